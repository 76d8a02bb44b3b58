#include "sketch/script.h"

#include <algorithm>
#include <cctype>
#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "lang/diagnostics.h"
#include "lang/format.h"
#include "lang/parse.h"

namespace drape::sketch {

namespace {

// Comment lines of at most `width` columns: "# " + first, "# " + indent + rest.
void comment(std::ostringstream& out, const std::string& text, const std::string& first = "",
             const std::string& indent = "", size_t width = 80) {
  // A number and its unit stay on one line.
  std::istringstream words(std::regex_replace(text, std::regex("([0-9]) (cm|m)\\b"), "$1\x01$2"));
  std::string word, line = "# " + first;
  bool empty = true;
  while (words >> word) {
    if (!empty && line.size() + 1 + word.size() > width) {
      std::replace(line.begin(), line.end(), '\x01', ' ');
      out << line << "\n";
      line = "# " + indent;
      empty = true;
    }
    line += (empty ? "" : " ") + word;
    empty = false;
  }
  std::replace(line.begin(), line.end(), '\x01', ' ');
  out << line << "\n";
}

std::string number(double v) {
  std::string s = fmt::format("{:.2f}", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

std::string style_identifier(const std::string& stem) {
  std::string id;
  for (char c : stem) id += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_';
  if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0])) || id[0] == '_') id = "sketch_" + id;
  return id;
}

std::string write_script(const Interpretation& r, const ScriptOptions& o) {
  const StyleRule* rule = nullptr;
  for (const auto& row : decision_table())
    if (row.style == r.style) rule = &row;
  std::ostringstream out;
  comment(out, fmt::format("Drawn as a sketch{} on {} and read by `drape sketch` as the standard style `{}` ({}).",
                           o.strokes_name.empty() ? "" : fmt::format(" (`{}`)", o.strokes_name),
                           o.body_description.empty() ? "the body" : o.body_description, r.style,
                           rule ? rule->title : r.style));
  if (rule) comment(out, fmt::format("The strokes show {}.", rule->reading));
  if (r.forced) {
    comment(out, fmt::format("The style was chosen with `--style {}`; the sketch's nearest were `{}` and `{}`.",
                             r.style, r.ranking[0].style, r.ranking[1].style));
  }
  out << "#\n# Inferred from the strokes:\n";
  for (const auto& line : r.inferred) comment(out, line, "- ", "  ");
  out << "#\n# Seen in the strokes, but the style has no parameter for it:\n";
  for (const auto& line : r.not_in_style) comment(out, line, "- ", "  ");
  out << fmt::format("style {} \"{}, from a sketch\"\n\n", o.style_name, rule ? rule->title : r.style);
  if (!o.body.empty()) out << "body " << o.body << "\n";
  out << "use " << r.style;
  for (size_t i = 0; i < r.params.size(); ++i) {
    const Param& p = r.params[i];
    out << (i == 0 ? " with " : ", ") << p.name << " = "
        << (p.centimetres ? fmt::format("{:.0f} cm", p.value * 100) : number(p.value) + " m");
  }
  out << "\n";
  // The formatter has the last word on layout.
  const std::string text = out.str();
  SourceFile src(o.style_name + ".drape", text);
  Diagnostics diags;
  ast::File tree = lang::Parse(src, diags);
  if (diags.has_errors()) return text;  // a bug here; `drape check` on the output says where
  return lang::Format(tree);
}

}  // namespace drape::sketch
