// The `.drape` script a sketch becomes: the chosen standard style with the
// inferred parameters, a comment saying where it came from and what was
// inferred, in the formatter's canonical layout.
#pragma once
#include <string>

#include "sketch/interpret.h"

namespace drape::sketch {

struct ScriptOptions {
  std::string style_name = "my_drape";  // the new style's name (an identifier)
  std::string strokes_name;             // the strokes file as the user named it (no folders)
  std::string body;                     // the `body` line's value, e.g. "preset(default)"; empty: none
  std::string body_description;         // "the default mannequin"
};

// A name the language accepts for a style, made from a file's stem
// ("my drape-2" -> "my_drape_2", "2x" -> "sketch_2x").
std::string style_identifier(const std::string& stem);

// The script text, formatted (lang::Format). Requires interpretation.style
// to be a style of decision_table().
std::string write_script(const Interpretation& interpretation, const ScriptOptions& options);

}  // namespace drape::sketch
