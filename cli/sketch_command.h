// `drape sketch new` (the sketch page) and `drape sketch STROKES.json` (the
// strokes read as a style): the CLI side of sketch/ (docs/sketch.md).
#pragma once
#include <string>

#include <CLI/CLI.hpp>

#include "runtime/body/body_library.h"

namespace drape::cli {

struct SketchOptions {
  std::string strokes;  // the strokes file (`drape sketch FILE`)
  std::string output;   // -o: the page (new) or the script
  std::string body_file, preset;
  std::string style;  // --style: choose this style when the sketch is ambiguous
  std::string png;    // --png: a picture of the strokes on the body
};

// Adds `sketch` (and its `new`) to `app`; returns the `sketch` subcommand.
CLI::App* add_sketch_command(CLI::App& app, SketchOptions& options, CLI::App** new_command);

// Exit codes as cli/driver.h: 1 for strokes that cannot be read as a style,
// 2 for usage and I/O errors. Nothing is written on failure.
int run_sketch_new(const SketchOptions& options, runtime::BodyLibrary& bodies);
int run_sketch(const SketchOptions& options, runtime::BodyLibrary& bodies);

}  // namespace drape::cli
