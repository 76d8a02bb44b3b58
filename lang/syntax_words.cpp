#include "lang/syntax_words.h"

#include <algorithm>

#include <fmt/format.h>

namespace drape::lang {

const std::vector<std::string>& verb_words() {
  static const std::vector<std::string> k = {"place", "fold", "pleat", "slide",   "wrap",    "pass", "lift",
                                             "tuck",  "pin",  "move",  "throw",   "release", "settle"};
  return k;
}

const std::vector<std::string>& statement_words() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> w = {"style",  "param",    "let",    "use",    "body",
                                  "material", "garment", "select", "together", "expect"};
    for (const auto& v : verb_words()) w.push_back(v);
    return w;
  }();
  return k;
}

const std::vector<std::string>& clause_words() {
  static const std::vector<std::string> k = {"to",    "over",  "at",        "every",     "lift",  "step",
                                             "along", "around", "turns",    "by",        "count", "depth",
                                             "clearance", "direction", "flare", "width", "leaving", "between",
                                             "release", "toward", "via"};
  return k;
}

const std::vector<std::string>& expect_kind_words() {
  static const std::vector<std::string> k = {"covers", "bare", "wraps", "above", "below"};
  return k;
}

bool is_reserved_word(std::string_view word) {
  static const std::vector<std::string> k = {"then",  "and",    "to", "over",    "at",
                                             "every", "along", "around", "by", "leaving", "between", "via"};
  if (std::find(k.begin(), k.end(), word) != k.end()) return true;
  return std::find(statement_words().begin(), statement_words().end(), word) != statement_words().end();
}

std::string verb_example(std::string_view verb) {
  static const std::pair<std::string_view, std::string_view> k[] = {
      {"place", "place lungi around waist leaving end.left free"},
      {"fold", "fold C every 2 lift 10 cm step 1 cm over 2 s"},
      {"pleat", "pleat sari.end.inner count 6 depth 10 cm at waist.front"},
      {"slide", "slide C along left_arm to shoulder.left over 3 s"},
      {"wrap", "wrap lungi.end.left around waist turns 1"},
      {"pass", "pass dhoti.end.back between legs to waist.back"},
      {"lift", "lift lungi.edge.bottom to waist.front"},
      {"tuck", "tuck lungi.end.left at waist.front"},
      {"pin", "pin dhoti.end.left to waist.front"},
      {"move", "move scarf.end.left to chest.left over 2 s"},
      {"throw", "throw toga.end.far over shoulder.left release after pass"},
      {"release", "release scarf.end.left"},
      {"settle", "settle 3 s"},
  };
  for (const auto& [v, e] : k) {
    if (v == verb) return std::string(e);
  }
  return "";
}

// Optimal string alignment distance: insertions, deletions, substitutions
// and swaps of two neighbours (`fodl` is one step from `fold`).
size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}


std::optional<std::string> closest_word(std::string_view word, const std::vector<std::string>& candidates) {
  if (word.empty() || word.size() > 32) return std::nullopt;
  std::optional<std::string> best;
  size_t best_d = 0;
  for (const auto& c : candidates) {
    size_t d = edit_distance(word, c);
    size_t limit = std::max<size_t>(1, std::min(word.size(), c.size()) / 3);
    if (d <= limit && (!best || d < best_d)) {
      best = c;
      best_d = d;
    }
  }
  return best;
}

std::string statement_help(std::string_view found) {
  if (auto c = closest_word(found, statement_words())) return fmt::format("did you mean `{}`?", *c);
  if (found == "then") return "`then` joins two actions on one line: fold C every 2 then slide along left_arm";
  for (const auto& w : clause_words()) {
    if (w == found) return fmt::format("`{}` is a clause; it goes after a verb: {}", w, verb_example("pin"));
  }
  return "a statement starts with a keyword (style, param, let, use, body, material, garment, select, together, "
         "expect) or a verb (place, fold, pleat, slide, wrap, pass, lift, tuck, pin, move, throw, release, settle)";
}

std::string junk_help(std::string_view first_word, std::string_view found) {
  bool is_verb = std::find(verb_words().begin(), verb_words().end(), first_word) != verb_words().end();
  if (found == ")") return "this `)` has no matching `(`";
  if (is_verb) {
    if (auto c = closest_word(found, clause_words())) return fmt::format("did you mean `{}`?", *c);
    return fmt::format("each clause starts with its word ({}); for example: {}", join(clause_words()),
                       verb_example(first_word));
  }
  if (first_word == "expect") return "separate the things to check with commas: expect covers shoulder.left, chest.left";
  if (first_word == "garment") return "a garment's properties go on their own indented lines below it";
  return "put each statement on its own line, or separate statements with `;`";
}

std::string clause_value_help(std::string_view clause, std::string_view verb) {
  if (clause == "to") {
    if (verb == "pin") return "a pin needs a landmark: pin dhoti.end.left to waist.front";
    return fmt::format("`to` needs a landmark: {}", verb_example(verb.empty() ? "move" : verb));
  }
  if (clause == "over") {
    return "`over` takes a duration (fold C every 2 over 2 s) or, for `throw`, a landmark "
           "(throw toga.end.far over shoulder.left)";
  }
  if (clause == "at") return "`at` takes a time (pin P to hip.right at 3 s) or a landmark (tuck lungi.end.left at waist.front)";
  static const std::pair<std::string_view, std::string_view> k[] = {
      {"every", "fold C every 2"},
      {"lift", "fold C every 2 lift 10 cm"},
      {"step", "fold C every 2 lift 10 cm step 1 cm"},
      {"toward", "fold C every 2 toward shoulder.left"},
      {"via", "pin P_S to shoulder.right via back.upper"},
      {"along", "slide C along left_arm"},
      {"around", "wrap lungi.end.left around waist turns 1"},
      {"turns", "wrap lungi.end.left around waist turns 1"},
      {"by", "lift lungi.edge.bottom by 20 cm"},
      {"count", "pleat sari.end.inner count 6 depth 10 cm"},
      {"depth", "pleat sari.end.inner count 6 depth 10 cm"},
      {"clearance", "wrap sari around waist turns 1 clearance 3 cm"},
      {"direction", "wrap sari around waist turns 1 direction clockwise"},
      {"flare", "place lungi around waist flare 20 deg"},
      {"width", "pleat sari.end.inner count 6 width 12 cm"},
      {"leaving", "place lungi around waist leaving end.left free"},
  };
  for (const auto& [c, e] : k) {
    if (c == clause) return fmt::format("for example: {}", e);
  }
  return "";
}

}  // namespace drape::lang
