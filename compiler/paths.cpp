#include "compiler/paths.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace drape::compiler::paths {

std::vector<Vec3> onto_ring(const Landmark& ring, const std::vector<Vec3>& points, double out, double layer_gap,
                            bool folded_up, double max_length, const std::vector<Vec3>& around,
                            std::vector<int>* ranks) {
  const size_t n = points.size();
  std::vector<Vec3> dir(n);
  std::vector<double> bearing(n), radius(n);
  for (size_t k = 0; k < n; ++k) {
    Vec3 d = points[k] - ring.ring_center;
    d.y() = 0;
    radius[k] = d.norm();
    if (radius[k] < 1e-9) d = Vec3::UnitZ();
    dir[k] = d.normalized();
    bearing[k] = std::atan2(dir[k].x(), dir[k].z());
  }
  // Whole turns wound so far, along the points' order.
  std::vector<int> layer(n, 0);
  std::vector<double> turned(n, 0.0);  // bearing, unwrapped along the points
  double unwrapped = 0;
  for (size_t k = 1; k < n; ++k) {
    unwrapped += std::remainder(bearing[k] - bearing[k - 1], 2 * std::numbers::pi);
    turned[k] = unwrapped;
    layer[k] = static_cast<int>(std::floor(std::abs(unwrapped) / (2 * std::numbers::pi) + 1e-6));
  }
  const int layers = n ? *std::max_element(layer.begin(), layer.end()) + 1 : 0;
  std::vector<double> mean_r(static_cast<size_t>(layers), 0.0);
  std::vector<int> count(static_cast<size_t>(layers), 0);
  for (size_t k = 0; k < n; ++k) {
    mean_r[static_cast<size_t>(layer[k])] += radius[k];
    ++count[static_cast<size_t>(layer[k])];
  }
  for (int l = 0; l < layers; ++l) mean_r[static_cast<size_t>(l)] /= std::max(count[static_cast<size_t>(l)], 1);
  // A layer's rank: how many layers lie inside it now.
  std::vector<int> rank(static_cast<size_t>(layers), 0);
  for (int l = 0; l < layers; ++l)
    for (int m = 0; m < layers; ++m)
      if (folded_up ? mean_r[static_cast<size_t>(m)] > mean_r[static_cast<size_t>(l)]
                    : mean_r[static_cast<size_t>(m)] < mean_r[static_cast<size_t>(l)])
        ++rank[static_cast<size_t>(l)];
  const double rx = std::max(ring.ring_radius_x, 1e-3), rz = std::max(ring.ring_radius_z, 1e-3);
  // How far the cloth already round the ring stands out at each bearing, in
  // 10-degree sectors: the most any of its points stands beyond the ring's
  // ellipse in that sector or the two beside it.
  constexpr int kSectors = 36;
  std::array<double, kSectors> stands_off{};
  auto sector_of = [&](double a) {
    const double turn = a / (2 * std::numbers::pi) + 0.5;  // atan2 range to [0, 1]
    return std::clamp(static_cast<int>(std::floor((turn - std::floor(turn)) * kSectors)), 0, kSectors - 1);
  };
  auto ellipse_radius = [&](const Vec3& d) {
    return 1.0 / std::sqrt((d.x() / rx) * (d.x() / rx) + (d.z() / rz) * (d.z() / rz));
  };
  {
    std::array<double, kSectors> own{};
    for (const Vec3& q : around) {
      Vec3 d = q - ring.ring_center;
      d.y() = 0;
      const double r = d.norm();
      if (!(r > 1e-9)) continue;
      d /= r;
      const int s = sector_of(std::atan2(d.x(), d.z()));
      own[static_cast<size_t>(s)] = std::max(own[static_cast<size_t>(s)], r - ellipse_radius(d));
    }
    for (int s = 0; s < kSectors; ++s)
      stands_off[static_cast<size_t>(s)] =
          std::max({own[static_cast<size_t>(s)], own[static_cast<size_t>((s + 1) % kSectors)],
                    own[static_cast<size_t>((s + kSectors - 1) % kSectors)]});
  }
  double mean_turned = 0;
  for (double a : turned) mean_turned += a;
  if (n) mean_turned /= static_cast<double>(n);
  // The points at their bearings, drawn `squeeze` times closer together
  // about their middle one.
  auto place = [&](double squeeze) {
    std::vector<Vec3> to;
    to.reserve(n);
    for (size_t k = 0; k < n; ++k) {
      const double a = bearing[0] + mean_turned + squeeze * (turned[k] - mean_turned);
      const Vec3 d(std::sin(a), 0.0, std::cos(a));
      const double r = ellipse_radius(d) + stands_off[static_cast<size_t>(sector_of(a))];
      to.push_back(ring.ring_center + d * (r + out + layer_gap * rank[static_cast<size_t>(layer[k])]));
    }
    return to;
  };
  if (ranks) {
    ranks->resize(n);
    for (size_t k = 0; k < n; ++k) (*ranks)[k] = rank[static_cast<size_t>(layer[k])];
  }
  std::vector<Vec3> to = place(1.0);
  if (max_length > 0.0) {
    // An edge as long as the ring round it cannot lie round the outside of
    // it: its points are drawn together until it fits.
    double squeeze = 1.0;
    for (int it = 0; it < 8 && length(to) > max_length; ++it) {
      squeeze *= std::max(0.1, max_length / length(to));
      to = place(squeeze);
    }
  }
  return to;
}

std::vector<double> under_another_turn(const Landmark& ring, const std::vector<Vec3>& points, double ramp) {
  const size_t n = points.size();
  std::vector<double> bearing(n), radius(n), turned(n, 0.0), along(n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    Vec3 d = points[k] - ring.ring_center;
    d.y() = 0;
    radius[k] = d.norm();
    bearing[k] = std::atan2(d.x(), d.z());
    if (k > 0) {
      turned[k] = turned[k - 1] + std::remainder(bearing[k] - bearing[k - 1], 2 * std::numbers::pi);
      along[k] = along[k - 1] + (points[k] - points[k - 1]).norm();
    }
  }
  const double sector = 15.0 * std::numbers::pi / 180.0;
  std::vector<char> under(n, 0);
  for (size_t k = 0; k < n; ++k)
    for (size_t j = 0; j < n && !under[k]; ++j)
      under[k] = std::abs(turned[j] - turned[k]) > std::numbers::pi &&
                 std::abs(std::remainder(bearing[j] - bearing[k], 2 * std::numbers::pi)) < sector &&
                 radius[j] > radius[k];
  std::vector<double> weight(n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < n; ++j)
      if (under[j]) nearest = std::min(nearest, std::abs(along[j] - along[k]));
    weight[k] = ramp > 0.0 ? std::clamp(1.0 - nearest / ramp, 0.0, 1.0) : (nearest == 0.0 ? 1.0 : 0.0);
  }
  return weight;
}

double length(const std::vector<Vec3>& points) {
  double l = 0;
  for (size_t i = 1; i < points.size(); ++i) l += (points[i] - points[i - 1]).norm();
  return l;
}

namespace {

// Pushes every point out to at least `clearance` from the body, a few times
// with smoothing in between so the path stays smooth.
void push_out(const BodyInfo& body, std::vector<Vec3>& pts, double clearance, bool keep_ends) {
  for (int iter = 0; iter < 6; ++iter) {
    bool moved = false;
    for (size_t i = keep_ends ? 1 : 0; i + (keep_ends ? 1 : 0) < pts.size(); ++i) {
      Vec3 n;
      double d = body.signed_distance(pts[i], &n);
      if (d < clearance) {
        pts[i] += n * (clearance - d);
        moved = true;
      }
    }
    if (!moved) break;
    std::vector<Vec3> smooth = pts;
    for (size_t i = 1; i + 1 < pts.size(); ++i) smooth[i] = 0.25 * pts[i - 1] + 0.5 * pts[i] + 0.25 * pts[i + 1];
    pts = smooth;
  }
  // A last pass without smoothing guarantees the clearance.
  for (size_t i = keep_ends ? 1 : 0; i + (keep_ends ? 1 : 0) < pts.size(); ++i) {
    Vec3 n;
    double d = body.signed_distance(pts[i], &n);
    if (d < clearance) pts[i] += n * (clearance - d);
  }
}

// Keeps every k-th point so a schedule stays readable; always keeps the last.
std::vector<Vec3> thin(const std::vector<Vec3>& pts, double min_spacing) {
  std::vector<Vec3> out;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (out.empty() || i + 1 == pts.size() || (pts[i] - out.back()).norm() >= min_spacing) out.push_back(pts[i]);
  }
  return out;
}

}  // namespace

std::vector<Vec3> straight(const BodyInfo& body, const Vec3& from, const Vec3& to, double clearance) {
  constexpr int kSamples = 24;
  std::vector<Vec3> pts;
  for (int i = 0; i <= kSamples; ++i) pts.push_back(from + (to - from) * (static_cast<double>(i) / kSamples));
  bool blocked = false;
  for (size_t i = 1; i + 1 < pts.size(); ++i) blocked |= body.signed_distance(pts[i], nullptr) < clearance;
  if (!blocked) return {to};
  push_out(body, pts, clearance, true);
  pts.erase(pts.begin());  // the track starts at the nodes' own position
  return thin(pts, 0.05);
}

std::vector<Vec3> along_chain(const Landmark& chain, double clearance, const Vec3& side) {
  std::vector<Vec3> pts;
  const auto& c = chain.chain;
  for (size_t i = c.size(); i-- > 0;) {
    double r = i < chain.chain_radius.size() ? chain.chain_radius[i] : 0.05;
    // Offset across the limb, on the `side` of it: the part of `side`
    // perpendicular to the limb's direction at this joint.
    Vec3 t = c[std::min(i + 1, c.size() - 1)] - c[i > 0 ? i - 1 : 0];
    Vec3 off = side;
    if (t.norm() > 1e-9) {
      t.normalize();
      off = side - side.dot(t) * t;
    }
    if (off.norm() < 1e-6) off = side;
    pts.push_back(c[i] + off.normalized() * (r + clearance));
  }
  return pts;
}

std::vector<Vec3> wrap(const Landmark& ring, const Vec3& from, double turns, bool anticlockwise, double clearance,
                       double layer_step) {
  const Vec3 c = ring.ring_center;
  double a0 = std::atan2(from.x() - c.x(), from.z() - c.z());  // angle from the front (+z) towards left (+x)
  double total = turns * 2 * std::numbers::pi;
  int steps = std::max(2, static_cast<int>(std::ceil(total / (std::numbers::pi / 12))));
  std::vector<Vec3> pts;
  for (int i = 1; i <= steps; ++i) {
    double f = static_cast<double>(i) / steps;
    // Seen from above (+y down onto the x-z plane), anticlockwise runs front -> left (+x)?
    // With x right-handed to z, increasing atan2(x, z) goes from +z towards +x: the wearer's left.
    double a = a0 + (anticlockwise ? 1 : -1) * f * total;
    double grow = clearance + layer_step * f * turns;
    double rx = ring.ring_radius_x + grow, rz = ring.ring_radius_z + grow;
    pts.emplace_back(c.x() + rx * std::sin(a), c.y(), c.z() + rz * std::cos(a));
  }
  return pts;
}

double winding_turns(const std::vector<Vec3>& points, const Vec3& center) {
  double total = 0;
  for (size_t i = 1; i < points.size(); ++i) {
    double a0 = std::atan2(points[i - 1].x() - center.x(), points[i - 1].z() - center.z());
    double a1 = std::atan2(points[i].x() - center.x(), points[i].z() - center.z());
    double d = a1 - a0;
    while (d > std::numbers::pi) d -= 2 * std::numbers::pi;
    while (d < -std::numbers::pi) d += 2 * std::numbers::pi;
    total += d;
  }
  return total / (2 * std::numbers::pi);
}

std::vector<Vec3> between_legs(const BodyInfo& body, const Vec3& from, const Vec3& crotch, const Vec3& to,
                               double clearance) {
  // Front of the crotch, under it, behind it, then up to the target.
  Vec3 front(crotch.x(), crotch.y() - 0.05, std::max(from.z(), crotch.z() + 0.15));
  Vec3 under(crotch.x(), crotch.y() - 0.10, crotch.z());
  Vec3 back(crotch.x(), crotch.y() - 0.05, std::min(to.z(), crotch.z() - 0.15));
  std::vector<Vec3> pts{front, under, back, Vec3(to.x(), (back.y() + to.y()) / 2, back.z()), to};
  // Refine and keep clear of the thighs and buttocks, but keep the points between the legs.
  std::vector<Vec3> dense;
  dense.push_back(from);
  for (const auto& p : pts) {
    Vec3 a = dense.back();
    for (int i = 1; i <= 6; ++i) dense.push_back(a + (p - a) * (i / 6.0));
  }
  for (auto& p : dense) {
    Vec3 n;
    double d = body.signed_distance(p, &n);
    if (d < clearance) p += n * (clearance - d);
  }
  dense.erase(dense.begin());
  dense.back() = to;
  return thin(dense, 0.05);
}

ThrowPath throw_over(const BodyInfo& body, const Vec3& from, const Landmark& over, double clearance) {
  const Vec3 top = over.point + over.normal.normalized() * clearance;
  // Which way it crosses: over a shoulder the cloth goes from back to front
  // (or front to back), across the line from the body's axis out to the
  // landmark; it continues away from where it came from.
  Vec3 radial(over.point.x(), 0, over.point.z());
  Vec3 horiz;
  if (radial.norm() > 0.05) {
    radial.normalize();
    horiz = Vec3::UnitY().cross(radial);
    Vec3 towards = top - from;
    towards.y() = 0;
    if (horiz.dot(towards) < 0) horiz = -horiz;
  } else {
    horiz = top - from;
    horiz.y() = 0;
    if (horiz.norm() < 1e-6) horiz = Vec3(0, 0, 1);
    horiz.normalize();
  }
  Vec3 lift_up = top + Vec3(0, clearance, 0);
  Vec3 before = top - horiz * 0.15 + Vec3(0, clearance * 0.5, 0);
  Vec3 after = top + horiz * 0.15 + Vec3(0, clearance * 0.5, 0);
  Vec3 land = top + horiz * 0.25 - Vec3(0, 0.25, 0);
  ThrowPath t;
  std::vector<Vec3> pts{before, lift_up, after, land};
  for (auto& p : pts) {
    Vec3 n;
    double d = body.signed_distance(p, &n);
    if (d < clearance) p += n * (clearance - d);
  }
  t.points = pts;
  std::vector<Vec3> with_start{from};
  with_start.insert(with_start.end(), pts.begin(), pts.begin() + 3);
  double to_after = length(with_start);
  std::vector<Vec3> all{from};
  all.insert(all.end(), pts.begin(), pts.end());
  double total = length(all);
  t.pass_fraction = total > 0 ? to_after / total : 0.5;
  return t;
}

}  // namespace drape::compiler::paths
