// The strokes a user draws on the sketch page, in body coordinates, and
// reading them from the page's JSON (docs/sketch.md). Reading checks the
// file's shape only (kinds, views, points); whether the strokes make sense
// on the body is interpret.h's business.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace drape::sketch {

// The five strokes of the Indian paper (Section 3.1).
enum class StrokeKind { Width, Depth, Height, FirstBottom, SecondBottom };

// Which panel of the page a stroke was drawn on. Front: points are (x, y),
// the wearer's left is +x. Side (seen from the wearer's left): points are
// (z, y), the body's front is +z. Metres, y up from the floor.
enum class View { Front, Side };

struct Stroke {
  StrokeKind kind = StrokeKind::Width;
  View view = View::Front;
  std::vector<Eigen::Vector2d> points;  // (x or z, y)
  int index = 0;                        // 1-based place in the file, for messages
};

// Where the strokes were drawn: a preset's name or a body file's path, as
// the page recorded it (empty when the file does not say).
struct SketchBodyRef {
  std::string preset;
  std::string file;
};

struct StrokeSet {
  SketchBodyRef body;
  std::vector<Stroke> strokes;
  const Stroke* find(StrokeKind kind) const;
};

// `width`, `depth`, `height`, `first_bottom`, `second_bottom`.
std::string_view kind_name(StrokeKind kind);
std::optional<StrokeKind> kind_from_name(std::string_view name);
// The place a stroke is drawn along, for messages: "along the garment's waistline".
std::string_view kind_hint(StrokeKind kind);
// Its colour on the page and in pictures, "#rrggbb".
std::string_view kind_color(StrokeKind kind);
View expected_view(StrokeKind kind);
std::string_view view_name(View view);

// Parses the page's JSON. On failure returns nullopt and appends one message
// per problem to `errors`, each starting with `source_name` and, where it
// can, the line and column or the stroke and point ("strokes.json: stroke 3
// (`height`), point 5: ..."), and saying what to do.
std::optional<StrokeSet> read_strokes(std::string_view text, const std::string& source_name,
                                      std::vector<std::string>* errors);

// The JSON form read_strokes reads (what the page's Save writes).
std::string write_strokes_json(const StrokeSet& set);

}  // namespace drape::sketch
