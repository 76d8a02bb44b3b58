// The page's views are at a known scale: a body point and its pixel agree,
// on the front and on the side, with the renderer's own picture.
#include <gtest/gtest.h>

#include "runtime/body/body_library.h"
#include "sketch/views.h"

namespace {

using namespace drape;
using Eigen::Vector2d;

const runtime::Body& default_body() {
  static runtime::BodyLibrary library;
  std::string err;
  const runtime::Body* b = library.body(BodySpec{}, &err);
  if (!b) ADD_FAILURE() << err;
  return *b;
}

int brightness(const runtime::Image& img, const Vector2d& px) {
  const auto p = img.pixel(static_cast<int>(px.x()), static_cast<int>(px.y()));
  return (p[0] + p[1] + p[2]) / 3;
}

TEST(Views, ABodyPointAndItsPixelAgree) {
  const runtime::Body& body = default_body();
  const double ppm = 200;
  const sketch::BodyViews views = sketch::render_body_views(body, ppm);
  const auto left = body.landmark("waist.left"), front = body.landmark("waist.front");
  ASSERT_TRUE(left && front);
  // Front view: 1 cm inside the waist's side is body, 3 cm outside is background.
  const auto& f = views.front;
  const Vector2d in_f = f.to_pixel({left->point.x() - 0.01, left->point.y()}, ppm);
  const Vector2d out_f = f.to_pixel({left->point.x() + 0.03, left->point.y()}, ppm);
  EXPECT_GT(in_f.x(), f.image.width / 2.0) << "the wearer's left is on the picture's right";
  EXPECT_LT(brightness(f.image, in_f) + 15, brightness(f.image, out_f));
  // Side view, seen from the wearer's left: the front is on the left.
  const auto& s = views.side;
  const Vector2d in_s = s.to_pixel({front->point.z() - 0.01, front->point.y()}, ppm);
  const Vector2d out_s = s.to_pixel({front->point.z() + 0.03, front->point.y()}, ppm);
  EXPECT_LT(in_s.x(), s.image.width / 2.0);
  EXPECT_LT(brightness(s.image, in_s) + 15, brightness(s.image, out_s));
  // The floor (y = 0) is inside the picture, below the feet.
  const Vector2d floor = f.to_pixel({0, 0}, ppm);
  EXPECT_GT(floor.y(), 0.9 * f.image.height);
  EXPECT_LT(floor.y(), f.image.height);
}

TEST(Views, TheSketchBodyIsTheBodysMeasurements) {
  const runtime::Body& body = default_body();
  const sketch::SketchBody s = sketch::sketch_body_of(body, "the default mannequin");
  EXPECT_DOUBLE_EQ(s.waist_height, *body.measurement("waist_height"));
  EXPECT_DOUBLE_EQ(s.waist_width, *body.measurement("waist_width"));
  EXPECT_DOUBLE_EQ(s.shoulder_height, *body.measurement("shoulder_height"));
  EXPECT_NEAR(s.front.max().y(), *body.measurement("height"), 0.02);
  EXPECT_GT(s.front.max().x(), s.waist_width / 2) << "the arms reach out past the waist";
  EXPECT_LT(s.side.max().x() - s.side.min().x(), 0.6);
}

}  // namespace
