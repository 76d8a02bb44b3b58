// Compile time of every script in stdlib/ and examples/ against the built-in
// default body (target: under 50 ms each). The body is built once first, as
// `drape run` builds it before compiling; the time measured is parse +
// compile (names, units, the pattern mesh and selections on it, paths
// against the body, lowering), the median of several runs.
//   bench_compile [RUNS [FILTER]]   FILTER: time only paths containing it
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "compiler/compile.h"
#include "lang/parse.h"
#include "runtime/body/body_library.h"
#include "runtime/pattern/pattern_library.h"

namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  const std::string only = argc > 2 ? argv[2] : "";  // time only the scripts whose path contains this
  const fs::path root = DRAPE_SOURCE_DIR;
  std::vector<fs::path> scripts;
  for (const char* dir : {"stdlib", "examples"})
    for (const auto& e : fs::directory_iterator(root / dir))
      if (e.path().extension() == ".drape" && e.path().string().find(only) != std::string::npos)
        scripts.push_back(e.path());
  std::sort(scripts.begin(), scripts.end());

  drape::runtime::BodyLibrary bodies;
  drape::runtime::PatternLibrary patterns;
  using Clock = std::chrono::steady_clock;
  // Warm up: build the default body (and its landmarks) once.
  {
    auto t0 = Clock::now();
    drape::SourceFile src("warm.drape", "garment g = rectangle(1 m, 1 m)\nplace g at chest.left\nsettle 1 s\n");
    drape::Diagnostics diags;
    auto tree = drape::lang::Parse(src, diags);
    drape::compiler::CompileOptions opt;
    (void)drape::compiler::Compile(tree, src, bodies, patterns, opt, diags);
    fmt::print("default body built in {:.2f} s (once, not counted)\n",
               std::chrono::duration<double>(Clock::now() - t0).count());
  }
  fmt::print("{:<34} {:>10} {:>10} {:>8}\n", "script", "median ms", "best ms", "tracks");
  double worst = 0;
  for (const auto& path : scripts) {
    const std::string text = read(path);
    const std::string rel = fs::relative(path, root).string();
    std::vector<double> ms;
    size_t tracks = 0;
    bool ok = true;
    for (int r = 0; r < runs; ++r) {
      auto t0 = Clock::now();
      drape::SourceFile src(rel, text);
      drape::Diagnostics diags;
      auto tree = drape::lang::Parse(src, diags);
      drape::compiler::CompileOptions opt;
      opt.stdlib_dir = (root / "stdlib").string();
      opt.read_file = [](const std::string& p) -> std::optional<std::string> {
        if (!fs::exists(p)) return std::nullopt;
        return read(p);
      };
      auto s = drape::compiler::Compile(tree, src, bodies, patterns, opt, diags);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      ok = ok && s.has_value();
      if (s) tracks = s->tracks.size();
    }
    std::sort(ms.begin(), ms.end());
    const double median = ms[ms.size() / 2];
    worst = std::max(worst, median);
    fmt::print("{:<34} {:>10.2f} {:>10.2f} {:>8}{}\n", rel, median, ms.front(), tracks, ok ? "" : "  (errors)");
  }
  fmt::print("slowest median: {:.2f} ms (target < 50 ms)\n", worst);
  return 0;
}
