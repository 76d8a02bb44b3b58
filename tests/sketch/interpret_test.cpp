// The sketch's interpretation: the hand-made strokes of each of the six
// drapes (tests/sketch/cases/), and the same strokes resampled and shaken,
// are read as that drape with parameters within 5 % of the strokes' own
// geometry; unclear sketches are reported with the two nearest styles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "sketch/interpret.h"
#include "sketch/strokes.h"

namespace {

using drape::sketch::Interpretation;
using drape::sketch::SketchBody;
using drape::sketch::Stroke;
using drape::sketch::StrokeKind;
using drape::sketch::StrokeSet;
using Eigen::Vector2d;

std::string read(const std::string& rel) {
  std::ifstream in(std::string(DRAPE_SOURCE_DIR) + "/" + rel);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The default mannequin's numbers (`drape body`), so these tests need no mesh.
SketchBody default_body() {
  SketchBody b;
  b.description = "the default mannequin";
  b.height = 1.690;
  b.waist_height = 1.031;
  b.waist_width = 0.322;
  b.waist_depth = 0.248;
  b.shoulder_height = 1.394;
  b.leg_spread = 0.119;
  b.front = Eigen::AlignedBox2d(Vector2d(-0.46, 0), Vector2d(0.46, 1.69));
  b.side = Eigen::AlignedBox2d(Vector2d(-0.16, 0), Vector2d(0.16, 1.69));
  return b;
}

StrokeSet load_case(const std::string& style) {
  std::vector<std::string> errors;
  auto set = drape::sketch::read_strokes(read("tests/sketch/cases/" + style + ".json"), style + ".json", &errors);
  EXPECT_TRUE(set) << (errors.empty() ? "" : errors[0]);
  return set ? *set : StrokeSet{};
}

const Stroke& stroke(const StrokeSet& s, StrokeKind k) { return *s.find(k); }

// The strokes' own geometry, measured here from the raw points and
// independently of sketch/: extents, mean heights, and the ellipse's
// perimeter by summing 4000 chords.
struct Geometry {
  double a, b, waist_y, height;
};

Geometry geometry(const StrokeSet& s) {
  auto extent = [](const Stroke& st, int axis) {
    double lo = 1e9, hi = -1e9;
    for (const auto& p : st.points) {
      lo = std::min(lo, p[axis]);
      hi = std::max(hi, p[axis]);
    }
    return std::pair{lo, hi};
  };
  Geometry g{};
  g.a = (extent(stroke(s, StrokeKind::Width), 0).second - extent(stroke(s, StrokeKind::Width), 0).first) / 2;
  g.b = (extent(stroke(s, StrokeKind::Depth), 0).second - extent(stroke(s, StrokeKind::Depth), 0).first) / 2;
  double sum = 0;
  for (const auto& p : stroke(s, StrokeKind::Width).points) sum += p.y();
  g.waist_y = sum / static_cast<double>(stroke(s, StrokeKind::Width).points.size());
  g.height = g.waist_y - extent(stroke(s, StrokeKind::Height), 1).first;
  return g;
}

double perimeter(double a, double b) {
  double l = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double t0 = 2 * M_PI * i / n, t1 = 2 * M_PI * (i + 1) / n;
    l += std::hypot(a * (std::cos(t1) - std::cos(t0)), b * (std::sin(t1) - std::sin(t0)));
  }
  return l;
}

// docs/sketch.md's parameter rules: length = k × the waist's round (k = the
// style's default length / 0.90 m), breadth = the garment height (twice it
// for the lungi, folded double), at most the waist's height less 8 cm.
struct Expected {
  double length, breadth;
};
Expected expected_params(const std::string& style, const Geometry& g, const SketchBody& body) {
  const std::map<std::string, std::pair<double, double>> rule = {
      {"wrap_around", {3.5, 1}},       {"lungi", {2.0, 2}},    {"sari_monk", {5.5, 1}}, {"dhoti_pleated", {4.5, 1}},
      {"dhoti_tucked_back", {4.5, 1}}, {"kshatriya", {4.5, 1}}};
  const auto [default_length, heights] = rule.at(style);
  return {default_length / 0.90 * perimeter(g.a, g.b), std::min(heights * g.height, body.waist_height - 0.08)};
}

double param(const Interpretation& r, const std::string& name) {
  for (const auto& p : r.params)
    if (p.name == name) return p.value;
  ADD_FAILURE() << "no parameter " << name;
  return 0;
}

// A repeatable generator of the same numbers on every platform
// (std::normal_distribution's are not specified): Box–Muller on mt19937.
struct Noise {
  std::mt19937 rng;
  explicit Noise(unsigned seed) : rng(seed) {}
  double uniform() { return (static_cast<double>(rng()) + 0.5) / 4294967296.0; }
  double gauss() { return std::sqrt(-2 * std::log(uniform())) * std::cos(2 * M_PI * uniform()); }
};

// The stroke as another hand would draw it: 12 to 60 points at random
// places along it (the ends included), each moved by Gaussian noise.
std::vector<Vector2d> redraw(const std::vector<Vector2d>& clean, Noise& noise, double sigma) {
  std::vector<double> at = {0};
  for (size_t i = 1; i < clean.size(); ++i) at.push_back(at.back() + (clean[i] - clean[i - 1]).norm());
  const int m = 12 + static_cast<int>(noise.rng() % 49);
  std::vector<double> s = {0, at.back()};
  for (int k = 2; k < m; ++k) s.push_back(noise.uniform() * at.back());
  std::sort(s.begin(), s.end());
  std::vector<Vector2d> out;
  for (double si : s) {
    size_t j = 1;
    while (j + 1 < at.size() && at[j] < si) ++j;
    const double u = at[j] > at[j - 1] ? (si - at[j - 1]) / (at[j] - at[j - 1]) : 0;
    const Vector2d p = clean[j - 1] + std::clamp(u, 0.0, 1.0) * (clean[j] - clean[j - 1]);
    out.push_back(p + sigma * Vector2d(noise.gauss(), noise.gauss()));
  }
  return out;
}

Interpretation read_as_style(const StrokeSet& s, const SketchBody& body) {
  std::vector<std::string> errors;
  auto f = drape::sketch::measure(s, body, "strokes.json", &errors);
  EXPECT_TRUE(f) << (errors.empty() ? "" : errors[0]);
  if (!f) return {};
  return drape::sketch::interpret(*f, body);
}

const char* kStyles[] = {"wrap_around", "lungi", "sari_monk", "dhoti_pleated", "dhoti_tucked_back", "kshatriya"};

TEST(Interpret, EachHandMadeSketchIsReadAsItsStyle) {
  const SketchBody body = default_body();
  double worst = 0;
  for (const std::string style : kStyles) {
    SCOPED_TRACE(style);
    const StrokeSet s = load_case(style);
    const Interpretation r = read_as_style(s, body);
    EXPECT_EQ(r.style, style);
    EXPECT_TRUE(r.confident);
    EXPECT_LT(r.ranking[0].distance, 0.05) << "a clean sketch is right on its row";
    EXPECT_GE(r.ranking[1].distance, 1.0) << "and a whole feature away from the next";
    const Expected e = expected_params(style, geometry(s), body);
    EXPECT_NEAR(param(r, "length"), e.length, 0.05 * e.length);
    EXPECT_NEAR(param(r, "breadth"), e.breadth, 0.05 * e.breadth);
    worst = std::max({worst, std::abs(param(r, "length") - e.length) / e.length,
                      std::abs(param(r, "breadth") - e.breadth) / e.breadth});
  }
  std::printf("worst parameter error over the six hand-made sketches: %.2f %%\n", 100 * worst);
}

TEST(Interpret, ShakenAndResampledSketchesAreReadTheSame) {
  const SketchBody body = default_body();
  double worst = 0;
  std::string worst_at;
  for (const std::string style : kStyles) {
    const StrokeSet clean = load_case(style);
    const Expected e = expected_params(style, geometry(clean), body);
    for (unsigned seed = 1; seed <= 25; ++seed) {
      SCOPED_TRACE(style + " seed " + std::to_string(seed));
      Noise noise(seed * 7919u + static_cast<unsigned>(style.size()));
      StrokeSet s = clean;
      for (Stroke& st : s.strokes) st.points = redraw(st.points, noise, 0.004);
      const Interpretation r = read_as_style(s, body);
      EXPECT_EQ(r.style, style);
      EXPECT_TRUE(r.confident) << "nearest " << r.ranking[0].style << " at " << r.ranking[0].distance;
      for (const auto& [name, want] : {std::pair{"length", e.length}, std::pair{"breadth", e.breadth}}) {
        const double err = std::abs(param(r, name) - want) / want;
        EXPECT_LT(err, 0.05) << name << " " << param(r, name) << " for " << want;
        if (err > worst) {
          worst = err;
          worst_at = style + " " + name + " seed " + std::to_string(seed);
        }
      }
    }
  }
  std::printf("worst parameter error over 150 shaken sketches: %.2f %% (%s)\n", 100 * worst, worst_at.c_str());
}

// Straight against curved, by the bend of the bottom stroke.
TEST(Interpret, AFlatterArchIsStillCurvedAndAFlatOneStraight) {
  const SketchBody body = default_body();
  for (double scale : {0.6, 1.0, 1.5}) {
    StrokeSet s = load_case("lungi");
    for (auto& p : s.strokes[3].points) p.y() = 0.50 + scale * (p.y() - 0.50);
    EXPECT_EQ(read_as_style(s, body).style, "lungi") << scale;
  }
  StrokeSet s = load_case("lungi");
  for (auto& p : s.strokes[3].points) p.y() = 0.50 + 0.05 * (p.y() - 0.50);
  EXPECT_EQ(read_as_style(s, body).style, "wrap_around") << "a hem 5 mm off straight is straight";
}

// The lungi's arch flattened step by step: clearly curved it is the lungi,
// clearly straight the wrap-around, and in between it is reported with
// those two, not guessed.
TEST(Interpret, AHemBetweenStraightAndCurvedIsReportedWithTheTwoNearest) {
  const SketchBody body = default_body();
  int unclear = 0;
  for (int step = 0; step <= 120; ++step) {
    const double scale = step / 120.0;
    SCOPED_TRACE("arch scaled by " + std::to_string(scale));
    StrokeSet s = load_case("lungi");
    for (auto& p : s.strokes[3].points) p.y() = 0.50 + scale * (p.y() - 0.50);
    std::vector<std::string> errors;
    auto f = drape::sketch::measure(s, body, "strokes.json", &errors);
    ASSERT_TRUE(f);
    const double bend = f->bottoms[0].fit.bend;
    const Interpretation r = drape::sketch::interpret(*f, body);
    if (bend < drape::sketch::kStraightBend) {
      EXPECT_EQ(r.style, "wrap_around") << bend;
      EXPECT_TRUE(r.confident) << bend;
      continue;
    }
    if (bend > drape::sketch::kCurvedBend) {
      EXPECT_EQ(r.style, "lungi") << bend;
      EXPECT_TRUE(r.confident) << bend;
      continue;
    }
    std::vector<std::string> two = {r.ranking[0].style, r.ranking[1].style};
    std::sort(two.begin(), two.end());
    EXPECT_EQ(two, (std::vector<std::string>{"lungi", "wrap_around"})) << bend;
    const double middle = (drape::sketch::kStraightBend + drape::sketch::kCurvedBend) / 2;
    if (std::abs(bend - middle) > 0.1 * (drape::sketch::kCurvedBend - drape::sketch::kStraightBend)) continue;
    // Near the middle of the band it is unclear, and says why.
    ++unclear;
    EXPECT_FALSE(r.confident) << bend;
    const auto why = drape::sketch::doubts(*f);
    ASSERT_EQ(why.size(), 1u);
    EXPECT_NE(why[0].find("`first_bottom` stroke is neither clearly straight nor clearly curved"), std::string::npos)
        << why[0];
    // Choosing one of them gives it, with its parameters.
    const Interpretation chosen = drape::sketch::interpret(*f, body, std::string("lungi"));
    EXPECT_EQ(chosen.style, "lungi");
    EXPECT_TRUE(chosen.forced);
    EXPECT_EQ(chosen.params.size(), 2u);
  }
  EXPECT_GE(unclear, 2) << "the sweep crosses the band";
}

TEST(Interpret, AHeightStrokeStoppingHalfWayUpIsReported) {
  const SketchBody body = default_body();
  StrokeSet s = load_case("wrap_around");
  s.strokes[2].points.insert(s.strokes[2].points.begin(), Vector2d(0.175, 1.18));
  std::vector<std::string> errors;
  auto f = drape::sketch::measure(s, body, "strokes.json", &errors);
  ASSERT_TRUE(f);
  const Interpretation r = drape::sketch::interpret(*f, body);
  EXPECT_FALSE(r.confident);
  std::vector<std::string> two = {r.ranking[0].style, r.ranking[1].style};
  std::sort(two.begin(), two.end());
  EXPECT_EQ(two, (std::vector<std::string>{"sari_monk", "wrap_around"}));
  EXPECT_NE(drape::sketch::doubts(*f)[0].find("between the waist and the shoulder"), std::string::npos);
  // Up to the shoulder it is the monk's sari.
  s.strokes[2].points.insert(s.strokes[2].points.begin(), Vector2d(0.16, 1.36));
  EXPECT_EQ(read_as_style(s, body).style, "sari_monk");
}

TEST(Interpret, OverlappingBottomStrokesAreNeitherOneHemNorTwoLegs) {
  const SketchBody body = default_body();
  StrokeSet s = load_case("dhoti_pleated");
  // The second leg's hem moved to overlap the first by 40 % of its width.
  for (auto& p : s.strokes[4].points) p.x() -= 0.10 + 0.4 * 0.23;
  std::vector<std::string> errors;
  auto f = drape::sketch::measure(s, body, "strokes.json", &errors);
  ASSERT_TRUE(f);
  EXPECT_GT(f->two, 0.1);
  EXPECT_LT(f->two, 0.9);
  EXPECT_FALSE(drape::sketch::interpret(*f, body).confident);
  // Well apart again, the legs are two.
  for (auto& p : s.strokes[4].points) p.x() += 0.3;
  EXPECT_EQ(read_as_style(s, body).style, "dhoti_pleated");
}

TEST(Interpret, EveryRowOfTheTableIsItsOwnNearest) {
  // The table's rows are a whole feature apart, so a clear sketch of one
  // cannot be nearer another.
  const auto& table = drape::sketch::decision_table();
  ASSERT_EQ(table.size(), 6u);
  for (const auto& row : table) {
    drape::sketch::Features f;
    f.two = row.two;
    f.shoulder = row.shoulder;
    drape::sketch::BottomMeasure b1, b2;
    b1.curved = row.curved_min;
    b2.curved = row.curved_max;
    f.bottoms = {b1};
    if (row.two > 0.5) f.bottoms.push_back(b2);
    for (const auto& other : table) {
      const double d = drape::sketch::rule_distance(f, other);
      if (other.style == row.style)
        EXPECT_EQ(d, 0) << row.style;
      else
        EXPECT_GE(d, 1.0) << row.style << " vs " << other.style;
    }
  }
}

}  // namespace
