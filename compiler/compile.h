// The compiler's entry point: a checked syntax tree, a body and a pattern
// source in; the schedule out. Everything a user can get wrong without
// simulating is reported here, at its span.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compiler/body_info.h"
#include "compiler/pattern_info.h"
#include "compiler/schedule.h"
#include "lang/ast.h"
#include "lang/diagnostics.h"

namespace drape::compiler {

// `--set NAME=VALUE` from the command line: `folds=10`, `body.height=1.62m`.
struct Override {
  std::string name;
  std::string value;  // source text of an expression, unit-checked like source
};

struct CompileOptions {
  std::vector<Override> overrides;
  BodySpec default_body;           // used when the script has no `body` statement
  std::string stdlib_dir;          // where `use NAME` looks for NAME.drape
  // Reads a file for `use`; returns nullopt when it cannot be read.
  std::function<std::optional<std::string>(const std::string& path)> read_file;
  double settle_gap = 0.5;         // s between consecutive actions
  double final_settle = 1.0;       // s after the last action
  // When above zero, every garment is meshed no finer than this edge
  // length (m), whatever its `resolution` says: `drape run --quality draft`
  // previews a style at 5 cm.
  double finest_edge = 0.0;
};

// Compiles `file` (parsed from `source`). Returns nullopt when there were
// errors (all of them are in `diags`). `source` must outlive `diags`.
std::optional<sched::Schedule> Compile(const ast::File& file, const SourceFile& source, BodySource& bodies,
                                       PatternSource& patterns, const CompileOptions& options,
                                       Diagnostics& diags);

}  // namespace drape::compiler
