// The `drape` driver's shared steps: find and read a script, parse and
// compile it against a body, and turn a drape into writable scenes. This is
// the only code that links all three stages.
#pragma once
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "compiler/compile.h"
#include "compiler/schedule.h"
#include "lang/ast.h"
#include "lang/diagnostics.h"
#include "runtime/body/body_library.h"
#include "runtime/io/scene.h"
#include "runtime/pattern/pattern_library.h"
#include "runtime/player/player.h"

namespace drape::cli {

// Exit codes: 0 ok, 1 errors in the script, 2 usage or I/O errors.
inline constexpr int kExitOk = 0;
inline constexpr int kExitScript = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInterrupted = 130;

std::optional<std::string> read_text_file(const std::string& path);

// The standard library folder: $DRAPE_STDLIB, else stdlib/ beside the
// build folder, else the source tree the binary was built from.
std::string stdlib_dir();

// A script argument is a path (`examples/scarf.drape`) or a stdlib style's
// name (`toga_virilis`). Returns the path, or nullopt with a message.
std::optional<std::string> resolve_script(const std::string& arg, std::string* message);

// Where the body comes from on the command line.
struct BodyChoice {
  std::string file;    // --body FILE
  std::string preset;  // --preset NAME
  BodySpec spec() const;
};

// One compiled script, with everything that must stay alive with it.
struct Compiled {
  std::shared_ptr<const SourceFile> source;
  ast::File tree;
  std::optional<sched::Schedule> schedule;
};

// Parses and compiles `path`. Diagnostics go to `diags`; returns a Compiled
// whose `schedule` is empty when there were errors.
Compiled compile_file(const std::string& path, const std::string& text, const std::vector<compiler::Override>& sets,
                      const BodyChoice& body, runtime::BodyLibrary& bodies, runtime::PatternLibrary& patterns,
                      Diagnostics& diags, double finest_edge = 0.0);

// Parses `--set NAME=VALUE` items; false with a message when one is malformed.
bool parse_sets(const std::vector<std::string>& items, std::vector<compiler::Override>* out, std::string* message);

// The scene to write: the body (named `body`) and each garment (by its name),
// with the style and the body's landmarks in the extras.
runtime::Scene make_scene(const runtime::Body& body, const runtime::DrapeResult& drape, const sched::Schedule& s,
                          bool animate);

// The body alone (for `drape body --png`).
runtime::Scene body_scene(const runtime::Body& body);

}  // namespace drape::cli
