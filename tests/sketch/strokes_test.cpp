// Reading the page's JSON, and the plane-curve measurements under the
// interpretation.
#include <gtest/gtest.h>

#include <cmath>

#include "sketch/fit.h"
#include "sketch/page.h"
#include "sketch/strokes.h"

namespace {

using namespace drape::sketch;
using Eigen::Vector2d;

std::string first(const std::vector<std::string>& v) { return v.empty() ? "" : v[0]; }

TEST(Strokes, ReadsWhatItWrites) {
  StrokeSet s;
  s.body.preset = "slim";
  s.strokes.push_back({StrokeKind::Depth, View::Side, {{-0.1, 1.0}, {0.1, 1.01}}, 1});
  s.strokes.push_back({StrokeKind::SecondBottom, View::Front, {{0.05, 0.1}, {0.2, 0.1}, {0.3, 0.12}}, 2});
  std::vector<std::string> errors;
  auto back = read_strokes(write_strokes_json(s), "s.json", &errors);
  ASSERT_TRUE(back) << first(errors);
  EXPECT_EQ(back->body.preset, "slim");
  ASSERT_EQ(back->strokes.size(), 2u);
  EXPECT_EQ(back->strokes[0].view, View::Side);
  EXPECT_EQ(back->strokes[1].kind, StrokeKind::SecondBottom);
  EXPECT_EQ(back->strokes[1].index, 2);
  EXPECT_NEAR(back->strokes[1].points[2].y(), 0.12, 1e-9);
}

TEST(Strokes, MalformedJsonSaysWhere) {
  std::vector<std::string> errors;
  EXPECT_FALSE(read_strokes("{\n  \"strokes\": [\n    {\"kind\": \"width\",, }\n", "s.json", &errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].rfind("s.json:3:", 0), 0u) << errors[0];
  EXPECT_NE(errors[0].find("malformed JSON"), std::string::npos) << errors[0];
}

TEST(Strokes, ShapeErrorsNameTheStrokeAndThePoint) {
  std::vector<std::string> errors;
  const char* text = R"({"strokes": [
    {"kind": "width", "view": "front", "points": [[0, 1], [0.1, 1]]},
    {"kind": "heigth", "view": "front", "points": [[0, 1], [0, 0.5]]},
    {"kind": "height", "view": "top", "points": [[0, 1], [0, 0.5]]},
    {"kind": "depth", "view": "side", "points": [[0, 1], ["a", 0.5]]},
    {"kind": "width", "view": "front", "points": [[0, 1], [0.2, 1]], "colour": "red"}
  ]})";
  EXPECT_FALSE(read_strokes(text, "s.json", &errors));
  auto has = [&](const std::string& what) {
    for (const auto& e : errors)
      if (e.find(what) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("stroke 2: `kind` is \"heigth\"; it must be one of width, depth, height")) << first(errors);
  EXPECT_TRUE(has("stroke 3 (`height`): `view` is \"top\"; it must be \"front\" or \"side\""));
  EXPECT_TRUE(has("stroke 4 (`depth`), point 2: expected [z, y], two numbers in metres"));
  EXPECT_TRUE(has("stroke 5: unknown key `colour`"));
}

TEST(Strokes, TwoOfAKindAreAnError) {
  std::vector<std::string> errors;
  const char* text = R"({"strokes": [
    {"kind": "height", "view": "front", "points": [[0, 1], [0, 0.5]]},
    {"kind": "height", "view": "front", "points": [[0.1, 1], [0.1, 0.5]]}]})";
  EXPECT_FALSE(read_strokes(text, "s.json", &errors));
  EXPECT_NE(first(errors).find("strokes 1 and 2 are both `height` strokes; keep one"), std::string::npos)
      << first(errors);
}

TEST(Fit, AStraightStrokeHasNoBendHoweverItIsSampled) {
  // Uneven spacing along a slanted line.
  std::vector<Vector2d> line;
  for (double t : {0.0, 0.01, 0.05, 0.3, 0.31, 0.7, 1.0}) line.emplace_back(0.4 * t, 0.1 + 0.05 * t);
  EXPECT_LT(fit_bend(line).bend, 1e-9);
  EXPECT_NEAR(fit_bend(line).length, std::hypot(0.4, 0.05), 1e-12);
}

TEST(Fit, AnArcsBendGrowsWithItsSag) {
  double last = 0;
  for (double sag : {0.01, 0.03, 0.06, 0.1}) {
    std::vector<Vector2d> arc;
    for (int i = 0; i <= 20; ++i) {
      const double x = i / 20.0;
      arc.emplace_back(x, 4 * sag * x * (1 - x));
    }
    const double bend = fit_bend(arc).bend;
    EXPECT_GT(bend, last);
    // ≈ 0.3 · sag / length (docs/sketch.md)
    EXPECT_NEAR(bend, 0.3 * sag / fit_bend(arc).length, 0.1 * 0.3 * sag) << sag;
    last = bend;
  }
}

TEST(Fit, ResampleKeepsTheEndsAndEvensTheSpacing) {
  std::vector<Vector2d> p = {{0, 0}, {1, 0}, {1, 3}};
  auto r = resample(p, 5);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r.front(), Vector2d(0, 0));
  EXPECT_EQ(r.back(), Vector2d(1, 3));
  EXPECT_NEAR((r[1] - Vector2d(1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((r[2] - Vector2d(1, 1)).norm(), 0, 1e-12);
}

TEST(Fit, EllipsePerimeter) {
  EXPECT_NEAR(ellipse_perimeter(1, 1), 2 * M_PI, 1e-12);
  EXPECT_NEAR(ellipse_perimeter(0.18, 0.14), 1.00924, 1e-5);  // by summing 10^5 chords
}

TEST(Page, Base64) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}

}  // namespace
