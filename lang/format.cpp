// The canonical formatter. One form for everything:
// - one statement a line, keywords as the grammar spells them, single spaces;
// - `a + b` around binary operators, `name: value` and `, ` in calls;
// - garment properties and the body of `together { }` indented 2 spaces;
// - comments where they were: whole-line comments above their statement at
//   its indentation, a trailing comment after two spaces (`x = 1  # note`);
// - at most one blank line between statements, none at the start of a
//   block, one newline at the end of the file;
// - numbers and units exactly as written, with one space between (`12 cm`);
// - a line longer than 100 columns (bytes, not counting a trailing comment)
//   is filled: broken after the commas of call arguments, as late as fits,
//   continuation lines indented 4 more spaces.
#include "lang/format.h"

#include <string>

namespace drape::lang {
namespace {

constexpr size_t kMaxColumns = 100;
// Marks a place after a call argument's comma where a long line may break.
// Never part of the output: strings cannot hold control characters.
constexpr char kBreak = '\x01';

void append_quoted(std::string& out, const std::string& s) {
  out += '"';
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  out += '"';
}

void append_name(std::string& out, const ast::Name& n) {
  for (size_t i = 0; i < n.parts.size(); ++i) {
    if (i) out += '.';
    out += n.parts[i].text;
  }
}

// Parentheses are in the tree (Paren), so an expression prints as written:
// the parser only nests operators the way precedence allows.
void append_expr(std::string& out, const ast::Expr& e) {
  std::visit(
      [&](const auto& n) {
        using T = std::decay_t<decltype(n)>;
        if constexpr (std::is_same_v<T, ast::NumberLit>) {
          out += n.text;
          if (!n.unit.empty()) {
            out += ' ';
            out += n.unit;
          }
        } else if constexpr (std::is_same_v<T, ast::StringLit>) {
          append_quoted(out, n.value);
        } else if constexpr (std::is_same_v<T, ast::ColorLit>) {
          out += n.hex;
        } else if constexpr (std::is_same_v<T, ast::Name>) {
          append_name(out, n);
        } else if constexpr (std::is_same_v<T, ast::Unary>) {
          out += n.op;
          append_expr(out, *n.operand);
        } else if constexpr (std::is_same_v<T, ast::Binary>) {
          append_expr(out, *n.lhs);
          out += ' ';
          out += n.op;
          out += ' ';
          append_expr(out, *n.rhs);
        } else if constexpr (std::is_same_v<T, ast::Paren>) {
          out += '(';
          append_expr(out, *n.inner);
          out += ')';
        } else if constexpr (std::is_same_v<T, ast::Call>) {
          append_name(out, n.callee);
          out += '(';
          for (size_t i = 0; i < n.args.size(); ++i) {
            if (i) {
              out += ',';
              out += kBreak;
            }
            if (n.args[i].name) {
              out += n.args[i].name->text;
              out += ": ";
            }
            append_expr(out, *n.args[i].value);
          }
          out += ')';
        }
      },
      e.node);
}

void append_action(std::string& out, const ast::Action& first) {
  for (const ast::Action* a = &first; a; a = a->then.get()) {
    if (a != &first) out += " then ";
    out += a->verb_ident.text;
    if (a->subject) {
      out += ' ';
      append_expr(out, *a->subject);
    }
    for (const auto& c : a->clauses) {
      out += ' ';
      out += c.keyword.text;
      if (c.value) {
        out += ' ';
        append_expr(out, *c.value);
        if (c.keyword.text == "leaving") out += " free";
      }
    }
  }
}

class Formatter {
 public:
  std::string out;

  void block(const std::vector<ast::Statement>& body, const std::vector<ast::Comment>& trailing, int indent) {
    bool something_before = false;
    for (const auto& s : body) {
      statement(s, indent, something_before);
      something_before = true;
    }
    for (const auto& c : trailing) {
      comment_line(c, indent, something_before);
      something_before = true;
    }
  }

 private:
  void pad(int indent) { out.append(static_cast<size_t>(indent), ' '); }

  void comment_line(const ast::Comment& c, int indent, bool something_before) {
    if (c.blank_line_before && something_before) out += '\n';
    pad(indent);
    out += c.text;
    out += '\n';
  }

  // Finishes the line that started at `line_start`: fills it when too long.
  void end_line(const std::optional<ast::Comment>& trailing) {
    wrap(line_start_, indent_);
    if (trailing) {
      out += "  ";
      out += trailing->text;
    }
    out += '\n';
  }

  void wrap(size_t line_start, int indent) {
    std::string line = out.substr(line_start);
    out.resize(line_start);
    // A break mark stands for one space, so the length is the printed length.
    if (line.size() <= kMaxColumns) {
      for (char c : line) out += c == kBreak ? ' ' : c;
      return;
    }
    // Greedy fill: each piece ends at a break mark (a comma of call arguments).
    size_t col = 0;
    size_t begin = 0;
    bool first = true;
    while (begin <= line.size()) {
      size_t end = line.find(kBreak, begin);
      if (end == std::string::npos) end = line.size();
      std::string_view piece(line.data() + begin, end - begin);
      if (first) {
        out += piece;
        col = piece.size();
        first = false;
      } else if (col + 1 + piece.size() > kMaxColumns) {
        out += '\n';
        out.append(static_cast<size_t>(indent) + 4, ' ');
        out += piece;
        col = static_cast<size_t>(indent) + 4 + piece.size();
      } else {
        out += ' ';
        out += piece;
        col += 1 + piece.size();
      }
      begin = end + 1;
    }
  }

  void start_line(int indent) {
    line_start_ = out.size();
    indent_ = indent;
    pad(indent);
  }

  void statement(const ast::Statement& s, int indent, bool something_before) {
    for (const auto& c : s.leading) {
      comment_line(c, indent, something_before);
      something_before = true;
    }
    if (s.blank_line_before && something_before) out += '\n';
    start_line(indent);
    std::visit(
        [&](const auto& n) {
          using T = std::decay_t<decltype(n)>;
          if constexpr (std::is_same_v<T, ast::StyleDecl>) {
            out += "style " + n.name.text;
            if (n.title) {
              out += ' ';
              append_quoted(out, n.title->value);
            }
            end_line(s.trailing);
          } else if constexpr (std::is_same_v<T, ast::ParamDecl>) {
            out += "param " + n.name.text + " = ";
            append_expr(out, *n.default_value);
            if (n.doc) {
              out += ' ';
              append_quoted(out, n.doc->value);
            }
            end_line(s.trailing);
          } else if constexpr (std::is_same_v<T, ast::LetDecl>) {
            named("let", n.name, *n.value, s.trailing);
          } else if constexpr (std::is_same_v<T, ast::UseDecl>) {
            out += "use ";
            if (n.is_path) {
              append_quoted(out, n.target);
            } else {
              out += n.target;
            }
            for (size_t i = 0; i < n.settings.size(); ++i) {
              out += i == 0 ? " with " : ", ";
              out += n.settings[i].name.text;
              out += " = ";
              append_expr(out, *n.settings[i].value);
            }
            end_line(s.trailing);
          } else if constexpr (std::is_same_v<T, ast::BodyDecl>) {
            out += "body ";
            append_expr(out, *n.value);
            end_line(s.trailing);
          } else if constexpr (std::is_same_v<T, ast::MaterialDecl>) {
            named("material", n.name, *n.value, s.trailing);
          } else if constexpr (std::is_same_v<T, ast::GarmentDecl>) {
            named("garment", n.name, *n.pattern, s.trailing);
            for (const auto& p : n.props) {
              for (const auto& c : p.leading) comment_line(c, indent + 2, false);
              start_line(indent + 2);
              out += p.key.text + " ";
              append_expr(out, *p.value);
              end_line(p.trailing);
            }
          } else if constexpr (std::is_same_v<T, ast::SelectDecl>) {
            named("select", n.name, *n.value, s.trailing);
          } else if constexpr (std::is_same_v<T, ast::Action>) {
            append_action(out, n);
            end_line(s.trailing);
          } else if constexpr (std::is_same_v<T, ast::Together>) {
            out += "together {";
            end_line(n.header_comment);
            block(n.body, n.trailing_comments, indent + 2);
            start_line(indent);
            out += "}";
            end_line(s.trailing);
          } else if constexpr (std::is_same_v<T, ast::ExpectDecl>) {
            out += "expect ";
            if (n.subject) {
              append_expr(out, *n.subject);
              out += ' ';
            }
            out += n.kind.text;
            for (size_t i = 0; i < n.targets.size(); ++i) {
              out += i ? ", " : " ";
              append_expr(out, *n.targets[i]);
            }
            if (n.at_least) {
              out += " at least ";
              append_expr(out, *n.at_least);
            }
            end_line(s.trailing);
          }
        },
        s.node);
  }

  void named(const char* keyword, const ast::Ident& name, const ast::Expr& value,
             const std::optional<ast::Comment>& trailing) {
    out += keyword;
    out += ' ';
    out += name.text;
    out += " = ";
    append_expr(out, value);
    end_line(trailing);
  }

  size_t line_start_ = 0;
  int indent_ = 0;
};

}  // namespace

std::string Format(const ast::File& file) {
  Formatter f;
  f.block(file.statements, file.trailing_comments, 0);
  return std::move(f.out);
}

}  // namespace drape::lang
