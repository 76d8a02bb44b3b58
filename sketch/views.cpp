#include "sketch/views.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

namespace drape::sketch {

SketchBody sketch_body_of(const runtime::Body& body, std::string description) {
  SketchBody s;
  s.description = std::move(description);
  auto m = [&](const char* name, double fallback) { return body.measurement(name).value_or(fallback); };
  s.height = m("height", s.height);
  s.waist_height = m("waist_height", 0.61 * s.height);
  s.waist_width = m("waist_width", s.waist_width);
  s.waist_depth = m("waist_depth", s.waist_depth);
  s.shoulder_height = m("shoulder_height", 0.818 * s.height);
  s.leg_spread = m("leg_spread", s.leg_spread);
  Eigen::AlignedBox2d front, side;
  for (const auto& v : body.vertices()) {
    front.extend(Eigen::Vector2d(v.x(), v.y()));
    side.extend(Eigen::Vector2d(v.z(), v.y()));
  }
  if (!front.isEmpty()) {
    s.front = front;
    s.side = side;
  }
  return s;
}

Eigen::Vector2d BodyView::to_pixel(const Eigen::Vector2d& p, double pixels_per_metre) const {
  return {image.width / 2.0 + sign * (p.x() - centre_h) * pixels_per_metre,
          image.height / 2.0 - (p.y() - centre_y) * pixels_per_metre};
}

BodyViews render_body_views(const runtime::Body& body, double pixels_per_metre) {
  runtime::Scene scene;
  scene.meshes.push_back(runtime::body_scene_mesh(body));
  const Eigen::AlignedBox3d b = runtime::scene_bounds(scene);
  BodyViews views;
  views.pixels_per_metre = pixels_per_metre;
  // Room round the body for a loose garment; the floor a little below the feet.
  const double pad = 0.25, below = 0.08, above = 0.12;
  const double y_lo = std::min(0.0, b.min().y()) - below, y_hi = b.max().y() + above;
  auto one = [&](runtime::ViewSide side, double h_lo, double h_hi, double sign) {
    BodyView v;
    v.centre_h = (h_lo + h_hi) / 2;
    v.centre_y = (y_lo + y_hi) / 2;
    v.sign = sign;
    runtime::ViewOptions o;
    o.side = side;
    o.width = static_cast<int>(std::ceil((h_hi - h_lo + 2 * pad) * pixels_per_metre));
    o.height = static_cast<int>(std::ceil((y_hi - y_lo) * pixels_per_metre));
    // Even sizes, so the picture's centre is a pixel corner and the mapping exact.
    o.width += o.width % 2;
    o.height += o.height % 2;
    o.pixels_per_metre = pixels_per_metre;
    const Eigen::Vector3d c = side == runtime::ViewSide::Front
                                  ? Eigen::Vector3d(v.centre_h, v.centre_y, b.center().z())
                                  : Eigen::Vector3d(b.center().x(), v.centre_y, v.centre_h);
    o.frame = Eigen::AlignedBox3d(c, c);
    o.background = {0.98, 0.98, 0.97};
    v.image = runtime::render_view(scene, o);
    return v;
  };
  views.front = one(runtime::ViewSide::Front, b.min().x(), b.max().x(), 1);
  views.side = one(runtime::ViewSide::Left, b.min().z(), b.max().z(), -1);
  return views;
}

namespace {

void disc(runtime::Image& img, double cx, double cy, double r, const std::array<std::uint8_t, 3>& c) {
  const int x0 = static_cast<int>(std::floor(cx - r)), x1 = static_cast<int>(std::ceil(cx + r));
  const int y0 = static_cast<int>(std::floor(cy - r)), y1 = static_cast<int>(std::ceil(cy + r));
  for (int y = std::max(0, y0); y <= std::min(img.height - 1, y1); ++y)
    for (int x = std::max(0, x0); x <= std::min(img.width - 1, x1); ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      if (dx * dx + dy * dy > r * r) continue;
      const size_t i = 3 * (static_cast<size_t>(y) * static_cast<size_t>(img.width) + static_cast<size_t>(x));
      img.rgb[i] = c[0];
      img.rgb[i + 1] = c[1];
      img.rgb[i + 2] = c[2];
    }
}

std::array<std::uint8_t, 3> rgb_of(const std::string& hex) {
  const long v = std::strtol(hex.c_str() + 1, nullptr, 16);
  return {static_cast<std::uint8_t>((v >> 16) & 0xff), static_cast<std::uint8_t>((v >> 8) & 0xff),
          static_cast<std::uint8_t>(v & 0xff)};
}

}  // namespace

runtime::Image strokes_picture(const BodyViews& views, const StrokeSet& strokes, double waist_height) {
  runtime::Image out;
  const int gap = 8;
  out.width = views.front.image.width + gap + views.side.image.width;
  out.height = std::max(views.front.image.height, views.side.image.height);
  out.rgb.assign(static_cast<size_t>(out.width) * static_cast<size_t>(out.height) * 3, 255);
  auto blit = [&](const runtime::Image& img, int ox) {
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const auto p = img.pixel(x, y);
        const size_t i = 3 * (static_cast<size_t>(y) * static_cast<size_t>(out.width) + static_cast<size_t>(x + ox));
        out.rgb[i] = p[0];
        out.rgb[i + 1] = p[1];
        out.rgb[i + 2] = p[2];
      }
  };
  blit(views.front.image, 0);
  const int side_x = views.front.image.width + gap;
  blit(views.side.image, side_x);
  // The body's waist as a dashed line on both views, as on the page.
  for (View v : {View::Front, View::Side}) {
    const BodyView& bv = views.of(v);
    const int ox = v == View::Front ? 0 : side_x;
    const int py =
        static_cast<int>(std::lround(bv.to_pixel(Eigen::Vector2d(0, waist_height), views.pixels_per_metre).y()));
    if (py < 0 || py >= out.height) continue;
    for (int x = 0; x < bv.image.width; ++x) {
      if ((x / 6) % 2) continue;
      const size_t i = 3 * (static_cast<size_t>(py) * static_cast<size_t>(out.width) + static_cast<size_t>(x + ox));
      out.rgb[i] = out.rgb[i + 1] = out.rgb[i + 2] = 120;
    }
  }
  for (const Stroke& s : strokes.strokes) {
    const BodyView& bv = views.of(s.view);
    const double ox = s.view == View::Front ? 0 : side_x;
    const auto c = rgb_of(std::string(kind_color(s.kind)));
    for (size_t i = 0; i < s.points.size(); ++i) {
      const Eigen::Vector2d a = bv.to_pixel(s.points[i], views.pixels_per_metre);
      const Eigen::Vector2d b = bv.to_pixel(s.points[i + 1 < s.points.size() ? i + 1 : i], views.pixels_per_metre);
      const int steps = std::max(1, static_cast<int>((b - a).norm()));
      for (int k = 0; k <= steps; ++k) {
        const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / steps);
        disc(out, p.x() + ox, p.y(), 2.2, c);
      }
    }
  }
  return out;
}

}  // namespace drape::sketch
