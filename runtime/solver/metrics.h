// Measurements of a cloth state for the end-of-run report and the tests.
// Pure functions of their arguments; none needs a solver.
#pragma once
#include <array>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "runtime/solver/collider.h"

namespace drape::runtime {

struct StrainStats {
  double max = 0.0;   // largest edge strain |x_a − x_b| / |uv_a − uv_b| − 1 (stretch positive)
  double mean = 0.0;  // mean of |strain| over the unique edges
  int worst_a = -1, worst_b = -1;  // the most stretched edge's vertices (-1: none)
};

// Edge strain of the mesh against its flat pattern (rest_uv, metres).
// Edges with zero rest length are skipped.
StrainStats edge_strain_stats(const std::vector<Eigen::Vector2d>& rest_uv,
                              const std::vector<Eigen::Vector3d>& positions,
                              const std::vector<std::array<int, 3>>& triangles);

// Number of pairs of triangles that share no vertex and intersect, by an
// exact segment–triangle crossing test on their edges (orientation signs;
// two non-coplanar triangles intersect iff an edge of one crosses the
// other). Coplanar touching pairs are not counted. A uniform grid over the
// triangles' boxes finds the candidates.
int count_self_intersections(const std::vector<Eigen::Vector3d>& positions,
                             const std::vector<std::array<int, 3>>& triangles);
// The intersecting pairs themselves (triangle indices, first < second).
std::vector<std::pair<int, int>> self_intersecting_pairs(const std::vector<Eigen::Vector3d>& positions,
                                                         const std::vector<std::array<int, 3>>& triangles);

// Whether segment pq passes through triangle abc (the test above: touching
// its boundary counts, lying in its plane does not).
bool segment_crosses_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Whether triangles (a0, a1, a2) and (b0, b1, b2) intersect (the test above).
bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& a2,
                         const Eigen::Vector3d& b0, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2);

// Lumped vertex masses (kg): each triangle's pattern area × density, a third
// to each corner. The solver uses the same masses.
std::vector<double> lumped_masses(const std::vector<Eigen::Vector2d>& rest_uv,
                                  const std::vector<std::array<int, 3>>& triangles, double density);

// ½ Σ m_i |v_i|² (J), summed in index order.
double kinetic_energy(const std::vector<double>& masses, const std::vector<Eigen::Vector3d>& velocities);

struct PenetrationStats {
  int count = 0;           // vertices deeper inside than `tolerance`
  double max_depth = 0.0;  // m, deepest vertex (0 if none inside)
};

// How far cloth vertices are inside a collider (signed distance < 0).
PenetrationStats penetration_stats(const std::vector<Eigen::Vector3d>& positions, const Collider& collider,
                                   double tolerance);

}  // namespace drape::runtime
