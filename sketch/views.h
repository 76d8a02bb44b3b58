// The body's front and side views at a known scale, shared by the sketch
// page (its background) and the strokes picture (docs, `--png`): a point in
// body coordinates and a pixel of either view map to each other exactly.
#pragma once
#include <string>

#include <Eigen/Core>

#include "runtime/body/body.h"
#include "runtime/io/render.h"
#include "sketch/interpret.h"
#include "sketch/strokes.h"

namespace drape::sketch {

// The numbers the interpretation needs, measured on `body`.
SketchBody sketch_body_of(const runtime::Body& body, std::string description);

struct BodyView {
  runtime::Image image;
  // Pixel of the body point (h, y), h being x (front) or z (side):
  //   px = width / 2 + sign · (h − centre_h) · pixels_per_metre
  //   py = height / 2 − (y − centre_y) · pixels_per_metre
  // sign is +1 on the front view (the wearer's left on the right) and −1 on
  // the side view, seen from the wearer's left (the front on the left).
  double centre_h = 0, centre_y = 0, sign = 1;
  Eigen::Vector2d to_pixel(const Eigen::Vector2d& p, double pixels_per_metre) const;
};

struct BodyViews {
  double pixels_per_metre = 300;
  BodyView front, side;
  const BodyView& of(View v) const { return v == View::Front ? front : side; }
};

// Renders both views with the floor at the bottom, a margin round the body.
BodyViews render_body_views(const runtime::Body& body, double pixels_per_metre);

// Both views side by side with the strokes drawn on them in their colours
// (the page's) and the body's waist dashed, for docs/sketch.md and
// `drape sketch --png`.
runtime::Image strokes_picture(const BodyViews& views, const StrokeSet& strokes, double waist_height);

}  // namespace drape::sketch
