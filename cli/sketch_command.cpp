#include "cli/sketch_command.h"

#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "cli/driver.h"
#include "runtime/io/atomic_file.h"
#include "runtime/io/render.h"
#include "sketch/interpret.h"
#include "sketch/page.h"
#include "sketch/script.h"
#include "sketch/strokes.h"
#include "sketch/views.h"

namespace drape::cli {

namespace fs = std::filesystem;

namespace {

constexpr double kPixelsPerMetre = 300;         // the page
constexpr double kPicturePixelsPerMetre = 150;  // --png: small enough for docs

bool folder_exists_for(const std::string& out) {
  const fs::path parent = fs::path(out).parent_path();
  std::error_code ec;
  if (parent.empty() || fs::is_directory(parent, ec)) return true;
  std::cerr << fmt::format("drape: cannot write `{}`: the folder `{}` does not exist\n", out, parent.string());
  return false;
}

std::string describe(const sketch::SketchBodyRef& ref) {
  if (!ref.file.empty()) return fmt::format("the body `{}`", fs::path(ref.file).filename().string());
  return ref.preset.empty() || ref.preset == "default" ? "the default mannequin"
                                                       : fmt::format("the `{}` mannequin", ref.preset);
}

const runtime::Body* load_body(const sketch::SketchBodyRef& ref, runtime::BodyLibrary& bodies) {
  if (!ref.file.empty() && !fs::exists(ref.file)) {
    std::cerr << fmt::format("drape: cannot read body `{}`: no such file\n", ref.file);
    return nullptr;
  }
  BodyChoice choice{ref.file, ref.preset};
  std::string err;
  const runtime::Body* body = bodies.body(choice.spec(), &err);
  if (!body)
    std::cerr << "drape: " << err << "\n";
  else if (!body->is_human()) {
    std::cerr << "drape: a sketch needs a human body (with a waist and legs), not a simple solid\n";
    return nullptr;
  }
  return body;
}

}  // namespace

CLI::App* add_sketch_command(CLI::App& app, SketchOptions& o, CLI::App** new_command) {
  auto* sk = app.add_subcommand(
      "sketch", "Read strokes drawn on the sketch page as a style (`drape sketch new` writes the page)");
  sk->add_option("strokes", o.strokes, "The strokes the page saved (strokes.json)");
  sk->add_option("-o,--output", o.output, "Where to write the script (default: beside the strokes, NAME.drape)");
  sk->add_option("--body", o.body_file, "The body the strokes were drawn on (default: the one the strokes name)");
  sk->add_option("--preset", o.preset, "Built-in body preset: default, slim, broad, tall, short, child");
  sk->add_option("--style", o.style, "Use this style when the sketch is ambiguous (one of the two it names)");
  sk->add_option("--png", o.png, "Also draw the strokes on the body's front and side views into this PNG");
  sk->require_subcommand(0, 1);
  auto* nc = sk->add_subcommand("new", "Write the sketch page: one HTML file to open in a browser, nothing fetched");
  nc->add_option("-o,--output", o.output, "Where to write the page (default: sketch.html)");
  nc->add_option("--body", o.body_file, "Draw on this body (.glb, .gltf or .obj) instead of the built-in mannequin");
  nc->add_option("--preset", o.preset, "Built-in body preset: default, slim, broad, tall, short, child");
  *new_command = nc;
  return sk;
}

int run_sketch_new(const SketchOptions& o, runtime::BodyLibrary& bodies) {
  const std::string out = o.output.empty() ? "sketch.html" : o.output;
  if (!folder_exists_for(out)) return kExitUsage;
  sketch::SketchBodyRef ref{o.preset, o.body_file};
  const runtime::Body* body = load_body(ref, bodies);
  if (!body) return kExitUsage;
  const sketch::SketchBody sb = sketch::sketch_body_of(*body, describe(ref));
  const sketch::BodyViews views = sketch::render_body_views(*body, kPixelsPerMetre);
  std::string html, err;
  if (!sketch::make_page(views, sb, ref, &html, &err) || !runtime::write_file_atomic(out, html, &err)) {
    std::cerr << "drape: " << err << "\n";
    return kExitUsage;
  }
  std::cout << "wrote " << out << "\n";
  return kExitOk;
}

int run_sketch(const SketchOptions& o, runtime::BodyLibrary& bodies) {
  if (o.strokes.empty()) {
    std::cerr << "drape: give the strokes file (`drape sketch strokes.json -o my_drape.drape`), or write the page "
                 "first with `drape sketch new -o sketch.html`\n";
    return kExitUsage;
  }
  const auto text = read_text_file(o.strokes);
  if (!text) {
    std::cerr << fmt::format("drape: cannot read `{}`\n", o.strokes);
    return kExitUsage;
  }
  const std::string name = fs::path(o.strokes).filename().string();
  std::vector<std::string> errors;
  auto report = [&]() {
    for (const auto& e : errors) std::cerr << e << "\n";
    std::cerr << fmt::format("drape: `{}` was not read as a style; nothing was written\n", o.strokes);
    return kExitScript;
  };
  auto strokes = sketch::read_strokes(*text, name, &errors);
  if (!strokes) return report();
  if (!o.style.empty()) {
    bool known = false;
    for (const auto& row : sketch::decision_table()) known = known || row.style == o.style;
    if (!known) {
      std::cerr << fmt::format(
          "drape: `--style {}`: not one of the sketch's styles (dhoti_pleated, "
          "dhoti_tucked_back, kshatriya, lungi, sari_monk, wrap_around)\n",
          o.style);
      return kExitUsage;
    }
  }
  // The body: the command line's, else the one the strokes were drawn on.
  sketch::SketchBodyRef ref = strokes->body;
  if (!o.body_file.empty() || !o.preset.empty()) ref = {o.preset, o.body_file};
  const std::string out =
      o.output.empty() ? (fs::path(o.strokes).parent_path() / (fs::path(o.strokes).stem().string() + ".drape")).string()
                       : o.output;
  if (!folder_exists_for(out) || (!o.png.empty() && !folder_exists_for(o.png))) return kExitUsage;
  const runtime::Body* body = load_body(ref, bodies);
  if (!body) return kExitUsage;
  const sketch::SketchBody sb = sketch::sketch_body_of(*body, describe(ref));
  auto features = sketch::measure(*strokes, sb, name, &errors);
  if (!features) return report();
  const std::optional<std::string> forced = o.style.empty() ? std::nullopt : std::optional<std::string>(o.style);
  sketch::Interpretation r = sketch::interpret(*features, sb, forced);
  if (!r.confident && !r.forced) {
    errors.push_back(
        fmt::format("{}: error: the sketch fits no style well: the nearest are `{}` (distance {:.2f}) "
                    "and `{}` ({:.2f}); a clear sketch is within {:.2f} of one style",
                    name, r.ranking[0].style, r.ranking[0].distance, r.ranking[1].style, r.ranking[1].distance,
                    sketch::kConfident));
    for (const auto& d : sketch::doubts(*features)) errors.push_back(fmt::format("  note: {}", d));
    errors.push_back(fmt::format("  help: draw the strokes again, or choose with `--style {}` or `--style {}`",
                                 r.ranking[0].style, r.ranking[1].style));
    return report();
  }
  sketch::ScriptOptions so;
  so.style_name = sketch::style_identifier(fs::path(out).stem().string());
  so.strokes_name = name;
  so.body_description = sb.description;
  if (!ref.file.empty()) {
    // Relative to the script, as the language reads a `body file(...)` path.
    std::error_code ec;
    fs::path rel = fs::relative(fs::absolute(ref.file), fs::absolute(fs::path(out)).parent_path(), ec);
    so.body = fmt::format("file(\"{}\")", ec ? ref.file : rel.string());
  } else {
    so.body = fmt::format("preset({})", ref.preset.empty() ? "default" : ref.preset);
  }
  const std::string script = sketch::write_script(r, so);
  std::string err;
  if (!o.png.empty()) {
    const sketch::BodyViews views = sketch::render_body_views(*body, kPicturePixelsPerMetre);
    if (!runtime::write_png(sketch::strokes_picture(views, *strokes, sb.waist_height), o.png, &err)) {
      std::cerr << "drape: " << err << "\n";
      return kExitUsage;
    }
  }
  if (!runtime::write_file_atomic(out, script, &err)) {
    std::cerr << "drape: " << err << "\n";
    return kExitUsage;
  }
  std::string params;
  for (const auto& p : r.params)
    params += fmt::format("{}{} = {}", params.empty() ? "" : ", ", p.name,
                          p.centimetres ? fmt::format("{:.0f} cm", p.value * 100) : fmt::format("{:.2f} m", p.value));
  std::cout << fmt::format("wrote {} ({}: {})\n", out, r.style, params);
  if (!o.png.empty()) std::cout << "wrote " << o.png << "\n";
  return kExitOk;
}

}  // namespace drape::cli
