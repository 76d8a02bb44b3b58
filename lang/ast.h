// The typed syntax tree of a .drape file. Every node carries its exact
// source span. The tree is plain data: names, units and selections are the
// compiler's business, not the parser's. Comments are kept (attached to the
// statement they precede or trail) so the formatter can put them back.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "lang/source.h"

namespace drape::ast {

struct Ident {
  std::string text;
  Span span;
};

// A `#` comment, kept so the formatter can put it back.
struct Comment {
  std::string text;  // including the leading '#', without trailing whitespace
  Span span;
  // Added by lang: a blank line directly above this comment line (the
  // formatter keeps it). Not meaningful for a statement's trailing comment.
  bool blank_line_before = false;
};

// ---------------------------------------------------------------- expressions

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

// `12`, `2.5 m`, `30 deg`, `40 %`, `380 g/m2`. `text` is the number exactly
// as written ("2.50"), `unit` the unit exactly as written ("" when none).
struct NumberLit {
  double value = 0;
  std::string text;
  std::string unit;
  Span unit_span;
};

// "a string": `value` has escapes resolved, the span covers the quotes.
struct StringLit {
  std::string value;
};

// `#efe8d8` (named colours such as `purple` are plain Names).
struct ColorLit {
  std::string hex;  // as written, including '#'
};

// `waist`, `shoulder.left`, `toga.edge.straight`, `body.shoulder_width`.
struct Name {
  std::vector<Ident> parts;  // at least one
};

// `-x`, `+x`.
struct Unary {
  char op = '-';
  ExprPtr operand;
};

// `a + b`, `a - b`, `a * b`, `a / b`, and for selections also `a & b`
// (intersection). `+`/`-` on selections are union/difference.
struct Binary {
  char op = '+';
  ExprPtr lhs;
  ExprPtr rhs;
};

// `( inner )`, kept so the formatter prints the user's parentheses back.
struct Paren {
  ExprPtr inner;
};

// One argument of a call: positional (`name` empty) or named (`radius: 0.4 m`).
struct Arg {
  std::optional<Ident> name;
  ExprPtr value;
  Span span;
};

// `rectangle(2 m, 1.15 m)`, `toga.node(along: toga.edge.straight, from: C)`.
// The callee is a Name (possibly dotted: a garment's query).
struct Call {
  Name callee;
  std::vector<Arg> args;
};

struct Expr {
  Span span;
  std::variant<NumberLit, StringLit, ColorLit, Name, Unary, Binary, Paren, Call> node;
};

// ----------------------------------------------------------------- statements

// `style toga_virilis "Toga virilis, Cicero (50 BC)"`
struct StyleDecl {
  Ident name;
  std::optional<StringLit> title;
  Span title_span;
};

// `param folds = 8 "nodes on line C that make the folds"`
struct ParamDecl {
  Ident name;
  ExprPtr default_value;
  std::optional<StringLit> doc;
  Span doc_span;
};

// `let reach = body.shoulder_width + 10 cm`
struct LetDecl {
  Ident name;
  ExprPtr value;
};

// `use materials` (a stdlib file by name) or `use "my_materials.drape"`;
// `use lungi with length = 2.2 m` sets parameters of the file it brings in.
struct UseSetting {
  Ident name;
  ExprPtr value;
  Span span;  // `length = 2.2 m`
};
struct UseDecl {
  std::string target;
  bool is_path = false;  // true when written as a string
  Span target_span;
  std::vector<UseSetting> settings;
};

// `body preset(slim)`, `body sphere(radius: 0.4 m)`: what the drape is put on.
// Without one the driver's body (default mannequin or --body) is used.
struct BodyDecl {
  ExprPtr value;
};

// `material wool_broadcloth = fabric(density: 380 g/m2, ...)`
struct MaterialDecl {
  Ident name;
  ExprPtr value;
};

// An indented property line under a garment:
//   material wool_broadcloth
//   color #efe8d8
//   band praetexta(edge: straight, width: 7 cm, color: purple)
//   resolution 2 cm
struct GarmentProp {
  Ident key;
  ExprPtr value;
  Span span;
  // Added by lang: comment lines directly above the property, and a comment
  // after it on its line.
  std::vector<Comment> leading;
  std::optional<Comment> trailing;
};

// `garment toga = toga_pattern(diameter: 6 m, fraction: 2/5)` and its props.
struct GarmentDecl {
  Ident name;
  ExprPtr pattern;  // a Call
  std::vector<GarmentProp> props;
};

// `select C = toga.line_c`, `select ends = lungi.end.left + lungi.end.right`
struct SelectDecl {
  Ident name;
  ExprPtr value;
};

// The verbs of the language, in the dresser's words.
enum class Verb {
  Place,    // place SEL around RING [leaving SEL free]
  Fold,     // fold SEL every N [lift D] [step D]
  Pleat,    // pleat SEL [count N] [depth D] [at LANDMARK]
  Slide,    // slide SEL along LIMB [to LANDMARK]
  Wrap,     // wrap SEL around RING turns N [direction clockwise|counterclockwise]
  Pass,     // pass SEL between legs to LANDMARK
  Lift,     // lift SEL to LANDMARK | lift SEL by D
  Tuck,     // tuck SEL at LANDMARK
  Pin,      // pin SEL to LANDMARK
  Move,     // move SEL to LANDMARK
  Throw,    // throw SEL over LANDMARK [release after pass]
  Release,  // release SEL
  Settle,   // settle D        (the duration is the action's `subject`)
};

// One clause of an action, introduced by its keyword:
//   `to X`, `over 2 s`, `at 3 s`, `every 2`, `lift 10 cm`, `step 1 cm`,
//   `along left_arm`, `around waist`, `turns 3`, `by 20 cm`, `count 6`,
//   `depth 10 cm`, `clearance 3 cm`, `direction clockwise`, `flare 20 deg`,
//   `leaving SEL free`, and the flag clauses with no value:
//   `between legs`, `release after pass`.
// `keyword` holds the clause's canonical keyword text ("to", "between legs",
// "release after pass", "leaving"); `value` is null for flag clauses.
struct Clause {
  Ident keyword;
  ExprPtr value;
  Span span;
};

// `fold C every 2 lift 10 cm over 2 s then slide along left_arm`
// A missing subject (null) means "what the hands hold": see docs/language.md.
struct Action {
  Verb verb = Verb::Settle;
  Ident verb_ident;
  ExprPtr subject;
  std::vector<Clause> clauses;
  std::unique_ptr<Action> then;  // `then VERB ...` chained after this one
  Span span;                     // this action only, without its `then` part
};

struct Statement;

// Actions that run at the same time:
//   together {
//     pin dhoti.corner.left_top to waist.left
//     pin dhoti.corner.right_top to waist.right
//   }
struct Together {
  std::vector<Statement> body;  // only Action statements (and comments)
  // Added by lang: a comment after `together {` on its line, and comment
  // lines after the last action, before `}`.
  std::optional<Comment> header_comment;
  std::vector<Comment> trailing_comments;
};

// `expect covers shoulder.left, chest.left`
// `expect bare arm.right.lower`
// `expect wraps waist at least 2`
// `expect above knee.left`, `expect lungi.edge.bottom above knee.left`
struct ExpectDecl {
  Ident kind;                    // covers | bare | wraps | above | below
  ExprPtr subject;               // optional garment part (above/below)
  std::vector<ExprPtr> targets;  // landmarks (covers/bare/above/below) or one ring (wraps)
  ExprPtr at_least;              // wraps: the count after `at least`
};

struct Statement {
  Span span;
  std::variant<StyleDecl, ParamDecl, LetDecl, UseDecl, BodyDecl, MaterialDecl, GarmentDecl, SelectDecl,
               Action, Together, ExpectDecl>
      node;
  std::vector<Comment> leading;     // whole-line comments directly above
  std::optional<Comment> trailing;  // a comment after the statement on its last line
  // A blank line directly above the statement's first line. When it has
  // leading comments, a blank line above them is on leading[0] instead.
  bool blank_line_before = false;
};

struct File {
  std::vector<Statement> statements;
  std::vector<Comment> trailing_comments;  // comments after the last statement
};

}  // namespace drape::ast
