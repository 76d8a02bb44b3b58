#include "runtime/body/mannequin.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include <fmt/format.h>

namespace drape::runtime {
namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// ---- Distance-like primitives (negative inside) ---------------------------

// Polynomial smooth minimum (Quilez): equals min(a, b) once |a - b| >= k.
inline double smin(double a, double b, double k) {
  double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

// A capsule whose radius goes linearly from ra at a to rb at b.
struct TaperedCapsule {
  Vec3 a, b;
  double ra, rb;
  double eval(const Vec3& p) const {
    Vec3 ba = b - a;
    double t = std::clamp((p - a).dot(ba) / ba.squaredNorm(), 0.0, 1.0);
    return (p - (a + t * ba)).norm() - (ra + t * (rb - ra));
  }
};

// An ellipsoid with semi-axes r along the orthonormal axes u, v, w
// (Quilez's first-order distance estimate).
struct Ellipsoid {
  Vec3 c;
  Vec3 r;
  Vec3 u = Vec3::UnitX(), v = Vec3::UnitY(), w = Vec3::UnitZ();
  double eval(const Vec3& p) const {
    Vec3 d = p - c;
    Vec3 q(d.dot(u), d.dot(v), d.dot(w));
    double k0 = q.cwiseQuotient(r).norm();
    double k1 = q.cwiseQuotient(r.cwiseProduct(r)).norm();
    if (k1 < 1e-12) return -r.minCoeff();
    return k0 * (k0 - 1.0) / k1;
  }
};

// Monotone cubic (Fritsch–Carlson) through keyframes: keeps the waist a
// local minimum and the hips a local maximum exactly at their keyframes.
struct Pchip {
  std::vector<double> x, y, m;
  void fit() {
    const size_t n = x.size();
    std::vector<double> d(n - 1);
    for (size_t i = 0; i + 1 < n; ++i) d[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
    m.assign(n, 0.0);
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for (size_t i = 1; i + 1 < n; ++i) {
      if (d[i - 1] * d[i] <= 0) continue;
      double w1 = 2 * (x[i + 1] - x[i]) + (x[i] - x[i - 1]);
      double w2 = (x[i + 1] - x[i]) + 2 * (x[i] - x[i - 1]);
      m[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i]);
    }
  }
  double operator()(double t) const {
    if (t <= x.front()) return y.front();
    if (t >= x.back()) return y.back();
    size_t i = std::upper_bound(x.begin(), x.end(), t) - x.begin() - 1;
    double h = x[i + 1] - x[i], s = (t - x[i]) / h;
    double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * y[i] + (s3 - 2 * s2 + s) * h * m[i] +
           (-2 * s3 + 3 * s2) * y[i + 1] + (s3 - s2) * h * m[i + 1];
  }
};

// Approximate distance to an ellipse with semi-axes (a, b) in the plane.
inline double ellipse_dist(double x, double z, double a, double b) {
  double k0 = std::hypot(x / a, z / b);
  double k1 = std::hypot(x / (a * a), z / (b * b));
  if (k1 < 1e-12) return -std::min(a, b);
  return k0 * (k0 - 1.0) / k1;
}

// The torso: elliptic cross-sections lofted along y with rounded caps.
struct Torso {
  enum Key { kBottom, kHip, kWaist, kChest, kArmpit, kTop, kCount };
  std::array<double, kCount> y{}, a{}, b{}, zc{};
  double cap_bottom = 0.05, cap_top = 0.08;
  Pchip pa, pb, pz;
  void fit() {
    pa.x.assign(y.begin(), y.end());
    pb.x = pz.x = pa.x;
    pa.y.assign(a.begin(), a.end());
    pb.y.assign(b.begin(), b.end());
    pz.y.assign(zc.begin(), zc.end());
    pa.fit();
    pb.fit();
    pz.fit();
  }
  double eval(const Vec3& p) const {
    double yc = std::clamp(p.y(), y[kBottom], y[kTop]);
    double s = 1.0;
    if (p.y() > y[kTop]) {
      double t = (p.y() - y[kTop]) / cap_top;
      s = std::sqrt(std::max(1.0 - t * t, 0.0));
    } else if (p.y() < y[kBottom]) {
      double t = (y[kBottom] - p.y()) / cap_bottom;
      s = std::sqrt(std::max(1.0 - t * t, 0.0));
    }
    s = std::max(s, 0.2);
    double d = ellipse_dist(p.x(), p.z() - pz(yc), pa(yc) * s, pb(yc) * s);
    d = std::max(d, p.y() - (y[kTop] + cap_top));
    d = std::max(d, (y[kBottom] - cap_bottom) - p.y());
    return d;
  }
};

struct Limb {
  TaperedCapsule upper, lower;
  Ellipsoid end;        // hand or foot
  Ellipsoid extra;      // deltoid or calf
  TaperedCapsule heel;  // the foot's length (legs only)
  bool is_leg = false;
  Vec3 lo, hi;          // bounds for culling
  double eval(const Vec3& p) const {
    double f = smin(upper.eval(p), lower.eval(p), 0.02);
    f = smin(f, extra.eval(p), 0.03);
    if (is_leg) f = smin(f, smin(heel.eval(p), end.eval(p), 0.02), 0.03);
    else f = smin(f, end.eval(p), 0.015);
    return f;
  }
  double box_dist(const Vec3& p) const {
    Vec3 d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
    return d.norm();
  }
};

struct Shape {
  Torso torso;
  TaperedCapsule neck;
  Ellipsoid head, nose;
  Limb arm[2], leg[2];
  TaperedCapsule trapezius[2];  // neck to shoulder: the slope a scarf or a yoke rests on
  double k_arm = 0.04, k_leg = 0.035, k_neck = 0.03, k_trapezius = 0.03;

  double eval(const Vec3& p) const {
    double f = torso.eval(p);
    for (const TaperedCapsule& c : trapezius) f = smin(f, c.eval(p), k_trapezius);
    f = smin(f, neck.eval(p), k_neck);
    f = smin(f, smin(head.eval(p), nose.eval(p), 0.012), 0.03);
    for (const Limb& l : arm)
      if (l.box_dist(p) < f + k_arm) f = smin(f, l.eval(p), k_arm);
    for (const Limb& l : leg)
      if (l.box_dist(p) < f + k_leg) f = smin(f, l.eval(p), k_leg);
    return std::max(f, -p.y());  // flat soles on the ground
  }
  Vec3 gradient(const Vec3& p) const {
    const double e = 1e-4;
    Vec3 g;
    for (int k = 0; k < 3; ++k) {
      Vec3 d = Vec3::Zero();
      d[k] = e;
      g[k] = (eval(p + d) - eval(p - d)) / (2 * e);
    }
    return g;
  }
};

double ellipse_perimeter(double a, double b) {
  return kPi * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));
}

// Semi-axes (a, b) with a / b = ratio and the given perimeter.
std::pair<double, double> ellipse_for(double girth, double ratio) {
  double unit = ellipse_perimeter(ratio, 1.0);
  double b = girth / unit;
  return {ratio * b, b};
}

// The resolved layout of the body: every height and joint.
struct Layout {
  MannequinParams p;
  JointMap joints;
  double chest_y = 0, neck_y = 0;
};

void place_limb_bounds(Limb* l, double pad) {
  std::vector<Vec3> pts = {l->upper.a, l->upper.b, l->lower.a, l->lower.b, l->end.c, l->extra.c,
                           l->heel.a, l->heel.b};
  if (!l->is_leg) pts.resize(6);
  Vec3 lo = pts[0], hi = pts[0];
  for (const auto& q : pts) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  l->lo = lo.array() - pad;
  l->hi = hi.array() + pad;
}

Shape make_shape(Layout* L) {
  MannequinParams& p = L->p;
  const double H = p.height;
  const double s = H / 1.75;                 // length scale against a 1.75 m adult
  const double hs = std::pow(s, 0.5);        // heads shrink slower than bodies
  const double stout_arm = p.chest_girth / (0.57 * H);
  const double stout_leg = p.hip_girth / (0.57 * H);
  const double sa = s * (0.5 + 0.5 * stout_arm);
  const double sl = s * (0.5 + 0.5 * stout_leg);
  Shape sh;

  // Heights.
  if (p.shoulder_height <= 0) p.shoulder_height = 0.818 * H;
  if (p.knee_height <= 0) p.knee_height = 0.285 * H;
  if (p.waist_height <= 0) p.waist_height = 0.61 * H;
  if (p.arm_length <= 0) p.arm_length = 0.335 * H;
  if (p.leg_length <= 0) p.leg_length = 0.52 * H;

  // Torso breadths from the girths.
  double waist_ratio = 1.3;
  if (p.waist_width > 0 && p.waist_depth > 0) waist_ratio = p.waist_width / p.waist_depth;
  auto [a_w, b_w] = ellipse_for(p.waist_girth, waist_ratio);
  auto [a_h, b_h] = ellipse_for(p.hip_girth, 1.3);
  double b_c = 0.5 * p.chest_depth;
  double a_c = std::max(b_c, ellipse_for(p.chest_girth, 1.0).first);
  {
    // a from the girth with the depth fixed (perimeter grows monotonically in a).
    double lo = b_c * 0.5, hi = b_c * 4;
    for (int it = 0; it < 60; ++it) {
      double mid = 0.5 * (lo + hi);
      (ellipse_perimeter(mid, b_c) < p.chest_girth ? lo : hi) = mid;
    }
    a_c = 0.5 * (lo + hi);
  }

  // Legs: hips apart by the pelvis, ankles by the spread.
  const double r_ankle = 0.034 * sl;
  const double hx = 0.56 * a_h;
  const double ax = 0.5 * p.leg_spread + r_ankle;
  const double ay = 0.042 * H;
  const double hy = ay + std::sqrt(std::max(std::pow(p.leg_length - ay, 2) - std::pow(ax - hx, 2),
                                            0.01));
  if (p.crotch_height <= 0) p.crotch_height = hy - 0.045 * H;
  if (p.hip_height <= 0) p.hip_height = hy - 0.02 * H;
  const double sh_y = p.shoulder_height - 0.045 * s;  // shoulder joint
  L->chest_y = sh_y - 0.3 * (sh_y - hy);

  const double head_ry = 0.118 * hs, head_rx = 0.078 * hs, head_rz = 0.098 * hs;
  const Vec3 head_c(0, H - head_ry, 0.012 * s);
  const double chin_y = head_c.y() - 0.75 * head_ry;
  Torso& t = sh.torso;
  // The pelvis closes just below the hip level down to the crotch; the
  // thighs fill out the hips below it.
  t.y[Torso::kHip] = std::max(p.hip_height, p.crotch_height + 0.03 * s);
  t.y[Torso::kBottom] = t.y[Torso::kHip] - 0.012 * s;
  t.cap_bottom = std::max(t.y[Torso::kBottom] - p.crotch_height, 0.01);
  t.y[Torso::kWaist] = p.waist_height;
  t.y[Torso::kChest] = L->chest_y;
  t.y[Torso::kArmpit] = L->chest_y + 0.45 * (sh_y - L->chest_y);
  t.y[Torso::kTop] = sh_y;
  t.cap_top = 0.7 * std::max(chin_y - sh_y, 0.02);  // the trapezius slopes up to the neck
  t.a = {0.97 * a_h, a_h, a_w, a_c, 0.97 * a_c, 0.66 * a_c};
  t.b = {0.97 * b_h, b_h, b_w, b_c, 0.92 * b_c, 0.70 * b_c};
  t.zc = {-0.006 * H, -0.012 * H, 0.0, 0.004 * H, 0.0, -0.012 * H};
  for (int k = 2; k < Torso::kCount; ++k)  // keep the keys in order for odd requests
    t.y[k] = std::max(t.y[k], t.y[k - 1] + 0.01);
  t.fit();

  // Neck and head.
  sh.head = {head_c, Vec3(head_rx, head_ry, head_rz)};
  sh.nose = {head_c + Vec3(0, -0.015 * hs, head_rz - 0.006 * hs),
             Vec3(0.012, 0.024, 0.02) * hs};
  const double r_neck = p.neck_girth / (2 * kPi);
  sh.neck = {Vec3(0, sh_y + 0.02 * s, -0.012 * s), Vec3(0, chin_y + 0.02 * hs, -0.01 * hs),
             r_neck, r_neck};
  L->neck_y = 0.5 * (t.y[Torso::kTop] + t.cap_top + chin_y);

  JointMap& J = L->joints;
  J["pelvis"] = Vec3(0, hy, t.zc[Torso::kHip] * 0.5);
  J["spine"] = Vec3(0, p.waist_height, 0);
  J["chest"] = Vec3(0, L->chest_y, t.zc[Torso::kChest]);
  J["neck"] = Vec3(0, L->neck_y, -0.011 * s);
  J["head"] = head_c;

  const double th = p.arm_abduction;
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;  // left is +X
    const char* name = side == 0 ? ".left" : ".right";
    // Arm.
    Vec3 shoulder(sx * 0.5 * p.shoulder_width, sh_y, -0.005 * s);
    Vec3 dir(sx * std::sin(th), -std::cos(th), 0);
    Vec3 fdir = Vec3(sx * std::sin(th - 0.05), -std::cos(th - 0.05), 0.06).normalized();
    Vec3 elbow = shoulder + 0.56 * p.arm_length * dir;
    Vec3 wrist = elbow + 0.44 * p.arm_length * fdir;
    double hand_len = 0.108 * H;
    Vec3 hand = wrist + 0.45 * hand_len * fdir;
    Limb& arm = sh.arm[side];
    arm.upper = {shoulder, elbow, 0.048 * sa, 0.037 * sa};
    arm.lower = {elbow, wrist, 0.036 * sa, 0.026 * sa};
    arm.extra = {shoulder + Vec3(sx * 0.008 * s, -0.02 * s, 0), Vec3(0.05, 0.065, 0.052) * sa};
    Vec3 thin = Vec3::UnitZ().cross(fdir).normalized();
    arm.end = {hand, Vec3(0.062 * hs, 0.02 * hs, 0.046 * hs), fdir, thin,
               fdir.cross(thin).normalized()};
    place_limb_bounds(&arm, 0.12 * s);
    J["shoulder" + std::string(name)] = shoulder;
    // The trapezius slopes down from the base of the neck to the top of the
    // shoulder (about 20 degrees), a little behind the joints.
    sh.trapezius[side] = {Vec3(sx * 0.7 * r_neck, sh_y + 0.05 * s, -0.02 * s),
                          Vec3(sx * (0.5 * p.shoulder_width - 0.035 * s), sh_y + 0.008 * s, -0.012 * s),
                          0.045 * s, 0.035 * s};
    J["elbow" + std::string(name)] = elbow;
    J["wrist" + std::string(name)] = wrist;
    J["hand" + std::string(name)] = hand;

    // Leg: straight from the hip joint to the ankle.
    Vec3 hip(sx * hx, hy, 0.0);
    Vec3 ankle(sx * ax, ay, -0.01 * s);
    double kt = (hy - p.knee_height) / (hy - ay);
    Vec3 knee = hip + kt * (ankle - hip) + Vec3(0, 0, 0.012 * s);
    Limb& leg = sh.leg[side];
    leg.is_leg = true;
    leg.upper = {hip + Vec3(0, 0.02 * s, 0), knee, 0.088 * sl, 0.052 * sl};
    leg.lower = {knee, ankle, 0.050 * sl, r_ankle};
    leg.extra = {knee + 0.3 * (ankle - knee) + Vec3(0, 0, -0.012 * s),
                 Vec3(0.05, 0.11, 0.052) * sl};
    Vec3 heel(sx * (ax + 0.002), 0.034 * s, ankle.z() - 0.04 * s);
    Vec3 toe(sx * (ax + 0.012 * s), 0.022 * s, ankle.z() + 0.17 * s);
    leg.heel = {heel, toe, 0.036 * s, 0.022 * s};
    leg.end = {Vec3(sx * (ax + 0.008 * s), 0.026 * s, ankle.z() + 0.10 * s),
               Vec3(0.045, 0.03, 0.075) * s};
    place_limb_bounds(&leg, 0.12 * s);
    J["hip" + std::string(name)] = hip;
    J["knee" + std::string(name)] = knee;
    J["ankle" + std::string(name)] = ankle;
    J["toe" + std::string(name)] = toe;
  }
  return sh;
}

// ---- Girths of the implicit body, for calibration -------------------------

double slice_girth(const Shape& sh, double y, const Eigen::Vector2d& center, double half_w,
                   double half_d, double* depth) {
  const double h = 0.0025;
  const int nx = static_cast<int>(2 * half_w / h) + 1, nz = static_cast<int>(2 * half_d / h) + 1;
  const double x0 = center.x() - half_w, z0 = center.y() - half_d;
  std::vector<double> f(static_cast<size_t>(nx) * nz);
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i)
      f[static_cast<size_t>(k) * nx + i] = sh.eval(Vec3(x0 + i * h, y, z0 + k * h));
  auto loops = contour_grid(f, nx, nz, x0, z0, h);
  const Loop2* loop = loop_around(loops, center);
  if (!loop) return 0;
  Loop2 hull = convex_hull(*loop);
  if (depth) {
    double lo = 1e9, hi = -1e9;
    for (const auto& q : hull) lo = std::min(lo, q.y()), hi = std::max(hi, q.y());
    *depth = hi - lo;
  }
  return closed_perimeter(hull);
}

// ---- Marching tetrahedra ---------------------------------------------------

TriMesh mesh_shape(const Shape& sh, const Vec3& lo, const Vec3& hi, double h) {
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  const int nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / h)) + 1;
  auto id = [&](int i, int j, int k) { return (static_cast<std::int64_t>(k) * ny + j) * nx + i; };
  auto pos = [&](int i, int j, int k) { return Vec3(lo.x() + i * h, lo.y() + j * h, lo.z() + k * h); };
  std::vector<float> f(static_cast<size_t>(nx) * ny * nz);

  // Sample in 4^3 blocks; a block whose centre is far from the surface is
  // filled with that sign only (the field is close to 1-Lipschitz; 3x margin).
  const int B = 4;
  for (int bk = 0; bk < nz; bk += B)
    for (int bj = 0; bj < ny; bj += B)
      for (int bi = 0; bi < nx; bi += B) {
        int ei = std::min(bi + B, nx), ej = std::min(bj + B, ny), ek = std::min(bk + B, nz);
        Vec3 c = 0.5 * (pos(bi, bj, bk) + pos(ei - 1, ej - 1, ek - 1));
        double radius = 0.5 * (pos(ei - 1, ej - 1, ek - 1) - pos(bi, bj, bk)).norm();
        double fc = sh.eval(c);
        bool far = std::abs(fc) > 3.0 * radius + 2 * h;
        for (int k = bk; k < ek; ++k)
          for (int j = bj; j < ej; ++j)
            for (int i = bi; i < ei; ++i) {
              double v = far ? fc : sh.eval(pos(i, j, k));
              if (std::abs(v) < 1e-9) v = 1e-9;  // no exact zeros: keeps the mesh manifold
              f[id(i, j, k)] = static_cast<float>(v);
            }
      }

  TriMesh mesh;
  std::unordered_map<std::int64_t, int> edge_vertex;
  edge_vertex.reserve(200000);
  // The 6 Kuhn tetrahedra of a cube share the diagonal 0 -> 7; corners are
  // bit-coded (x = 1, y = 2, z = 4). Every tet edge is a monotone diagonal,
  // so it is keyed by its lower node and its direction code.
  static const int tets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                 {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  auto vertex_on = [&](int ci, int cj, int ck, int c0, int c1) {
    if (c0 > c1) std::swap(c0, c1);  // c0 is the lower corner (monotone)
    int i0 = ci + (c0 & 1), j0 = cj + ((c0 >> 1) & 1), k0 = ck + (c0 >> 2);
    int dir = c1 ^ c0;  // 1..7
    std::int64_t key = id(i0, j0, k0) * 8 + dir;
    auto [it, inserted] = edge_vertex.emplace(key, static_cast<int>(mesh.vertices.size()));
    if (inserted) {
      int i1 = ci + (c1 & 1), j1 = cj + ((c1 >> 1) & 1), k1 = ck + (c1 >> 2);
      double f0 = f[id(i0, j0, k0)], f1 = f[id(i1, j1, k1)];
      double s = f0 / (f0 - f1);
      mesh.vertices.push_back(pos(i0, j0, k0) + s * (pos(i1, j1, k1) - pos(i0, j0, k0)));
    }
    return it->second;
  };
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        float v[8];
        int in_mask = 0;
        for (int c = 0; c < 8; ++c) {
          v[c] = f[id(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2))];
          in_mask |= (v[c] < 0) << c;
        }
        if (in_mask == 0 || in_mask == 255) continue;
        for (const auto& tet : tets) {
          int ins[4], outs[4], ni = 0, no = 0;
          for (int q = 0; q < 4; ++q) (v[tet[q]] < 0 ? ins[ni++] : outs[no++]) = tet[q];
          if (ni == 0 || ni == 4) continue;
          auto corner = [&](int c) { return Vec3(c & 1, (c >> 1) & 1, c >> 2); };
          // Orient with the edge midpoints of the exact grid, so a nearly
          // degenerate triangle still gets the combinatorially right order.
          auto emit = [&](std::array<std::pair<int, int>, 3> e) {
            Vec3 m[3];
            for (int q = 0; q < 3; ++q) m[q] = 0.5 * (corner(e[q].first) + corner(e[q].second));
            Vec3 n = (m[1] - m[0]).cross(m[2] - m[0]);
            Vec3 out_dir = Vec3::Zero();
            for (int q = 0; q < no; ++q) out_dir += corner(outs[q]) / no;
            for (int q = 0; q < ni; ++q) out_dir -= corner(ins[q]) / ni;
            if (n.dot(out_dir) < 0) std::swap(e[1], e[2]);
            std::array<int, 3> tri;
            for (int q = 0; q < 3; ++q) tri[q] = vertex_on(i, j, k, e[q].first, e[q].second);
            mesh.triangles.push_back(tri);
          };
          if (ni == 1) {
            emit({{{ins[0], outs[0]}, {ins[0], outs[1]}, {ins[0], outs[2]}}});
          } else if (ni == 3) {
            emit({{{outs[0], ins[0]}, {outs[0], ins[1]}, {outs[0], ins[2]}}});
          } else {
            // Quad (i0o0, i0o1, i1o1, i1o0) split along i0o0 - i1o1.
            emit({{{ins[0], outs[0]}, {ins[0], outs[1]}, {ins[1], outs[1]}}});
            emit({{{ins[0], outs[0]}, {ins[1], outs[1]}, {ins[1], outs[0]}}});
          }
        }
      }
  return mesh;
}

// Moves vertices onto the zero set with two Newton steps along the gradient
// (linear interpolation leaves them up to ~h²·curvature inside).
void project_to_surface(const Shape& sh, TriMesh* mesh) {
  for (auto& v : mesh->vertices)
    for (int it = 0; it < 2; ++it) {
      double fv = sh.eval(v);
      Vec3 g = sh.gradient(v);
      double g2 = g.squaredNorm();
      if (g2 < 1e-12) break;
      Vec3 step = fv * g / g2;
      if (step.norm() > 0.5 * 0.01) break;  // keep within the cell
      v -= step;
    }
}

// Tangential relaxation: pulls each vertex toward its neighbours' centroid
// within the tangent plane, evening out the slivers marching tetrahedra
// leaves; topology is untouched.
void relax(const Shape& sh, TriMesh* mesh, int rounds) {
  const size_t nv = mesh->vertices.size();
  std::vector<std::vector<int>> nbr(nv);
  for (const auto& t : mesh->triangles)
    for (int k = 0; k < 3; ++k) {
      nbr[t[k]].push_back(t[(k + 1) % 3]);
      nbr[t[k]].push_back(t[(k + 2) % 3]);
    }
  for (auto& n : nbr) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  std::vector<Vec3> next(nv);
  for (int r = 0; r < rounds; ++r) {
    for (size_t i = 0; i < nv; ++i) {
      const Vec3& v = mesh->vertices[i];
      if (nbr[i].empty()) { next[i] = v; continue; }
      Vec3 c = Vec3::Zero();
      for (int n : nbr[i]) c += mesh->vertices[n];
      c /= static_cast<double>(nbr[i].size());
      Vec3 g = sh.gradient(v);
      Vec3 d = c - v;
      if (g.squaredNorm() > 1e-12) {
        Vec3 n = g.normalized();
        d -= d.dot(n) * n;
      }
      next[i] = v + 0.5 * d;
    }
    mesh->vertices.swap(next);
    project_to_surface(sh, mesh);
  }
}

}  // namespace

const std::vector<std::string>& mannequin_preset_names() {
  static const std::vector<std::string> names = {"default", "slim", "broad",
                                                 "tall",    "short", "child"};
  return names;
}

bool mannequin_preset(std::string_view name, MannequinParams* out) {
  // Sources (docs/bodies.md): ANSUR II (Gordon et al. 2014) means for US
  // Army men and women; CDC/NCHS NHANES 2011–2014 anthropometric reference
  // data (Fryar et al. 2016) for the child. Values rounded to the centimetre.
  MannequinParams p;
  if (name == "default") {
    // Midway between the ANSUR II female and male means.
    p.height = 1.69;
    p.shoulder_width = 0.38;
    p.chest_girth = 1.00;
    p.chest_depth = 0.25;
    p.waist_girth = 0.90;
    p.hip_girth = 1.02;
    p.neck_girth = 0.365;
  } else if (name == "slim") {
    // ANSUR II women, about the 10th percentile of girths at mean stature.
    p.height = 1.63;
    p.shoulder_width = 0.35;
    p.chest_girth = 0.86;
    p.chest_depth = 0.21;
    p.waist_girth = 0.72;
    p.hip_girth = 0.92;
    p.neck_girth = 0.31;
  } else if (name == "broad") {
    // ANSUR II men, about the 90th percentile of girths at mean stature.
    p.height = 1.76;
    p.shoulder_width = 0.43;
    p.chest_girth = 1.18;
    p.chest_depth = 0.29;
    p.waist_girth = 1.08;
    p.hip_girth = 1.12;
    p.neck_girth = 0.43;
  } else if (name == "tall") {
    // ANSUR II men, about the 95th percentile of stature, mean-like girths.
    p.height = 1.88;
    p.shoulder_width = 0.42;
    p.chest_girth = 1.08;
    p.chest_depth = 0.26;
    p.waist_girth = 0.94;
    p.hip_girth = 1.06;
    p.neck_girth = 0.40;
  } else if (name == "short") {
    // ANSUR II women, about the 5th percentile of stature.
    p.height = 1.52;
    p.shoulder_width = 0.34;
    p.chest_girth = 0.89;
    p.chest_depth = 0.23;
    p.waist_girth = 0.79;
    p.hip_girth = 0.95;
    p.neck_girth = 0.32;
  } else if (name == "child") {
    // NHANES 2011–2014, 10-year-olds (boys and girls pooled), means.
    p.height = 1.43;
    p.shoulder_width = 0.30;
    p.chest_girth = 0.72;
    p.chest_depth = 0.18;
    p.waist_girth = 0.67;
    p.hip_girth = 0.78;
    p.neck_girth = 0.29;
    p.leg_spread = 0.10;
  } else {
    return false;
  }
  *out = p;
  return true;
}

namespace {
struct ParamSlot {
  const char* name;
  double MannequinParams::*field;
  double lo, hi;  // plausible range (SI)
};
const std::vector<ParamSlot>& param_slots() {
  static const std::vector<ParamSlot> slots = {
      {"height", &MannequinParams::height, 0.8, 2.3},
      {"shoulder_width", &MannequinParams::shoulder_width, 0.18, 0.6},
      {"chest_girth", &MannequinParams::chest_girth, 0.45, 1.7},
      {"chest_depth", &MannequinParams::chest_depth, 0.1, 0.45},
      {"waist_girth", &MannequinParams::waist_girth, 0.4, 1.7},
      {"waist_width", &MannequinParams::waist_width, 0.12, 0.6},
      {"waist_depth", &MannequinParams::waist_depth, 0.08, 0.5},
      {"waist_height", &MannequinParams::waist_height, 0.4, 1.5},
      {"hip_girth", &MannequinParams::hip_girth, 0.5, 1.8},
      {"hip_height", &MannequinParams::hip_height, 0.3, 1.3},
      {"neck_girth", &MannequinParams::neck_girth, 0.2, 0.6},
      {"arm_length", &MannequinParams::arm_length, 0.25, 0.9},
      {"leg_length", &MannequinParams::leg_length, 0.35, 1.3},
      {"crotch_height", &MannequinParams::crotch_height, 0.3, 1.1},
      {"shoulder_height", &MannequinParams::shoulder_height, 0.6, 1.9},
      {"knee_height", &MannequinParams::knee_height, 0.2, 0.7},
      {"leg_spread", &MannequinParams::leg_spread, 0.0, 0.6},
      {"arm_abduction", &MannequinParams::arm_abduction, 0.2, 1.6},
      {"resolution", &MannequinParams::resolution, 0.004, 0.03},
  };
  return slots;
}
}  // namespace

std::vector<std::string> mannequin_param_names() {
  std::vector<std::string> n;
  for (const auto& s : param_slots()) n.push_back(s.name);
  return n;
}

bool set_mannequin_param(MannequinParams* params, std::string_view name, double value,
                         std::string* error) {
  for (const auto& s : param_slots()) {
    if (name != s.name) continue;
    if (!(value >= s.lo && value <= s.hi)) {
      if (error)
        *error = fmt::format("body measurement `{}` = {:g} is outside the plausible range "
                             "{:g} .. {:g} (SI units: metres, radians)",
                             name, value, s.lo, s.hi);
      return false;
    }
    params->*(s.field) = value;
    return true;
  }
  if (error) {
    std::string list;
    for (const auto& s : param_slots()) list += (list.empty() ? "" : ", ") + std::string(s.name);
    *error = fmt::format("the mannequin has no measurement `{}`; known: {}", name, list);
  }
  return false;
}

MannequinBuild build_mannequin(const MannequinParams& params) {
  Layout L;
  L.p = params;
  // Calibrate: measure the implicit body's tape girths where the measuring
  // code will, and scale the keyframes until they match.
  MannequinParams target = params;
  double scale_w = 1, scale_h = 1, scale_c = 1, scale_d = 1, scale_n = 1;
  Shape sh;
  int rounds = 0;
  for (; rounds < 12; ++rounds) {
    Layout trial;
    trial.p = target;
    trial.p.waist_girth = params.waist_girth * scale_w;
    trial.p.hip_girth = params.hip_girth * scale_h;
    trial.p.chest_girth = params.chest_girth * scale_c;
    trial.p.chest_depth = params.chest_depth * scale_d;
    trial.p.neck_girth = params.neck_girth * scale_n;
    if (params.waist_width > 0) trial.p.waist_width = params.waist_width * scale_w;
    if (params.waist_depth > 0) trial.p.waist_depth = params.waist_depth * scale_w;
    sh = make_shape(&trial);
    L = trial;
    const Torso& t = sh.torso;
    auto girth_at = [&](int key, double* depth) {
      return slice_girth(sh, t.y[key], Eigen::Vector2d(0, t.zc[key]), t.a[key] + 0.1,
                         t.b[key] + 0.08, depth);
    };
    double depth = 0;
    double gw = girth_at(Torso::kWaist, nullptr);
    double gh = girth_at(Torso::kHip, nullptr);
    double gc = girth_at(Torso::kChest, &depth);
    // The neck is measured as its narrowest section, as landmarks.cpp does.
    double gn = std::numeric_limits<double>::infinity();
    {
      const double sy = L.joints["shoulder.left"].y(), hy = L.joints["head"].y();
      const double lo = L.neck_y - 0.3 * (L.neck_y - sy), hi = L.neck_y + 0.4 * (hy - L.neck_y);
      for (int q = 0; q <= 12; ++q)
        gn = std::min(gn, slice_girth(sh, lo + (hi - lo) * q / 12.0,
                                      Eigen::Vector2d(0, L.joints["neck"].z()), 0.12, 0.12, nullptr));
    }
    double ew = params.waist_girth / gw, eh = params.hip_girth / gh, ec = params.chest_girth / gc,
           ed = params.chest_depth / depth, en = params.neck_girth / gn;
    double worst = std::max({std::abs(ew - 1), std::abs(eh - 1), std::abs(ec - 1),
                             std::abs(ed - 1), std::abs(en - 1)});
    if (worst < 0.002) break;
    scale_w *= ew;
    scale_h *= eh;
    scale_c *= ec;
    scale_d *= ed;
    scale_n *= en;
  }

  // Mesh the calibrated shape.
  Vec3 lo(-1e9, 0, -1e9), hi(1e9, 0, 1e9);
  lo = Vec3(1e9, 1e9, 1e9);
  hi = -lo;
  for (const auto& [n, p] : L.joints) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  lo = lo.array() - 0.25;
  hi = hi.array() + 0.25;
  lo.y() = -0.02;
  hi.y() = params.height + 0.02;
  // Symmetric grid in x, so left and right mesh alike.
  double half_x = std::max(-lo.x(), hi.x());
  const double h = params.resolution;
  half_x = std::ceil(half_x / h) * h;
  lo.x() = -half_x;
  hi.x() = half_x;
  MannequinBuild out;
  out.mesh = mesh_shape(sh, lo, hi, h);
  project_to_surface(sh, &out.mesh);
  relax(sh, &out.mesh, 2);
  out.joints = L.joints;
  out.resolved = L.p;
  out.resolved.waist_girth = params.waist_girth;
  out.resolved.hip_girth = params.hip_girth;
  out.resolved.chest_girth = params.chest_girth;
  out.resolved.chest_depth = params.chest_depth;
  out.resolved.neck_girth = params.neck_girth;
  out.calibration_rounds = rounds;
  return out;
}

}  // namespace drape::runtime
