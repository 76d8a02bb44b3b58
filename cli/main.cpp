// `drape`: the thin driver over lang, compiler and runtime.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <iostream>
#include <limits>
#include <sstream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/diff_command.h"
#include "cli/driver.h"
#include "cli/fmt_command.h"
#include "cli/sketch_command.h"
#include "compiler/schedule_io.h"
#include "compiler/units.h"
#include "lang/parse.h"
#include "runtime/body/body.h"
#include "runtime/body/body_report.h"
#include "runtime/io/atomic_file.h"
#include "runtime/io/gltf_writer.h"
#include "runtime/io/obj_writer.h"
#include "runtime/io/render.h"

#ifndef DRAPE_VERSION
#define DRAPE_VERSION "0.0.0"
#endif

namespace fs = std::filesystem;
using namespace drape;
using namespace drape::cli;

namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void on_sigint(int) { g_interrupted.store(true); }

// A draft's cloth is meshed no finer than this (m): a preview in seconds,
// the folds coarser (`--quality draft`).
constexpr double kDraftEdge = 0.05;

struct CommonScriptOptions {
  std::vector<std::string> sets;
  std::string body_file;
  std::string preset;
  double finest_edge = 0.0;  // m; set by `run --quality draft`, not an option of its own
};

void add_body_options(CLI::App* cmd, CommonScriptOptions& o) {
  cmd->add_option("--set", o.sets, "Override a parameter or body measurement: NAME=VALUE (e.g. folds=10, body.height=1.62m)");
  cmd->add_option("--body", o.body_file, "Drape on this body (.glb, .gltf or .obj) instead of the built-in mannequin");
  cmd->add_option("--preset", o.preset, "Built-in body preset: default, slim, broad, tall, short, child");
}

// " (near shoulder.left)": the point landmark nearest to p, for saying
// where in the drape something happened; empty when the body has none.
std::string nearest_point_landmark(const runtime::Body& body, const Eigen::Vector3d& p) {
  std::string best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& name : body.landmark_names()) {
    const auto l = body.landmark(name);
    if (!l || l->kind != Landmark::Kind::Point) continue;
    const double d = (l->point - p).norm();
    if (d < best_d) {
      best_d = d;
      best = name;
    }
  }
  return best.empty() ? "" : fmt::format(" (near {})", best);
}

// Reads, parses and compiles one script; prints diagnostics. Returns an exit code
// (0 when the schedule is ready).
int load_and_compile(const std::string& arg, const CommonScriptOptions& o, runtime::BodyLibrary& bodies,
                     runtime::PatternLibrary& patterns, Compiled* out, std::string* path_out = nullptr) {
  std::string msg;
  auto path = resolve_script(arg, &msg);
  if (!path) {
    std::cerr << "drape: " << msg << "\n";
    return kExitUsage;
  }
  std::optional<std::string> text;
  if (*path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    text = ss.str();
    *path = "<stdin>";
  } else {
    text = read_text_file(*path);
  }
  if (!text) {
    std::cerr << fmt::format("drape: cannot read `{}`\n", *path);
    return kExitUsage;
  }
  std::vector<compiler::Override> sets;
  if (!parse_sets(o.sets, &sets, &msg)) {
    std::cerr << "drape: " << msg << "\n";
    return kExitUsage;
  }
  if (!o.body_file.empty() && !fs::exists(o.body_file)) {
    std::cerr << fmt::format("drape: cannot read body `{}`: no such file\n", o.body_file);
    return kExitUsage;
  }
  BodyChoice choice{o.body_file, o.preset};
  Diagnostics diags;
  *out = compile_file(*path, *text, sets, choice, bodies, patterns, diags, o.finest_edge);
  diags.render(std::cerr);
  if (path_out) *path_out = *path;
  if (!out->schedule) {
    // A body that cannot be loaded is an I/O problem, not a script error.
    for (const auto& d : diags.all())
      if (d.code == "D0601" && !o.body_file.empty()) return kExitUsage;
    return kExitScript;
  }
  return kExitOk;
}

std::string with_extension(const std::string& path, const std::string& ext) {
  fs::path p(path);
  p.replace_extension(ext);
  return p.string();
}

bool is_terminal() { return isatty(fileno(stderr)) != 0; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"drape: drape unstitched garments (togas, dhotis, saris) on a body from a .drape script"};
  app.set_version_flag("--version", std::string("drape ") + DRAPE_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  runtime::BodyLibrary bodies;
  runtime::PatternLibrary patterns;
  int exit_code = kExitOk;

  // ---------------------------------------------------------------- run
  auto* run = app.add_subcommand("run", "Drape a script (a file or a standard style's name) and write a .glb and a PNG preview");
  std::string run_script, run_out, run_png, run_report, run_obj, run_frames, run_quality = "normal";
  CommonScriptOptions run_opts;
  bool run_quiet = false, run_animate = false, run_no_png = false, run_no_self = false;
  double run_fps = 0, run_until = 0;
  int run_threads = 0;
  run->add_option("script", run_script, "The .drape file, or a standard style's name (see `drape list`)")->required();
  run->add_option("-o,--output", run_out, "Where to write the glTF binary (default: next to the script, or ./NAME.glb for a standard style)");
  run->add_option("--png", run_png, "Where to write the preview picture (default: beside the .glb)");
  run->add_flag("--no-png", run_no_png, "Do not write a preview picture");
  run->add_option("--obj", run_obj, "Also write the body and garments as an OBJ file");
  run->add_option("--report", run_report, "Write the end-of-run report as JSON");
  run->add_option("--frames", run_frames, "Write the cloth at each frame as OBJ files into this folder");
  run->add_option("--fps", run_fps, "Frames per second for --frames and --animate (default 24)");
  run->add_flag("--animate", run_animate, "Put the draping itself into the .glb as an animation");
  run->add_option("--until", run_until, "Stop after this many simulated seconds, to see the drape half way (expectations are still checked)")
      ->check(CLI::PositiveNumber);
  run->add_option("--quality", run_quality,
                  "draft, normal or high: how finely time is stepped; a draft also meshes the cloth no finer than 5 cm, "
                  "unless --set resolution=... says otherwise")
      ->check(CLI::IsMember({"draft", "normal", "high"}));
  run->add_option("--threads", run_threads, "Threads for the solver (default: all cores)");
  run->add_flag("-q,--quiet", run_quiet, "No progress line and no summary");
  run->add_flag("--no-self-collision", run_no_self, "Let the cloth pass through itself (faster; layers may cross)");
  add_body_options(run, run_opts);

  // ---------------------------------------------------------------- check
  auto* check = app.add_subcommand("check", "Compile scripts without simulating: every error, no output");
  std::vector<std::string> check_files;
  CommonScriptOptions check_opts;
  check->add_option("scripts", check_files, "The .drape files (or standard style names)")->required();
  add_body_options(check, check_opts);

  // ---------------------------------------------------------------- compile
  auto* comp = app.add_subcommand("compile", "Compile a script and print its schedule, its JSON form or its syntax tree");
  std::string comp_file, comp_emit = "schedule";
  CommonScriptOptions comp_opts;
  comp->add_option("script", comp_file, "The .drape file")->required();
  comp->add_option("--emit", comp_emit, "schedule (canonical text), json, or tree")
      ->check(CLI::IsMember({"schedule", "json", "tree"}));
  add_body_options(comp, comp_opts);

  // ---------------------------------------------------------------- fmt
  auto* fmtc = app.add_subcommand("fmt", "Rewrite scripts in the canonical layout");
  std::vector<std::string> fmt_files;
  bool fmt_check = false, fmt_diff = false;
  fmtc->add_option("files", fmt_files, "The .drape files (`-` reads standard input)")->required();
  fmtc->add_flag("--check", fmt_check, "Change nothing; exit 1 and name the files that would change");
  fmtc->add_flag("--diff", fmt_diff, "Change nothing; print what would change as a unified diff");

  // ---------------------------------------------------------------- diff
  auto* diffc = app.add_subcommand("diff", "Say what changed between two scripts' schedules");
  std::string diff_a, diff_b;
  CommonScriptOptions diff_opts;
  diffc->add_option("old", diff_a, "The old script")->required();
  diffc->add_option("new", diff_b, "The new script")->required();
  add_body_options(diffc, diff_opts);

  // ---------------------------------------------------------------- body
  auto* bodyc = app.add_subcommand("body", "Print a body's measurements and landmarks; --png draws them");
  CommonScriptOptions body_opts;
  bool body_as_json = false;
  std::string body_png;
  add_body_options(bodyc, body_opts);
  bodyc->add_flag("--json", body_as_json, "Machine-readable output with the names the language uses");
  bodyc->add_option("--png", body_png, "Render the body with its landmarks marked");

  // ---------------------------------------------------------------- list / new
  auto* list = app.add_subcommand("list", "List the standard library's styles");
  auto* newc = app.add_subcommand("new", "Start a new style file from an existing style");
  std::string new_name, new_from;
  newc->add_option("name", new_name, "The new style's name (writes NAME.drape)")->required();
  newc->add_option("--from", new_from, "The standard style to start from")->required();

  // ---------------------------------------------------------------- sketch
  SketchOptions sketch_opts;
  CLI::App* sketch_new = nullptr;
  auto* sketchc = add_sketch_command(app, sketch_opts, &sketch_new);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  }

  if (*run) {
    Compiled c;
    std::string path;
    // A draft is meshed at 5 cm or coarser, unless the user names a resolution.
    const bool resolution_set = std::any_of(run_opts.sets.begin(), run_opts.sets.end(),
                                            [](const std::string& s) { return s.rfind("resolution=", 0) == 0; });
    if (run_quality == "draft" && !resolution_set) run_opts.finest_edge = kDraftEdge;
    int rc = load_and_compile(run_script, run_opts, bodies, patterns, &c, &path);
    if (rc != kExitOk) return rc;
    const sched::Schedule& s = *c.schedule;
    if (s.garments.empty()) {
      std::cerr << fmt::format("drape: `{}` declares no garment: there is nothing to drape\n", path);
      return kExitScript;
    }
    std::string err;
    const runtime::Body* body = bodies.body(s.body, &err);
    if (!body) {
      std::cerr << "drape: " << err << "\n";
      return kExitUsage;
    }
    // Outputs: next to the script, or in the current folder for a standard style.
    std::string glb = run_out;
    if (glb.empty()) {
      bool is_stdlib = path.rfind(stdlib_dir(), 0) == 0;
      glb = is_stdlib ? fs::path(path).stem().string() + ".glb" : with_extension(path, ".glb");
    }
    std::string png = run_no_png ? "" : (run_png.empty() ? with_extension(glb, ".png") : run_png);
    // Say now, not after minutes of simulation, when an output cannot be written.
    for (const std::string& out : {glb, png, run_report, run_obj}) {
      if (out.empty()) continue;
      fs::path parent = fs::path(out).parent_path();
      std::error_code ec;
      if (!parent.empty() && !fs::is_directory(parent, ec)) {
        std::cerr << fmt::format("drape: cannot write `{}`: the folder `{}` does not exist\n", out, parent.string());
        return kExitUsage;
      }
    }
    if (run_fps <= 0) run_fps = 24;
    runtime::PlayOptions po;
    po.threads = run_threads;
    po.self_collision = !run_no_self;
    po.quality = run_quality == "draft" ? runtime::Quality::Draft
                 : run_quality == "high" ? runtime::Quality::High
                                         : runtime::Quality::Normal;
    if (po.quality == runtime::Quality::Draft) po.frame_dt = 1.0 / 40.0;
    po.record_fps = (run_animate || !run_frames.empty()) ? run_fps : 0;
    po.until = run_until;
    po.cancel = &g_interrupted;
    bool tty = is_terminal() && !run_quiet;
    auto progress_text = [](const runtime::Progress& p) {
      std::string what = p.statement ? fmt::format("{}:{} {}", p.statement->file, p.statement->line, p.statement->text) : "settling";
      if (what.size() > 56) what = what.substr(0, 53) + "...";
      return fmt::format("[{:5.1f}/{:.1f} s] {} | {:.0f} substeps/s | ETA {:.0f} s", p.simulated, p.duration, what,
                         p.substeps_per_second, p.eta);
    };
    if (tty) {
      po.progress = [progress_text](const runtime::Progress& p) {
        std::cerr << "\r\033[K" << progress_text(p) << std::flush;
      };
    } else if (!run_quiet) {
      // Into a log: a line when a new statement starts playing, and every
      // 30 s of wall time between.
      po.progress = [progress_text, last_wall = -1e9, last = static_cast<const sched::SourceRef*>(nullptr)](
                        const runtime::Progress& p) mutable {
        if (p.statement == last && p.wall - last_wall < 30.0) return;
        last = p.statement;
        last_wall = p.wall;
        std::cerr << progress_text(p) << "\n" << std::flush;
      };
    }
    std::signal(SIGINT, on_sigint);
    runtime::DrapeResult result;
    if (!runtime::Play(s, *body, patterns, po, &result, &err)) {
      if (tty) std::cerr << "\n";
      std::cerr << "drape: " << err << "\n";
      return kExitUsage;
    }
    std::signal(SIGINT, SIG_DFL);
    if (tty) std::cerr << "\r\033[K";
    if (result.cancelled) {
      std::cerr << "drape: interrupted; nothing was written\n";
      return kExitInterrupted;
    }
    for (const auto& p : result.problems)
      std::cerr << fmt::format("{}:{}:{}: {}: {}\n", p.source.file, p.source.line, p.source.column,
                               p.error ? "error" : "warning", p.message);
    runtime::Scene scene = make_scene(*body, result, s, run_animate);
    if (!runtime::write_glb(scene, glb, &err)) {
      std::cerr << "drape: " << err << "\n";
      return kExitUsage;
    }
    if (!png.empty()) {
      runtime::Scene still = make_scene(*body, result, s, false);
      runtime::PreviewOptions pv;
      if (!runtime::render_preview_png(still, pv, png, &err)) {
        std::cerr << "drape: " << err << "\n";
        return kExitUsage;
      }
    }
    if (!run_obj.empty() && !runtime::write_obj(make_scene(*body, result, s, false), run_obj, &err)) {
      std::cerr << "drape: " << err << "\n";
      return kExitUsage;
    }
    if (!run_frames.empty()) {
      std::error_code ec;
      fs::create_directories(run_frames, ec);
      size_t frames = result.garments.empty() ? 0 : result.garments[0].frames.size();
      for (size_t k = 0; k < frames; ++k) {
        runtime::Scene fr;
        for (const auto& g : result.garments) {
          runtime::SceneMesh m;
          m.name = g.name;
          m.positions = g.frames[k];
          m.triangles = g.triangles;
          m.uvs = g.uvs;
          fr.meshes.push_back(std::move(m));
        }
        if (!runtime::write_obj(fr, fmt::format("{}/frame_{:05d}.obj", run_frames, k), &err)) {
          std::cerr << "drape: " << err << "\n";
          return kExitUsage;
        }
      }
    }
    nlohmann::json report = runtime::report_json(result, s);
    if (!run_report.empty() && !runtime::write_file_atomic(run_report, report.dump(2) + "\n", &err)) {
      std::cerr << "drape: " << err << "\n";
      return kExitUsage;
    }
    int passed = 0;
    for (const auto& e : result.expectations) passed += e.passed;
    if (!run_quiet) {
      std::cerr << fmt::format(
          "drape: {} {} {:.1f} s ({:.1f} s simulated, {} substeps, {} vertices, {} triangles{})\n",
          s.style.empty() ? path : s.style, result.blew_up_at >= 0 ? "blew up and stopped after" : "draped in",
          result.wall_seconds, result.simulated_seconds, result.substeps, result.vertices, result.triangles,
          run_opts.finest_edge > 0
              ? fmt::format("; a draft: the cloth meshed at {:.0f} cm or coarser, --quality normal for its folds",
                            run_opts.finest_edge * 100)
              : std::string());
      std::cerr << fmt::format(
          "  strain max {:.1f}%{} mean {:.2f}%, penetrations {}, self-intersections {}, kinetic energy {:.2g} J\n",
          result.strain_max * 100, nearest_point_landmark(*body, result.strain_max_at), result.strain_mean * 100,
          result.penetration_count, result.self_intersections, result.kinetic_energy_end);
      for (const auto& e : result.expectations)
        std::cerr << fmt::format("  expect {}: {} ({})\n", e.text, e.passed ? "passed" : "FAILED", e.detail);
    }
    std::cout << "wrote " << glb << "\n";
    if (!png.empty()) std::cout << "wrote " << png << "\n";
    if (!run_report.empty()) std::cout << "wrote " << run_report << "\n";
    if (!run_obj.empty()) std::cout << "wrote " << run_obj << "\n";
    const bool blew_up = result.blew_up_at >= 0;
    return !blew_up && passed == static_cast<int>(result.expectations.size()) ? kExitOk : kExitScript;
  }

  if (*check) {
    int worst = kExitOk;
    for (const auto& f : check_files) {
      Compiled c;
      int rc = load_and_compile(f, check_opts, bodies, patterns, &c);
      worst = std::max(worst, rc);
    }
    if (worst == kExitOk) std::cerr << fmt::format("drape: {} script{} ok\n", check_files.size(), check_files.size() == 1 ? "" : "s");
    return worst;
  }

  if (*comp) {
    if (comp_emit == "tree") {
      std::string msg;
      auto path = resolve_script(comp_file, &msg);
      if (!path) {
        std::cerr << "drape: " << msg << "\n";
        return kExitUsage;
      }
      auto text = read_text_file(*path);
      if (!text) {
        std::cerr << fmt::format("drape: cannot read `{}`\n", *path);
        return kExitUsage;
      }
      SourceFile src(*path, *text);
      Diagnostics diags;
      ast::File tree = lang::Parse(src, diags);
      diags.render(std::cerr);
      if (diags.has_errors()) return kExitScript;
      std::cout << lang::DumpTree(tree, true);
      return kExitOk;
    }
    Compiled c;
    int rc = load_and_compile(comp_file, comp_opts, bodies, patterns, &c);
    if (rc != kExitOk) return rc;
    if (comp_emit == "json") std::cout << sched::to_json(*c.schedule).dump(1) << "\n";
    else std::cout << sched::to_text(*c.schedule);
    return kExitOk;
  }

  if (*sketchc) return *sketch_new ? run_sketch_new(sketch_opts, bodies) : run_sketch(sketch_opts, bodies);

  if (*fmtc) return run_fmt(fmt_files, fmt_check, fmt_diff, std::cout, std::cerr);

  if (*diffc) {
    Compiled a, b;
    int rc = load_and_compile(diff_a, diff_opts, bodies, patterns, &a);
    if (rc != kExitOk) return rc;
    rc = load_and_compile(diff_b, diff_opts, bodies, patterns, &b);
    if (rc != kExitOk) return rc;
    std::string text = describe_schedule_diff(*a.schedule, *b.schedule);
    std::cout << text;
    return kExitOk;
  }

  if (*bodyc) {
    BodyChoice choice{body_opts.body_file, body_opts.preset};
    BodySpec spec = choice.spec();
    std::vector<compiler::Override> sets;
    std::string msg;
    if (!parse_sets(body_opts.sets, &sets, &msg)) {
      std::cerr << "drape: " << msg << "\n";
      return kExitUsage;
    }
    for (const auto& s : sets) {
      if (s.name.rfind("body.", 0) != 0) {
        std::cerr << fmt::format("drape: `--set {}`: `drape body` takes body measurements only (body.NAME=VALUE)\n", s.name);
        return kExitUsage;
      }
      // Parse the value with the language's units.
      auto src = std::make_shared<const SourceFile>("--set " + s.name, "param x = " + s.value + "\n");
      Diagnostics diags;
      diags.keep(src);
      ast::File parsed = lang::Parse(*src, diags);
      const ast::NumberLit* num = nullptr;
      if (!parsed.statements.empty())
        if (auto* p = std::get_if<ast::ParamDecl>(&parsed.statements[0].node))
          num = std::get_if<ast::NumberLit>(&p->default_value->node);
      auto unit = num ? parse_unit(num->unit.empty() ? "m" : num->unit) : std::nullopt;
      if (!num || !unit) {
        diags.render(std::cerr);
        std::cerr << fmt::format("drape: `--set {}={}`: give a number with a unit, e.g. 1.62m\n", s.name, s.value);
        return kExitUsage;
      }
      spec.params[s.name.substr(5)] = num->value * unit->scale;
    }
    std::string err;
    const runtime::Body* body = bodies.body(spec, &err);
    if (!body) {
      std::cerr << "drape: " << err << "\n";
      return kExitUsage;
    }
    for (const auto& w : body->warnings()) std::cerr << "drape: warning: " << w << "\n";
    nlohmann::json j = runtime::describe_body_json(*body);
    if (body_as_json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << body->describe() << "\n\nmeasurements:\n";
      for (const auto& m : body->measurement_names())
        if (auto v = body->measurement(m)) std::cout << fmt::format("  body.{:<18} {:.3f} m\n", m, *v);
      std::cout << "\nlandmarks:\n";
      for (const auto& l : body->landmark_names()) {
        if (auto lm = body->landmark(l))
          std::cout << fmt::format("  {:<20} ({:+.3f}, {:+.3f}, {:+.3f}){}\n", l, lm->point.x(), lm->point.y(), lm->point.z(),
                                   lm->kind == Landmark::Kind::Ring    ? "  ring"
                                   : lm->kind == Landmark::Kind::Chain ? "  limb"
                                                                       : "");
      }
    }
    if (!body_png.empty()) {
      runtime::Scene scene = body_scene(*body);
      runtime::PreviewOptions pv;
      for (const auto& l : body->landmark_names()) {
        auto lm = body->landmark(l);
        if (!lm || lm->kind == Landmark::Kind::Chain) continue;
        runtime::Marker m;
        m.position = lm->point;
        pv.markers.push_back(m);
      }
      if (!runtime::render_preview_png(scene, pv, body_png, &err)) {
        std::cerr << "drape: " << err << "\n";
        return kExitUsage;
      }
      std::cout << "wrote " << body_png << "\n";
    }
    return kExitOk;
  }

  if (*list) {
    std::error_code ec;
    std::vector<std::pair<std::string, std::string>> styles;
    for (const auto& e : fs::directory_iterator(stdlib_dir(), ec)) {
      if (e.path().extension() != ".drape") continue;
      auto text = read_text_file(e.path().string());
      if (!text) continue;
      SourceFile src(e.path().string(), *text);
      Diagnostics diags;
      ast::File tree = lang::Parse(src, diags);
      for (const auto& st : tree.statements) {
        if (auto* sd = std::get_if<ast::StyleDecl>(&st.node)) {
          styles.emplace_back(sd->name.text, sd->title ? sd->title->value : "");
          break;
        }
      }
    }
    std::sort(styles.begin(), styles.end());
    for (const auto& [n, t] : styles) std::cout << fmt::format("{:<20} {}\n", n, t);
    return kExitOk;
  }

  if (*newc) {
    std::string msg;
    auto from = resolve_script(new_from, &msg);
    if (!from) {
      std::cerr << "drape: " << msg << "\n";
      return kExitUsage;
    }
    auto text = read_text_file(*from);
    if (!text) {
      std::cerr << fmt::format("drape: cannot read `{}`\n", *from);
      return kExitUsage;
    }
    std::string out = new_name + ".drape";
    if (fs::exists(out)) {
      std::cerr << fmt::format("drape: `{}` already exists; not overwriting it\n", out);
      return kExitUsage;
    }
    // Rename the style; keep everything else for the user to vary.
    std::string body = *text;
    std::string old_name = fs::path(*from).stem().string();
    auto pos = body.find("style " + old_name);
    if (pos != std::string::npos) body.replace(pos, 6 + old_name.size(), "style " + new_name);
    body = fmt::format("# Started from the standard style `{}` with `drape new`.\n", old_name) + body;
    std::string err;
    if (!runtime::write_file_atomic(out, body, &err)) {
      std::cerr << "drape: " << err << "\n";
      return kExitUsage;
    }
    std::cout << "wrote " << out << "\n";
    return kExitOk;
  }
  return exit_code;
}
