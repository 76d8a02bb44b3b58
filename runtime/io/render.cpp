#include "runtime/io/render.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <stb_easy_font.h>
#include <stb_image_write.h>

#include "runtime/io/atomic_file.h"

namespace drape::runtime {
namespace {

using Eigen::Vector3d;
using Color = Eigen::Vector3d;  // linear RGB

struct Camera {
  Vector3d forward = Vector3d::Zero(), right = Vector3d::Zero(), up = Vector3d::UnitY();  // forward: direction of view
  Vector3d centre = Vector3d::Zero();             // world point at the picture's centre
  double scale = 1;             // pixels per metre (at the supersampled size)
  int width = 0, height = 0;
  Eigen::Vector2d to_screen(const Vector3d& p) const {
    return {(p - centre).dot(right) * scale + width / 2.0, height / 2.0 - (p - centre).dot(up) * scale};
  }
  double depth(const Vector3d& p) const { return p.dot(forward); }
};

void basis(ViewSide side, Vector3d* forward, Vector3d* right) {
  *forward = {0, 0, -1};
  *right = {1, 0, 0};
  switch (side) {
    case ViewSide::Front: *forward = {0, 0, -1}; *right = {1, 0, 0}; break;
    case ViewSide::Back: *forward = {0, 0, 1}; *right = {-1, 0, 0}; break;
    case ViewSide::Left: *forward = {-1, 0, 0}; *right = {0, 0, -1}; break;
    case ViewSide::Right: *forward = {1, 0, 0}; *right = {0, 0, 1}; break;
  }
}

Color linear(const std::array<double, 3>& srgb) {
  return {srgb_to_linear(srgb[0]), srgb_to_linear(srgb[1]), srgb_to_linear(srgb[2])};
}

// Extent of a box seen along a view: (width, height) in metres.
Eigen::Vector2d view_extent(const Eigen::AlignedBox3d& box, ViewSide side) {
  Vector3d f = Vector3d::Zero(), r = Vector3d::Zero();
  basis(side, &f, &r);
  const Vector3d d = box.sizes();
  return {std::abs(d.dot(r)), d.y()};
}

// Framebuffer at the supersampled size.
struct Frame {
  int w, h;
  std::vector<float> depth;
  std::vector<int> id;
  std::vector<Color> color;
};

constexpr double kClothDepthBias = 0.004;  // m

void shade_into(const Scene& scene, const Camera& cam, Frame* fb) {
  const Vector3d to_cam = -cam.forward;
  // Key light from the viewer's upper left, fill from the right, in view space.
  const Vector3d key = (to_cam * 0.75 + cam.up * 0.85 - cam.right * 0.45).normalized();
  const Vector3d fill = (to_cam * 0.6 + cam.up * 0.05 + cam.right * 0.8).normalized();
  for (size_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const SceneMesh& m = scene.meshes[mi];
    const std::vector<Vector3d> normals = normals_of(m);
    std::vector<Color> albedo;
    if (!m.vertex_colors.empty()) {
      albedo.reserve(m.vertex_colors.size());
      for (const auto& c : m.vertex_colors) albedo.push_back(linear(c));
    }
    const Color base = linear(m.color);
    std::vector<Eigen::Vector2d> s(m.positions.size());
    std::vector<double> d(m.positions.size());
    // Cloth (two-sided) is drawn a little nearer than it is: it lies on the
    // skin at its thickness (under a millimetre), and a flat triangle
    // across a curve of the body dips below the skin between its corners,
    // which showed the body through the cloth in specks.
    const double bias = m.double_sided ? kClothDepthBias : 0.0;
    for (size_t i = 0; i < m.positions.size(); ++i) {
      s[i] = cam.to_screen(m.positions[i]);
      d[i] = cam.depth(m.positions[i]) - bias;
    }
    for (const auto& t : m.triangles) {
      const size_t i0 = static_cast<size_t>(t[0]), i1 = static_cast<size_t>(t[1]), i2 = static_cast<size_t>(t[2]);
      const Eigen::Vector2d &a = s[i0], &b = s[i1], &c = s[i2];
      const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
      if (std::abs(area) < 1e-12) continue;
      // Clamp in floating point first: a far-away vertex must not overflow int.
      auto clamp_to = [](double v, int hi) { return static_cast<int>(std::clamp(v, -1.0, static_cast<double>(hi))); };
      const int x0 = std::max(0, clamp_to(std::floor(std::min({a.x(), b.x(), c.x()})), fb->w));
      const int x1 = std::min(fb->w - 1, clamp_to(std::ceil(std::max({a.x(), b.x(), c.x()})), fb->w));
      const int y0 = std::max(0, clamp_to(std::floor(std::min({a.y(), b.y(), c.y()})), fb->h));
      const int y1 = std::min(fb->h - 1, clamp_to(std::ceil(std::max({a.y(), b.y(), c.y()})), fb->h));
      const double inv = 1.0 / area;
      for (int y = y0; y <= y1; ++y) {
        const double py = y + 0.5;
        for (int x = x0; x <= x1; ++x) {
          const double px = x + 0.5;
          const double w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) * inv;
          const double w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) * inv;
          const double w2 = 1 - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const double z = w0 * d[i0] + w1 * d[i1] + w2 * d[i2];
          const size_t pix = static_cast<size_t>(y) * static_cast<size_t>(fb->w) + static_cast<size_t>(x);
          if (z >= fb->depth[pix]) continue;
          fb->depth[pix] = static_cast<float>(z);
          fb->id[pix] = static_cast<int>(mi);
          Vector3d n = w0 * normals[i0] + w1 * normals[i1] + w2 * normals[i2];
          const double len = n.norm();
          n = len > 1e-12 ? Vector3d(n / len) : to_cam;
          if (n.dot(to_cam) < 0) n = -n;  // both-sided: cloth shows its inside too
          const Color alb = albedo.empty() ? base : Color(w0 * albedo[i0] + w1 * albedo[i1] + w2 * albedo[i2]);
          const double facing = std::clamp(n.dot(to_cam), 0.0, 1.0);
          const double light = 0.12 + 0.10 * (0.5 + 0.5 * n.y()) + 0.80 * std::max(0.0, n.dot(key)) +
                               0.20 * std::max(0.0, n.dot(fill));
          const double rim = 0.22 * std::pow(1.0 - facing, 3.0);
          fb->color[pix] = alb * light + Color::Constant(rim) * (0.5 + 0.5 * alb.mean());
        }
      }
    }
  }
}

// Screen-space ambient occlusion, cheap: a pixel whose neighbours at about
// `radius` (world metres) are nearer the camera lies in a valley (a fold,
// an armpit) and gets darker, which is what makes folds read in a picture.
void occlusion(const Camera& cam, Frame* fb, double radius) {
  const int r = std::max(2, static_cast<int>(radius * cam.scale));
  const int dirs[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  std::vector<float> factor(fb->color.size(), 1.0f);
  for (int y = 0; y < fb->h; ++y) {
    for (int x = 0; x < fb->w; ++x) {
      const size_t p = static_cast<size_t>(y) * static_cast<size_t>(fb->w) + static_cast<size_t>(x);
      if (fb->id[p] < 0) continue;
      double occ = 0;
      for (const auto& d : dirs) {
        const double len = (d[0] && d[1]) ? 0.7071 : 1.0;
        const int nx = x + static_cast<int>(d[0] * r * len), ny = y + static_cast<int>(d[1] * r * len);
        if (nx < 0 || ny < 0 || nx >= fb->w || ny >= fb->h) continue;
        const size_t q = static_cast<size_t>(ny) * static_cast<size_t>(fb->w) + static_cast<size_t>(nx);
        if (fb->id[q] < 0) continue;
        const double dz = fb->depth[p] - fb->depth[q];  // > 0: the neighbour is nearer
        if (dz > 0 && dz < 4 * radius) occ += std::min(1.0, dz / radius);
      }
      factor[p] = static_cast<float>(1.0 - 0.55 * occ / 8.0);
    }
  }
  for (size_t p = 0; p < factor.size(); ++p) fb->color[p] *= factor[p];
}

// Darkens pixels where depth jumps or the mesh changes, so silhouettes and
// layers of cloth read as lines.
void outline(const Camera& cam, Frame* fb, int ss) {
  const double jump = 0.03;  // m
  std::vector<float> factor(fb->color.size(), 1.0f);
  const int r = std::max(1, ss / 2);
  for (int y = 0; y < fb->h; ++y) {
    for (int x = 0; x < fb->w; ++x) {
      const size_t p = static_cast<size_t>(y) * static_cast<size_t>(fb->w) + static_cast<size_t>(x);
      if (fb->id[p] < 0) continue;
      bool edge = false;
      for (int dy = -r; dy <= r && !edge; ++dy)
        for (int dx = -r; dx <= r && !edge; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= fb->w || ny >= fb->h) continue;
          const size_t q = static_cast<size_t>(ny) * static_cast<size_t>(fb->w) + static_cast<size_t>(nx);
          if (fb->id[q] < 0) { edge = true; break; }
          // Only the nearer side of a jump draws the line.
          if (fb->depth[q] - fb->depth[p] > jump) edge = true;
        }
      if (edge) factor[p] = 0.45f;
    }
  }
  for (size_t p = 0; p < factor.size(); ++p) fb->color[p] *= factor[p];
  (void)cam;
}

void draw_disc(Frame* fb, double cx, double cy, double radius, const Color& color, bool ring) {
  const int x0 = std::max(0, static_cast<int>(cx - radius - 2)), x1 = std::min(fb->w - 1, static_cast<int>(cx + radius + 2));
  const int y0 = std::max(0, static_cast<int>(cy - radius - 2)), y1 = std::min(fb->h - 1, static_cast<int>(cy + radius + 2));
  const double border = std::max(1.5, radius * 0.3);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double dist = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      if (dist > radius) continue;
      const size_t p = static_cast<size_t>(y) * static_cast<size_t>(fb->w) + static_cast<size_t>(x);
      if (dist > radius - border) fb->color[p] = Color::Constant(0.02);
      else if (!ring) fb->color[p] = color;
    }
}

// Draws text with stb_easy_font (quads) at (x, y) in the final image.
void draw_text(Image* img, int x, int y, const std::string& text, int scale, std::array<std::uint8_t, 3> color) {
  std::vector<char> buffer(text.size() * 300 + 64);
  std::string copy = text;
  const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buffer.data(), static_cast<int>(buffer.size()));
  for (int q = 0; q < quads; ++q) {
    float v[4][4];
    std::memcpy(v, buffer.data() + static_cast<size_t>(q) * 64, 64);
    const int qx0 = x + static_cast<int>(v[0][0] * scale), qy0 = y + static_cast<int>(v[0][1] * scale);
    const int qx1 = x + static_cast<int>(v[2][0] * scale), qy1 = y + static_cast<int>(v[2][1] * scale);
    for (int py = std::max(0, qy0); py < std::min(img->height, qy1); ++py)
      for (int px = std::max(0, qx0); px < std::min(img->width, qx1); ++px) {
        const size_t i = 3 * (static_cast<size_t>(py) * static_cast<size_t>(img->width) + static_cast<size_t>(px));
        img->rgb[i] = color[0];
        img->rgb[i + 1] = color[1];
        img->rgb[i + 2] = color[2];
      }
  }
}

void stb_append(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
}

}  // namespace

Eigen::AlignedBox3d scene_bounds(const Scene& scene) {
  Eigen::AlignedBox3d box;
  for (const auto& m : scene.meshes)
    for (const auto& p : m.positions)
      if (p.allFinite()) box.extend(p);
  return box;
}

Eigen::AlignedBox3d preview_frame(const Scene& scene) {
  Eigen::AlignedBox3d all = scene_bounds(scene);
  for (const auto& m : scene.meshes) {
    if (m.name != "body") continue;
    Eigen::AlignedBox3d body;
    for (const auto& p : m.positions)
      if (p.allFinite()) body.extend(p);
    if (body.isEmpty()) break;
    const Vector3d pad(0.3, 0.3, 0.3);
    return all.intersection(Eigen::AlignedBox3d(body.min() - pad, body.max() + pad));
  }
  return all;
}

Image render_view(const Scene& scene, const ViewOptions& o) {
  const int ss = std::clamp(o.supersample, 1, 4);
  Camera cam;
  basis(o.side, &cam.forward, &cam.right);
  cam.up = {0, 1, 0};
  cam.width = std::max(1, o.width) * ss;
  cam.height = std::max(1, o.height) * ss;
  Eigen::AlignedBox3d box = o.frame ? *o.frame : scene_bounds(scene);
  if (box.isEmpty()) box = Eigen::AlignedBox3d(Vector3d(-0.5, 0, -0.5), Vector3d(0.5, 1.8, 0.5));
  cam.centre = box.center();
  if (o.pixels_per_metre > 0) {
    cam.scale = o.pixels_per_metre * ss;
  } else {
    const Eigen::Vector2d ext = view_extent(box, o.side).cwiseMax(1e-3);
    const double usable = 1 - 2 * std::clamp(o.margin, 0.0, 0.45);
    cam.scale = std::min(cam.width * usable / ext.x(), cam.height * usable / ext.y());
  }

  Frame fb{cam.width, cam.height, {}, {}, {}};
  const size_t n = static_cast<size_t>(fb.w) * static_cast<size_t>(fb.h);
  fb.depth.assign(n, std::numeric_limits<float>::infinity());
  fb.id.assign(n, -1);
  fb.color.assign(n, Color::Zero());
  // Background: a soft vertical gradient, and a floor below y = 0.
  const Color bg = linear(o.background);
  const double ground_y = cam.to_screen(Vector3d(cam.centre.x(), 0, cam.centre.z())).y();
  for (int y = 0; y < fb.h; ++y) {
    const double t = static_cast<double>(y) / fb.h;
    Color c = bg * (1.04 - 0.1 * t);
    if (o.ground && y >= ground_y) {
      const double below = (y - ground_y) / (0.25 * fb.h);
      c = bg * (0.80 + 0.08 * std::min(1.0, below));
    }
    for (int x = 0; x < fb.w; ++x) fb.color[static_cast<size_t>(y) * static_cast<size_t>(fb.w) + static_cast<size_t>(x)] = c;
  }
  if (o.ground && ground_y >= 0 && ground_y < fb.h) {
    for (int dy = 0; dy < ss; ++dy) {
      const int y = std::min(fb.h - 1, static_cast<int>(ground_y) + dy);
      for (int x = 0; x < fb.w; ++x) fb.color[static_cast<size_t>(y) * static_cast<size_t>(fb.w) + static_cast<size_t>(x)] = bg * 0.55;
    }
  }

  shade_into(scene, cam, &fb);
  occlusion(cam, &fb, 0.05);
  outline(cam, &fb, ss);

  for (const auto& mk : o.markers) {
    if (!mk.position.allFinite()) continue;
    const Eigen::Vector2d sp = cam.to_screen(mk.position);
    if (!(sp.x() >= 0 && sp.y() >= 0 && sp.x() < fb.w && sp.y() < fb.h)) continue;
    const int px = static_cast<int>(sp.x()), py = static_cast<int>(sp.y());
    const double z = cam.depth(mk.position);
    const bool hidden = z > fb.depth[static_cast<size_t>(py) * static_cast<size_t>(fb.w) + static_cast<size_t>(px)] + 0.02;
    draw_disc(&fb, sp.x(), sp.y(), mk.radius_px * ss, linear(mk.color), hidden);
  }

  // Box-filter down to the output size, then to sRGB bytes (through a table:
  // pow per pixel costs more than the rasterising).
  static const std::vector<std::uint8_t> to_srgb8 = [] {
    std::vector<std::uint8_t> t(4097);
    for (size_t i = 0; i < t.size(); ++i)
      t[i] = static_cast<std::uint8_t>(std::lround(255.0 * linear_to_srgb(static_cast<double>(i) / 4096.0)));
    return t;
  }();
  Image img;
  img.width = std::max(1, o.width);
  img.height = std::max(1, o.height);
  img.rgb.resize(static_cast<size_t>(img.width) * static_cast<size_t>(img.height) * 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      Color sum = Color::Zero();
      for (int dy = 0; dy < ss; ++dy)
        for (int dx = 0; dx < ss; ++dx)
          sum += fb.color[static_cast<size_t>(y * ss + dy) * static_cast<size_t>(fb.w) + static_cast<size_t>(x * ss + dx)];
      sum /= ss * ss;
      const size_t i = 3 * (static_cast<size_t>(y) * static_cast<size_t>(img.width) + static_cast<size_t>(x));
      for (int k = 0; k < 3; ++k)
        img.rgb[i + static_cast<size_t>(k)] =
            to_srgb8[static_cast<size_t>(std::lround(std::clamp(sum[k], 0.0, 1.0) * 4096.0))];
    }
  if (!o.label.empty()) draw_text(&img, 10, 10, o.label, 2, {70, 70, 70});
  return img;
}

Image render_preview(const Scene& scene, const PreviewOptions& o) {
  const ViewSide sides[3] = {ViewSide::Front, ViewSide::Left, ViewSide::Back};
  const char* names[3] = {"front", "left side", "back"};
  const int panel_w = std::max(1, o.width / 3);
  const int h = std::max(1, o.height);
  Eigen::AlignedBox3d box = o.frame ? *o.frame : preview_frame(scene);
  if (box.isEmpty()) box = Eigen::AlignedBox3d(Vector3d(-0.5, 0, -0.5), Vector3d(0.5, 1.8, 0.5));
  // One scale for all three panels, so sizes compare across views.
  const double margin = 0.06;
  double scale = std::numeric_limits<double>::infinity();
  for (ViewSide side : sides) {
    const Eigen::Vector2d ext = view_extent(box, side).cwiseMax(1e-3);
    scale = std::min({scale, panel_w * (1 - 2 * margin) / ext.x(), h * (1 - 2 * margin) / ext.y()});
  }
  Image out;
  out.width = std::max(1, o.width);
  out.height = h;
  out.rgb.assign(static_cast<size_t>(out.width) * static_cast<size_t>(out.height) * 3, 0);
  for (int k = 0; k < 3; ++k) {
    ViewOptions v;
    v.width = (k == 2) ? out.width - 2 * panel_w : panel_w;
    v.height = h;
    v.side = sides[k];
    v.frame = box;
    v.pixels_per_metre = scale;
    v.background = o.background;
    v.supersample = o.supersample;
    v.markers = o.markers;
    if (o.labels) v.label = names[k];
    const Image panel = render_view(scene, v);
    const int x_off = k * panel_w;
    for (int y = 0; y < h; ++y)
      std::memcpy(out.rgb.data() + 3 * (static_cast<size_t>(y) * static_cast<size_t>(out.width) + static_cast<size_t>(x_off)),
                  panel.rgb.data() + 3 * static_cast<size_t>(y) * static_cast<size_t>(panel.width),
                  3 * static_cast<size_t>(panel.width));
    // A thin separator between panels.
    if (k > 0)
      for (int y = 0; y < h; ++y) {
        const size_t i = 3 * (static_cast<size_t>(y) * static_cast<size_t>(out.width) + static_cast<size_t>(x_off));
        out.rgb[i] = out.rgb[i + 1] = out.rgb[i + 2] = 200;
      }
  }
  return out;
}

bool png_bytes(const Image& image, std::string* bytes, std::string* error) {
  bytes->clear();
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 3) {
    if (error) *error = "cannot encode PNG: image has no pixels or a wrong buffer size";
    return false;
  }
  if (!stbi_write_png_to_func(stb_append, bytes, image.width, image.height, 3, image.rgb.data(), image.width * 3)) {
    if (error) *error = "PNG encoding failed";
    return false;
  }
  return true;
}

bool write_png(const Image& image, const std::string& path, std::string* error) {
  std::string bytes;
  if (!png_bytes(image, &bytes, error)) return false;
  return write_file_atomic(path, bytes, error);
}

bool render_preview_png(const Scene& scene, const PreviewOptions& options, const std::string& path,
                        std::string* error) {
  if (!validate_scene(scene, error)) return false;
  return write_png(render_preview(scene, options), path, error);
}

}  // namespace drape::runtime
