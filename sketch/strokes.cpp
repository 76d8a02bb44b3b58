#include "sketch/strokes.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace drape::sketch {

using nlohmann::json;

namespace {

constexpr StrokeKind kAllKinds[] = {StrokeKind::Width, StrokeKind::Depth, StrokeKind::Height, StrokeKind::FirstBottom,
                                    StrokeKind::SecondBottom};

// 1-based line and column of a byte offset (nlohmann counts bytes from 1).
std::pair<int, int> line_col(std::string_view text, size_t byte) {
  int line = 1, col = 1;
  for (size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

std::string short_dump(const json& j) {
  std::string s = j.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

}  // namespace

const Stroke* StrokeSet::find(StrokeKind kind) const {
  for (const auto& s : strokes)
    if (s.kind == kind) return &s;
  return nullptr;
}

namespace {

// Each kind of stroke: its name in the file, where it is drawn (for
// messages), and its colour on the page and in pictures. In kAllKinds order.
struct KindInfo {
  StrokeKind kind;
  std::string_view name, hint, color;
};
constexpr KindInfo kKinds[] = {
    {StrokeKind::Width, "width", "across the front view along the garment's waistline, from one side to the other",
     "#1f77b4"},
    {StrokeKind::Depth, "depth", "across the side view along the body's waist, from back to front", "#9467bd"},
    {StrokeKind::Height, "height",
     "down the front view along the garment's left or right edge, from the waistline to the hem", "#2ca02c"},
    {StrokeKind::FirstBottom, "first_bottom", "along the garment's lower edge in the front view", "#d62728"},
    {StrokeKind::SecondBottom, "second_bottom", "along the second lower edge (the other leg) in the front view",
     "#ff7f0e"},
};

const KindInfo& info(StrokeKind kind) {
  for (const auto& k : kKinds)
    if (k.kind == kind) return k;
  return kKinds[0];  // every kind is in the table
}

}  // namespace

std::string_view kind_name(StrokeKind kind) { return info(kind).name; }

std::optional<StrokeKind> kind_from_name(std::string_view name) {
  for (const auto& k : kKinds)
    if (k.name == name) return k.kind;
  return std::nullopt;
}

std::string_view kind_hint(StrokeKind kind) { return info(kind).hint; }

std::string_view kind_color(StrokeKind kind) { return info(kind).color; }

View expected_view(StrokeKind kind) { return kind == StrokeKind::Depth ? View::Side : View::Front; }

std::string_view view_name(View view) { return view == View::Front ? "front" : "side"; }

std::optional<StrokeSet> read_strokes(std::string_view text, const std::string& source_name,
                                      std::vector<std::string>* errors) {
  const size_t errors_before = errors->size();
  auto fail = [&](std::string msg) { errors->push_back(fmt::format("{}: error: {}", source_name, msg)); };
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    auto [line, col] = line_col(text, e.byte);
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ..." -> the reason.
    if (auto p = what.find("syntax error"); p != std::string::npos) what = what.substr(p);
    errors->push_back(fmt::format("{}:{}:{}: error: malformed JSON ({}); save the strokes again from the sketch page",
                                  source_name, line, col, what));
    return std::nullopt;
  }
  if (!doc.is_object()) {
    fail("expected a JSON object with a `strokes` list (the file the sketch page's Save writes)");
    return std::nullopt;
  }
  static const std::set<std::string> kTopKeys = {"format", "version", "units", "body", "page", "strokes"};
  for (const auto& [key, _] : doc.items())
    if (!kTopKeys.count(key))
      fail(fmt::format("unknown key `{}` (known: body, format, page, strokes, units, version)", key));
  if (doc.contains("format") && doc["format"] != "drape-sketch")
    fail(fmt::format("`format` is {}, expected \"drape-sketch\"", short_dump(doc["format"])));
  if (doc.contains("version") && doc["version"] != 1)
    fail(fmt::format("`version` is {}; this drape reads version 1", short_dump(doc["version"])));
  if (doc.contains("units") && doc["units"] != "m")
    fail(fmt::format("`units` is {}; points must be in metres (\"m\")", short_dump(doc["units"])));

  StrokeSet set;
  if (doc.contains("body")) {
    const json& b = doc["body"];
    if (b.is_object() && b.contains("preset") && b["preset"].is_string())
      set.body.preset = b["preset"];
    else if (b.is_object() && b.contains("file") && b["file"].is_string())
      set.body.file = b["file"];
    else
      fail("`body` must be {\"preset\": NAME} or {\"file\": PATH}");
  }
  if (!doc.contains("strokes") || !doc["strokes"].is_array()) {
    fail("no `strokes` list: draw the strokes on the sketch page and press Save");
    return std::nullopt;
  }
  int index = 0;
  for (const json& js : doc["strokes"]) {
    ++index;
    const std::string where = fmt::format("stroke {}", index);
    if (!js.is_object()) {
      fail(fmt::format("{}: expected an object with `kind`, `view` and `points`, found {}", where, short_dump(js)));
      continue;
    }
    Stroke s;
    s.index = index;
    bool ok = true;
    for (const auto& [key, _] : js.items())
      if (key != "kind" && key != "view" && key != "points") {
        fail(fmt::format("{}: unknown key `{}` (known: kind, view, points)", where, key));
        ok = false;
      }
    std::optional<StrokeKind> kind;
    if (js.contains("kind") && js["kind"].is_string()) kind = kind_from_name(js["kind"].get<std::string>());
    if (!kind) {
      fail(fmt::format("{}: `kind` is {}; it must be one of width, depth, height, first_bottom, second_bottom", where,
                       js.contains("kind") ? short_dump(js["kind"]) : std::string("missing")));
      continue;
    }
    s.kind = *kind;
    const std::string named = fmt::format("stroke {} (`{}`)", index, kind_name(s.kind));
    if (!js.contains("view") || !js["view"].is_string() || (js["view"] != "front" && js["view"] != "side")) {
      fail(fmt::format("{}: `view` is {}; it must be \"front\" or \"side\"", named,
                       js.contains("view") ? short_dump(js["view"]) : std::string("missing")));
      ok = false;
    } else {
      s.view = js["view"] == "front" ? View::Front : View::Side;
    }
    if (!js.contains("points") || !js["points"].is_array()) {
      fail(fmt::format("{}: no `points` list; draw it again {}", named, kind_hint(s.kind)));
      continue;
    }
    int pi = 0;
    for (const json& jp : js["points"]) {
      ++pi;
      if (!jp.is_array() || jp.size() != 2 || !jp[0].is_number() || !jp[1].is_number() ||
          !std::isfinite(jp[0].get<double>()) || !std::isfinite(jp[1].get<double>())) {
        fail(fmt::format("{}, point {}: expected [{}, y], two numbers in metres, found {}", named, pi,
                         s.view == View::Side ? "z" : "x", short_dump(jp)));
        ok = false;
        continue;
      }
      s.points.emplace_back(jp[0].get<double>(), jp[1].get<double>());
    }
    if (ok) set.strokes.push_back(std::move(s));
  }
  // One stroke of each kind.
  for (StrokeKind k : kAllKinds) {
    std::vector<int> at;
    for (const auto& s : set.strokes)
      if (s.kind == k) at.push_back(s.index);
    if (at.size() > 1)
      fail(fmt::format("strokes {} and {} are both `{}` strokes; keep one (undo the other on the sketch page)", at[0],
                       at[1], kind_name(k)));
  }
  if (errors->size() > errors_before) return std::nullopt;
  return set;
}

std::string write_strokes_json(const StrokeSet& set) {
  json doc = {{"format", "drape-sketch"}, {"version", 1}, {"units", "m"}};
  if (!set.body.file.empty())
    doc["body"] = {{"file", set.body.file}};
  else if (!set.body.preset.empty())
    doc["body"] = {{"preset", set.body.preset}};
  json strokes = json::array();
  for (const auto& s : set.strokes) {
    json pts = json::array();
    for (const auto& p : s.points) {
      // Millimetres are plenty for a hand-drawn stroke.
      pts.push_back({std::round(p.x() * 1e4) / 1e4, std::round(p.y() * 1e4) / 1e4});
    }
    strokes.push_back({{"kind", kind_name(s.kind)}, {"view", view_name(s.view)}, {"points", pts}});
  }
  doc["strokes"] = strokes;
  return doc.dump(1) + "\n";
}

}  // namespace drape::sketch
