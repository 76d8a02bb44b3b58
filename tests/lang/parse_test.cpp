// Unit tests of the parser: the design card's one-liner, exact spans,
// comment attachment, awkward text (CRLF, BOM, tabs, non-ASCII), hostile
// input (nesting bombs, huge lines, NUL, invalid UTF-8) and the grammar's
// own consistency check.
#include <gtest/gtest.h>

#include <tao/pegtl/contrib/analyze.hpp>

#include "lang/format.h"
#include "lang/grammar.h"
#include "tests/lang/test_util.h"

namespace drape::lang::testing {
namespace {

std::string slice(const std::string& text, Span s) { return text.substr(s.begin, s.end - s.begin); }

const ast::Action& action_at(const ast::File& f, size_t i) { return std::get<ast::Action>(f.statements.at(i).node); }

std::string first_code(const Parsed& p) {
  auto at = p.diagnostics.find("error[");
  return at == std::string::npos ? "" : p.diagnostics.substr(at + 6, 5);
}

TEST(Grammar, AnalyzeFindsNoProblems) {
  // PEGTL's static check: no rule can loop without consuming input.
  EXPECT_EQ(tao::pegtl::analyze<grammar::statement>(1), 0u);
  EXPECT_EQ(tao::pegtl::analyze<grammar::garment_prop>(1), 0u);
}

TEST(Parse, DesignCardOneLiner) {
  std::string text =
      "fold C every 2; slide along left_arm; pin P_S to shoulder.right; throw over shoulder.left release after pass";
  Parsed p = parse_text(text);
  ASSERT_EQ(p.errors, 0u) << p.diagnostics;
  ASSERT_EQ(p.tree.statements.size(), 4u);
  const auto& fold = action_at(p.tree, 0);
  EXPECT_EQ(fold.verb, ast::Verb::Fold);
  ASSERT_TRUE(fold.subject);
  EXPECT_EQ(std::get<ast::Name>(fold.subject->node).parts.at(0).text, "C");
  ASSERT_EQ(fold.clauses.size(), 1u);
  EXPECT_EQ(fold.clauses[0].keyword.text, "every");
  EXPECT_EQ(std::get<ast::NumberLit>(fold.clauses[0].value->node).value, 2);
  const auto& slide = action_at(p.tree, 1);
  EXPECT_EQ(slide.verb, ast::Verb::Slide);
  EXPECT_FALSE(slide.subject);  // no subject: what the hands hold
  EXPECT_EQ(slide.clauses.at(0).keyword.text, "along");
  const auto& pin = action_at(p.tree, 2);
  EXPECT_EQ(pin.verb, ast::Verb::Pin);
  EXPECT_EQ(slice(text, pin.subject->span), "P_S");
  EXPECT_EQ(slice(text, pin.clauses.at(0).value->span), "shoulder.right");
  const auto& thr = action_at(p.tree, 3);
  EXPECT_EQ(thr.verb, ast::Verb::Throw);
  EXPECT_FALSE(thr.subject);
  ASSERT_EQ(thr.clauses.size(), 2u);
  EXPECT_EQ(thr.clauses[0].keyword.text, "over");
  EXPECT_EQ(thr.clauses[1].keyword.text, "release after pass");
  EXPECT_FALSE(thr.clauses[1].value);
  EXPECT_EQ(slice(text, thr.clauses[1].span), "release after pass");
  EXPECT_EQ(slice(text, thr.span), "throw over shoulder.left release after pass");
}

// The first example, as a dresser would read it: a style, two parameters,
// the garment and its properties, the start, two pairs of actions done
// together, a settle and the expectations.
TEST(Parse, TheScarfExample) {
  const std::string text = read_file(std::filesystem::path(source_dir()) / "examples" / "scarf.drape");
  Parsed p = parse_text(text, "examples/scarf.drape");
  ASSERT_EQ(p.errors, 0u) << p.diagnostics;
  const auto& st = p.tree.statements;
  ASSERT_EQ(st.size(), 10u);
  EXPECT_EQ(std::get<ast::StyleDecl>(st[0].node).name.text, "scarf");
  EXPECT_EQ(std::get<ast::StyleDecl>(st[0].node).title->value, "A scarf over both shoulders");
  const auto& length = std::get<ast::ParamDecl>(st[1].node);
  EXPECT_EQ(length.name.text, "length");
  EXPECT_EQ(slice(text, length.default_value->span), "1.25 m");
  EXPECT_EQ(std::get<ast::ParamDecl>(st[2].node).name.text, "breadth");
  const auto& g = std::get<ast::GarmentDecl>(st[3].node);
  EXPECT_EQ(g.name.text, "scarf");
  EXPECT_EQ(slice(text, g.pattern->span), "rectangle(length, breadth)");
  ASSERT_EQ(g.props.size(), 3u);
  EXPECT_EQ(g.props[0].key.text, "material");
  EXPECT_EQ(g.props[1].key.text, "color");
  EXPECT_EQ(g.props[2].key.text, "resolution");
  EXPECT_EQ(slice(text, g.props[2].value->span), "2.5 cm");
  const auto& place = std::get<ast::Action>(st[4].node);
  EXPECT_EQ(place.verb, ast::Verb::Place);
  EXPECT_EQ(slice(text, place.clauses.at(0).value->span), "neck.back");
  EXPECT_FALSE(st[4].leading.empty()) << "the start has its comment";
  // Both ends thrown over the tops of the shoulders at once, then pinned.
  const auto& throws = std::get<ast::Together>(st[5].node);
  ASSERT_EQ(throws.body.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const auto& a = std::get<ast::Action>(throws.body[i].node);
    EXPECT_EQ(a.verb, ast::Verb::Throw);
    const std::string side = i == 0 ? "left" : "right";
    EXPECT_EQ(slice(text, a.subject->span), "scarf.end." + side);
    ASSERT_EQ(a.clauses.size(), 2u);
    EXPECT_EQ(a.clauses[0].keyword.text, "over");
    EXPECT_EQ(slice(text, a.clauses[0].value->span), "shoulder." + side + ".top");
    EXPECT_EQ(slice(text, a.clauses[1].value->span), "2 s");
  }
  const auto& pins = std::get<ast::Together>(st[6].node);
  ASSERT_EQ(pins.body.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const auto& a = std::get<ast::Action>(pins.body[i].node);
    EXPECT_EQ(a.verb, ast::Verb::Pin);
    EXPECT_EQ(a.clauses.at(0).keyword.text, "to");
    EXPECT_EQ(slice(text, a.clauses[0].value->span), i == 0 ? "chest.left" : "chest.right");
  }
  const auto& settle = std::get<ast::Action>(st[7].node);
  EXPECT_EQ(settle.verb, ast::Verb::Settle);
  EXPECT_EQ(slice(text, settle.subject->span), "3 s");
  const auto& covers = std::get<ast::ExpectDecl>(st[8].node);
  EXPECT_EQ(covers.kind.text, "covers");
  EXPECT_EQ(covers.targets.size(), 3u);
  const auto& above = std::get<ast::ExpectDecl>(st[9].node);
  EXPECT_EQ(above.kind.text, "above");
  EXPECT_EQ(slice(text, above.subject->span), "scarf");
}

TEST(Parse, SpansAreExact) {
  std::string text = "select P_H = toga.node(along: toga.edge.straight,\n    distance: body.shoulder_width + 12cm)\n";
  Parsed p = parse_text(text);
  ASSERT_EQ(p.errors, 0u) << p.diagnostics;
  const auto& st = p.tree.statements.at(0);
  EXPECT_EQ(slice(text, st.span), text.substr(0, text.size() - 1));
  const auto& sel = std::get<ast::SelectDecl>(st.node);
  EXPECT_EQ(slice(text, sel.name.span), "P_H");
  const auto& call = std::get<ast::Call>(sel.value->node);
  EXPECT_EQ(slice(text, call.callee.parts.at(1).span), "node");
  ASSERT_EQ(call.args.size(), 2u);
  EXPECT_EQ(slice(text, call.args[0].name->span), "along");
  EXPECT_EQ(slice(text, call.args[0].span), "along: toga.edge.straight");
  EXPECT_EQ(slice(text, call.args[1].value->span), "body.shoulder_width + 12cm");
  const auto& sum = std::get<ast::Binary>(call.args[1].value->node);
  EXPECT_EQ(sum.op, '+');
  const auto& num = std::get<ast::NumberLit>(sum.rhs->node);
  EXPECT_EQ(num.text, "12");
  EXPECT_EQ(num.unit, "cm");
  EXPECT_EQ(slice(text, num.unit_span), "cm");
  EXPECT_EQ(slice(text, sum.rhs->span), "12cm");
}

TEST(Parse, PrecedenceAndUnits) {
  Parsed p = parse_text("let x = a & b + c * -d / (e - 2.5e-5 N*m) - 380 g/m2\n");
  ASSERT_EQ(p.errors, 0u) << p.diagnostics;
  const auto& v = *std::get<ast::LetDecl>(p.tree.statements.at(0).node).value;
  const auto& amp = std::get<ast::Binary>(v.node);
  EXPECT_EQ(amp.op, '&');  // loosest
  const auto& minus = std::get<ast::Binary>(amp.rhs->node);
  EXPECT_EQ(minus.op, '-');  // left-associative: (b + c*...) - 380 g/m2
  EXPECT_EQ(std::get<ast::NumberLit>(minus.rhs->node).unit, "g/m2");
  const auto& plus = std::get<ast::Binary>(minus.lhs->node);
  EXPECT_EQ(plus.op, '+');
  const auto& div = std::get<ast::Binary>(plus.rhs->node);
  EXPECT_EQ(div.op, '/');
  const auto& mul = std::get<ast::Binary>(div.lhs->node);
  EXPECT_EQ(mul.op, '*');
  EXPECT_EQ(std::get<ast::Unary>(mul.rhs->node).op, '-');
  const auto& paren = std::get<ast::Paren>(div.rhs->node);
  const auto& inner = std::get<ast::Binary>(paren.inner->node);
  const auto& n = std::get<ast::NumberLit>(inner.rhs->node);
  EXPECT_EQ(n.text, "2.5e-5");
  EXPECT_DOUBLE_EQ(n.value, 2.5e-5);
  EXPECT_EQ(n.unit, "N*m");
}

TEST(Parse, CommentsAreAttached) {
  std::string text =
      "# header\n\n# about folds\nparam folds = 8  # m\nsettle 1 s\n\n# between\n\n"
      "garment g = rectangle(1 m, 1 m)  # header line\n  # the cloth\n  material wool  # warm\n"
      "together {  # at once\n  # left\n  pin a to b\n  # end of block\n}  # done\n# the end\n";
  Parsed p = parse_text(text);
  ASSERT_EQ(p.errors, 0u) << p.diagnostics;
  const auto& s = p.tree.statements;
  ASSERT_EQ(s.size(), 4u);
  ASSERT_EQ(s[0].leading.size(), 2u);
  EXPECT_EQ(s[0].leading[0].text, "# header");
  EXPECT_EQ(s[0].leading[1].text, "# about folds");
  EXPECT_TRUE(s[0].leading[1].blank_line_before);
  EXPECT_EQ(s[0].trailing->text, "# m");
  EXPECT_FALSE(s[1].blank_line_before);
  ASSERT_EQ(s[2].leading.size(), 1u);
  EXPECT_TRUE(s[2].leading[0].blank_line_before);
  EXPECT_TRUE(s[2].blank_line_before);
  EXPECT_EQ(s[2].trailing->text, "# header line");
  const auto& g = std::get<ast::GarmentDecl>(s[2].node);
  ASSERT_EQ(g.props.size(), 1u);
  EXPECT_EQ(g.props[0].leading.at(0).text, "# the cloth");
  EXPECT_EQ(g.props[0].trailing->text, "# warm");
  const auto& t = std::get<ast::Together>(s[3].node);
  EXPECT_EQ(t.header_comment->text, "# at once");
  ASSERT_EQ(t.body.size(), 1u);
  EXPECT_EQ(t.body[0].leading.at(0).text, "# left");
  EXPECT_EQ(t.trailing_comments.at(0).text, "# end of block");
  EXPECT_EQ(s[3].trailing->text, "# done");
  ASSERT_EQ(p.tree.trailing_comments.size(), 1u);
  EXPECT_EQ(p.tree.trailing_comments[0].text, "# the end");
}

TEST(Parse, CrlfBomTabsAndNonAscii) {
  std::string lf = "style sari \"Nivi sari — Bengal\"\ngarment s = rectangle(5.5 m, 1.1 m)\n\tcolor #aa3300\n# naïve comment\nsettle 2 s\n";
  std::string crlf;
  for (char c : lf) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  std::string bom = "\xEF\xBB\xBF" + crlf;
  Parsed a = parse_text(lf), b = parse_text(bom);
  ASSERT_EQ(a.errors, 0u) << a.diagnostics;
  ASSERT_EQ(b.errors, 0u) << b.diagnostics;
  EXPECT_EQ(DumpTree(a.tree, false), DumpTree(b.tree, false));
  EXPECT_EQ(std::get<ast::StyleDecl>(b.tree.statements[0].node).title->value, "Nivi sari — Bengal");
  EXPECT_EQ(std::get<ast::GarmentDecl>(b.tree.statements[1].node).props.size(), 1u);
  EXPECT_EQ(b.tree.statements[2].leading.at(0).text, "# naïve comment");  // no CR kept
  EXPECT_EQ(Format(b.tree), Format(a.tree));
}

TEST(Parse, NestingBombGivesOneDiagnostic) {
  std::string text = "let x = " + std::string(10000, '(') + "1" + std::string(10000, ')') + "\nsettle 1 s\n";
  Parsed p = parse_text(text);
  EXPECT_EQ(first_code(p), "D0113");
  EXPECT_EQ(p.errors, 1u) << p.diagnostics;
  ASSERT_EQ(p.tree.statements.size(), 1u);  // recovery: the next statement still parses
  // Deep chains of signs and operators are bounded too.
  Parsed signs = parse_text("let x = " + std::string(5000, '-') + "1\n");
  EXPECT_EQ(first_code(signs), "D0113");
  std::string chain = "let x = (1";
  for (int i = 0; i < 3000; ++i) chain += "\n + 1";
  Parsed ops = parse_text(chain + ")\n");
  EXPECT_EQ(first_code(ops), "D0113");
}

TEST(Parse, HugeLineNulAndInvalidUtf8) {
  std::string huge = "let x = \"" + std::string(10 << 20, 'a') + "\"\n";
  Parsed p = parse_text(huge);
  EXPECT_EQ(first_code(p), "D0004");
  EXPECT_TRUE(p.tree.statements.empty());
  Parsed nul = parse_text(std::string("settle 1 s\nlet x\0= 1\n", 22));
  EXPECT_EQ(first_code(nul), "D0002");
  EXPECT_NE(nul.diagnostics.find(":2:6:"), std::string::npos) << nul.diagnostics;
  for (const char* bad : {"style s \"\xC0\xAF\"\n", "# \xED\xA0\x80\n", "# \xF5\x80\x80\x80\n", "# \xE2\x82\n"}) {
    Parsed u = parse_text(bad);
    EXPECT_EQ(first_code(u), "D0003") << bad;
  }
}

TEST(Parse, RecoversAndKeepsReporting) {
  Parsed p = parse_text("let = 1\nsettle 2 s\nlet y 2\npin a to\nsettle 1 s\n");
  EXPECT_EQ(p.errors, 3u) << p.diagnostics;
  EXPECT_EQ(p.tree.statements.size(), 2u);
  // The error count is capped.
  std::string many;
  for (int i = 0; i < 100; ++i) many += "let = 1\n";
  Parsed q = parse_text(many);
  EXPECT_EQ(q.errors, 20u);
  EXPECT_NE(q.diagnostics.find("D0001"), std::string::npos);
}

TEST(Parse, ExpectationForms) {
  Parsed p = parse_text(
      "expect covers shoulder.left, chest.left, back.upper\nexpect bare arm.right.lower\n"
      "expect wraps waist at least 2\nexpect above knee.left\nexpect lungi.edge.bottom above knee.left\n");
  ASSERT_EQ(p.errors, 0u) << p.diagnostics;
  const auto& e0 = std::get<ast::ExpectDecl>(p.tree.statements[0].node);
  EXPECT_EQ(e0.kind.text, "covers");
  EXPECT_EQ(e0.targets.size(), 3u);
  const auto& e2 = std::get<ast::ExpectDecl>(p.tree.statements[2].node);
  EXPECT_EQ(e2.kind.text, "wraps");
  ASSERT_TRUE(e2.at_least);
  EXPECT_EQ(std::get<ast::NumberLit>(e2.at_least->node).value, 2);
  const auto& e3 = std::get<ast::ExpectDecl>(p.tree.statements[3].node);
  EXPECT_FALSE(e3.subject);
  const auto& e4 = std::get<ast::ExpectDecl>(p.tree.statements[4].node);
  ASSERT_TRUE(e4.subject);
  EXPECT_EQ(e4.kind.text, "above");
}

TEST(Parse, ThenChainsAndFlagClauses) {
  std::string text = "pass dhoti.end.back between   legs to waist.back then pin at 3 s then release\n";
  Parsed p = parse_text(text);
  ASSERT_EQ(p.errors, 0u) << p.diagnostics;
  const auto& a = action_at(p.tree, 0);
  EXPECT_EQ(a.clauses.at(0).keyword.text, "between legs");
  EXPECT_EQ(slice(text, a.clauses.at(0).span), "between   legs");
  ASSERT_TRUE(a.then);
  EXPECT_EQ(a.then->verb, ast::Verb::Pin);
  EXPECT_EQ(slice(text, a.then->span), "pin at 3 s");
  ASSERT_TRUE(a.then->then);
  EXPECT_EQ(a.then->then->verb, ast::Verb::Release);
  EXPECT_FALSE(a.then->then->subject);
  EXPECT_EQ(slice(text, a.span), "pass dhoti.end.back between   legs to waist.back");
}

TEST(Parse, KeywordsAreWholeWords) {
  // `torso` is not `to`, `settled` not `settle`; keywords may follow a dot.
  Parsed p = parse_text("pin torso.to to settled.at\nlet body_width = body.shoulder_width\n");
  ASSERT_EQ(p.errors, 0u) << p.diagnostics;
  const auto& a = action_at(p.tree, 0);
  EXPECT_EQ(std::get<ast::Name>(a.subject->node).parts.at(1).text, "to");
  EXPECT_EQ(a.clauses.size(), 1u);
  Parsed q = parse_text("let x = body\n");
  EXPECT_EQ(first_code(q), "D0106");
}

}  // namespace
}  // namespace drape::lang::testing
