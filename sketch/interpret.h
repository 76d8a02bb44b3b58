// From strokes to a style: measures the strokes against the body (waist
// ellipse, garment height, hems), tests each bottom stroke for straight line
// against higher-order curve, and picks the nearest of the six Indian drapes
// by the decision table in docs/sketch.md, with its parameters.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sketch/fit.h"
#include "sketch/strokes.h"

namespace drape::sketch {

// What the interpretation needs to know of the body the strokes were drawn
// on (metres, the body's frame). sketch_body.h builds it from a runtime body;
// tests may write one by hand.
struct SketchBody {
  std::string description;  // "the default mannequin", for messages
  double height = 1.69;
  double waist_height = 1.03;
  double waist_width = 0.32;  // the body's own waist, side to side
  double waist_depth = 0.23;  // front to back
  double shoulder_height = 1.38;
  double leg_spread = 0.12;
  Eigen::AlignedBox2d front{Eigen::Vector2d(-0.45, 0), Eigen::Vector2d(0.45, 1.69)};  // (x, y) of the mesh
  Eigen::AlignedBox2d side{Eigen::Vector2d(-0.15, 0), Eigen::Vector2d(0.15, 1.69)};   // (z, y) of the mesh
};

// One bottom stroke, measured.
struct BottomMeasure {
  StrokeKind kind = StrokeKind::FirstBottom;
  BendFit fit;
  double curved = 0;  // 0 straight (hem left as it falls) .. 1 curved (picked up)
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
};

struct Features {
  // Waist ellipse (width and depth strokes): semi-axes, centre, perimeter.
  double waist_a = 0, waist_b = 0, waist_x = 0, waist_z = 0, waist_y = 0, perimeter = 0;
  double garment_height = 0;           // waistline (mean height of the width stroke) to the height stroke's low end
  double height_top = 0;               // the height stroke's highest point
  double reach = 0;                    // (height_top − waistline) / (shoulder − waistline)
  double shoulder = 0;                 // 0 .. 1: the height stroke goes up over the body to the shoulder
  std::vector<BottomMeasure> bottoms;  // first, then second when drawn
  double two = 0;                      // 0 .. 1: two distinguishable bottom boundaries (the legs wrapped separately)
  double hem_width = 0;                // across all bottom strokes
  double leg_gap = 0;                  // between two bottom strokes (0 with one)
};

// The thresholds of the decision (docs/sketch.md explains them).
inline constexpr double kStraightBend = 0.010;   // bend below this: straight
inline constexpr double kCurvedBend = 0.020;     // above this: curved
inline constexpr double kWaistReach = 0.25;      // reach below this: the garment stops at the waist
inline constexpr double kShoulderReach = 0.60;   // above this: it goes up to the shoulder
inline constexpr double kTwoOverlap = 0.20;      // bottom strokes overlapping less (of the shorter): two boundaries
inline constexpr double kOneOverlap = 0.60;      // more: one boundary drawn twice
inline constexpr double kConfident = 0.40;       // nearest style's distance below this, and ...
inline constexpr double kMargin = 0.30;          // ... the next one at least this much further
inline constexpr double kFloorClearance = 0.08;  // breadth at most the waist's height less this (as the stdlib)

// A row of the decision table: the features a style's sketch shows.
struct StyleRule {
  std::string style, title;
  double two = 0;                         // bottom boundaries: 0 one, 1 two
  double curved_min = 0, curved_max = 0;  // the straighter and the more curved bottom stroke
  double shoulder = 0;                    // the height stroke reaches the shoulder
  double length_girths = 5;               // length = this × the waist ellipse's perimeter
  double breadth_heights = 1;             // breadth = this × the garment height
  std::vector<std::string> kept;          // the style's parameters the sketch does not set
  std::string reading;                    // one line: what the strokes show
};
const std::vector<StyleRule>& decision_table();

// Measures the strokes. Returns nullopt with one message per problem (which
// stroke, which point, what to do), each starting with `source_name`.
std::optional<Features> measure(const StrokeSet& strokes, const SketchBody& body, const std::string& source_name,
                                std::vector<std::string>* errors);

struct StyleScore {
  std::string style;
  double distance = 0;
};

struct Param {
  std::string name;
  double value = 0;  // SI (m) or a count
  bool centimetres = false;
};

struct Interpretation {
  Features features;
  std::vector<StyleScore> ranking;  // every style, nearest first
  bool confident = false;           // the nearest is clearly the one
  std::string style;                // the chosen style (the nearest, or the forced one)
  bool forced = false;
  std::vector<Param> params;
  std::vector<std::string> inferred;      // what the strokes said, one line each
  std::vector<std::string> not_in_style;  // what they said that the style has no parameter for
};

// The distance of the features from a row (the sum of the feature gaps).
double rule_distance(const Features& f, const StyleRule& rule);

// Ranks the styles and fills the chosen one's parameters. `forced_style`
// (a style of the table) takes the place of the nearest.
Interpretation interpret(const Features& features, const SketchBody& body,
                         const std::optional<std::string>& forced_style = std::nullopt);

// Why a sketch is not clear, one reason a line: each feature that lies
// between its two readings ("the first bottom stroke is neither clearly
// straight nor clearly curved ..."), or, when every feature is clear, that no
// style shows them together.
std::vector<std::string> doubts(const Features& features);

}  // namespace drape::sketch
