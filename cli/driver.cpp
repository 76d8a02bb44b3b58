#include "cli/driver.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "lang/parse.h"
#include "runtime/body/body.h"

namespace drape::cli {

namespace fs = std::filesystem;

std::optional<std::string> read_text_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return ss.str();
}

namespace {

std::string executable_dir() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.parent_path().string();
}

}  // namespace

std::string stdlib_dir() {
  if (const char* env = std::getenv("DRAPE_STDLIB"); env && *env) return env;
  std::error_code ec;
  std::string exe = executable_dir();
  for (const char* rel : {"/../../stdlib", "/../stdlib", "/stdlib"}) {
    fs::path p = fs::path(exe + rel);
    if (!exe.empty() && fs::exists(p / "materials.drape", ec)) return fs::weakly_canonical(p, ec).string();
  }
#ifdef DRAPE_STDLIB_DIR
  return DRAPE_STDLIB_DIR;
#else
  return "stdlib";
#endif
}

std::optional<std::string> resolve_script(const std::string& arg, std::string* message) {
  std::error_code ec;
  if (arg == "-") return arg;
  if (fs::is_regular_file(arg, ec)) return arg;
  bool looks_like_name = arg.find('/') == std::string::npos && arg.find('.') == std::string::npos;
  if (looks_like_name) {
    fs::path p = fs::path(stdlib_dir()) / (arg + ".drape");
    if (fs::is_regular_file(p, ec)) return p.string();
    *message = fmt::format("no file `{}` and no standard style `{}` (see `drape list`)", arg, arg);
    return std::nullopt;
  }
  *message = fmt::format("cannot read `{}`: no such file", arg);
  return std::nullopt;
}

BodySpec BodyChoice::spec() const {
  BodySpec s;
  if (!file.empty()) {
    s.kind = "file";
    s.name = file;
  } else {
    s.kind = "preset";
    s.name = preset.empty() ? "default" : preset;
  }
  return s;
}

bool parse_sets(const std::vector<std::string>& items, std::vector<compiler::Override>* out, std::string* message) {
  for (const auto& item : items) {
    auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      *message = fmt::format("`--set {}`: write NAME=VALUE, e.g. `--set folds=10` or `--set body.height=1.62m`", item);
      return false;
    }
    out->push_back({item.substr(0, eq), item.substr(eq + 1)});
  }
  return true;
}

Compiled compile_file(const std::string& path, const std::string& text, const std::vector<compiler::Override>& sets,
                      const BodyChoice& body, runtime::BodyLibrary& bodies, runtime::PatternLibrary& patterns,
                      Diagnostics& diags, double finest_edge) {
  Compiled c;
  c.source = std::make_shared<const SourceFile>(path, text);
  diags.keep(c.source);
  c.tree = lang::Parse(*c.source, diags);
  if (diags.has_errors()) return c;
  compiler::CompileOptions opt;
  opt.overrides = sets;
  opt.finest_edge = finest_edge;
  opt.default_body = body.spec();
  opt.stdlib_dir = stdlib_dir();
  opt.read_file = [](const std::string& p) { return read_text_file(p); };
  c.schedule = compiler::Compile(c.tree, *c.source, bodies, patterns, opt, diags);
  return c;
}

namespace {

nlohmann::json landmarks_json(const runtime::Body& body) {
  nlohmann::json lms = nlohmann::json::object();
  for (const auto& name : body.landmark_names()) {
    if (auto lm = body.landmark(name)) lms[name] = {lm->point.x(), lm->point.y(), lm->point.z()};
  }
  return lms;
}

}  // namespace

runtime::Scene body_scene(const runtime::Body& body) {
  runtime::Scene s;
  s.meshes.push_back(runtime::body_scene_mesh(body));
  s.extras = {{"drape", {{"body", body.describe()}, {"landmarks", landmarks_json(body)}}}};
  return s;
}

runtime::Scene make_scene(const runtime::Body& body, const runtime::DrapeResult& drape, const sched::Schedule& s,
                          bool animate) {
  runtime::Scene scene;
  scene.meshes.push_back(runtime::body_scene_mesh(body));
  for (const auto& g : drape.garments) {
    runtime::SceneMesh m;
    m.name = g.name;
    m.positions = g.positions;
    m.triangles = g.triangles;
    m.uvs = g.uvs;
    m.color = {g.color.r, g.color.g, g.color.b};
    m.vertex_colors = g.vertex_colors;
    m.double_sided = true;
    m.roughness = 0.9;
    if (animate) m.frames = g.frames;
    scene.meshes.push_back(std::move(m));
  }
  if (animate) scene.fps = drape.record_fps;
  scene.extras = {{"drape", {{"style", s.style}, {"title", s.title}, {"landmarks", landmarks_json(body)}}}};
  return scene;
}

}  // namespace drape::cli
