// DumpTree: a stable, indented text form of the syntax tree, for golden
// tests and for checking that formatting keeps meaning.
#include <string>

#include <fmt/format.h>

#include "lang/parse.h"

namespace drape::lang {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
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
  return out + "\"";
}

const char* verb_name(ast::Verb v) {
  switch (v) {
    case ast::Verb::Place: return "place";
    case ast::Verb::Fold: return "fold";
    case ast::Verb::Pleat: return "pleat";
    case ast::Verb::Slide: return "slide";
    case ast::Verb::Wrap: return "wrap";
    case ast::Verb::Pass: return "pass";
    case ast::Verb::Lift: return "lift";
    case ast::Verb::Tuck: return "tuck";
    case ast::Verb::Pin: return "pin";
    case ast::Verb::Move: return "move";
    case ast::Verb::Throw: return "throw";
    case ast::Verb::Release: return "release";
    case ast::Verb::Settle: return "settle";
  }
  return "?";
}

class Dumper {
 public:
  explicit Dumper(bool spans) : spans_(spans) {}
  std::string out;

  void file(const ast::File& f) {
    line(0, "file");
    for (const auto& s : f.statements) statement(1, s);
    for (const auto& c : f.trailing_comments) comment(1, "trailing_comment", c);
  }

 private:
  std::string at(Span s) const { return spans_ ? fmt::format(" @{}..{}", s.begin, s.end) : ""; }
  std::string id(const ast::Ident& i) const {
    return spans_ ? fmt::format("{}@{}..{}", i.text, i.span.begin, i.span.end) : i.text;
  }
  void line(int depth, const std::string& text) {
    out.append(static_cast<size_t>(depth) * 2, ' ');
    out += text;
    out += '\n';
  }

  void comment(int depth, const char* what, const ast::Comment& c) {
    line(depth, fmt::format("{}{} {}{}", what, c.blank_line_before ? " (blank line before)" : "", quoted(c.text),
                            at(c.span)));
  }

  void expr(int depth, const ast::Expr& e) {
    std::visit(
        [&](const auto& n) {
          using T = std::decay_t<decltype(n)>;
          if constexpr (std::is_same_v<T, ast::NumberLit>) {
            std::string unit;
            if (!n.unit.empty()) unit = fmt::format(" unit {}{}", n.unit, spans_ ? fmt::format("@{}..{}", n.unit_span.begin, n.unit_span.end) : std::string());
            line(depth, fmt::format("number {} = {}{}{}", n.text, n.value, unit, at(e.span)));
          } else if constexpr (std::is_same_v<T, ast::StringLit>) {
            line(depth, fmt::format("string {}{}", quoted(n.value), at(e.span)));
          } else if constexpr (std::is_same_v<T, ast::ColorLit>) {
            line(depth, fmt::format("color {}{}", n.hex, at(e.span)));
          } else if constexpr (std::is_same_v<T, ast::Name>) {
            line(depth, fmt::format("name {}{}", name(n), at(e.span)));
          } else if constexpr (std::is_same_v<T, ast::Unary>) {
            line(depth, fmt::format("unary {}{}", n.op, at(e.span)));
            expr(depth + 1, *n.operand);
          } else if constexpr (std::is_same_v<T, ast::Binary>) {
            line(depth, fmt::format("binary {}{}", n.op, at(e.span)));
            expr(depth + 1, *n.lhs);
            expr(depth + 1, *n.rhs);
          } else if constexpr (std::is_same_v<T, ast::Paren>) {
            line(depth, fmt::format("paren{}", at(e.span)));
            expr(depth + 1, *n.inner);
          } else if constexpr (std::is_same_v<T, ast::Call>) {
            line(depth, fmt::format("call {}{}", name(n.callee), at(e.span)));
            for (const auto& a : n.args) {
              line(depth + 1, fmt::format("arg{}{}", a.name ? fmt::format(" {}", id(*a.name)) : std::string(), at(a.span)));
              expr(depth + 2, *a.value);
            }
          }
        },
        e.node);
  }

  std::string name(const ast::Name& n) const {
    std::string s;
    for (const auto& p : n.parts) {
      if (!s.empty()) s += '.';
      s += id(p);
    }
    return s;
  }

  void action(int depth, const ast::Action& a) {
    line(depth, fmt::format("action {}{}", verb_name(a.verb), at(a.span)));
    if (a.verb_ident.text != verb_name(a.verb)) line(depth + 1, fmt::format("verb_ident {}", id(a.verb_ident)));
    if (a.subject) {
      line(depth + 1, "subject");
      expr(depth + 2, *a.subject);
    }
    for (const auto& c : a.clauses) {
      line(depth + 1, fmt::format("clause {}{}", id(c.keyword), at(c.span)));
      if (c.value) expr(depth + 2, *c.value);
    }
    if (a.then) {
      line(depth + 1, "then");
      action(depth + 2, *a.then);
    }
  }

  void statement(int depth, const ast::Statement& s) {
    for (const auto& c : s.leading) comment(depth, "comment", c);
    std::string head = fmt::format("statement{}{}", s.blank_line_before ? " (blank line before)" : "", at(s.span));
    line(depth, head);
    int d = depth + 1;
    std::visit(
        [&](const auto& n) {
          using T = std::decay_t<decltype(n)>;
          if constexpr (std::is_same_v<T, ast::StyleDecl>) {
            line(d, fmt::format("style {}{}", id(n.name), n.title ? fmt::format(" {}{}", quoted(n.title->value), at(n.title_span)) : std::string()));
          } else if constexpr (std::is_same_v<T, ast::ParamDecl>) {
            line(d, fmt::format("param {}{}", id(n.name), n.doc ? fmt::format(" {}{}", quoted(n.doc->value), at(n.doc_span)) : std::string()));
            expr(d + 1, *n.default_value);
          } else if constexpr (std::is_same_v<T, ast::LetDecl>) {
            line(d, fmt::format("let {}", id(n.name)));
            expr(d + 1, *n.value);
          } else if constexpr (std::is_same_v<T, ast::UseDecl>) {
            line(d, fmt::format("use {}{}", n.is_path ? quoted(n.target) : n.target, at(n.target_span)));
            for (const auto& u : n.settings) {
              line(d + 1, fmt::format("with {}{}", id(u.name), at(u.span)));
              expr(d + 2, *u.value);
            }
          } else if constexpr (std::is_same_v<T, ast::BodyDecl>) {
            line(d, "body");
            expr(d + 1, *n.value);
          } else if constexpr (std::is_same_v<T, ast::MaterialDecl>) {
            line(d, fmt::format("material {}", id(n.name)));
            expr(d + 1, *n.value);
          } else if constexpr (std::is_same_v<T, ast::GarmentDecl>) {
            line(d, fmt::format("garment {}", id(n.name)));
            expr(d + 1, *n.pattern);
            for (const auto& p : n.props) {
              for (const auto& c : p.leading) comment(d + 1, "comment", c);
              line(d + 1, fmt::format("prop {}{}", id(p.key), at(p.span)));
              expr(d + 2, *p.value);
              if (p.trailing) comment(d + 2, "trailing", *p.trailing);
            }
          } else if constexpr (std::is_same_v<T, ast::SelectDecl>) {
            line(d, fmt::format("select {}", id(n.name)));
            expr(d + 1, *n.value);
          } else if constexpr (std::is_same_v<T, ast::Action>) {
            action(d, n);
          } else if constexpr (std::is_same_v<T, ast::Together>) {
            line(d, "together");
            if (n.header_comment) comment(d + 1, "header_comment", *n.header_comment);
            for (const auto& b : n.body) statement(d + 1, b);
            for (const auto& c : n.trailing_comments) comment(d + 1, "trailing_comment", c);
          } else if constexpr (std::is_same_v<T, ast::ExpectDecl>) {
            line(d, fmt::format("expect {}", id(n.kind)));
            if (n.subject) {
              line(d + 1, "subject");
              expr(d + 2, *n.subject);
            }
            for (const auto& t : n.targets) {
              line(d + 1, "target");
              expr(d + 2, *t);
            }
            if (n.at_least) {
              line(d + 1, "at_least");
              expr(d + 2, *n.at_least);
            }
          }
        },
        s.node);
    if (s.trailing) comment(d, "trailing", *s.trailing);
  }

  bool spans_;
};

}  // namespace

std::string DumpTree(const ast::File& file, bool spans) {
  Dumper d(spans);
  d.file(file);
  return std::move(d.out);
}

}  // namespace drape::lang
