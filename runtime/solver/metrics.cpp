#include "runtime/solver/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include <Eigen/Geometry>

namespace drape::runtime {

using Vec3 = Eigen::Vector3d;

StrainStats edge_strain_stats(const std::vector<Eigen::Vector2d>& rest_uv, const std::vector<Vec3>& positions,
                              const std::vector<std::array<int, 3>>& triangles) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(triangles.size() * 3);
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  StrainStats s;
  s.max = -1.0;
  double sum = 0.0;
  int n = 0;
  for (const auto& [a, b] : edges) {
    const double rest = (rest_uv[static_cast<size_t>(a)] - rest_uv[static_cast<size_t>(b)]).norm();
    if (rest <= 0.0) continue;
    const double strain = (positions[static_cast<size_t>(a)] - positions[static_cast<size_t>(b)]).norm() / rest - 1.0;
    if (strain > s.max) {
      s.max = strain;
      s.worst_a = a;
      s.worst_b = b;
    }
    sum += std::abs(strain);
    ++n;
  }
  if (n == 0) return {};
  s.mean = sum / n;
  return s;
}

// Segment pq crosses triangle abc (touching its boundary counts), for a
// segment that passes through the triangle's plane. Both ends within 1e-9 of
// the triangle's size of that plane are a segment lying in it, which is not
// counted: cloth lying flat is not cloth passing through itself. Without
// that, a sheet sagging by nanometres (a flat sheet a moment after it is let
// go) had pairs of triangles a centimetre apart counted as crossing: with
// all six points in one plane within rounding, the orientation of the
// segment's line against each edge was zero, and three zeros read as "inside".
//
// The test is on distances, not on signs of volumes with one tolerance:
// the ends' signed distances to the plane say where the segment meets it,
// and that point is inside the triangle when it is on the inner side of
// each edge (within the same 1e-9 of the triangle's size).
bool segment_crosses_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n_raw = (b - a).cross(c - a);
  const double n_len = n_raw.norm();
  const double size = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  if (!(n_len > 1e-12 * size * size)) return false;  // a degenerate (or not finite) triangle
  const Vec3 n = n_raw / n_len;
  const double eps = 1e-9 * size;
  const double dp = (p - a).dot(n), dq = (q - a).dot(n);
  if (std::abs(dp) <= eps && std::abs(dq) <= eps) return false;  // in the plane
  if ((dp > eps && dq > eps) || (dp < -eps && dq < -eps)) return false;  // one side
  if (dp == dq) return false;
  const Vec3 meet = p + (dp / (dp - dq)) * (q - p);
  // Distance of the meeting point inside each edge (positive: inside).
  const double in_ab = n.cross(b - a).normalized().dot(meet - a);
  const double in_bc = n.cross(c - b).normalized().dot(meet - b);
  const double in_ca = n.cross(a - c).normalized().dot(meet - c);
  return in_ab >= -eps && in_bc >= -eps && in_ca >= -eps;
}

bool triangles_intersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1,
                         const Vec3& b2) {
  return segment_crosses_triangle(a0, a1, b0, b1, b2) || segment_crosses_triangle(a1, a2, b0, b1, b2) ||
         segment_crosses_triangle(a2, a0, b0, b1, b2) || segment_crosses_triangle(b0, b1, a0, a1, a2) ||
         segment_crosses_triangle(b1, b2, a0, a1, a2) || segment_crosses_triangle(b2, b0, a0, a1, a2);
}

int count_self_intersections(const std::vector<Vec3>& positions, const std::vector<std::array<int, 3>>& triangles) {
  return static_cast<int>(self_intersecting_pairs(positions, triangles).size());
}

std::vector<std::pair<int, int>> self_intersecting_pairs(const std::vector<Vec3>& positions,
                                                         const std::vector<std::array<int, 3>>& triangles) {
  std::vector<std::pair<int, int>> pairs;
  const int nt = static_cast<int>(triangles.size());
  if (nt < 2) return pairs;
  std::vector<Vec3> lo(static_cast<size_t>(nt)), hi(static_cast<size_t>(nt));
  double extent = 0.0;
  for (int t = 0; t < nt; ++t) {
    const auto& tri = triangles[static_cast<size_t>(t)];
    const Vec3& a = positions[static_cast<size_t>(tri[0])];
    const Vec3& b = positions[static_cast<size_t>(tri[1])];
    const Vec3& c = positions[static_cast<size_t>(tri[2])];
    lo[static_cast<size_t>(t)] = a.cwiseMin(b).cwiseMin(c);
    hi[static_cast<size_t>(t)] = a.cwiseMax(b).cwiseMax(c);
    const double ext = (hi[static_cast<size_t>(t)] - lo[static_cast<size_t>(t)]).maxCoeff();
    if (std::isfinite(ext)) extent += ext;
  }
  const double cell = std::max(extent / nt, 1e-9);
  size_t table = 1;
  while (table < static_cast<size_t>(2 * nt)) table <<= 1;
  const auto mask = static_cast<std::uint32_t>(table - 1);
  // Non-finite boxes visit no bucket; boxes wider than the table visit each once.
  auto cells = [&](int t, auto&& fn) {
    const Vec3 l = lo[static_cast<size_t>(t)] / cell, h = hi[static_cast<size_t>(t)] / cell;
    if (!l.allFinite() || !h.allFinite()) return;
    if (((h - l).array() + 2.0).prod() > static_cast<double>(table)) {
      for (std::uint32_t b = 0; b <= mask; ++b) fn(b);
      return;
    }
    for (int ix = static_cast<int>(std::floor(l.x())); ix <= static_cast<int>(std::floor(h.x())); ++ix)
      for (int iy = static_cast<int>(std::floor(l.y())); iy <= static_cast<int>(std::floor(h.y())); ++iy)
        for (int iz = static_cast<int>(std::floor(l.z())); iz <= static_cast<int>(std::floor(h.z())); ++iz)
          fn(((static_cast<std::uint32_t>(ix) * 73856093u) ^ (static_cast<std::uint32_t>(iy) * 19349663u) ^
              (static_cast<std::uint32_t>(iz) * 83492791u)) &
             mask);
  };
  std::vector<int> offsets(table + 1, 0);
  for (int t = 0; t < nt; ++t) cells(t, [&](std::uint32_t h) { ++offsets[h + 1]; });
  for (size_t h = 0; h < table; ++h) offsets[h + 1] += offsets[h];
  std::vector<int> entries(static_cast<size_t>(offsets[table]));
  std::vector<int> cursor(offsets.begin(), offsets.end() - 1);
  for (int t = 0; t < nt; ++t) cells(t, [&](std::uint32_t h) { entries[static_cast<size_t>(cursor[h]++)] = t; });

  std::vector<int> found;
  for (int t = 0; t < nt; ++t) {
    found.clear();
    const auto& ta = triangles[static_cast<size_t>(t)];
    cells(t, [&](std::uint32_t h) {
      for (int k = offsets[h]; k < offsets[h + 1]; ++k) {
        const int u = entries[static_cast<size_t>(k)];
        if (u <= t) continue;
        if ((lo[static_cast<size_t>(t)].array() > hi[static_cast<size_t>(u)].array()).any() ||
            (hi[static_cast<size_t>(t)].array() < lo[static_cast<size_t>(u)].array()).any())
          continue;
        const auto& tb = triangles[static_cast<size_t>(u)];
        bool shares = false;
        for (int i : ta)
          for (int j : tb) shares = shares || i == j;
        if (!shares) found.push_back(u);
      }
    });
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    for (int u : found) {
      const auto& tb = triangles[static_cast<size_t>(u)];
      if (triangles_intersect(positions[static_cast<size_t>(ta[0])], positions[static_cast<size_t>(ta[1])],
                              positions[static_cast<size_t>(ta[2])], positions[static_cast<size_t>(tb[0])],
                              positions[static_cast<size_t>(tb[1])], positions[static_cast<size_t>(tb[2])]))
        pairs.emplace_back(t, u);
    }
  }
  return pairs;
}

std::vector<double> lumped_masses(const std::vector<Eigen::Vector2d>& rest_uv,
                                  const std::vector<std::array<int, 3>>& triangles, double density) {
  std::vector<double> m(rest_uv.size(), 0.0);
  for (const auto& t : triangles) {
    const Eigen::Vector2d d1 = rest_uv[static_cast<size_t>(t[1])] - rest_uv[static_cast<size_t>(t[0])];
    const Eigen::Vector2d d2 = rest_uv[static_cast<size_t>(t[2])] - rest_uv[static_cast<size_t>(t[0])];
    const double area = 0.5 * std::abs(d1.x() * d2.y() - d2.x() * d1.y());
    for (int i : t) m[static_cast<size_t>(i)] += density * area / 3.0;
  }
  return m;
}

double kinetic_energy(const std::vector<double>& masses, const std::vector<Vec3>& velocities) {
  double e = 0.0;
  const size_t n = std::min(masses.size(), velocities.size());
  for (size_t i = 0; i < n; ++i) e += 0.5 * masses[i] * velocities[i].squaredNorm();
  return e;
}

PenetrationStats penetration_stats(const std::vector<Vec3>& positions, const Collider& collider, double tolerance) {
  PenetrationStats s;
  for (const Vec3& p : positions) {
    Vec3 n;
    const double d = collider.distance(p, &n);
    if (d < 0.0) s.max_depth = std::max(s.max_depth, -d);
    if (d < -tolerance) ++s.count;
  }
  return s;
}

}  // namespace drape::runtime
