#include "runtime/solver/untangle.h"

#include <algorithm>
#include <numeric>
#include <utility>

#include <Eigen/Geometry>

#include "runtime/solver/metrics.h"

namespace drape::runtime {

using Vec3 = Eigen::Vector3d;

namespace {

struct UnionFind {
  std::vector<int> up;
  explicit UnionFind(int n) : up(static_cast<size_t>(n)) { std::iota(up.begin(), up.end(), 0); }
  int root(int v) {
    while (up[static_cast<size_t>(v)] != v) {
      up[static_cast<size_t>(v)] = up[static_cast<size_t>(up[static_cast<size_t>(v)])];
      v = up[static_cast<size_t>(v)];
    }
    return v;
  }
  void join(int a, int b) {
    a = root(a);
    b = root(b);
    if (a != b) up[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
};

}  // namespace

TangleFinder::TangleFinder(const std::vector<std::array<int, 3>>& triangles, int num_vertices)
    : triangles_(triangles), num_vertices_(num_vertices) {
  std::vector<std::array<int, 4>> slots;  // lower, higher, triangle, corner
  slots.reserve(triangles.size() * 3);
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t][static_cast<size_t>(k)], b = triangles[t][static_cast<size_t>((k + 1) % 3)];
      slots.push_back({std::min(a, b), std::max(a, b), static_cast<int>(t), k});
    }
  std::sort(slots.begin(), slots.end());
  triangle_edges_.assign(triangles.size(), {-1, -1, -1});
  for (size_t i = 0; i < slots.size(); ++i) {
    if (i == 0 || slots[i][0] != slots[i - 1][0] || slots[i][1] != slots[i - 1][1])
      edges_.push_back({slots[i][0], slots[i][1]});
    triangle_edges_[static_cast<size_t>(slots[i][2])][static_cast<size_t>(slots[i][3])] =
        static_cast<int>(edges_.size()) - 1;
  }
  UnionFind pieces(num_vertices);
  for (const auto& e : edges_) pieces.join(e[0], e[1]);
  piece_.resize(static_cast<size_t>(num_vertices));
  for (int v = 0; v < num_vertices; ++v) piece_[static_cast<size_t>(v)] = pieces.root(v);
}

Tangles TangleFinder::find(const std::vector<Vec3>& x, const std::vector<double>& inv_mass) const {
  Tangles out;
  const auto pairs = self_intersecting_pairs(x, triangles_);
  out.crossing_pairs = static_cast<int>(pairs.size());
  if (pairs.empty()) return out;

  // Every edge that passes through a triangle of the pair it belongs to.
  struct Piercing {
    int edge, triangle;
  };
  std::vector<Piercing> piercings;
  std::vector<char> cut(edges_.size(), 0);
  auto pierce = [&](int from, int through) {
    const auto& tri = triangles_[static_cast<size_t>(through)];
    for (int e : triangle_edges_[static_cast<size_t>(from)]) {
      const auto& ed = edges_[static_cast<size_t>(e)];
      if (segment_crosses_triangle(x[static_cast<size_t>(ed[0])], x[static_cast<size_t>(ed[1])],
                                   x[static_cast<size_t>(tri[0])], x[static_cast<size_t>(tri[1])],
                                   x[static_cast<size_t>(tri[2])])) {
        piercings.push_back({e, through});
        cut[static_cast<size_t>(e)] = 1;
      }
    }
  };
  for (const auto& [t1, t2] : pairs) {
    pierce(t1, t2);
    pierce(t2, t1);
  }

  // The parts of the cloth cut along them; the largest part of each piece
  // (the lowest vertex breaks a tie) is where the cloth is as it should be.
  UnionFind parts(num_vertices_);
  for (size_t e = 0; e < edges_.size(); ++e)
    if (!cut[e]) parts.join(edges_[e][0], edges_[e][1]);
  std::vector<int> part(static_cast<size_t>(num_vertices_)), size(static_cast<size_t>(num_vertices_), 0);
  for (int v = 0; v < num_vertices_; ++v) {
    part[static_cast<size_t>(v)] = parts.root(v);
    ++size[static_cast<size_t>(part[static_cast<size_t>(v)])];
  }
  std::vector<int> main_part(static_cast<size_t>(num_vertices_), -1);  // by piece
  for (int v = 0; v < num_vertices_; ++v) {
    if (part[static_cast<size_t>(v)] != v) continue;  // roots only
    int& best = main_part[static_cast<size_t>(piece_[static_cast<size_t>(v)])];
    if (best < 0 || size[static_cast<size_t>(v)] > size[static_cast<size_t>(best)]) best = v;
  }
  // A part with a held vertex in it goes where its hands take it.
  std::vector<char> held_part(static_cast<size_t>(num_vertices_), 0);  // by root
  for (int v = 0; v < num_vertices_ && v < static_cast<int>(inv_mass.size()); ++v)
    if (inv_mass[static_cast<size_t>(v)] <= 0.0) held_part[static_cast<size_t>(part[static_cast<size_t>(v)])] = 1;
  std::vector<int> stray_index(static_cast<size_t>(num_vertices_), -1);  // by root
  out.vertex_part.assign(static_cast<size_t>(num_vertices_), -1);
  for (int v = 0; v < num_vertices_; ++v) {
    const int root = part[static_cast<size_t>(v)];
    if (root == main_part[static_cast<size_t>(piece_[static_cast<size_t>(v)])] || held_part[static_cast<size_t>(root)]) continue;
    if (stray_index[static_cast<size_t>(root)] < 0) stray_index[static_cast<size_t>(root)] = out.stray_parts++;
    out.vertex_part[static_cast<size_t>(v)] = stray_index[static_cast<size_t>(root)];
    ++out.stray_vertices;
  }

  // Each piercing edge from a stray part into a larger one: the way back
  // for its stray end, and the layer it crosses.
  const int nt = static_cast<int>(triangles_.size());
  std::vector<int> crossed(static_cast<size_t>(nt), -1);
  for (const auto& [e, t] : piercings) {
    int in = edges_[static_cast<size_t>(e)][0], on = edges_[static_cast<size_t>(e)][1];
    const int size_in = size[static_cast<size_t>(part[static_cast<size_t>(in)])];
    const int size_on = size[static_cast<size_t>(part[static_cast<size_t>(on)])];
    // An edge that does not join two parts is on a crossing that does not
    // ring anything (two free edges through each other, scissor-like): no
    // part of it is known to be on the wrong side.
    if (part[static_cast<size_t>(in)] == part[static_cast<size_t>(on)] || size_in == size_on) continue;
    if (size_in > size_on) std::swap(in, on);
    const int stray = out.vertex_part[static_cast<size_t>(in)];
    if (stray < 0) continue;
    const auto& tri = triangles_[static_cast<size_t>(t)];
    const Vec3& a = x[static_cast<size_t>(tri[0])];
    const Vec3 n = (x[static_cast<size_t>(tri[1])] - a).cross(x[static_cast<size_t>(tri[2])] - a);
    const double side = (x[static_cast<size_t>(on)] - a).dot(n);
    if (side == 0.0) continue;
    out.way_back.push_back({in, t, side > 0.0 ? 1.0 : -1.0});
    crossed[static_cast<size_t>(t)] = stray;
  }
  if (out.empty()) return out;
  std::sort(out.way_back.begin(), out.way_back.end(), [](const Tangles::WayBack& l, const Tangles::WayBack& r) {
    return l.vertex != r.vertex ? l.vertex < r.vertex : l.triangle < r.triangle;
  });
  out.way_back.erase(std::unique(out.way_back.begin(), out.way_back.end(),
                                 [](const Tangles::WayBack& l, const Tangles::WayBack& r) {
                                   return l.vertex == r.vertex && l.triangle == r.triangle;
                                 }),
                     out.way_back.end());

  // The layer: the crossed triangles, those sharing a corner with one, and
  // their vertices. A triangle of a stray part: one with a corner in it.
  std::vector<int> corner_of_crossed(static_cast<size_t>(num_vertices_), -1);
  for (int t = 0; t < nt; ++t)
    if (crossed[static_cast<size_t>(t)] >= 0)
      for (int v : triangles_[static_cast<size_t>(t)]) corner_of_crossed[static_cast<size_t>(v)] = crossed[static_cast<size_t>(t)];
  out.triangle_layer.assign(static_cast<size_t>(nt), -1);
  out.triangle_part.assign(static_cast<size_t>(nt), -1);
  out.vertex_layer.assign(static_cast<size_t>(num_vertices_), -1);
  for (int t = 0; t < nt; ++t)
    for (int v : triangles_[static_cast<size_t>(t)]) {
      if (corner_of_crossed[static_cast<size_t>(v)] >= 0) out.triangle_layer[static_cast<size_t>(t)] = corner_of_crossed[static_cast<size_t>(v)];
      if (out.vertex_part[static_cast<size_t>(v)] >= 0) out.triangle_part[static_cast<size_t>(t)] = out.vertex_part[static_cast<size_t>(v)];
    }
  for (int t = 0; t < nt; ++t)
    if (out.triangle_layer[static_cast<size_t>(t)] >= 0)
      for (int v : triangles_[static_cast<size_t>(t)]) out.vertex_layer[static_cast<size_t>(v)] = out.triangle_layer[static_cast<size_t>(t)];
  return out;
}

}  // namespace drape::runtime
