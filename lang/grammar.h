// The PEGTL grammar of one .drape statement (internal to lang/).
//
// The file level — lines, comments, blank lines, the indented property lines
// of a garment and the body of a `together { }` block — is walked by the
// driver in parse.cpp, one statement at a time, so that a broken statement
// can be skipped and the next one parsed. Everything inside a statement is
// this grammar. Each rule reads as a sentence; the rules a syntax error can
// attach to are reached through `expect_or<Rule, Tag>`, which raises the
// diagnostic listed for `Tag` in parse.cpp's error table. The parse tree
// keeps only the rules named in `Selector`; parse.cpp turns it into the
// typed tree of lang/ast.h. No name or unit is interpreted here.
#pragma once
#include <cstdint>
#include <string_view>
#include <vector>

#include <tao/pegtl.hpp>
#include <tao/pegtl/contrib/analyze_traits.hpp>
#include <tao/pegtl/contrib/parse_tree.hpp>

namespace drape::lang::grammar {

using namespace tao::pegtl;  // NOLINT: this header is the grammar, nothing else

// Parentheses nest at most this deep; deeper input gets D0112, never a stack overflow.
inline constexpr size_t kMaxNesting = 256;

// The input of one statement: a window of the file that knows its offset in
// the whole file and which parentheses are open (newlines inside them are
// plain whitespace).
class Input : public memory_input<tracking_mode::lazy, eol::lf_crlf, const char*> {
 public:
  Input(const char* file_begin, const char* begin, const char* end)
      : memory_input(begin, end, ""), file_begin_(file_begin) {}
  uint32_t offset() const { return offset_of(current()); }
  uint32_t offset_of(const char* p) const { return static_cast<uint32_t>(p - file_begin_); }
  std::vector<uint32_t> open_parens;  // file offsets of the `(` currently open

 private:
  const char* file_begin_;
};

// ------------------------------------------------------------ error tags
// A tag names one kind of syntax error; parse.cpp maps it to a code, a
// message and a help line. `expect_or<R, Tag>`: R here, or that error.
template <typename R, typename Tag>
struct expect_or : sor<R, tao::pegtl::raise<Tag>> {};

// Tags are rules that never match (so PEGTL can name them).
// Statement kinds, for errors that differ only in the statement they are in.
struct style_k : failure {};
struct param_k : failure {};
struct let_k : failure {};
struct material_k : failure {};
struct garment_k : failure {};
struct select_k : failure {};
struct body_k : failure {};
struct use_k : failure {};  // the settings after `use NAME with`
template <typename K>
struct missing_name : failure {};
template <typename K>
struct missing_equals : failure {};
template <typename K>
struct missing_value : failure {};

struct unknown_statement : failure {};
struct junk_after_statement : failure {};
struct missing_operand : failure {};
struct missing_dot_name : failure {};
struct missing_close_paren : failure {};
struct missing_close_call : failure {};
struct missing_paren_value : failure {};
struct missing_arg : failure {};
struct missing_named_value : failure {};
struct unterminated_string : failure {};
struct bad_escape : failure {};
struct unknown_unit : failure {};
struct too_deep : failure {};
struct comment_in_parens : failure {};
struct bad_colour : failure {};
struct leading_dot_number : failure {};
struct missing_clause_value : failure {};
struct missing_free : failure {};
struct missing_legs : failure {};
struct missing_after_pass : failure {};
struct missing_then_action : failure {};
struct missing_expect_kind : failure {};
struct missing_expect_target : failure {};
struct missing_least : failure {};
struct missing_least_count : failure {};
struct missing_use_target : failure {};
struct missing_brace : failure {};
struct missing_prop_value : failure {};

// ------------------------------------------------------------ characters

// Whitespace on a line: spaces, tabs, and a carriage return that is not part of a CRLF.
struct blank : sor<one<' ', '\t'>, seq<one<'\r'>, not_at<one<'\n'>>>> {};
// A line ends with LF or CRLF.
struct newline : sor<string<'\r', '\n'>, one<'\n'>> {};
struct ident_first : ranges<'a', 'z', 'A', 'Z', '_'> {};
struct ident_other : ranges<'a', 'z', 'A', 'Z', '0', '9', '_'> {};
// A word is a letter or `_` followed by letters, digits and `_`.
struct word : seq<ident_first, star<ident_other>> {};

// Succeeds, consuming nothing, when the input is inside parentheses.
struct inside_parens {
  using rule_t = inside_parens;
  using subs_t = empty_list;
  template <apply_mode, rewind_mode, template <typename...> class, template <typename...> class, typename ParseInput,
            typename... States>
  static bool match(ParseInput& in, States&&...) {
    return !in.open_parens.empty();
  }
};

// A colour is `#` and exactly six hex digits: `#efe8d8`.
struct colour_lit : seq<one<'#'>, rep<6, xdigit>, not_at<ident_other>> {};

// Inside parentheses a line break is whitespace; a comment there would be
// lost by the formatter, so it is an error.
struct nested_break
    : seq<inside_parens, sor<newline, seq<at<one<'#'>>, not_at<colour_lit>, tao::pegtl::raise<comment_in_parens>>>> {};
struct ws : star<sor<blank, nested_break>> {};

// ------------------------------------------------------------ keywords

// A keyword is a whole word: `to` is a keyword, `torso` is not.
template <typename S>
struct key : seq<S, not_at<ident_other>> {};

#define DRAPE_KEYWORD(name) \
  struct kw_##name : key<TAO_PEGTL_STRING(#name)> {}
DRAPE_KEYWORD(style);
DRAPE_KEYWORD(param);
DRAPE_KEYWORD(let);
DRAPE_KEYWORD(use);
DRAPE_KEYWORD(body);
DRAPE_KEYWORD(material);
DRAPE_KEYWORD(garment);
DRAPE_KEYWORD(select);
DRAPE_KEYWORD(together);
DRAPE_KEYWORD(expect);
DRAPE_KEYWORD(then);
struct kw_and : key<TAO_PEGTL_STRING("and")> {};
// verbs
DRAPE_KEYWORD(place);
DRAPE_KEYWORD(fold);
DRAPE_KEYWORD(pleat);
DRAPE_KEYWORD(slide);
DRAPE_KEYWORD(wrap);
DRAPE_KEYWORD(pass);
DRAPE_KEYWORD(lift);
DRAPE_KEYWORD(tuck);
DRAPE_KEYWORD(pin);
DRAPE_KEYWORD(move);
DRAPE_KEYWORD(throw);
DRAPE_KEYWORD(release);
DRAPE_KEYWORD(settle);
// clause words
DRAPE_KEYWORD(to);
DRAPE_KEYWORD(over);
DRAPE_KEYWORD(at);
DRAPE_KEYWORD(every);
DRAPE_KEYWORD(step);
DRAPE_KEYWORD(along);
DRAPE_KEYWORD(around);
DRAPE_KEYWORD(turns);
DRAPE_KEYWORD(by);
DRAPE_KEYWORD(count);
DRAPE_KEYWORD(depth);
DRAPE_KEYWORD(clearance);
DRAPE_KEYWORD(direction);
DRAPE_KEYWORD(flare);
DRAPE_KEYWORD(width);
DRAPE_KEYWORD(leaving);
DRAPE_KEYWORD(between);
DRAPE_KEYWORD(toward);
DRAPE_KEYWORD(via);
// words that only appear inside a fixed phrase (not reserved)
DRAPE_KEYWORD(free);
DRAPE_KEYWORD(legs);
DRAPE_KEYWORD(after);
DRAPE_KEYWORD(least);
DRAPE_KEYWORD(with);
DRAPE_KEYWORD(covers);
DRAPE_KEYWORD(bare);
DRAPE_KEYWORD(wraps);
DRAPE_KEYWORD(above);
DRAPE_KEYWORD(below);
#undef DRAPE_KEYWORD

// An action starts with one of the dresser's verbs.
// (`*_word` rules are never stored in the parse tree, so they can be used in
// `at<>`, which would otherwise leave the looked-ahead node behind.)
struct verb_word : sor<kw_place, kw_fold, kw_pleat, kw_slide, kw_wrap, kw_pass, kw_lift, kw_tuck, kw_pin, kw_move,
                       kw_throw, kw_release, kw_settle> {};
struct verb : verb_word {};
// A clause that takes a value starts with one of these words.
struct clause_keyword_word : sor<kw_to, kw_over, kw_at, kw_every, kw_lift, kw_step, kw_along, kw_around, kw_turns,
                                 kw_by, kw_count, kw_depth, kw_clearance, kw_direction, kw_flare, kw_width,
                                 kw_toward, kw_via> {};
struct clause_word : clause_keyword_word {};
// Reserved words cannot name a value (they may follow a dot: `dhoti.end.to` is
// fine). The clause words that are plain nouns (`width`, `count`, `depth`,
// `step`, `turns`, `clearance`, `direction`, `flare`) stay usable as names
// (`param width = 30 cm`); an action's subject just may not start with one.
struct preposition : sor<kw_to, kw_over, kw_at, kw_every, kw_along, kw_around, kw_by, kw_leaving, kw_between, kw_via> {};
struct reserved : sor<kw_style, kw_param, kw_let, kw_use, kw_body, kw_material, kw_garment, kw_select, kw_together,
                      kw_expect, kw_then, kw_and, verb_word, preposition> {};
// What may not start an action's subject: any clause word.
struct clause_start : sor<clause_keyword_word, kw_leaving, kw_between, kw_release> {};

// ------------------------------------------------------------ names

// A name is a word that is not reserved.
struct name_word : seq<not_at<reserved>, word> {};
// The first part of a dotted name; `body` may start one (`body.shoulder_width`).
struct name_first : sor<seq<kw_body, at<one<'.'>>>, name_word> {};
// Any word may follow a dot.
struct name_part : word {};
// `waist`, `shoulder.left`, `toga.edge.straight`.
struct dotted_name : seq<name_first, star<one<'.'>, expect_or<name_part, missing_dot_name>>> {};

// ------------------------------------------------------------ literals

// A number: digits, an optional fraction, an optional exponent: `2`, `2.5`, `3.0e4`, `2.5e-5`.
struct number_text
    : seq<plus<digit>, opt<one<'.'>, plus<digit>>, opt<one<'e', 'E'>, opt<one<'+', '-'>>, plus<digit>>> {};

// A unit atom is a known unit, possibly with a one-digit power (`m2`), as a whole word.
template <typename S>
struct unit_atom_of : seq<S, opt<digit>, not_at<ident_other>> {};
struct unit_atom
    : sor<unit_atom_of<TAO_PEGTL_STRING("min")>, unit_atom_of<TAO_PEGTL_STRING("mm")>,
          unit_atom_of<TAO_PEGTL_STRING("mg")>, unit_atom_of<TAO_PEGTL_STRING("ms")>,
          unit_atom_of<TAO_PEGTL_STRING("mN")>, unit_atom_of<TAO_PEGTL_STRING("m")>,
          unit_atom_of<TAO_PEGTL_STRING("cm")>, unit_atom_of<TAO_PEGTL_STRING("km")>,
          unit_atom_of<TAO_PEGTL_STRING("kg")>, unit_atom_of<TAO_PEGTL_STRING("g")>,
          unit_atom_of<TAO_PEGTL_STRING("s")>, unit_atom_of<TAO_PEGTL_STRING("deg")>,
          unit_atom_of<TAO_PEGTL_STRING("rad")>, unit_atom_of<one<'%'>>, unit_atom_of<TAO_PEGTL_STRING("N")>,
          unit_atom_of<TAO_PEGTL_STRING("uN")>, unit_atom_of<TAO_PEGTL_STRING("Pa")>> {};
// A unit is atoms joined by `/` or `*` with no spaces: `g/m2`, `N*m`.
struct unit : seq<unit_atom, star<one<'/', '*'>, unit_atom>> {};
// A quantity: a number and, after optional spaces, a unit. Letters glued to
// a number that are not a unit (`12cms`) are an error.
struct number : seq<number_text, sor<seq<star<blank>, unit>, seq<at<ident_first>, tao::pegtl::raise<unknown_unit>>, success>> {};

// A string is written in double quotes; `\"`, `\\` and `\n` are its escapes.
struct escape_code : one<'"', '\\', 'n'> {};
struct escape : seq<one<'\\'>, expect_or<escape_code, bad_escape>> {};
// Any character but the quote, the backslash and control characters (a tab is fine).
struct string_char : sor<one<'\t'>, seq<not_at<range<'\x00', '\x1f'>>, not_one<'"', '\\', '\x7f'>>> {};
struct string_lit : seq<one<'"'>, star<sor<escape, string_char>>, expect_or<one<'"'>, unterminated_string>> {};

// ------------------------------------------------------------ expressions

struct expr;

// `(` then R, counting how deep parentheses are open; R must close them.
template <typename R>
struct parens_of {
  using rule_t = parens_of;
  using subs_t = type_list<one<'('>, R>;
  template <apply_mode A, rewind_mode M, template <typename...> class Action, template <typename...> class Control,
            typename ParseInput, typename... States>
  static bool match(ParseInput& in, States&&... st) {
    if (in.empty() || in.peek_char() != '(') return false;
    if (in.open_parens.size() >= kMaxNesting) Control<too_deep>::raise(static_cast<const ParseInput&>(in), st...);
    auto m = in.template mark<M>();
    in.open_parens.push_back(in.offset());
    in.bump(1);
    bool ok = Control<R>::template match<A, rewind_mode::required, Action, Control>(in, st...);
    in.open_parens.pop_back();
    return m(ok);
  }
};

// A call's argument: `name: value` or just a value.
struct arg_name : word {};
struct named_arg_head : seq<arg_name, star<blank>, one<':'>> {};
struct arg : sor<seq<named_arg_head, ws, expect_or<expr, missing_named_value>>, expr> {};
struct arg_list : seq<arg, star<ws, one<','>, ws, expect_or<arg, missing_arg>>> {};
struct call_args : seq<ws, opt<arg_list, ws>, expect_or<one<')'>, missing_close_call>> {};
// A name, or a call: a (dotted) name, then arguments in parentheses:
// `rectangle(2 m, 1.15 m)`. (One rule for both, so a name is read once.)
struct call_parens : parens_of<call_args> {};
struct call : seq<dotted_name, opt<star<blank>, call_parens>> {};
// A value in parentheses, kept as written.
struct paren_body : seq<ws, expect_or<expr, missing_paren_value>, ws, expect_or<one<')'>, missing_close_paren>> {};
struct paren_expr : parens_of<paren_body> {};

// (Each alternative is guarded by its first character, so the parse tree
// never allocates a node for an alternative that cannot match.)
struct primary : sor<seq<at<digit>, number>, seq<at<one<'"'>>, string_lit>, seq<at<one<'#'>>, colour_lit>,
                     seq<one<'#'>, at<ident_other>, tao::pegtl::raise<bad_colour>>, seq<at<one<'('>>, paren_expr>,
                     seq<at<ident_first>, call>, seq<at<one<'.'>, digit>, tao::pegtl::raise<leading_dot_number>>> {};
struct sign : one<'-', '+'> {};
struct signed_value : seq<plus<sign, ws>, primary> {};
struct unary : sor<seq<at<one<'-', '+'>>, signed_value>, primary> {};
struct mul_op : one<'*', '/'> {};
struct product : seq<unary, star<ws, mul_op, ws, expect_or<unary, missing_operand>>> {};
struct add_op : one<'+', '-'> {};
struct sum : seq<product, star<ws, add_op, ws, expect_or<product, missing_operand>>> {};
struct amp_op : one<'&'> {};
// An expression: `&` (intersection) binds loosest, then `+ -`, then `* /`, then signs.
struct expr : seq<sum, star<ws, amp_op, ws, expect_or<sum, missing_operand>>> {};

// ------------------------------------------------------------ statements

// A statement ends at a line break, `;`, a comment, a `}` or the end of the file.
struct stmt_end : at<sor<one<'\n', '\r', ';', '}', '#'>, eof>> {};

struct decl_name : name_word {};
struct equals : one<'='> {};

template <typename K>
struct named_value : seq<ws, expect_or<decl_name, missing_name<K>>, ws, expect_or<equals, missing_equals<K>>, ws,
                         expect_or<expr, missing_value<K>>> {};

// `style toga_virilis "Toga virilis, Cicero (50 BC)"`
// (A style's name is never used in an expression, so any word will do: `style wrap`.)
struct style_name : word {};
struct style_decl : seq<kw_style, ws, expect_or<style_name, missing_name<style_k>>, opt<ws, string_lit>> {};
// `param folds = 8 "nodes on line C that make the folds"`
struct param_decl : seq<kw_param, named_value<param_k>, opt<ws, string_lit>> {};
// `let reach = body.shoulder_width + 10 cm`
struct let_decl : seq<kw_let, named_value<let_k>> {};
// `use materials`, `use "my_materials.drape"`, and a base style with some
// of its parameters set: `use lungi with length = 2.2 m, breadth = 1.1 m`.
struct use_name : name_word {};
struct use_setting : seq<expect_or<decl_name, missing_name<use_k>>, ws, expect_or<equals, missing_equals<use_k>>, ws,
                         expect_or<expr, missing_value<use_k>>> {};
struct use_with : seq<kw_with, ws, use_setting, star<ws, one<','>, ws, use_setting>> {};
struct use_decl
    : seq<kw_use, ws, expect_or<sor<string_lit, use_name>, missing_use_target>, opt<ws, use_with>> {};
// `body sphere(radius: 0.4 m)`
struct body_decl : seq<kw_body, not_at<one<'.'>>, ws, expect_or<expr, missing_value<body_k>>> {};
// `material wool = fabric(density: 380 g/m2)`
struct material_decl : seq<kw_material, named_value<material_k>> {};
// `garment toga = toga_pattern(diameter: 6 m)` (its property lines are read by the driver)
struct garment_decl : seq<kw_garment, named_value<garment_k>> {};
// `select C = toga.line_c`
struct select_decl : seq<kw_select, named_value<select_k>> {};
// `together {` (its body and `}` are read by the driver)
struct together_open : seq<kw_together, ws, expect_or<one<'{'>, missing_brace>> {};

// Expectations: `expect [SUBJECT] KIND TARGET (, TARGET)* [at least N]`.
struct expect_kind : sor<kw_covers, kw_bare, kw_wraps, kw_above, kw_below> {};
struct at_least : seq<kw_at, ws, expect_or<kw_least, missing_least>, ws, expect_or<expr, missing_least_count>> {};
struct expect_targets : seq<expect_or<expr, missing_expect_target>,
                            star<ws, one<','>, ws, expect_or<expr, missing_expect_target>>, opt<ws, at_least>> {};
struct expect_decl : seq<kw_expect, ws,
                         sor<seq<expect_kind, ws, expect_targets>,
                             seq<expr, ws, expect_or<expect_kind, missing_expect_kind>, ws, expect_targets>,
                             tao::pegtl::raise<missing_expect_kind>>> {};

// Clauses of an action.
struct value_clause : seq<clause_word, ws, expect_or<expr, missing_clause_value>> {};
struct leaving_clause
    : seq<kw_leaving, ws, expect_or<expr, missing_clause_value>, ws, expect_or<kw_free, missing_free>> {};
struct between_clause : seq<kw_between, ws, expect_or<kw_legs, missing_legs>> {};
struct release_clause
    : seq<kw_release, ws, expect_or<kw_after, missing_after_pass>, ws, expect_or<kw_pass, missing_after_pass>> {};
struct clause : sor<seq<at<kw_leaving>, leaving_clause>, seq<at<kw_between>, between_clause>,
                   seq<at<kw_release>, release_clause>, seq<at<clause_keyword_word>, value_clause>> {};
// One action: a verb, an optional subject, then clauses.
struct single_action : seq<verb, opt<ws, not_at<clause_start>, expr>, star<ws, clause>> {};
// Actions chained with `then` run one after the other.
struct action_chain : seq<single_action, star<ws, kw_then, ws, expect_or<single_action, missing_then_action>>> {};

// A line that starts with `then` continues the action on the line above.
struct then_line : seq<ws, kw_then, ws, expect_or<single_action, missing_then_action>,
                       star<ws, kw_then, ws, expect_or<single_action, missing_then_action>>, ws,
                       expect_or<stmt_end, junk_after_statement>> {};

template <typename K, typename R>
struct guarded : seq<at<K>, R> {};
struct simple_statement
    : sor<guarded<kw_style, style_decl>, guarded<kw_param, param_decl>, guarded<kw_let, let_decl>,
          guarded<kw_use, use_decl>, guarded<kw_body, body_decl>, guarded<kw_material, material_decl>,
          guarded<kw_garment, garment_decl>, guarded<kw_select, select_decl>, guarded<kw_expect, expect_decl>,
          guarded<verb_word, action_chain>, tao::pegtl::raise<unknown_statement>> {};
// One statement, as the driver asks for it.
struct statement
    : seq<ws, sor<seq<at<kw_together>, together_open>,
                  seq<simple_statement, ws, expect_or<stmt_end, junk_after_statement>>>> {};

// A garment property line: `material wool_broadcloth`, `color #efe8d8`.
struct prop_key : word {};
struct garment_prop
    : seq<ws, prop_key, ws, expect_or<expr, missing_prop_value>, ws, expect_or<stmt_end, junk_after_statement>> {};

// ------------------------------------------------------------ parse tree

template <typename Rule>
using Selector = parse_tree::selector<
    Rule,
    parse_tree::store_content::on<verb, clause_word, decl_name, style_name, then_line, use_name, name_first, name_part, arg_name,
                                  prop_key, number_text, unit, string_lit, colour_lit, sign, mul_op, add_op, amp_op, use_setting,
                                  expect_kind, style_decl, param_decl, let_decl, use_decl, body_decl, material_decl,
                                  garment_decl, select_decl, together_open, expect_decl, at_least, value_clause,
                                  leaving_clause, between_clause, release_clause, single_action, action_chain,
                                  garment_prop, number, dotted_name, arg, paren_expr, call_parens>,
    parse_tree::fold_one::on<call, signed_value, product, sum, expr>>;

}  // namespace drape::lang::grammar

namespace tao::pegtl {
template <typename Name>
struct analyze_traits<Name, drape::lang::grammar::inside_parens> : analyze_opt_traits<> {};
template <typename Name, typename R>
struct analyze_traits<Name, drape::lang::grammar::parens_of<R>> : analyze_seq_traits<one<'('>, R> {};
}  // namespace tao::pegtl
