// The parser: a line-level driver over the PEGTL statement grammar
// (lang/grammar.h), a converter from PEGTL's parse tree to the typed tree of
// lang/ast.h, and the table of syntax errors (D00xx: the text itself, D01xx:
// syntax). PEGTL and its exceptions never leave this file.
#include "lang/parse.h"

#include <algorithm>
#include <charconv>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "lang/grammar.h"
#include "lang/syntax_words.h"

namespace drape::lang {
namespace {

namespace g = grammar;
namespace pegtl = tao::pegtl;
using Node = pegtl::parse_tree::node;

// Limits that keep hostile input from exhausting memory or the stack.
constexpr size_t kMaxFileBytes = 64u << 20;
constexpr size_t kMaxLineBytes = 64u << 10;
constexpr int kMaxExprDepth = 1000;     // nodes from an expression's root to its deepest leaf
constexpr size_t kMaxThenChain = 256;   // actions joined by `then` in one statement

// ------------------------------------------------------------ error table

// What a syntax error says. `{found}` becomes what was seen at the error
// ("`x`", "end of line"); `{prev}` the token just before it.
enum class ErrorSpan { Found, StringStart, GluedWord, Escape, HashWord, Point };
struct ErrorText {
  const char* code;
  std::string message;
  std::string help;
  ErrorSpan span = ErrorSpan::Found;
  bool note_open_paren = false;
};

template <typename Tag>
struct error_text;

template <typename K>
struct kind_text;
template <>
struct kind_text<g::style_k> {
  static constexpr const char* word = "style";
  static constexpr const char* example = "style toga_virilis \"Toga virilis, Cicero (50 BC)\"";
};
template <>
struct kind_text<g::param_k> {
  static constexpr const char* word = "param";
  static constexpr const char* example = "param folds = 8 \"nodes on line C that make the folds\"";
};
template <>
struct kind_text<g::let_k> {
  static constexpr const char* word = "let";
  static constexpr const char* example = "let reach = body.shoulder_width + 10 cm";
};
template <>
struct kind_text<g::material_k> {
  static constexpr const char* word = "material";
  static constexpr const char* example = "material wool = fabric(density: 380 g/m2, bending: 2.5e-5 N*m)";
};
template <>
struct kind_text<g::garment_k> {
  static constexpr const char* word = "garment";
  static constexpr const char* example = "garment lungi = rectangle(2 m, 1.15 m)";
};
template <>
struct kind_text<g::select_k> {
  static constexpr const char* word = "select";
  static constexpr const char* example = "select ends = lungi.end.left + lungi.end.right";
};
template <>
struct kind_text<g::body_k> {
  static constexpr const char* word = "body";
  static constexpr const char* example = "body sphere(radius: 0.4 m)";
};

template <>
struct kind_text<g::use_k> {
  static constexpr const char* word = "with";
  static constexpr const char* example = "use lungi with length = 2.2 m, breadth = 1.1 m";
};

template <typename K>
struct error_text<g::missing_name<K>> {
  static ErrorText get() {
    return {"D0103", fmt::format("expected a name after `{}`, found {{found}}", kind_text<K>::word),
            fmt::format("for example: {}", kind_text<K>::example)};
  }
};
template <typename K>
struct error_text<g::missing_equals<K>> {
  static ErrorText get() {
    return {"D0105", fmt::format("expected `=` after the name in `{}`, found {{found}}", kind_text<K>::word),
            fmt::format("for example: {}", kind_text<K>::example)};
  }
};
template <typename K>
struct error_text<g::missing_value<K>> {
  static ErrorText get() {
    const char* after = std::string_view(kind_text<K>::word) == "body" ? "`body`" : "`=`";
    return {"D0106", fmt::format("expected a value after {}, found {{found}}", after),
            fmt::format("for example: {}", kind_text<K>::example)};
  }
};

template <>
struct error_text<g::missing_equals<g::use_k>> {
  static ErrorText get() {
    return {"D0105", "expected `=` after the parameter's name, found {found}",
            fmt::format("for example: {}", kind_text<g::use_k>::example)};
  }
};

#define DRAPE_ERROR(tag, ...)                                  \
  template <>                                                  \
  struct error_text<g::tag> {                                  \
    static ErrorText get() { return ErrorText{__VA_ARGS__}; }  \
  }

DRAPE_ERROR(unknown_statement, "D0101", "expected a statement, found {found}", "");
DRAPE_ERROR(junk_after_statement, "D0102", "expected the end of the statement, found {found}", "");
DRAPE_ERROR(missing_operand, "D0106", "expected a value after `{prev}`, found {found}",
            "an operator needs a value on both sides: body.shoulder_width + 10 cm");
DRAPE_ERROR(missing_paren_value, "D0106", "expected a value inside `( )`, found {found}",
            "for example: (body.shoulder_width + 10 cm) / 2");
DRAPE_ERROR(missing_named_value, "D0106", "expected a value after `{prev}`, found {found}",
            "named arguments are written `name: value`: fabric(density: 380 g/m2)");
DRAPE_ERROR(missing_close_paren, "D0107", "expected `)` to close the parenthesis, found {found}",
            "for example: (body.shoulder_width + 10 cm) / 2", ErrorSpan::Found, true);
DRAPE_ERROR(missing_close_call, "D0108", "expected `,` or `)` in the arguments, found {found}",
            "arguments are separated by commas and closed by `)`: rectangle(2 m, 1.15 m)", ErrorSpan::Found, true);
DRAPE_ERROR(missing_arg, "D0109", "expected an argument after `,`, found {found}",
            "for example: rectangle(2 m, 1.15 m)");
DRAPE_ERROR(unterminated_string, "D0110", "string is not closed before the end of the line",
            "a string is written on one line between double quotes: \"Toga virilis\"", ErrorSpan::StringStart);
DRAPE_ERROR(bad_escape, "D0111", "unknown escape {found} in a string",
            "the escapes are `\\\"` (a quote), `\\\\` (a backslash) and `\\n` (a new line)", ErrorSpan::Escape);
DRAPE_ERROR(unknown_unit, "D0112", "unknown unit {found}",
            "the units are m cm mm km, s ms min, deg rad %, kg g mg, N mN uN, Pa, with a power digit (m2) and "
            "joined by `/` or `*` (g/m2, N*m)",
            ErrorSpan::GluedWord);
DRAPE_ERROR(too_deep, "D0113", "parentheses are nested too deeply (more than 256)",
            "split the expression with `let`: let half = (a + b) / 2", ErrorSpan::Point);
DRAPE_ERROR(comment_in_parens, "D0114", "a comment cannot go inside parentheses",
            "move the comment to its own line above the statement", ErrorSpan::Found);
DRAPE_ERROR(bad_colour, "D0115", "a colour is `#` and six hex digits, found {found}", "for example: color #efe8d8",
            ErrorSpan::HashWord);
DRAPE_ERROR(leading_dot_number, "D0116", "a number needs a digit before its `.`", "write `0.5`, not `.5`",
            ErrorSpan::Point);
DRAPE_ERROR(missing_dot_name, "D0117", "expected a name after `.`, found {found}",
            "dotted names look like shoulder.left or toga.edge.straight");
DRAPE_ERROR(missing_clause_value, "D0118", "expected a value after `{prev}`, found {found}", "");
DRAPE_ERROR(missing_free, "D0119", "expected `free` after the part that is left free, found {found}",
            "for example: place lungi around waist leaving end.left free");
DRAPE_ERROR(missing_legs, "D0120", "expected `legs` after `between`, found {found}",
            "for example: pass dhoti.end.back between legs to waist.back");
DRAPE_ERROR(missing_after_pass, "D0121", "expected `release after pass`, found {found}",
            "for example: throw toga.end.far over shoulder.left release after pass");
DRAPE_ERROR(missing_then_action, "D0122", "expected an action after `then`, found {found}",
            "`then` joins two actions: wrap lungi.end.left around waist turns 1 then tuck at waist.front");
DRAPE_ERROR(missing_expect_kind, "D0123", "expected `covers`, `bare`, `wraps`, `above` or `below`, found {found}",
            "for example: expect covers shoulder.left, chest.left");
DRAPE_ERROR(missing_expect_target, "D0124", "expected what to check after `{prev}`, found {found}",
            "for example: expect covers shoulder.left, chest.left  or  expect wraps waist at least 2");
DRAPE_ERROR(missing_least, "D0125", "expected `least` after `at` in an expectation, found {found}",
            "for example: expect wraps waist at least 2");
DRAPE_ERROR(missing_least_count, "D0125", "expected a count after `at least`, found {found}",
            "for example: expect wraps waist at least 2");
DRAPE_ERROR(missing_use_target, "D0126", "expected a library name or a \"file\" after `use`, found {found}",
            "for example: use materials  or  use \"my_materials.drape\"");
DRAPE_ERROR(missing_brace, "D0127", "expected `{` after `together`, found {found}",
            "actions that run at the same time go in a block: together { ... } with one action a line");
DRAPE_ERROR(missing_prop_value, "D0132", "expected a value for the garment property `{prev}`, found {found}",
            "a property line is a word and a value, indented under its garment: material wool_broadcloth");
#undef DRAPE_ERROR

// Thrown by the grammar's control at a syntax error; caught in this file.
struct SyntaxFailure {
  ErrorText text;
  uint32_t offset;
  std::optional<uint32_t> open_paren;
};

template <typename Rule>
struct control : pegtl::normal<Rule> {
  template <typename ParseInput, typename... States>
  [[noreturn]] static void raise(const ParseInput& in, States&&...) {
    std::optional<uint32_t> paren;
    if (!in.open_parens.empty()) paren = in.open_parens.back();
    throw SyntaxFailure{error_text<Rule>::get(), in.offset(), paren};
  }
};

// A converter-level error (the grammar matched, the tree is not acceptable).
struct TreeError {
  const char* code;
  std::string message;
  Span span;
  std::string help;
};

// ------------------------------------------------------------ text helpers

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }
bool is_ident_first(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_ident_other(char c) { return is_ident_first(c) || (c >= '0' && c <= '9'); }
bool is_newline_at(std::string_view t, size_t p) {
  return p < t.size() && (t[p] == '\n' || (t[p] == '\r' && p + 1 < t.size() && t[p + 1] == '\n'));
}

// Length of the UTF-8 sequence starting at `p` (1 for ASCII or a bad byte).
size_t utf8_length(std::string_view t, size_t p) {
  unsigned char c = static_cast<unsigned char>(t[p]);
  size_t n = c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
  return std::min(n, t.size() - p);
}

// What a diagnostic says it found at `offset`, and the span to underline.
struct Found {
  std::string text;  // "`word`", "end of line", "end of file"
  std::string raw;   // the token itself ("" at the end of a line)
  Span span;
};

Found found_at(std::string_view t, size_t p) {
  while (p < t.size() && (t[p] == ' ' || t[p] == '\t' || (t[p] == '\r' && !is_newline_at(t, p)))) ++p;
  auto at = static_cast<uint32_t>(p);
  if (p >= t.size()) return {"end of file", "", {at, at}};
  if (is_newline_at(t, p)) return {"end of line", "", {at, at}};
  size_t e = p + 1;
  char c = t[p];
  if (is_ident_first(c)) {
    while (e < t.size() && is_ident_other(t[e])) ++e;
  } else if (c >= '0' && c <= '9') {
    while (e < t.size() && (is_ident_other(t[e]) || t[e] == '.')) ++e;
  } else if (c == '"') {
    while (e < t.size() && t[e] != '"' && t[e] != '\n') e += (t[e] == '\\' && e + 1 < t.size()) ? 2 : 1;
    if (e < t.size() && t[e] == '"') ++e;
  } else if (c == '#') {
    while (e < t.size() && is_ident_other(t[e])) ++e;
  } else if (static_cast<unsigned char>(c) >= 0x80) {
    e = p + utf8_length(t, p);
  }
  e = std::min(e, t.size());
  std::string raw(t.substr(p, e - p));
  if (raw.size() > 40) raw = raw.substr(0, 37) + "...";
  if (c == '#' && e == p + 1) return {"a comment", raw, {at, static_cast<uint32_t>(e)}};
  return {fmt::format("`{}`", raw), raw, {at, static_cast<uint32_t>(e)}};
}

// The token just before `offset` (a word, or one character).
std::string token_before(std::string_view t, size_t p) {
  while (p > 0 && (t[p - 1] == ' ' || t[p - 1] == '\t')) --p;
  if (p == 0) return "";
  size_t b = p - 1;
  if (is_ident_other(t[b])) {
    while (b > 0 && is_ident_other(t[b - 1])) --b;
  }
  return std::string(t.substr(b, p - b));
}

// The first word of a statement (its keyword or verb).
std::string first_word(std::string_view t, size_t p) {
  while (p < t.size() && is_blank(t[p])) ++p;
  size_t b = p;
  while (p < t.size() && is_ident_other(t[p])) ++p;
  return std::string(t.substr(b, p - b));
}

std::string replace_all(std::string s, std::string_view what, std::string_view with) {
  for (size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + with.size())) {
    s.replace(i, what.size(), with);
  }
  return s;
}

// ------------------------------------------------------------ the parser

class Parser {
 public:
  Parser(const SourceFile& file, Diagnostics& diags) : file_(file), diags_(diags), text_(file.text()) {}

  ast::File run() {
    ast::File out;
    if (!check_text()) return out;
    uint32_t pos = 0;
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;
    bool closed = false;
    out.statements = parse_block(pos, nullptr, closed, &out.trailing_comments);
    return out;
  }

 private:
  // ---------------------------------------------------------- the text itself

  // NUL bytes, invalid UTF-8 and huge lines make the text unreadable as a
  // script: report them (once per kind) and parse nothing.
  bool check_text() {
    if (text_.size() > kMaxFileBytes) {
      diags_.error(&file_, {0, 0}, "D0005",
                   fmt::format("file is too large ({} bytes; the limit is {} bytes)", text_.size(), kMaxFileBytes));
      return false;
    }
    bool nul = false, bad_utf8 = false, long_line = false;
    size_t line_start = 0;
    size_t n = text_.size();
    for (size_t i = 0; i < n;) {
      auto c = static_cast<unsigned char>(text_[i]);
      if (c == '\n') {
        line_start = i + 1;
        ++i;
        continue;
      }
      if (!long_line && i - line_start >= kMaxLineBytes) {
        long_line = true;
        size_t e = line_start;
        while (e < n && text_[e] != '\n') ++e;
        diags_
            .error(&file_, {static_cast<uint32_t>(line_start), static_cast<uint32_t>(line_start)}, "D0004",
                   fmt::format("line is too long ({} bytes; the limit is {} bytes)", e - line_start, kMaxLineBytes))
            .help("break long lists over several lines inside their parentheses");
      }
      if (c == 0) {
        if (!nul) {
          nul = true;
          diags_.error(&file_, span_at(i, i + 1), "D0002", "the file contains a NUL byte")
              .help("a .drape file is plain text; this looks like a binary file");
        }
        ++i;
        continue;
      }
      if (c < 0x80) {
        ++i;
        continue;
      }
      size_t len = utf8_sequence_length(i);
      if (len == 0) {
        if (!bad_utf8) {
          bad_utf8 = true;
          diags_.error(&file_, span_at(i, i + 1), "D0003", fmt::format("invalid UTF-8 byte 0x{:02X}", c))
              .help("save the file as UTF-8");
        }
        ++i;
        continue;
      }
      i += len;
    }
    return !(nul || bad_utf8 || long_line);
  }

  // Length of a valid UTF-8 sequence at `i`, or 0 when it is invalid
  // (overlong forms, surrogates and code points above U+10FFFF included).
  size_t utf8_sequence_length(size_t i) const {
    auto b = [&](size_t k) { return i + k < text_.size() ? static_cast<unsigned char>(text_[i + k]) : 0u; };
    auto cont = [&](size_t k) { return (b(k) & 0xC0u) == 0x80u; };
    unsigned c = b(0);
    if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
    if (c == 0xE0) return (b(1) >= 0xA0 && b(1) <= 0xBF && cont(2)) ? 3 : 0;
    if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) return (cont(1) && cont(2)) ? 3 : 0;
    if (c == 0xED) return (b(1) >= 0x80 && b(1) <= 0x9F && cont(2)) ? 3 : 0;
    if (c == 0xF0) return (b(1) >= 0x90 && b(1) <= 0xBF && cont(2) && cont(3)) ? 4 : 0;
    if (c >= 0xF1 && c <= 0xF3) return (cont(1) && cont(2) && cont(3)) ? 4 : 0;
    if (c == 0xF4) return (b(1) >= 0x80 && b(1) <= 0x8F && cont(2) && cont(3)) ? 4 : 0;
    return 0;
  }

  static Span span_at(size_t b, size_t e) { return {static_cast<uint32_t>(b), static_cast<uint32_t>(e)}; }

  // ---------------------------------------------------------- line structure

  // What lies between two statements: comment lines and blank lines.
  struct Gap {
    std::vector<ast::Comment> comments;
    bool blank_before_token = false;  // a blank line directly above the token's line
    bool any_blank = false;           // any blank line in the gap
    uint32_t token = 0;               // where the next token starts (text size at the end)
    bool token_at_line_start = false;
    bool token_indented = false;
  };

  // Reads comment lines, blank lines and stray `;` from `pos`. At the start
  // of a block (`first`), blank lines above the first element are dropped.
  Gap scan_gap(uint32_t pos, bool at_line_start, bool first) const {
    Gap gap;
    size_t p = pos, n = text_.size();
    bool fresh_line = at_line_start;  // only blanks (or `;`) so far on this line
    bool line_empty = at_line_start;  // nothing at all so far on this line
    size_t line_begin = pos;
    bool seen = !first;
    bool pending_blank = false;
    while (true) {
      while (p < n && (text_[p] == ' ' || text_[p] == '\t' || (text_[p] == '\r' && !is_newline_at(text_, p)))) ++p;
      if (p >= n) break;
      char c = text_[p];
      if (is_newline_at(text_, p)) {
        if (line_empty && fresh_line && seen) {
          pending_blank = true;
          gap.any_blank = true;
        }
        p += c == '\r' ? 2 : 1;
        fresh_line = line_empty = true;
        line_begin = p;
        continue;
      }
      if (c == ';') {
        ++p;
        line_empty = false;
        continue;
      }
      if (c == '#') {
        size_t e = p;
        while (e < n && text_[e] != '\n') ++e;
        size_t te = e;
        while (te > p && is_blank(text_[te - 1])) --te;
        ast::Comment cm;
        cm.text = std::string(text_.substr(p, te - p));
        cm.span = span_at(p, te);
        cm.blank_line_before = pending_blank;
        gap.comments.push_back(std::move(cm));
        pending_blank = false;
        line_empty = false;
        seen = true;
        p = e;
        continue;
      }
      break;
    }
    gap.token = static_cast<uint32_t>(std::min(p, n));
    gap.blank_before_token = pending_blank;
    gap.token_at_line_start = fresh_line;
    gap.token_indented = fresh_line && p < n && p > line_begin &&
                         std::all_of(text_.begin() + static_cast<std::ptrdiff_t>(line_begin),
                                     text_.begin() + static_cast<std::ptrdiff_t>(p),
                                     [](char c) { return c == ' ' || c == '\t' || c == '\r'; });
    return gap;
  }

  // After a statement: an optional `;`, then a comment on the same line.
  // Returns whether the next statement starts on this same line.
  bool finish_line(uint32_t& pos, std::optional<ast::Comment>& trailing) const {
    size_t p = pos, n = text_.size();
    auto skip_blanks = [&] {
      while (p < n && (text_[p] == ' ' || text_[p] == '\t' || (text_[p] == '\r' && !is_newline_at(text_, p)))) ++p;
    };
    skip_blanks();
    bool semicolon = false;
    if (p < n && text_[p] == ';') {
      semicolon = true;
      ++p;
      skip_blanks();
    }
    if (p < n && text_[p] == '#') {
      size_t e = p;
      while (e < n && text_[e] != '\n') ++e;
      size_t te = e;
      while (te > p && is_blank(text_[te - 1])) --te;
      ast::Comment cm;
      cm.text = std::string(text_.substr(p, te - p));
      cm.span = span_at(p, te);
      trailing = std::move(cm);
      pos = static_cast<uint32_t>(e);
      return false;
    }
    pos = static_cast<uint32_t>(p);
    return semicolon && p < n && !is_newline_at(text_, p);
  }

  // Statements until the end of the file, or (inside `together`) the `}`.
  std::vector<ast::Statement> parse_block(uint32_t& pos, ast::Together* together, bool& closed,
                                          std::vector<ast::Comment>* file_trailing) {
    std::vector<ast::Statement> out;
    bool at_line_start = together == nullptr;  // a block's body starts after its `{`
    bool first = true;
    while (true) {
      Gap gap = scan_gap(pos, at_line_start, first);
      pos = gap.token;
      at_line_start = false;
      if (pos >= text_.size()) {
        if (together) together->trailing_comments = std::move(gap.comments);
        if (file_trailing) *file_trailing = std::move(gap.comments);
        return out;
      }
      if (text_[pos] == '}') {
        if (together) {
          together->trailing_comments = std::move(gap.comments);
          closed = true;
          ++pos;
          return out;
        }
        diags_.error(&file_, span_at(pos, pos + 1), "D0130", "found `}` but no `together` block is open")
            .help("a block starts with `together {` on its own line");
        ++pos;
        at_line_start = false;
        continue;
      }
      if (first_word(text_, pos) == "then" && !out.empty() && std::holds_alternative<ast::Action>(out.back().node) &&
          gap.comments.empty() && !gap.any_blank && gap.token_at_line_start) {
        parse_then_line(pos, out.back());
        first = false;
        continue;
      }
      if (!together && gap.token_indented) {
        Found f = found_at(text_, pos);
        diags_.error(&file_, f.span, "D0131", "this line is indented, but it does not belong to a garment")
            .help(gap.any_blank ? "a garment's property lines follow it directly, with no blank line between"
                                : "only garment properties and the actions inside `together { }` are indented; "
                                  "start other statements at the left margin");
        pos = recover(pos, pos);
        skip_indented_lines(pos);
        first = false;
        continue;
      }
      size_t before = out.size();
      parse_statement(pos, together, out);
      if (out.size() > before) {
        ast::Statement& s = out.back();
        s.leading = std::move(gap.comments);
        s.blank_line_before = first ? false : gap.blank_before_token;
        if (first && !s.leading.empty()) s.leading.front().blank_line_before = false;
      }
      first = false;
      // parse_statement leaves `pos` before the line break that ends the statement.
      at_line_start = false;
    }
  }

  // Parses the statement at `pos`, appending it to `out` unless it is broken
  // (then a diagnostic is reported and `pos` moves past it).
  void parse_statement(uint32_t& pos, ast::Together* together, std::vector<ast::Statement>& out) {
    same_line_next_ = false;
    uint32_t begin = pos;
    uint32_t end = 0;
    std::unique_ptr<Node> root;
    if (!run<g::statement>(pos, root, end)) {
      std::string word = first_word(text_, begin);
      pos = recover(begin, end);
      if (word == "garment") skip_indented_lines(pos);
      if (word == "together") skip_together_body(pos);
      return;
    }
    const Node& n = *root->children.front();
    ast::Statement st;
    try {
      if (n.is_type<g::together_open>()) {
        if (together) {
          throw TreeError{"D0129", "a `together` block cannot contain another `together`", node_span(n),
                          "list the actions that run at the same time in one block"};
        }
        pos = end;
        parse_together(begin, pos, st);
        out.push_back(std::move(st));
        return;
      }
      convert_statement(n, st);
    } catch (const TreeError& e) {
      report(e);
      pos = recover(begin, end);
      if (n.is_type<g::together_open>()) skip_together_body(pos);
      return;
    }
    if (together && !std::holds_alternative<ast::Action>(st.node)) {
      report(TreeError{"D0129", fmt::format("only actions can run together, found `{}`", first_word(text_, begin)),
                       st.span, "move it above the `together` block"});
      pos = end;
      std::optional<ast::Comment> ignored;
      same_line_next_ = finish_line(pos, ignored);
      return;
    }
    pos = end;
    same_line_next_ = finish_line(pos, st.trailing);
    if (auto* gd = std::get_if<ast::GarmentDecl>(&st.node); gd && !same_line_next_) {
      parse_props(pos, *gd, st);
    }
    out.push_back(std::move(st));
  }

  // `then ...` on the line after an action: more of that action's chain.
  void parse_then_line(uint32_t& pos, ast::Statement& st) {
    uint32_t begin = pos;
    uint32_t end = 0;
    std::unique_ptr<Node> root;
    if (!run<g::then_line>(begin, root, end)) {
      pos = recover(begin, end);
      return;
    }
    ast::Action* last = &std::get<ast::Action>(st.node);
    size_t chain = 1;
    while (last->then) {
      last = last->then.get();
      ++chain;
    }
    try {
      const Node& n = *root->children.front();
      if (chain + n.children.size() > kMaxThenChain) {
        throw TreeError{"D0113", fmt::format("too many actions joined by `then` (more than {})", kMaxThenChain),
                        node_span(n), "write the actions as separate statements"};
      }
      for (const auto& c : n.children) {
        last->then = std::make_unique<ast::Action>(convert_action(*c));
        last = last->then.get();
      }
      st.span.end = node_span(n).end;
    } catch (const TreeError& e) {
      report(e);
      pos = recover(begin, end);
      return;
    }
    pos = end;
    std::optional<ast::Comment> trailing;
    same_line_next_ = finish_line(pos, trailing);
    if (trailing) {
      // A statement has one trailing comment; keep both texts rather than lose one.
      if (st.trailing) {
        st.trailing->text += " " + trailing->text;
      } else {
        st.trailing = std::move(trailing);
      }
    }
  }

  // The property lines of a garment: indented, directly below it.
  void parse_props(uint32_t& pos, ast::GarmentDecl& gd, ast::Statement& st) {
    while (true) {
      Gap gap = scan_gap(pos, false, false);
      if (gap.token >= text_.size() || !gap.token_at_line_start || !gap.token_indented || gap.any_blank ||
          text_[gap.token] == '}' || text_[gap.token] == ';') {
        return;
      }
      uint32_t begin = gap.token;
      uint32_t end = 0;
      std::unique_ptr<Node> root;
      if (!run<g::garment_prop>(begin, root, end)) {
        pos = recover(begin, end);
        continue;
      }
      const Node& n = *root->children.front();
      ast::GarmentProp prop;
      try {
        prop.key = ident(*n.children.at(0));
        prop.value = convert_expr(*n.children.at(1), 0).expr;
      } catch (const TreeError& e) {
        report(e);
        pos = recover(begin, end);
        continue;
      }
      prop.span = node_span(n);
      prop.leading = std::move(gap.comments);
      pos = end;
      finish_line(pos, prop.trailing);
      st.span.end = prop.span.end;
      gd.props.push_back(std::move(prop));
    }
  }

  // `together {` ... `}`: `pos` is just after the `{`.
  void parse_together(uint32_t begin, uint32_t& pos, ast::Statement& st) {
    ast::Together tg;
    // A comment right after the `{`.
    {
      size_t p = pos;
      while (p < text_.size() && (text_[p] == ' ' || text_[p] == '\t')) ++p;
      if (p < text_.size() && text_[p] == '#') {
        size_t e = p;
        while (e < text_.size() && text_[e] != '\n') ++e;
        size_t te = e;
        while (te > p && is_blank(text_[te - 1])) --te;
        ast::Comment cm;
        cm.text = std::string(text_.substr(p, te - p));
        cm.span = span_at(p, te);
        tg.header_comment = std::move(cm);
        pos = static_cast<uint32_t>(e);
      }
    }
    bool closed = false;
    tg.body = parse_block(pos, &tg, closed, nullptr);
    if (!closed) {
      diags_.error(&file_, span_at(begin, begin + 8), "D0128", "this `together` block is not closed")
          .help("end the block with `}` on its own line after its last action");
    }
    st.span = span_at(begin, pos);
    st.node = std::move(tg);
    same_line_next_ = finish_line(pos, st.trailing);
    if (!same_line_next_ && pos < text_.size() && !is_newline_at(text_, pos) && closed) {
      Found f = found_at(text_, pos);
      diags_.error(&file_, f.span, "D0102", fmt::format("expected the end of the statement, found {}", f.text))
          .help("put the next statement on its own line");
      pos = recover(pos, pos);
    }
  }

  // Runs one grammar rule at `pos`. On a syntax error reports it and returns false.
  template <typename Rule>
  bool run(uint32_t pos, std::unique_ptr<Node>& root, uint32_t& end) {
    g::Input in(text_.data(), text_.data() + pos, text_.data() + text_.size());
    try {
      root = pegtl::parse_tree::parse<Rule, Node, g::Selector, pegtl::nothing, control>(in);
    } catch (const SyntaxFailure& f) {
      report_syntax(pos, f);
      end = f.offset;
      return false;
    } catch (const pegtl::parse_error& e) {
      // Not expected (the grammar raises only through `control`), but never let it escape.
      Found f = found_at(text_, pos);
      diags_.error(&file_, f.span, "D0102", fmt::format("cannot read this statement, found {}", f.text));
      end = pos;
      return false;
    }
    if (!root || root->children.empty()) {
      Found f = found_at(text_, pos);
      diags_.error(&file_, f.span, "D0101", fmt::format("expected a statement, found {}", f.text));
      end = pos;
      return false;
    }
    end = in.offset();
    return true;
  }

  // ---------------------------------------------------------- recovery

  // From a broken statement at `begin` (error at `err`), the position of the
  // next statement: the next line break or `;` outside parentheses and
  // strings, or — when a parenthesis was never closed — the next line that
  // starts at the left margin after the error.
  uint32_t recover(uint32_t begin, uint32_t err) const {
    size_t p = begin, n = text_.size();
    int depth = 0;
    bool in_string = false;
    while (p < n) {
      char c = text_[p];
      if (in_string) {
        if (c == '\\') {
          p += 2;
          continue;
        }
        if (c == '"') in_string = false;
        if (c == '\n') {
          in_string = false;
          continue;
        }
        ++p;
        continue;
      }
      if (c == '\n' || c == ';') {
        if (depth == 0) break;
        if (c == '\n' && p >= err && p + 1 < n && !is_blank(text_[p + 1]) && text_[p + 1] != '\n' &&
            text_[p + 1] != ')') {
          break;
        }
      } else if (c == '"') {
        in_string = true;
      } else if (c == '(') {
        ++depth;
      } else if (c == ')') {
        depth = std::max(0, depth - 1);
      } else if (c == '#' && (depth == 0 || p >= err)) {
        while (p < n && text_[p] != '\n') ++p;
        continue;
      }
      ++p;
    }
    if (p <= begin) p = std::min(n, static_cast<size_t>(begin) + 1);
    return static_cast<uint32_t>(std::min(p, n));
  }

  // Skips the indented lines below the current line (a broken garment's properties).
  void skip_indented_lines(uint32_t& pos) const {
    size_t p = pos, n = text_.size();
    while (p < n && text_[p] != '\n') ++p;
    while (p < n) {
      size_t q = p + 1;
      if (q >= n || !(text_[q] == ' ' || text_[q] == '\t')) break;
      size_t r = q;
      while (r < n && is_blank(text_[r])) ++r;
      if (r >= n || text_[r] == '\n' || text_[r] == '}') break;
      p = q;
      while (p < n && text_[p] != '\n') ++p;
    }
    pos = static_cast<uint32_t>(p);
  }

  // Skips a broken `together` header's body, up to and including its `}` line.
  void skip_together_body(uint32_t& pos) const {
    size_t p = pos, n = text_.size();
    while (p < n && text_[p] != '\n') ++p;
    while (p < n) {
      size_t q = p + 1;
      size_t r = q;
      while (r < n && is_blank(text_[r])) ++r;
      if (r >= n) {
        p = n;
        break;
      }
      if (text_[r] == '}') {
        p = r + 1;
        break;
      }
      if (r == q && text_[r] != '\n' && text_[r] != '#') break;  // a statement at the left margin
      p = r;
      while (p < n && text_[p] != '\n') ++p;
    }
    pos = static_cast<uint32_t>(std::min(p, n));
  }

  // ---------------------------------------------------------- diagnostics

  void report(const TreeError& e) {
    Diagnostic& d = diags_.error(&file_, e.span, e.code, e.message);
    if (!e.help.empty()) d.help(e.help);
  }

  void report_syntax(uint32_t stmt_begin, const SyntaxFailure& f) {
    const ErrorText& t = f.text;
    Found found = found_at(text_, f.offset);
    std::string prev = token_before(text_, f.offset);
    std::string code = t.code;
    std::string message = replace_all(replace_all(t.message, "{found}", found.text), "{prev}", prev);
    std::string help = t.help;
    Span span = found.span;
    std::string verb = first_word(text_, stmt_begin);
    switch (t.span) {
      case ErrorSpan::Found:
        break;
      case ErrorSpan::Point:
        span = span_at(f.offset, f.offset + 1);
        break;
      case ErrorSpan::StringStart: {
        // Underline from the opening quote to the end of the line.
        size_t b = f.offset;
        while (b > stmt_begin && text_[b - 1] != '\n') {
          --b;
          if (text_[b] == '"' && (b == 0 || text_[b - 1] != '\\')) break;
        }
        span = span_at(b, std::max<size_t>(f.offset, b + 1));
        break;
      }
      case ErrorSpan::GluedWord: {
        size_t e = f.offset;
        while (e < text_.size() && (is_ident_other(text_[e]) || text_[e] == '/' || text_[e] == '*')) ++e;
        span = span_at(f.offset, e);
        message = fmt::format("unknown unit `{}`", text_.substr(f.offset, e - f.offset));
        if (text_[f.offset] == 'e' || text_[f.offset] == 'E') {
          help = "a power of ten is written with digits right after `e`: 3.0e4, 2.5e-5; " + help;
        }
        break;
      }
      case ErrorSpan::Escape: {
        size_t b = f.offset > 0 ? f.offset - 1 : 0;
        size_t e = f.offset < text_.size() && !is_newline_at(text_, f.offset) ? f.offset + utf8_length(text_, f.offset)
                                                                               : f.offset;
        span = span_at(b, e);
        message = fmt::format("unknown escape `{}` in a string", text_.substr(b, e - b));
        break;
      }
      case ErrorSpan::HashWord: {
        size_t b = f.offset > 0 ? f.offset - 1 : 0;
        size_t e = f.offset;
        while (e < text_.size() && is_ident_other(text_[e])) ++e;
        span = span_at(b, e);
        message = fmt::format("a colour is `#` and six hex digits, found `{}`", text_.substr(b, e - b));
        break;
      }
    }
    // Context-dependent wording.
    if (code == "D0103" && is_reserved_word(found.raw)) {
      code = "D0104";
      message = fmt::format("`{}` is a reserved word and cannot be used as a name", found.raw);
      help = "reserved words are the statement keywords, the verbs and the clause words; choose another name";
    } else if (code == "D0101") {
      help = statement_help(found.raw);
    } else if (code == "D0102") {
      help = junk_help(verb, found.raw);
    } else if (code == "D0118") {
      help = clause_value_help(prev, verb);
    } else if (code == "D0108" && line_break_before(f.offset)) {
      help = "is the closing `)` missing? a call may span lines, but it must be closed";
    } else if (code == "D0108" && !found.raw.empty() &&
               (is_ident_other(found.raw[0]) || found.raw[0] == '"' || found.raw[0] == '#')) {
      help = fmt::format("is a `,` missing before {}? arguments are separated by commas: rectangle(2 m, 1.15 m)",
                         found.text);
    } else if (code == "D0122" || code == "D0123") {
      auto& cands = code == "D0122" ? verb_words() : expect_kind_words();
      if (auto close = closest_word(found.raw, cands)) help = fmt::format("did you mean `{}`?", *close);
    }
    if (!found.raw.empty() && static_cast<unsigned char>(found.raw[0]) >= 0x80 && code != "D0110") {
      help = "names are written in ASCII letters, digits and `_`; other characters may appear only in strings and "
             "comments";
    }
    Diagnostic& d = diags_.error(&file_, span, code, message);
    if (t.note_open_paren && f.open_paren) d.note_at(&file_, span_at(*f.open_paren, *f.open_paren + 1), "the `(` is here");
    if (!help.empty()) d.help(help);
  }

  // Whether only whitespace, with a line break in it, separates `offset` from the previous token.
  bool line_break_before(size_t offset) const {
    while (offset > 0 && (is_blank(text_[offset - 1]) || text_[offset - 1] == '\n')) {
      if (text_[--offset] == '\n') return true;
    }
    return false;
  }

  // ---------------------------------------------------------- conversion

  Span node_span(const Node& n) const {
    if (n.has_content()) return span_at(n.m_begin.data - text_.data(), n.m_end.data - text_.data());
    // Folded nodes (operator chains) lose their content: span their children.
    Span s{0, 0};
    if (!n.children.empty()) s = {node_span(*n.children.front()).begin, node_span(*n.children.back()).end};
    return s;
  }

  ast::Ident ident(const Node& n) const { return {std::string(n.string_view()), node_span(n)}; }

  struct Converted {
    ast::ExprPtr expr;
    int depth = 1;
  };

  static ast::ExprPtr make_expr(Span span, auto&& node) {
    auto e = std::make_unique<ast::Expr>();
    e->span = span;
    e->node = std::move(node);
    return e;
  }

  TreeError too_deep_error(Span span) const {
    return {"D0113", "this expression is nested too deeply", span,
            "split it with `let`: let part = ... and use `part` in the expression"};
  }

  Converted convert_expr(const Node& n, int depth) {
    Span span = node_span(n);
    if (depth > kMaxExprDepth) throw too_deep_error(span);
    if (n.is_type<g::number>()) {
      ast::NumberLit lit;
      const Node& num = *n.children.at(0);
      lit.text = std::string(num.string_view());
      auto [ptr, ec] = std::from_chars(lit.text.data(), lit.text.data() + lit.text.size(), lit.value);
      if (ec != std::errc() || ptr != lit.text.data() + lit.text.size()) {
        throw TreeError{"D0134", fmt::format("the number `{}` is out of range", lit.text), node_span(num),
                        "numbers must fit a double (about 1e308)"};
      }
      if (n.children.size() > 1) {
        lit.unit = std::string(n.children[1]->string_view());
        lit.unit_span = node_span(*n.children[1]);
      }
      return {make_expr(span, std::move(lit)), 1};
    }
    if (n.is_type<g::string_lit>()) return {make_expr(span, ast::StringLit{unescape(n.string_view())}), 1};
    if (n.is_type<g::colour_lit>()) return {make_expr(span, ast::ColorLit{std::string(n.string_view())}), 1};
    if (n.is_type<g::dotted_name>()) return {make_expr(span, convert_name(n)), 1};
    if (n.is_type<g::call>()) {
      // A callee and its parenthesised arguments (a bare name folds to dotted_name).
      ast::Call call;
      call.callee = convert_name(*n.children.at(0));
      const Node& args = *n.children.at(1);
      span = {node_span(*n.children[0]).begin, node_span(args).end};
      int d = 1;
      for (size_t i = 0; i < args.children.size(); ++i) {
        const Node& a = *args.children[i];
        ast::Arg arg;
        arg.span = node_span(a);
        size_t vi = 0;
        if (a.children.size() == 2) {
          arg.name = ident(*a.children[0]);
          vi = 1;
        }
        Converted v = convert_expr(*a.children.at(vi), depth + 1);
        d = std::max(d, v.depth + 1);
        arg.value = std::move(v.expr);
        call.args.push_back(std::move(arg));
      }
      return {make_expr(span, std::move(call)), d};
    }
    if (n.is_type<g::paren_expr>()) {
      Converted inner = convert_expr(*n.children.at(0), depth + 1);
      return {make_expr(span, ast::Paren{std::move(inner.expr)}), inner.depth + 1};
    }
    if (n.is_type<g::signed_value>()) {
      // Signs, then the operand: `- -x` nests one Unary per sign.
      size_t signs = n.children.size() - 1;
      if (static_cast<int>(signs) + depth > kMaxExprDepth) throw too_deep_error(span);
      Converted acc = convert_expr(*n.children.back(), depth + static_cast<int>(signs));
      for (size_t i = signs; i-- > 0;) {
        Span s{node_span(*n.children[i]).begin, acc.expr->span.end};
        char op = n.children[i]->string_view()[0];
        acc.expr = make_expr(s, ast::Unary{op, std::move(acc.expr)});
        ++acc.depth;
      }
      return acc;
    }
    if (n.is_type<g::product>() || n.is_type<g::sum>() || n.is_type<g::expr>()) {
      // operand (op operand)*, left to right.
      Converted acc = convert_expr(*n.children.at(0), depth + 1);
      for (size_t i = 1; i + 1 < n.children.size(); i += 2) {
        Converted rhs = convert_expr(*n.children[i + 1], depth + 1);
        int d = std::max(acc.depth, rhs.depth) + 1;
        if (d + depth > kMaxExprDepth) throw too_deep_error(span);
        Span s{acc.expr->span.begin, rhs.expr->span.end};
        char op = n.children[i]->string_view()[0];
        acc.expr = make_expr(s, ast::Binary{op, std::move(acc.expr), std::move(rhs.expr)});
        acc.depth = d;
      }
      return acc;
    }
    throw TreeError{"D0102", fmt::format("cannot read `{}` as a value", file_.slice(span)), span, ""};
  }

  ast::Name convert_name(const Node& n) const {
    ast::Name name;
    for (const auto& c : n.children) name.parts.push_back(ident(*c));
    return name;
  }

  static std::string unescape(std::string_view quoted) {
    std::string out;
    std::string_view s = quoted.substr(1, quoted.size() >= 2 ? quoted.size() - 2 : 0);
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '\\' && i + 1 < s.size()) {
        char c = s[++i];
        out += c == 'n' ? '\n' : c;
      } else {
        out += s[i];
      }
    }
    return out;
  }

  ast::ExprPtr expr_child(const Node& n, size_t i) { return convert_expr(*n.children.at(i), 0).expr; }

  void convert_statement(const Node& n, ast::Statement& st) {
    st.span = node_span(n);
    if (n.is_type<g::style_decl>()) {
      ast::StyleDecl d;
      d.name = ident(*n.children.at(0));
      if (n.children.size() > 1) {
        d.title = ast::StringLit{unescape(n.children[1]->string_view())};
        d.title_span = node_span(*n.children[1]);
      }
      st.node = std::move(d);
    } else if (n.is_type<g::param_decl>()) {
      ast::ParamDecl d;
      d.name = ident(*n.children.at(0));
      d.default_value = expr_child(n, 1);
      if (n.children.size() > 2) {
        d.doc = ast::StringLit{unescape(n.children[2]->string_view())};
        d.doc_span = node_span(*n.children[2]);
      }
      st.node = std::move(d);
    } else if (n.is_type<g::let_decl>()) {
      st.node = ast::LetDecl{ident(*n.children.at(0)), expr_child(n, 1)};
    } else if (n.is_type<g::use_decl>()) {
      const Node& t = *n.children.at(0);
      ast::UseDecl d;
      d.is_path = t.is_type<g::string_lit>();
      d.target = d.is_path ? unescape(t.string_view()) : std::string(t.string_view());
      d.target_span = node_span(t);
      for (size_t i = 1; i < n.children.size(); ++i) {
        const Node& c = *n.children[i];
        ast::UseSetting u;
        u.name = ident(*c.children.at(0));
        u.value = expr_child(c, 1);
        u.span = node_span(c);
        d.settings.push_back(std::move(u));
      }
      st.node = std::move(d);
    } else if (n.is_type<g::body_decl>()) {
      st.node = ast::BodyDecl{expr_child(n, 0)};
    } else if (n.is_type<g::material_decl>()) {
      st.node = ast::MaterialDecl{ident(*n.children.at(0)), expr_child(n, 1)};
    } else if (n.is_type<g::garment_decl>()) {
      ast::GarmentDecl d;
      d.name = ident(*n.children.at(0));
      d.pattern = expr_child(n, 1);
      if (!std::holds_alternative<ast::Call>(d.pattern->node)) {
        throw TreeError{"D0133",
                        fmt::format("a garment is made from a pattern, found `{}`", file_.slice(d.pattern->span)),
                        d.pattern->span, "name the pattern and its size: garment lungi = rectangle(2 m, 1.15 m)"};
      }
      st.node = std::move(d);
    } else if (n.is_type<g::select_decl>()) {
      st.node = ast::SelectDecl{ident(*n.children.at(0)), expr_child(n, 1)};
    } else if (n.is_type<g::expect_decl>()) {
      ast::ExpectDecl d;
      size_t i = 0;
      if (!n.children.at(0)->is_type<g::expect_kind>()) d.subject = expr_child(n, i++);
      d.kind = ident(*n.children.at(i++));
      for (; i < n.children.size(); ++i) {
        const Node& c = *n.children[i];
        if (c.is_type<g::at_least>()) {
          d.at_least = expr_child(c, 0);
        } else {
          d.targets.push_back(expr_child(n, i));
        }
      }
      st.node = std::move(d);
    } else if (n.is_type<g::action_chain>()) {
      if (n.children.size() > kMaxThenChain) {
        throw TreeError{"D0113", fmt::format("too many actions joined by `then` (more than {})", kMaxThenChain),
                        st.span, "write the actions as separate statements"};
      }
      std::unique_ptr<ast::Action> next;
      for (size_t i = n.children.size(); i-- > 1;) {
        auto a = std::make_unique<ast::Action>(convert_action(*n.children[i]));
        a->then = std::move(next);
        next = std::move(a);
      }
      ast::Action first = convert_action(*n.children.at(0));
      first.then = std::move(next);
      st.node = std::move(first);
    } else {
      throw TreeError{"D0101", "cannot read this statement", st.span, ""};
    }
  }

  ast::Action convert_action(const Node& n) {
    ast::Action a;
    a.span = node_span(n);
    a.verb_ident = ident(*n.children.at(0));
    a.verb = verb_of(a.verb_ident.text);
    for (size_t i = 1; i < n.children.size(); ++i) {
      const Node& c = *n.children[i];
      Span cs = node_span(c);
      if (c.is_type<g::value_clause>()) {
        a.clauses.push_back({ident(*c.children.at(0)), expr_child(c, 1), cs});
      } else if (c.is_type<g::leaving_clause>()) {
        a.clauses.push_back({{"leaving", {cs.begin, cs.begin + 7}}, expr_child(c, 0), cs});
      } else if (c.is_type<g::between_clause>()) {
        a.clauses.push_back({{"between legs", cs}, nullptr, cs});
      } else if (c.is_type<g::release_clause>()) {
        a.clauses.push_back({{"release after pass", cs}, nullptr, cs});
      } else {
        a.subject = expr_child(n, i);
      }
    }
    return a;
  }

  static ast::Verb verb_of(std::string_view w) {
    using V = ast::Verb;
    static constexpr std::pair<std::string_view, V> kVerbs[] = {
        {"place", V::Place}, {"fold", V::Fold},   {"pleat", V::Pleat}, {"slide", V::Slide},     {"wrap", V::Wrap},
        {"pass", V::Pass},   {"lift", V::Lift},   {"tuck", V::Tuck},   {"pin", V::Pin},         {"move", V::Move},
        {"throw", V::Throw}, {"release", V::Release}, {"settle", V::Settle}};
    for (const auto& [k, v] : kVerbs) {
      if (k == w) return v;
    }
    return V::Settle;
  }

  const SourceFile& file_;
  Diagnostics& diags_;
  std::string_view text_;
  bool same_line_next_ = false;
};

}  // namespace

ast::File Parse(const SourceFile& file, Diagnostics& diags) { return Parser(file, diags).run(); }

}  // namespace drape::lang
