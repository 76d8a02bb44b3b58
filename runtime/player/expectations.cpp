#include "runtime/player/expectations.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

namespace drape::runtime {

namespace {

// Möller–Trumbore: does the ray o + t d (t in (0, max_t)) hit the triangle?
bool ray_hits(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t, const Eigen::Vector3d& a,
              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  Eigen::Vector3d e1 = b - a, e2 = c - a;
  Eigen::Vector3d p = d.cross(e2);
  double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return false;
  double inv = 1 / det;
  Eigen::Vector3d s = o - a;
  double u = s.dot(p) * inv;
  if (u < 0 || u > 1) return false;
  Eigen::Vector3d q = s.cross(e1);
  double v = d.dot(q) * inv;
  if (v < 0 || u + v > 1) return false;
  double t = e2.dot(q) * inv;
  return t > 0 && t < max_t;
}

}  // namespace

std::string bearing_words(double deg) {
  static const char* const kWords[] = {"front", "front left", "left", "back left",
                                       "back",  "back right", "right", "front right"};
  const double turned = std::fmod(std::fmod(deg, 360.0) + 360.0 + 22.5, 360.0);
  return kWords[std::min(7, static_cast<int>(turned / 45.0))];
}

int min_layers_around(const sched::Expectation& e, const std::vector<Eigen::Vector3d>& positions,
                      const std::vector<std::array<int, 3>>& triangles, double step_deg, double* fewest_at_deg) {
  const Eigen::Vector3d c = e.target.ring_center;
  // The waistband: heights from the ring's down to kWrapsBand under it.
  // (Counted at the ring's height alone, a band placed with its top edge
  // there was counted as bare wherever that edge had sagged a millimetre.)
  std::vector<double> heights;
  for (int k = 0; k < kWrapsHeights; ++k) heights.push_back(c.y() - kWrapsBand * k / (kWrapsHeights - 1));
  // Triangles that straddle each height.
  std::vector<std::vector<const std::array<int, 3>*>> near(heights.size());
  for (const auto& t : triangles) {
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (int i : t) {
      lo = std::min(lo, positions[static_cast<size_t>(i)].y());
      hi = std::max(hi, positions[static_cast<size_t>(i)].y());
    }
    for (size_t h = 0; h < heights.size(); ++h)
      if (lo <= heights[h] && hi >= heights[h]) near[h].push_back(&t);
  }
  int fewest = std::numeric_limits<int>::max();
  for (double deg = 0; deg < 360 - 1e-9; deg += step_deg) {
    double a = deg * std::numbers::pi / 180;
    Eigen::Vector3d d(std::sin(a), 0, std::cos(a));
    // Count crossings beyond the ring (the cloth lies outside the body), at
    // the height in the band where this bearing has most.
    int most = 0;
    for (size_t h = 0; h < heights.size(); ++h) {
      const Eigen::Vector3d o(c.x(), heights[h], c.z());
      int hits = 0;
      for (const auto* t : near[h]) {
        if (ray_hits(o, d, 2.0, positions[static_cast<size_t>((*t)[0])], positions[static_cast<size_t>((*t)[1])],
                     positions[static_cast<size_t>((*t)[2])]))
          ++hits;
      }
      most = std::max(most, hits);
    }
    if (most < fewest) {
      fewest = most;
      if (fewest_at_deg) *fewest_at_deg = deg;
    }
  }
  return fewest == std::numeric_limits<int>::max() ? 0 : fewest;
}

ExpectationResult evaluate_expectation(const sched::Expectation& e, const std::vector<Eigen::Vector3d>& positions,
                                       const std::vector<std::array<int, 3>>& triangles, const Collider& body) {
  (void)body;
  ExpectationResult r;
  r.text = e.text;
  r.source = e.source;
  using K = sched::Expectation::Kind;
  auto subject = [&](auto&& fn) {
    if (e.subject_nodes.empty())
      for (const auto& p : positions) fn(p);
    else
      for (int n : e.subject_nodes) fn(positions[static_cast<size_t>(n)]);
  };
  switch (e.kind) {
    case K::Covers:
    case K::Bare: {
      // Covered: cloth lies on the landmark (within kCoverRadius), or hangs
      // over it (a skirt over a knee): straight out from it along its
      // normal, cloth is met within kCoverReach.
      double nearest = std::numeric_limits<double>::max();
      subject([&](const Eigen::Vector3d& p) { nearest = std::min(nearest, (p - e.target.point).norm()); });
      double over = std::numeric_limits<double>::max();
      if (e.target.normal.norm() > 0) {
        const Eigen::Vector3d d = e.target.normal.normalized();
        std::vector<char> in_subject;
        if (!e.subject_nodes.empty()) {
          in_subject.assign(positions.size(), 0);
          for (int n : e.subject_nodes) in_subject[static_cast<size_t>(n)] = 1;
        }
        for (const auto& t : triangles) {
          if (!in_subject.empty() &&
              !(in_subject[static_cast<size_t>(t[0])] && in_subject[static_cast<size_t>(t[1])] && in_subject[static_cast<size_t>(t[2])]))
            continue;
          const Eigen::Vector3d& a = positions[static_cast<size_t>(t[0])];
          if ((a - e.target.point).norm() > kCoverReach + 1.0) continue;
          if (ray_hits(e.target.point, d, kCoverReach, a, positions[static_cast<size_t>(t[1])], positions[static_cast<size_t>(t[2])])) {
            const Eigen::Vector3d ctr = (a + positions[static_cast<size_t>(t[1])] + positions[static_cast<size_t>(t[2])]) / 3;
            over = std::min(over, (ctr - e.target.point).dot(d));
          }
        }
      }
      const bool covered = nearest <= kCoverRadius || over <= kCoverReach;
      r.passed = e.kind == K::Covers ? covered : !covered;
      if (over <= kCoverReach)
        r.detail = fmt::format("cloth hangs over {}, {:.1f} cm out from it (cloth within {:.0f} cm straight out covers it)",
                               e.landmark, over * 100, kCoverReach * 100);
      else
        r.detail = fmt::format("nearest cloth is {:.1f} cm from {} ({} within {:.0f} cm), and none hangs over it",
                               nearest * 100, e.landmark, e.kind == K::Covers ? "needs to be" : "must not be",
                               kCoverRadius * 100);
      break;
    }
    case K::Wraps: {
      double fewest_at = 0.0;
      int layers = min_layers_around(e, positions, triangles, 10, &fewest_at);
      r.passed = layers >= e.at_least;
      r.detail = fmt::format("at least {} layer{} all round {} (needs {})", layers, layers == 1 ? "" : "s", e.landmark,
                             e.at_least);
      if (!r.passed)
        r.detail += fmt::format(": {} at the {} ({:.0f}° round from the front)", layers, bearing_words(fewest_at),
                                fewest_at);
      break;
    }
    case K::Above:
    case K::Below: {
      double lo = std::numeric_limits<double>::max(), hi = -lo;
      subject([&](const Eigen::Vector3d& p) {
        lo = std::min(lo, p.y());
        hi = std::max(hi, p.y());
      });
      double h = e.target.point.y();
      if (e.kind == K::Above) {
        r.passed = lo >= h - 0.01;
        r.detail = fmt::format("lowest cloth at {:.2f} m, {} at {:.2f} m", lo, e.landmark, h);
      } else {
        r.passed = hi <= h + 0.01;
        r.detail = fmt::format("highest cloth at {:.2f} m, {} at {:.2f} m", hi, e.landmark, h);
      }
      break;
    }
  }
  return r;
}

}  // namespace drape::runtime
