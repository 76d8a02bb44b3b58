#include "runtime/solver/self_collision.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_set>

#include "runtime/solver/constraints.h"

namespace drape::runtime {

namespace {

inline std::uint32_t cell_hash(int ix, int iy, int iz) {
  const auto ux = static_cast<std::uint32_t>(ix), uy = static_cast<std::uint32_t>(iy),
             uz = static_cast<std::uint32_t>(iz);
  return (ux * 73856093u) ^ (uy * 19349663u) ^ (uz * 83492791u);
}

inline bool overlaps(const Eigen::Vector3d& alo, const Eigen::Vector3d& ahi, const Eigen::Vector3d& blo,
                     const Eigen::Vector3d& bhi) {
  return (alo.array() <= bhi.array()).all() && (ahi.array() >= blo.array()).all();
}

// Each list sorted and without repeats, laid end to end (CSR).
void to_csr(std::vector<std::vector<int>>& lists, std::vector<int>* offsets, std::vector<int>* flat) {
  offsets->assign(1, 0);
  flat->clear();
  for (auto& list : lists) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    flat->insert(flat->end(), list.begin(), list.end());
    offsets->push_back(static_cast<int>(flat->size()));
  }
}

// The unit vector of v, or zero.
inline Eigen::Vector3d unit_or_zero(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 1e-300 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}

// Boxes of the mean size a single box may span (a 16 x 16 x 16 block), and
// the candidate triangles kept per vertex and edges per feature edge (the
// nearest): they bound the search's cost
// when the cloth is crumpled into a pile or something has gone wrong.
constexpr double kMaxCellsPerBox = 4096.0;
constexpr size_t kMaxPairsPerVertex = 48;
constexpr size_t kMaxPairsPerEdge = 16;
// A repair adds its pairs to one serial group: past this many (or an eighth
// of the pairs listed), the next escape makes a full search instead.
constexpr size_t kMostRepairedPairs = 4096;
// A pair's push moves no vertex further than this many times the overlap it
// undoes (project() says why). 1 and 2 both stopped the toga's flings; with
// 1 the tucked-back dhoti at 5 cm left its waist bare at the front, a
// result that flips with any change there (docs/solver.md).
constexpr double kMostPushPerOverlap = 2.0;
// Patches (SelfCollision::build_patches): how many triangles each is grown
// to, and how far from one axis the normals of a piece of cloth may turn for
// it to count as smooth (below 90°: a piece whose normals all stay within
// θ of one axis is a height field over the plane across it, so two of its
// points within the thickness of each other are within thickness / cos θ
// of each other along the cloth, a fraction of an edge).
constexpr int kTrianglesPerPatch = 24;
// Edges per run of edges with one box (SelfCollision::build).
constexpr int kEdgesPerRun = 8;
constexpr double kSmoothHalfAngle = 80.0 * 3.14159265358979323846 / 180.0;

// Whether either edge passes through a triangle of the other, by the signs
// of volumes: (p, q) crosses (u, v, w) when p and q lie on either side of
// its plane and the line through them passes inside its three edges. A
// filter, not the report's exact test: a touching case may go either way.
bool edges_cross_round(const std::vector<Eigen::Vector3d>& x, const std::vector<std::array<int, 3>>& triangles,
                       const std::vector<std::array<int, 2>>& edges,
                       const std::vector<std::array<int, 2>>& edge_triangles, int e1, int e2) {
  using Vec3 = Eigen::Vector3d;
  auto volume = [](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) { return (b - a).cross(c - a).dot(d - a); };
  for (const auto& [e, f] : {std::pair{e1, e2}, std::pair{e2, e1}}) {
    const Vec3& p = x[static_cast<size_t>(edges[static_cast<size_t>(e)][0])];
    const Vec3& q = x[static_cast<size_t>(edges[static_cast<size_t>(e)][1])];
    for (int t : edge_triangles[static_cast<size_t>(f)]) {
      if (t < 0) continue;
      const auto& tri = triangles[static_cast<size_t>(t)];
      const Vec3& u = x[static_cast<size_t>(tri[0])];
      const Vec3& v = x[static_cast<size_t>(tri[1])];
      const Vec3& w = x[static_cast<size_t>(tri[2])];
      const double vp = volume(u, v, w, p), vq = volume(u, v, w, q);
      if (!((vp > 0.0 && vq < 0.0) || (vp < 0.0 && vq > 0.0))) continue;
      const double s0 = volume(p, q, u, v), s1 = volume(p, q, v, w), s2 = volume(p, q, w, u);
      if ((s0 > 0.0 && s1 > 0.0 && s2 > 0.0) || (s0 < 0.0 && s1 < 0.0 && s2 < 0.0)) return true;
    }
  }
  return false;
}

}  // namespace

// Cuts the cloth into patches of about kTrianglesPerPatch triangles, each
// grown breadth-first across edges from the lowest-numbered triangle not yet
// taken, so a patch is a compact piece of cloth whatever the pattern. Each
// vertex is owned by the patch of the first of its triangles; two patches
// are beside each other when they share a vertex.
void SelfCollision::build_patches(const std::vector<std::array<int, 3>>& triangles, int num_vertices) {
  const int nt = static_cast<int>(triangles.size());
  std::vector<std::array<int, 3>> edges;  // (lower vertex, higher vertex, triangle)
  edges.reserve(3 * static_cast<size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[static_cast<size_t>(t)][static_cast<size_t>(k)];
      const int b = triangles[static_cast<size_t>(t)][static_cast<size_t>((k + 1) % 3)];
      edges.push_back({std::min(a, b), std::max(a, b), t});
    }
  std::sort(edges.begin(), edges.end());
  std::vector<std::vector<int>> across(static_cast<size_t>(nt));
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1]) ++j;
    for (size_t l = i; l < j; ++l)
      for (size_t r = i; r < j; ++r)
        if (l != r) across[static_cast<size_t>(edges[l][2])].push_back(edges[r][2]);
    i = j;
  }
  std::vector<int> patch_of(static_cast<size_t>(nt), -1);
  patch_offsets_.assign(1, 0);
  patch_triangles_.clear();
  std::vector<int> grown;
  for (int seed = 0; seed < nt; ++seed) {
    if (patch_of[static_cast<size_t>(seed)] >= 0) continue;
    const int id = static_cast<int>(patch_offsets_.size()) - 1;
    grown.assign(1, seed);
    patch_of[static_cast<size_t>(seed)] = id;
    for (size_t head = 0; head < grown.size() && grown.size() < kTrianglesPerPatch; ++head)
      for (int u : across[static_cast<size_t>(grown[head])])
        if (patch_of[static_cast<size_t>(u)] < 0 && grown.size() < kTrianglesPerPatch) {
          patch_of[static_cast<size_t>(u)] = id;
          grown.push_back(u);
        }
    patch_triangles_.insert(patch_triangles_.end(), grown.begin(), grown.end());
    patch_offsets_.push_back(static_cast<int>(patch_triangles_.size()));
  }
  const int np = static_cast<int>(patch_offsets_.size()) - 1;
  patches_.assign(static_cast<size_t>(np), Patch{});
  // The edges, each owned by the patch of its lowest-numbered triangle, with
  // their triangles (two inside the cloth; one, and −1, on its boundary; a
  // third or more, where the mesh is not a manifold, left out).
  edges_.clear();
  edge_triangles_.clear();
  std::vector<int> edge_owner;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    int owner = patch_of[static_cast<size_t>(edges[i][2])];
    while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1]) {
      owner = std::min(owner, patch_of[static_cast<size_t>(edges[j][2])]);
      ++j;
    }
    edges_.push_back({edges[i][0], edges[i][1]});
    edge_triangles_.push_back({edges[i][2], j - i > 1 ? edges[i + 1][2] : -1});
    edge_owner.push_back(owner);
    i = j;
  }
  // Numbered patch by patch, so that a patch's edges lie together in memory.
  {
    std::vector<int> order(edges_.size());
    for (size_t e = 0; e < order.size(); ++e) order[e] = static_cast<int>(e);
    std::stable_sort(order.begin(), order.end(),
                     [&](int l, int r) { return edge_owner[static_cast<size_t>(l)] < edge_owner[static_cast<size_t>(r)]; });
    std::vector<std::array<int, 2>> sorted_edges(edges_.size()), sorted_triangles(edges_.size());
    for (size_t k = 0; k < order.size(); ++k) {
      sorted_edges[k] = edges_[static_cast<size_t>(order[k])];
      sorted_triangles[k] = edge_triangles_[static_cast<size_t>(order[k])];
    }
    edges_.swap(sorted_edges);
    edge_triangles_.swap(sorted_triangles);
  }
  edge_feature_.assign(edges_.size(), 0);
  patch_edge_offsets_.assign(static_cast<size_t>(np) + 1, 0);
  for (int owner : edge_owner) ++patch_edge_offsets_[static_cast<size_t>(owner) + 1];
  for (int id = 0; id < np; ++id) patch_edge_offsets_[static_cast<size_t>(id) + 1] += patch_edge_offsets_[static_cast<size_t>(id)];
  vertex_patch_.assign(static_cast<size_t>(num_vertices), -1);
  std::vector<std::vector<int>> patches_at(static_cast<size_t>(num_vertices));
  for (int id = 0; id < np; ++id)
    for (int k = patch_offsets_[static_cast<size_t>(id)]; k < patch_offsets_[static_cast<size_t>(id) + 1]; ++k)
      for (int v : triangles[static_cast<size_t>(patch_triangles_[static_cast<size_t>(k)])]) {
        if (vertex_patch_[static_cast<size_t>(v)] < 0) vertex_patch_[static_cast<size_t>(v)] = id;
        auto& at = patches_at[static_cast<size_t>(v)];
        if (at.empty() || at.back() != id) at.push_back(id);
      }
  std::vector<std::vector<int>> beside(static_cast<size_t>(np));
  for (const auto& at : patches_at)
    for (int a : at)
      for (int b : at)
        if (a != b) beside[static_cast<size_t>(a)].push_back(b);
  to_csr(beside, &adjacent_offsets_, &adjacent_);

  // What a repair (below) looks up: each triangle's patch and place in the
  // entries, each edge's patch, each triangle's edges, each vertex's
  // triangles, each patch's vertices.
  triangle_patch_.assign(static_cast<size_t>(nt), -1);
  triangle_entry_.assign(static_cast<size_t>(nt), -1);
  for (int id = 0; id < np; ++id)
    for (int k = patch_offsets_[static_cast<size_t>(id)]; k < patch_offsets_[static_cast<size_t>(id) + 1]; ++k) {
      triangle_patch_[static_cast<size_t>(patch_triangles_[static_cast<size_t>(k)])] = id;
      triangle_entry_[static_cast<size_t>(patch_triangles_[static_cast<size_t>(k)])] = k;
    }
  edge_patch_.assign(edges_.size(), -1);
  for (int id = 0; id < np; ++id)
    for (int e = patch_edge_offsets_[static_cast<size_t>(id)]; e < patch_edge_offsets_[static_cast<size_t>(id) + 1]; ++e)
      edge_patch_[static_cast<size_t>(e)] = id;
  std::vector<std::vector<int>> triangles_at(static_cast<size_t>(num_vertices)), edges_at(static_cast<size_t>(num_vertices)),
      owned(static_cast<size_t>(np));
  for (int t = 0; t < nt; ++t)
    for (int v : triangles[static_cast<size_t>(t)]) triangles_at[static_cast<size_t>(v)].push_back(t);
  for (int e = 0; e < static_cast<int>(edges_.size()); ++e)
    for (int v : edges_[static_cast<size_t>(e)]) edges_at[static_cast<size_t>(v)].push_back(e);
  for (int v = 0; v < num_vertices; ++v)
    if (vertex_patch_[static_cast<size_t>(v)] >= 0) owned[static_cast<size_t>(vertex_patch_[static_cast<size_t>(v)])].push_back(v);
  triangle_edges_.assign(static_cast<size_t>(nt), {-1, -1, -1});
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[static_cast<size_t>(t)][static_cast<size_t>(k)];
      const int b = triangles[static_cast<size_t>(t)][static_cast<size_t>((k + 1) % 3)];
      for (int e : edges_at[static_cast<size_t>(a)])
        if (edges_[static_cast<size_t>(e)] == std::array<int, 2>{std::min(a, b), std::max(a, b)})
          triangle_edges_[static_cast<size_t>(t)][static_cast<size_t>(k)] = e;
    }
  to_csr(triangles_at, &vertex_triangle_offsets_, &vertex_triangles_);
  to_csr(owned, &patch_vertex_offsets_, &patch_vertices_);
}

void SelfCollision::build(const std::vector<Vec3>& x, const std::vector<Vec3>& x_end,
                          const std::vector<std::array<int, 3>>& triangles, double pad, double thickness,
                          ThreadPool& pool, double path_seconds) {
  ++builds_;
  timed_ = path_seconds > 0.0;
  if (timed_) {
    path_from_ = x;
    path_to_ = x_end;
    path_times_.assign(x.size(), {0.0, path_seconds});
  }
  const int nv = static_cast<int>(x.size());
  const int nt = static_cast<int>(triangles.size());
  vertex_box_.resize(static_cast<size_t>(nv));
  triangle_box_.resize(static_cast<size_t>(nt));
  contacts_.clear();
  if (nt == 0) return;

  // Each vertex's neighbours along the mesh's edges (sorted, CSR), once.
  if (neighbour_offsets_.size() != static_cast<size_t>(nv) + 1) {
    std::vector<std::vector<int>> around(static_cast<size_t>(nv));
    for (const auto& tri : triangles)
      for (int a : tri)
        for (int b : tri)
          if (a != b) around[static_cast<size_t>(a)].push_back(b);
    to_csr(around, &neighbour_offsets_, &neighbours_);
    build_patches(triangles, nv);
  }
  auto neighbours = [&](int a, int b) {
    return std::binary_search(neighbours_.begin() + neighbour_offsets_[static_cast<size_t>(a)],
                              neighbours_.begin() + neighbour_offsets_[static_cast<size_t>(a) + 1], b);
  };

  // Swept, padded boxes of the vertices and of the triangles.
  pool.parallel_for(nv, [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      const Vec3& p = x[static_cast<size_t>(i)];
      const Vec3& q = x_end[static_cast<size_t>(i)];
      vertex_box_[static_cast<size_t>(i)] = {p.cwiseMin(q).array() - pad, p.cwiseMax(q).array() + pad};
    }
  });
  // Each triangle's box, bounding sphere and sizes; the sizes are summed
  // afterwards in triangle order, so the sums do not depend on the thread
  // count.
  triangle_sphere_.resize(static_cast<size_t>(nt));
  triangle_sizes_.resize(static_cast<size_t>(nt));
  triangle_normals_.resize(3 * static_cast<size_t>(nt));
  triangle_turn_.resize(static_cast<size_t>(nt));
  pool.parallel_for(nt, [&](int tb, int te) {
  for (int t = tb; t < te; ++t) {
    const auto& tri = triangles[static_cast<size_t>(t)];
    {
      const Vec3& a0 = x[static_cast<size_t>(tri[0])];
      const Vec3& a1 = x[static_cast<size_t>(tri[1])];
      const Vec3& a2 = x[static_cast<size_t>(tri[2])];
      triangle_sizes_[static_cast<size_t>(t)][1] = (a0.cwiseMax(a1).cwiseMax(a2) - a0.cwiseMin(a1).cwiseMin(a2)).maxCoeff();
      Sphere& sp = triangle_sphere_[static_cast<size_t>(t)];
      sp.centre = (a0 + a1 + a2) / 3.0;
      sp.radius = 0.0;
      sp.motion = Vec3::Zero();
      for (int v : tri) sp.motion += x_end[static_cast<size_t>(v)] - x[static_cast<size_t>(v)];
      sp.motion /= 3.0;
      sp.motion_spread = 0.0;
      for (int v : tri) {
        sp.radius = std::max(sp.radius, (x[static_cast<size_t>(v)] - sp.centre).norm());
        sp.motion_spread = std::max(
            sp.motion_spread, (x_end[static_cast<size_t>(v)] - x[static_cast<size_t>(v)] - sp.motion).norm());
      }
    }
    Box bx = vertex_box_[static_cast<size_t>(tri[0])];
    for (int k = 1; k < 3; ++k) {
      bx.lo = bx.lo.cwiseMin(vertex_box_[static_cast<size_t>(tri[static_cast<size_t>(k)])].lo);
      bx.hi = bx.hi.cwiseMax(vertex_box_[static_cast<size_t>(tri[static_cast<size_t>(k)])].hi);
    }
    triangle_box_[static_cast<size_t>(t)] = bx;
    triangle_sizes_[static_cast<size_t>(t)][0] = (bx.hi - bx.lo).maxCoeff();
    // The normal along the straight paths from x to x_end,
    // n(s) = (e1 + s Δe1) × (e2 + s Δe2), is quadratic in s: in Bernstein
    // form (1−s)² n_now + 2s(1−s) n_mid + s² n_end, with
    // n_mid = (e1 × e2_end + e1_end × e2)/2, so it stays in the cone of
    // those three. How far the pad may turn it more is bounded by the pad
    // over the triangle's least height.
    const Vec3 e1 = x[static_cast<size_t>(tri[1])] - x[static_cast<size_t>(tri[0])];
    const Vec3 e2 = x[static_cast<size_t>(tri[2])] - x[static_cast<size_t>(tri[0])];
    const Vec3 f1 = x_end[static_cast<size_t>(tri[1])] - x_end[static_cast<size_t>(tri[0])];
    const Vec3 f2 = x_end[static_cast<size_t>(tri[2])] - x_end[static_cast<size_t>(tri[0])];
    const Vec3 n_now = e1.cross(e2);
    Vec3* normals = &triangle_normals_[3 * static_cast<size_t>(t)];
    normals[0] = unit_or_zero(n_now);
    normals[1] = unit_or_zero(e1.cross(f2) + f1.cross(e2));
    normals[2] = unit_or_zero(f1.cross(f2));
    const double longest = std::sqrt(std::max({e1.squaredNorm(), e2.squaredNorm(), (e2 - e1).squaredNorm()}));
    const double twice_area = n_now.norm();
    triangle_turn_[static_cast<size_t>(t)] =
        twice_area > 1e-300 ? pad * longest / twice_area : std::numeric_limits<double>::infinity();
  }
  });
  double extent_sum = 0;  // of the swept, padded boxes
  double size_sum = 0;    // of the triangles themselves, without motion or padding
  for (const auto& sz : triangle_sizes_) {
    if (std::isfinite(sz[0])) extent_sum += sz[0];
    size_sum += sz[1];
  }

  // A box spanning more than a few triangles' worth belongs to a runaway
  // vertex (or a torn cloth): it takes no part in self-contact this step,
  // so that one bad vertex cannot make the search quadratic.
  const double box_size = std::max({extent_sum / nt, size_sum / nt, 1e-6});
  const double inv_box_size = 1.0 / box_size;
  inv_box_size_ = inv_box_size;
  pad_ = pad;
  thickness_ = thickness;
  repaired_pairs_ = 0;
  auto runaway = [&](const Box& bx) {
    if (!bx.lo.allFinite() || !bx.hi.allFinite()) return true;
    return ((bx.hi - bx.lo).array() * inv_box_size + 2.0).prod() > kMaxCellsPerBox;
  };

  // The edges that get edge–edge pairs (the feature edges): those of the
  // cloth's free boundary and, if asked, its sharp creases. An edge inside
  // the cloth is kept off another sheet by the vertex–triangle pairs of its
  // own two ends where that sheet is flat: the distance to a plane is linear
  // along a segment, so an edge whose ends are the thickness off it is that
  // far off it all along. It can only pass through the other sheet round
  // that sheet's boundary, or over a crease in it that rises between its
  // ends: at a distance d from the crease, a turn of the normal by δ across
  // it raises the sheet by about d·tan(δ/2). With creases asked for, an edge
  // is one when its two triangles' normals, now, midway along the predicted
  // paths or at their end, differ by more than δ_c, where
  // d·tan(δ_c/2) = thickness / 2 at d = 3/4 of the mean triangle size (half
  // the longest edge that could cross it).
  const int ne = static_cast<int>(edges_.size());
  const bool any_edge_edge = edge_edge_boundary_ || edge_edge_creases_;
  const double crease_reach = 0.75 * std::max(size_sum / nt, 1e-9);
  const double crease_cos = std::cos(2.0 * std::atan(0.5 * thickness / crease_reach));
  auto is_feature = [&](int e) {
    const auto& tt = edge_triangles_[static_cast<size_t>(e)];
    if (tt[1] < 0) return edge_edge_boundary_;
    if (!edge_edge_creases_) return false;
    const Vec3* n0 = &triangle_normals_[3 * static_cast<size_t>(tt[0])];
    const Vec3* n1 = &triangle_normals_[3 * static_cast<size_t>(tt[1])];
    // Two triangles of one orientation have their normals on one side; a
    // zero normal (a triangle folded flat) makes a crease.
    for (int j = 0; j < 3; ++j)
      if (!(n0[j].dot(n1[j]) >= crease_cos)) return true;
    return false;
  };
  if (!any_edge_edge) std::fill(edge_feature_.begin(), edge_feature_.end(), 0);
  edge_box_.resize(static_cast<size_t>(ne));
  edge_sphere_.resize(any_edge_edge ? static_cast<size_t>(ne) : 0);
  // An edge's box: its ends' boxes together.
  auto edge_box = [&](int e) {
    const Box& b0 = vertex_box_[static_cast<size_t>(edges_[static_cast<size_t>(e)][0])];
    const Box& b1 = vertex_box_[static_cast<size_t>(edges_[static_cast<size_t>(e)][1])];
    return Box{b0.lo.cwiseMin(b1.lo), b0.hi.cwiseMax(b1.hi)};
  };
  // Its bounding sphere and its ends' motion, as for a triangle.
  auto edge_sphere = [&](int e) {
    const int u = edges_[static_cast<size_t>(e)][0], w = edges_[static_cast<size_t>(e)][1];
    Sphere sp;
    sp.centre = 0.5 * (x[static_cast<size_t>(u)] + x[static_cast<size_t>(w)]);
    sp.radius = 0.5 * (x[static_cast<size_t>(w)] - x[static_cast<size_t>(u)]).norm();
    const Vec3 move_u = x_end[static_cast<size_t>(u)] - x[static_cast<size_t>(u)];
    const Vec3 move_w = x_end[static_cast<size_t>(w)] - x[static_cast<size_t>(w)];
    sp.motion = 0.5 * (move_u + move_w);
    sp.motion_spread = 0.5 * (move_u - move_w).norm();
    return sp;
  };

  // Each patch: the box of its triangles, the box of the vertices it owns,
  // and its normal cone (an axis, and the largest angle to it of any of its
  // triangles' normals from x to x_end, plus what the pad may add).
  const int np = static_cast<int>(patches_.size());
  const double inf = std::numeric_limits<double>::infinity();
  const Box empty{Vec3::Constant(inf), Vec3::Constant(-inf)};
  entries_.resize(patch_triangles_.size());
  pool.parallel_for(np, [&](int pb, int pe) {
    for (int id = pb; id < pe; ++id) {
      Patch& patch = patches_[static_cast<size_t>(id)];
      patch.triangles = empty;
      patch.vertices = empty;
      patch.feature_edges = empty;
      for (int e = patch_edge_offsets_[static_cast<size_t>(id)];
           any_edge_edge && e < patch_edge_offsets_[static_cast<size_t>(id) + 1]; ++e) {
        edge_feature_[static_cast<size_t>(e)] = is_feature(e) ? 1 : 0;
        Box& eb = edge_box_[static_cast<size_t>(e)];
        eb = edge_box(e);
        edge_sphere_[static_cast<size_t>(e)] = edge_sphere(e);
        if (runaway(eb)) {
          eb = empty;
          continue;
        }
        if (!edge_feature_[static_cast<size_t>(e)]) continue;
        patch.feature_edges.lo = patch.feature_edges.lo.cwiseMin(eb.lo);
        patch.feature_edges.hi = patch.feature_edges.hi.cwiseMax(eb.hi);
      }
      Vec3 sum = Vec3::Zero();
      const int kb = patch_offsets_[static_cast<size_t>(id)], ke = patch_offsets_[static_cast<size_t>(id) + 1];
      for (int k = kb; k < ke; ++k) {
        const int t = patch_triangles_[static_cast<size_t>(k)];
        const Vec3* normals = &triangle_normals_[3 * static_cast<size_t>(t)];
        sum += normals[0] + normals[2];
        for (int p : triangles[static_cast<size_t>(t)]) {
          const Box& vb = vertex_box_[static_cast<size_t>(p)];
          if (vertex_patch_[static_cast<size_t>(p)] != id || runaway(vb)) continue;
          patch.vertices.lo = patch.vertices.lo.cwiseMin(Vec3(vb.lo.array() - thickness));
          patch.vertices.hi = patch.vertices.hi.cwiseMax(Vec3(vb.hi.array() + thickness));
        }
        const Box& tb = triangle_box_[static_cast<size_t>(t)];
        TriangleEntry& entry = entries_[static_cast<size_t>(k)];
        entry.triangle = t;
        if (runaway(tb)) {
          for (int d = 0; d < 3; ++d) entry.lo[d] = inf, entry.hi[d] = -inf;
          continue;
        }
        for (int d = 0; d < 3; ++d) entry.lo[d] = tb.lo[d], entry.hi[d] = tb.hi[d];
        patch.triangles.lo = patch.triangles.lo.cwiseMin(tb.lo);
        patch.triangles.hi = patch.triangles.hi.cwiseMax(tb.hi);
      }
      const Vec3 axis = unit_or_zero(sum);
      double least_cos = axis.squaredNorm() > 0.0 ? 1.0 : -1.0, most_turn = 0.0;
      for (int k = kb; k < ke && least_cos > 0.0; ++k) {
        const int t = patch_triangles_[static_cast<size_t>(k)];
        const Vec3* normals = &triangle_normals_[3 * static_cast<size_t>(t)];
        // A triangle folded flat on the way has no normal to bound.
        if (normals[0].squaredNorm() == 0.0 || normals[2].squaredNorm() == 0.0) least_cos = -1.0;
        for (int j = 0; j < 3; ++j)
          if (normals[j].squaredNorm() > 0.0) least_cos = std::min(least_cos, axis.dot(normals[j]));
        most_turn = std::max(most_turn, triangle_turn_[static_cast<size_t>(t)]);
      }
      patch.axis = axis;
      patch.half_angle = least_cos > 0.0 && most_turn < 1.0
                             ? std::acos(std::min(1.0, least_cos)) + std::atan(most_turn)
                             : 3.14159265358979323846;
    }
  }, 64);

  // Runs of kEdgesPerRun edges in edge order (along a patch's rows), each
  // with the box of its edges, so that a feature edge skips a run at once.
  run_box_.resize(any_edge_edge ? static_cast<size_t>((ne + kEdgesPerRun - 1) / kEdgesPerRun) : 0);
  pool.parallel_for(static_cast<int>(run_box_.size()), [&](int rb_first, int rb_last) {
    for (int run = rb_first; run < rb_last; ++run) {
      Box box = empty;
      for (int e = run * kEdgesPerRun; e < std::min(ne, (run + 1) * kEdgesPerRun); ++e) {
        box.lo = box.lo.cwiseMin(edge_box_[static_cast<size_t>(e)].lo);
        box.hi = box.hi.cwiseMax(edge_box_[static_cast<size_t>(e)].hi);
      }
      run_box_[static_cast<size_t>(run)] = box;
    }
  });

  // The patches whose triangles each patch's vertices are tested against:
  // those whose boxes meet, less the patch itself and those beside it (they
  // share a vertex) when the two lie in one smooth piece of cloth, a height
  // field over one plane, whose close points are neighbours along the cloth.
  // Broad phase: a hash of the patches' triangle boxes in cells of the
  // mean patch box; a patch box spanning more than 64 cells (a flapping
  // corner's) is kept on a short list that every patch reads instead.
  double extent_total = 0.0;
  int extent_count = 0;
  for (const Patch& patch : patches_)
    if (patch.triangles.lo.x() <= patch.triangles.hi.x()) {
      extent_total += (patch.triangles.hi - patch.triangles.lo).maxCoeff();
      ++extent_count;
    }
  const double patch_cell = std::max(extent_count > 0 ? extent_total / extent_count : 1.0, 1e-6);
  const double inv_patch_cell = 1.0 / patch_cell;
  size_t patch_table = 1;
  while (patch_table < 4 * static_cast<size_t>(np)) patch_table <<= 1;
  const std::uint32_t patch_mask = static_cast<std::uint32_t>(patch_table - 1);
  // Visits the buckets of a box's cells; false (and visits none) when the
  // box is empty or spans more than 64 cells.
  auto for_patch_cells = [&](const Box& bx, auto&& fn) {
    if (!(bx.lo.array() <= bx.hi.array()).all()) return false;
    const Eigen::Array3d lo = (bx.lo.array() * inv_patch_cell).floor(), hi = (bx.hi.array() * inv_patch_cell).floor();
    if (((hi - lo) + 1.0).prod() > 64.0) return false;
    for (int ix = static_cast<int>(lo.x()); ix <= static_cast<int>(hi.x()); ++ix)
      for (int iy = static_cast<int>(lo.y()); iy <= static_cast<int>(hi.y()); ++iy)
        for (int iz = static_cast<int>(lo.z()); iz <= static_cast<int>(hi.z()); ++iz)
          fn(cell_hash(ix, iy, iz) & patch_mask);
    return true;
  };
  patch_bucket_offsets_.assign(patch_table + 1, 0);
  std::vector<int> wide;
  for (int id = 0; id < np; ++id) {
    const Box& tb = patches_[static_cast<size_t>(id)].triangles;
    if (!(tb.lo.array() <= tb.hi.array()).all()) continue;
    if (!for_patch_cells(tb, [&](std::uint32_t h) { ++patch_bucket_offsets_[h + 1]; })) wide.push_back(id);
  }
  for (size_t h = 0; h < patch_table; ++h) patch_bucket_offsets_[h + 1] += patch_bucket_offsets_[h];
  patch_bucket_entries_.resize(static_cast<size_t>(patch_bucket_offsets_[patch_table]));
  {
    std::vector<int> cursor(patch_bucket_offsets_.begin(), patch_bucket_offsets_.end() - 1);
    for (int id = 0; id < np; ++id)
      for_patch_cells(patches_[static_cast<size_t>(id)].triangles,
                      [&](std::uint32_t h) { patch_bucket_entries_[static_cast<size_t>(cursor[h]++)] = id; });
  }
  // Two patches are one smooth piece when they are the same patch, or share
  // a vertex, and their cones fit in one of half-angle kSmoothHalfAngle
  // round the mean of their axes: the angle from that mean to either axis
  // is half the angle between them, so the test is
  // ½ angle(a, b) + max(θa, θb) < kSmoothHalfAngle.
  auto smooth_together = [&](int a, int b) {
    const Patch& pa = patches_[static_cast<size_t>(a)];
    if (a == b) return pa.half_angle < kSmoothHalfAngle;
    const Patch& pb = patches_[static_cast<size_t>(b)];
    const double room = 2.0 * (kSmoothHalfAngle - std::max(pa.half_angle, pb.half_angle));
    if (room <= 0.0) return false;
    const auto first = adjacent_.begin() + adjacent_offsets_[static_cast<size_t>(a)];
    const auto last = adjacent_.begin() + adjacent_offsets_[static_cast<size_t>(a) + 1];
    if (!std::binary_search(first, last, b)) return false;
    return room >= 3.14159265358979323846 || pa.axis.dot(pb.axis) > std::cos(room);
  };
  // Adds to *seen the patches listed in the cells of `box`; false (and adds
  // none) when the box spans more than 64 cells.
  auto read_cells = [&](const Box& box, std::vector<int>* seen) {
    return for_patch_cells(box, [&](std::uint32_t h) {
      for (int k = patch_bucket_offsets_[h]; k < patch_bucket_offsets_[h + 1]; ++k)
        seen->push_back(patch_bucket_entries_[static_cast<size_t>(k)]);
    });
  };
  // The wide patches too, then each once (the first time it is listed):
  // mark[k] == stamp once patch k is kept, so no sort is needed.
  auto with_wide = [&](std::vector<int>* seen, std::vector<int>* mark, int stamp) {
    seen->insert(seen->end(), wide.begin(), wide.end());
    size_t kept = 0;
    for (int k : *seen)
      if ((*mark)[static_cast<size_t>(k)] != stamp) {
        (*mark)[static_cast<size_t>(k)] = stamp;
        (*seen)[kept++] = k;
      }
    seen->resize(kept);
  };
  // The patches whose boxes may meet `box`, once each.
  auto patches_meeting = [&](const Box& box, std::vector<int>* seen, std::vector<int>* mark, int stamp) {
    seen->clear();
    if (!read_cells(box, seen)) {
      // A box spanning many cells reads every patch.
      seen->resize(static_cast<size_t>(np));
      for (int k = 0; k < np; ++k) (*seen)[static_cast<size_t>(k)] = k;
      return;
    }
    with_wide(seen, mark, stamp);
  };
  std::vector<std::vector<int>>& partners_of = partners_of_;
  partners_of.resize(static_cast<size_t>(np));
  std::vector<int> skips(static_cast<size_t>(pool.chunks_for(np, 64)), 0);
  pool.parallel_chunks(
      np,
      [&](int c, int pb, int pe) {
        int skipped = 0;
        std::vector<int> seen, mark(static_cast<size_t>(np), -1);
        for (int id = pb; id < pe; ++id) {
          auto& list = partners_of[static_cast<size_t>(id)];
          list.clear();
          const Box& vb = patches_[static_cast<size_t>(id)].vertices;
          if (!(vb.lo.x() <= vb.hi.x())) continue;
          auto consider = [&](int other) {
            const Box& tb = patches_[static_cast<size_t>(other)].triangles;
            if (!overlaps(vb.lo, vb.hi, tb.lo, tb.hi)) return;
            if (smooth_together(id, other)) {
              ++skipped;
              return;
            }
            list.push_back(other);
          };
          patches_meeting(vb, &seen, &mark, id);
          for (int other : seen) consider(other);
          std::sort(list.begin(), list.end());
        }
        skips[static_cast<size_t>(c)] = skipped;
      },
      64);
  smooth_skips_ = 0;
  for (int k : skips) smooth_skips_ += k;
  partner_offsets_.assign(1, 0);
  partners_.clear();
  for (const auto& list : partners_of) {
    partners_.insert(partners_.end(), list.begin(), list.end());
    partner_offsets_.push_back(static_cast<int>(partners_.size()));
  }
  // The patches each patch's feature edges are tested against: those whose
  // triangles' box (which holds the edges the patch owns) meets the box of
  // its feature edges grown by the thickness, less those that lie with it
  // in one smooth piece of cloth. Where that box spans too many cells (the
  // feature edges of a flapping patch lie far apart), each feature edge
  // reads the cells of its own box instead; one whose own box spans too
  // many is left out of this search, as a runaway is.
  edge_partners_of_.resize(static_cast<size_t>(np));
  pool.parallel_chunks(
      np,
      [&](int, int pb, int pe) {
        std::vector<int> seen, mark(static_cast<size_t>(np), -1);
        for (int id = pb; id < pe; ++id) {
          auto& list = edge_partners_of_[static_cast<size_t>(id)];
          list.clear();
          const Box& own = patches_[static_cast<size_t>(id)].feature_edges;
          if (!(own.lo.x() <= own.hi.x())) continue;
          const Box grown{own.lo.array() - thickness, own.hi.array() + thickness};
          seen.clear();
          if (!read_cells(grown, &seen)) {
            for (int e = patch_edge_offsets_[static_cast<size_t>(id)]; e < patch_edge_offsets_[static_cast<size_t>(id) + 1]; ++e) {
              Box& eb = edge_box_[static_cast<size_t>(e)];
              if (!edge_feature_[static_cast<size_t>(e)] || !(eb.lo.x() <= eb.hi.x())) continue;
              if (!read_cells(Box{eb.lo.array() - thickness, eb.hi.array() + thickness}, &seen)) eb = empty;
            }
          }
          with_wide(&seen, &mark, id);
          for (int other : seen) {
            const Box& tb = patches_[static_cast<size_t>(other)].triangles;
            if (!overlaps(grown.lo, grown.hi, tb.lo, tb.hi) || smooth_together(id, other)) continue;
            list.push_back(other);
          }
          std::sort(list.begin(), list.end());
        }
      },
      64);

  // Query every vertex box (grown by the thickness) against the triangles
  // of its patch's partners.
  // A vertex's query costs a microsecond or so: worth sharing from a few
  // hundred vertices on.
  constexpr int kGrainVertexQuery = 512;
  const int chunks = pool.chunks_for(nv, kGrainVertexQuery);
  per_thread_.resize(static_cast<size_t>(chunks));
  pool.parallel_chunks(
      nv,
      [&](int c, int vb, int ve) {
        {
          auto& out = per_thread_[static_cast<size_t>(c)];
          out.clear();
          std::vector<int> found, overlapping(256);
          std::vector<double> gaps;
          for (int p = vb; p < ve; ++p) {
            const int owner = vertex_patch_[static_cast<size_t>(p)];
            const Box& pb = vertex_box_[static_cast<size_t>(p)];
            if (owner < 0 || runaway(pb)) continue;
            Box qb{pb.lo.array() - thickness, pb.hi.array() + thickness};
            const Vec3& xp = x[static_cast<size_t>(p)];
            const Vec3 move_p = x_end[static_cast<size_t>(p)] - xp;
            found.clear();
            // The boxes that overlap the query's, tested without branches
            // (which the pattern of hits makes unpredictable), gathering
            // hits into `overlapping`.
            const double q_lo[3] = {qb.lo.x(), qb.lo.y(), qb.lo.z()};
            const double q_hi[3] = {qb.hi.x(), qb.hi.y(), qb.hi.z()};
            size_t hits = 0;
            for (int k = partner_offsets_[static_cast<size_t>(owner)]; k < partner_offsets_[static_cast<size_t>(owner) + 1]; ++k) {
              const int other = partners_[static_cast<size_t>(k)];
              const Box& tb = patches_[static_cast<size_t>(other)].triangles;
              if (!overlaps(qb.lo, qb.hi, tb.lo, tb.hi)) continue;
              const int kb = patch_offsets_[static_cast<size_t>(other)], ke = patch_offsets_[static_cast<size_t>(other) + 1];
              const size_t room = hits + static_cast<size_t>(ke - kb);
              if (overlapping.size() < room) overlapping.resize(2 * room);
              for (int j = kb; j < ke; ++j) {
                const TriangleEntry& en = entries_[static_cast<size_t>(j)];
                const bool hit = (q_lo[0] <= en.hi[0]) & (q_lo[1] <= en.hi[1]) & (q_lo[2] <= en.hi[2]) &
                                 (q_hi[0] >= en.lo[0]) & (q_hi[1] >= en.lo[1]) & (q_hi[2] >= en.lo[2]);
                overlapping[hits] = en.triangle;
                hits += hit;
              }
            }
            for (size_t k = 0; k < hits; ++k) {
              const int t = overlapping[k];
              const auto& tri = triangles[static_cast<size_t>(t)];
              if (tri[0] == p || tri[1] == p || tri[2] == p) continue;
              // The narrow phase's test below, bounded cheaply with the
              // triangle's bounding sphere and its vertices' motion about
              // their mean: on a smooth sheet this drops the triangles
              // round the vertex, its neighbours in the cloth.
              const Sphere& sp = triangle_sphere_[static_cast<size_t>(t)];
              const double reach_bound = (sp.motion - move_p).norm() + sp.motion_spread;
              const double keep = sp.radius + thickness + reach_bound + 2.0 * pad;
              if ((xp - sp.centre).squaredNorm() > keep * keep) continue;
              // A triangle round one of the vertex's neighbours is marked
              // (negative): the narrow phase keeps it only once the cloth
              // has folded the vertex over it.
              found.push_back(neighbours(p, tri[0]) || neighbours(p, tri[1]) || neighbours(p, tri[2]) ? ~t : t);
            }
            // In triangle order, whatever the order the patches were read in.
            std::sort(found.begin(), found.end(), [](int l, int r) { return (l < 0 ? ~l : l) < (r < 0 ? ~r : r); });
            const size_t first = out.size();
            gaps.clear();
            for (int marked : found) {
              const bool round_neighbour = marked < 0;
              const int t = round_neighbour ? ~marked : marked;
              const auto& tri = triangles[static_cast<size_t>(t)];
              const Vec3& a = x[static_cast<size_t>(tri[0])];
              const Vec3& b = x[static_cast<size_t>(tri[1])];
              const Vec3& c3 = x[static_cast<size_t>(tri[2])];
              // Narrow phase: they can only meet if the gap now is less than
              // their relative motion (each may stray `pad` from its
              // predicted path before a rebuild) plus the thickness. Cloth
              // falling as a whole thus makes no pairs with itself.
              double relative_motion = 0.0;
              for (int v : tri)
                relative_motion = std::max(relative_motion, (x_end[static_cast<size_t>(v)] - x[static_cast<size_t>(v)] - move_p).norm());
              const Eigen::Vector3d bary = closest_point_barycentric(xp, a, b, c3);
              const double gap = (xp - (bary[0] * a + bary[1] * b + bary[2] * c3)).norm();
              if (gap > thickness + relative_motion + 2.0 * pad) continue;
              const Vec3 n = (b - a).cross(c3 - a);
              const double plane = (xp - a).dot(n);
              // A triangle round one of the vertex's neighbours lies beside
              // it in the cloth's own surface until the cloth folds the
              // vertex over it: beside it and within the thickness of its
              // plane, the side the vertex is on means nothing, and a pair
              // listed with the wrong side would push the cloth through
              // itself at the first bend. It is listed once the vertex is
              // over the face or clear of its plane.
              if (round_neighbour && bary.minCoeff() <= 1e-9 && plane * plane < thickness * thickness * n.squaredNorm())
                continue;
              out.push_back({p, t, plane >= 0.0 ? 1.0 : -1.0});
              gaps.push_back(gap);
            }
            if (out.size() - first > kMaxPairsPerVertex) {
              // Keep the nearest (ties by triangle index: deterministic).
              std::vector<size_t> order(out.size() - first);
              for (size_t k = 0; k < order.size(); ++k) order[k] = k;
              std::sort(order.begin(), order.end(), [&](size_t l, size_t r) {
                return gaps[l] != gaps[r] ? gaps[l] < gaps[r] : out[first + l].triangle < out[first + r].triangle;
              });
              std::vector<VertexTriangleContact> kept;
              for (size_t k = 0; k < kMaxPairsPerVertex; ++k) kept.push_back(out[first + order[k]]);
              std::sort(kept.begin(), kept.end(), [](const auto& l, const auto& r) { return l.triangle < r.triangle; });
              out.resize(first);
              out.insert(out.end(), kept.begin(), kept.end());
            }
          }
        }
      },
      kGrainVertexQuery);
  for (int c = 0; c < chunks; ++c) contacts_.insert(contacts_.end(), per_thread_[static_cast<size_t>(c)].begin(),
                                                   per_thread_[static_cast<size_t>(c)].end());
  // A stray part's pairs with the layer it went through hold it there.
  if (!tangles_.empty())
    std::erase_if(contacts_, [&](const VertexTriangleContact& c) { return tangles_.holds(c.vertex, c.triangle); });

  // Each feature edge against the edges of its patch's edge partners (a
  // feature edge against another only from the lower-numbered one): pairs
  // whose interiors can come within the thickness, their closest points
  // stacked rather than side by side, and the cloth round them not already
  // through itself there (a side found then would hold the crossing).
  edge_contacts_.clear();
  auto crossing_round = [&](int e1, int e2) { return edges_cross_round(x, triangles, edges_, edge_triangles_, e1, e2); };
  // The feature edges, in order, in chunks shared between the threads.
  feature_list_.clear();
  for (int id = 0; id < np; ++id)
    for (int e = patch_edge_offsets_[static_cast<size_t>(id)]; e < patch_edge_offsets_[static_cast<size_t>(id) + 1]; ++e)
      if (edge_feature_[static_cast<size_t>(e)]) feature_list_.push_back({e, id});
  const int nf = static_cast<int>(feature_list_.size());
  const int edge_chunks = pool.chunks_for(nf, 256);
  per_thread_edges_.resize(static_cast<size_t>(edge_chunks));
  pool.parallel_chunks(nf, [&](int c, int fb_first, int fb_last) {
    auto& out = per_thread_edges_[static_cast<size_t>(c)];
    out.clear();
    std::vector<int> found;
    struct Near {
      double gap;
      int edge;
      Vec3 normal;
    };
    std::vector<Near> near;
    // ring[v] == stamp: v is within one edge of an end of the feature edge.
    std::vector<int> ring(static_cast<size_t>(nv), 0);
    // The runs of the partners' edges whose boxes meet the box of all the
    // feature edges of one patch (grown by the thickness), found once for
    // that patch's feature edges, which come one after another: each as
    // (run, first edge, end), grouped by partner as (partner, first, end).
    struct Run {
      int run, first, end;
    };
    std::vector<Run> runs;
    std::vector<std::array<int, 3>> partner_runs;
    int runs_patch = -1;
    for (int fi = fb_first; fi < fb_last; ++fi) {
      const auto [e1, own_patch] = feature_list_[static_cast<size_t>(fi)];
      const Box& b1 = edge_box_[static_cast<size_t>(e1)];
      if (!(b1.lo.x() <= b1.hi.x())) continue;
      if (own_patch != runs_patch) {
        runs_patch = own_patch;
        runs.clear();
        partner_runs.clear();
        const Box& own = patches_[static_cast<size_t>(own_patch)].feature_edges;
        const Box grown{own.lo.array() - thickness, own.hi.array() + thickness};
        for (int other : edge_partners_of_[static_cast<size_t>(own_patch)]) {
          const int first = static_cast<int>(runs.size());
          const int e2_begin = patch_edge_offsets_[static_cast<size_t>(other)];
          const int e2_end = patch_edge_offsets_[static_cast<size_t>(other) + 1];
          for (int run = e2_begin / kEdgesPerRun; run * kEdgesPerRun < e2_end; ++run) {
            const Box& rb = run_box_[static_cast<size_t>(run)];
            if (overlaps(grown.lo, grown.hi, rb.lo, rb.hi))
              runs.push_back({run, std::max(e2_begin, run * kEdgesPerRun), std::min(e2_end, (run + 1) * kEdgesPerRun)});
          }
          if (static_cast<int>(runs.size()) > first) partner_runs.push_back({other, first, static_cast<int>(runs.size())});
        }
      }
      const Box q{b1.lo.array() - thickness, b1.hi.array() + thickness};
      // Held in locals, so that the inner loop below keeps them in registers.
      const double qlx = q.lo.x(), qly = q.lo.y(), qlz = q.lo.z(), qhx = q.hi.x(), qhy = q.hi.y(), qhz = q.hi.z();
      const Box* const boxes = edge_box_.data();
      const Box* const run_boxes = run_box_.data();
      const int a = edges_[static_cast<size_t>(e1)][0], b = edges_[static_cast<size_t>(e1)][1];
      const Sphere& s1 = edge_sphere_[static_cast<size_t>(e1)];
      const Vec3& xa = x[static_cast<size_t>(a)];
      const Vec3& xb = x[static_cast<size_t>(b)];
      const Vec3 d1 = xb - xa;
      const double inv_len1_sq = d1.squaredNorm() > 0.0 ? 1.0 / d1.squaredNorm() : 0.0;
      // The vertices within one edge of either end: an edge with an end
      // among them lies within two edges of this one along the cloth.
      const int stamp = fi + 1;
      for (int v : {a, b}) {
        ring[static_cast<size_t>(v)] = stamp;
        for (int k = neighbour_offsets_[static_cast<size_t>(v)]; k < neighbour_offsets_[static_cast<size_t>(v) + 1]; ++k)
          ring[static_cast<size_t>(neighbours_[static_cast<size_t>(k)])] = stamp;
      }
      // In edge order: the partners are sorted, and each owns a run of edges.
      found.clear();
      for (const auto& [other, first_run, end_run] : partner_runs) {
        const Box& pbx = patches_[static_cast<size_t>(other)].triangles;
        if (!overlaps(q.lo, q.hi, pbx.lo, pbx.hi)) continue;
        for (int r = first_run; r < end_run; ++r) {
          const auto [run, run_first, run_end] = runs[static_cast<size_t>(r)];
          const Box& rb = run_boxes[run];
          if (rb.lo.x() > qhx || rb.hi.x() < qlx || rb.lo.y() > qhy || rb.hi.y() < qly || rb.lo.z() > qhz || rb.hi.z() < qlz)
            continue;
          // The run's edges whose boxes meet the query's, gathered without
          // branches (the pattern of hits is unpredictable), then filtered.
          int hit[kEdgesPerRun];
          int hits = 0;
          for (int e2 = run_first; e2 < run_end; ++e2) {
            const Box& b2 = boxes[e2];
            hit[hits] = e2;
            hits += (b2.lo.x() <= qhx) & (b2.hi.x() >= qlx) & (b2.lo.y() <= qhy) & (b2.hi.y() >= qly) &
                    (b2.lo.z() <= qhz) & (b2.hi.z() >= qlz);
          }
          for (int k = 0; k < hits; ++k) {
            const int e2 = hit[k];
            if ((edge_feature_[static_cast<size_t>(e2)] && e2 <= e1) || ring[static_cast<size_t>(edges_[static_cast<size_t>(e2)][0])] == stamp ||
                ring[static_cast<size_t>(edges_[static_cast<size_t>(e2)][1])] == stamp)
              continue;
            // The narrow phase's gap test below, bounded cheaply: the gap is
            // at least the distance from the edge to the other's bounding
            // sphere less its radius, and the ends' relative motion at most
            // that of the spheres' centres plus their spreads.
            const Sphere& s2 = edge_sphere_[static_cast<size_t>(e2)];
            const double reach = thickness + (s1.motion - s2.motion).norm() + s1.motion_spread + s2.motion_spread + 2.0 * pad;
            const double keep = s1.radius + s2.radius + reach;
            if ((s1.centre - s2.centre).squaredNorm() > keep * keep) continue;
            const double along = std::clamp((s2.centre - xa).dot(d1) * inv_len1_sq, 0.0, 1.0);
            const double keep2 = s2.radius + reach;
            if ((xa + along * d1 - s2.centre).squaredNorm() <= keep2 * keep2) found.push_back(e2);
          }
        }
      }
      near.clear();
      for (int e2 : found) {
        const int c2 = edges_[static_cast<size_t>(e2)][0], d2 = edges_[static_cast<size_t>(e2)][1];
        const Vec3 &xc = x[static_cast<size_t>(c2)], &xd = x[static_cast<size_t>(d2)];
        double sa = 0, tb = 0;
        closest_points_of_segments(xa, xb, xc, xd, &sa, &tb);
        const Vec3 d = (xa + sa * d1) - (xc + tb * (xd - xc));
        const double gap = d.norm();
        // Narrow phase: as for a vertex and a triangle, they can only meet
        // if the gap is less than their relative motion, plus the pad
        // each, plus the thickness.
        double relative_motion = 0.0;
        for (int u : {a, b})
          for (int w : {c2, d2})
            relative_motion = std::max(relative_motion, ((x_end[static_cast<size_t>(u)] - x[static_cast<size_t>(u)]) -
                                                         (x_end[static_cast<size_t>(w)] - x[static_cast<size_t>(w)])).norm());
        if (gap > thickness + relative_motion + 2.0 * pad) continue;
        const Vec3 n = d1.cross(xd - xc);
        const double n_len = n.norm();
        // Nearly parallel edges have no common normal to keep a side along
        // (their ends are over each other's faces: vertex–triangle pairs);
        // closest points side by side give no side either.
        if (n_len < 0.1 * d1.norm() * (xd - xc).norm()) continue;
        const double stacked = d.dot(n) / n_len;
        if (std::abs(stacked) < 0.25 * gap) continue;
        near.push_back({gap, e2, (stacked >= 0.0 ? 1.0 : -1.0) * n / n_len});
      }
      // Only the nearest kMaxPairsPerEdge, as for a vertex (ties by edge:
      // deterministic), and those only where the cloth is not already
      // through itself.
      if (near.size() > kMaxPairsPerEdge) {
        std::nth_element(near.begin(), near.begin() + kMaxPairsPerEdge, near.end(), [](const Near& l, const Near& r) {
          return l.gap != r.gap ? l.gap < r.gap : l.edge < r.edge;
        });
        near.resize(kMaxPairsPerEdge);
        std::sort(near.begin(), near.end(), [](const Near& l, const Near& r) { return l.edge < r.edge; });
      }
      for (const Near& m : near)
        if (!crossing_round(e1, m.edge)) out.push_back({e1, m.edge, m.normal});
    }
  }, 256);
  for (const auto& part : per_thread_edges_) edge_contacts_.insert(edge_contacts_.end(), part.begin(), part.end());
  if (!tangles_.empty())
    std::erase_if(edge_contacts_, [&](const EdgeEdgeContact& c) {
      const auto& ea = edges_[static_cast<size_t>(c.edge_a)];
      const auto& eb = edges_[static_cast<size_t>(c.edge_b)];
      return tangles_.holds_edges(ea[0], ea[1], eb[0], eb[1]);
    });

  // Colour the pairs: a colour's pairs share no vertex.
  // Vertex–triangle pairs first, then edge–edge ones.
  std::vector<std::array<int, 4>> sets(contacts_.size() + edge_contacts_.size());
  for (size_t k = 0; k < contacts_.size(); ++k) {
    const auto& tri = triangles[static_cast<size_t>(contacts_[k].triangle)];
    sets[k] = {contacts_[k].vertex, tri[0], tri[1], tri[2]};
  }
  for (size_t k = 0; k < edge_contacts_.size(); ++k) {
    const auto& ea = edges_[static_cast<size_t>(edge_contacts_[k].edge_a)];
    const auto& eb = edges_[static_cast<size_t>(edge_contacts_[k].edge_b)];
    sets[contacts_.size() + k] = {ea[0], ea[1], eb[0], eb[1]};
  }
  colours_ = colour_constraints(sets, nv);
}

Eigen::Vector3d SelfCollision::on_path(int v, double since_search) const {
  const auto [t0, t1] = path_times_[static_cast<size_t>(v)];
  const double f = t1 > t0 ? std::clamp((since_search - t0) / (t1 - t0), 0.0, 1.0) : 1.0;
  return path_from_[static_cast<size_t>(v)] + f * (path_to_[static_cast<size_t>(v)] - path_from_[static_cast<size_t>(v)]);
}

int SelfCollision::escaped(const std::vector<Vec3>& x, const Vec3& frame_offset, ThreadPool& pool, int most,
                           std::vector<int>* out, double since_search) const {
  out->clear();
  if (vertex_box_.size() != x.size()) return most + 1;
  const int n = static_cast<int>(x.size());
  std::vector<std::vector<int>> found(static_cast<size_t>(pool.chunks_for(n)));
  pool.parallel_chunks(n, [&](int c, int b, int e) {
    auto& list = found[static_cast<size_t>(c)];
    for (int i = b; i < e && static_cast<int>(list.size()) <= most; ++i) {
      const Box& bx = vertex_box_[static_cast<size_t>(i)];
      const Vec3 p = x[static_cast<size_t>(i)] - frame_offset;
      if ((p.array() < bx.lo.array()).any() || (p.array() > bx.hi.array()).any() ||
          (timed_ && (p - on_path(i, since_search)).squaredNorm() > pad_ * pad_))
        list.push_back(i);
    }
  });
  for (const auto& list : found) out->insert(out->end(), list.begin(), list.end());
  if (static_cast<int>(out->size()) > most) out->resize(static_cast<size_t>(most) + 1);
  return static_cast<int>(out->size());
}

// A repair does for a few vertices what build() does for all: each gets a
// new box, from where it is to where it is now predicted to be, and the
// boxes of its triangles and edges, their patches and runs grow to hold it.
// Then, one after another (so the result does not depend on the threads):
//   - each moved vertex against every triangle whose box meets its own;
//   - each of its triangles against every other vertex whose box meets it;
//   - each of its edges, and the far edge of each of its triangles, made
//     feature edges (their creases are not known without a prediction for
//     every vertex, so any may be one), against every edge whose box meets
//     theirs.
// The narrow phase is build()'s: the gap now against the relative motion
// predicted to the end of the step (x_end, given for every vertex), the
// rules for the cloth's own surface, the nearest pairs kept, no pair where
// the cloth is already through itself. Pairs already listed are not listed
// again. The new pairs
// go last, in one serial group: a Gauss–Seidel pass over them after the
// coloured ones.
bool SelfCollision::repair(const std::vector<Vec3>& x, const Vec3& frame_offset, const std::vector<Vec3>& x_end,
                           const std::vector<int>& moved, const std::vector<std::array<int, 3>>& triangles,
                           double since_search, double path_end) {
  if (moved.empty()) return true;
  const int nv = static_cast<int>(x.size());
  const int nt = static_cast<int>(triangles.size());
  const int ne = static_cast<int>(edges_.size());
  if (builds_ == 0 || vertex_box_.size() != x.size() || triangle_box_.size() != triangles.size() ||
      triangle_patch_.size() != triangles.size())
    return false;
  const size_t listed = contacts_.size() + edge_contacts_.size();
  if (repaired_pairs_ > std::max<size_t>(kMostRepairedPairs, listed / 8)) return false;
  const double pad = pad_, thickness = thickness_;
  auto runaway = [&](const Box& bx) {
    if (!bx.lo.allFinite() || !bx.hi.allFinite()) return true;
    return ((bx.hi - bx.lo).array() * inv_box_size_ + 2.0).prod() > kMaxCellsPerBox;
  };
  std::vector<Box> fresh;
  for (int v : moved) {
    const Vec3 p = x[static_cast<size_t>(v)] - frame_offset;
    const Vec3& q = x_end[static_cast<size_t>(v)];
    fresh.push_back({p.cwiseMin(q).array() - pad, p.cwiseMax(q).array() + pad});
    if (runaway(fresh.back())) return false;
  }
  ++repairs_;
  const double inf = std::numeric_limits<double>::infinity();
  const Box empty{Vec3::Constant(inf), Vec3::Constant(-inf)};
  auto grow = [](Box* into, const Box& bx) {
    into->lo = into->lo.cwiseMin(bx.lo);
    into->hi = into->hi.cwiseMax(bx.hi);
  };
  auto grown_by = [](const Box& bx, double d) { return Box{bx.lo.array() - d, bx.hi.array() + d}; };
  auto neighbours = [&](int a, int b) {
    return std::binary_search(neighbours_.begin() + neighbour_offsets_[static_cast<size_t>(a)],
                              neighbours_.begin() + neighbour_offsets_[static_cast<size_t>(a) + 1], b);
  };

  // The moved vertices' boxes, and what holds them.
  std::vector<char> is_moved(static_cast<size_t>(nv), 0), is_near(static_cast<size_t>(nt), 0), is_asked(static_cast<size_t>(ne), 0);
  std::vector<int> near_triangles, asked_edges;
  for (size_t k = 0; k < moved.size(); ++k) {
    const int v = moved[k];
    is_moved[static_cast<size_t>(v)] = 1;
    vertex_box_[static_cast<size_t>(v)] = fresh[k];
    if (timed_) {
      path_from_[static_cast<size_t>(v)] = x[static_cast<size_t>(v)] - frame_offset;
      path_to_[static_cast<size_t>(v)] = x_end[static_cast<size_t>(v)];
      path_times_[static_cast<size_t>(v)] = {since_search, path_end};
    }
    if (vertex_patch_[static_cast<size_t>(v)] >= 0)
      grow(&patches_[static_cast<size_t>(vertex_patch_[static_cast<size_t>(v)])].vertices, grown_by(fresh[k], thickness));
    for (int j = vertex_triangle_offsets_[static_cast<size_t>(v)]; j < vertex_triangle_offsets_[static_cast<size_t>(v) + 1]; ++j) {
      const int t = vertex_triangles_[static_cast<size_t>(j)];
      if (!is_near[static_cast<size_t>(t)]) near_triangles.push_back(t);
      is_near[static_cast<size_t>(t)] = 1;
    }
  }
  std::sort(near_triangles.begin(), near_triangles.end());
  for (int t : near_triangles) {
    const auto& tri = triangles[static_cast<size_t>(t)];
    Box bx = vertex_box_[static_cast<size_t>(tri[0])];
    grow(&bx, vertex_box_[static_cast<size_t>(tri[1])]);
    grow(&bx, vertex_box_[static_cast<size_t>(tri[2])]);
    TriangleEntry& entry = entries_[static_cast<size_t>(triangle_entry_[static_cast<size_t>(t)])];
    if (runaway(bx)) {
      triangle_box_[static_cast<size_t>(t)] = empty;
      for (int d = 0; d < 3; ++d) entry.lo[d] = inf, entry.hi[d] = -inf;
    } else {
      triangle_box_[static_cast<size_t>(t)] = bx;
      for (int d = 0; d < 3; ++d) entry.lo[d] = bx.lo[d], entry.hi[d] = bx.hi[d];
      grow(&patches_[static_cast<size_t>(triangle_patch_[static_cast<size_t>(t)])].triangles, bx);
    }
    for (int e : triangle_edges_[static_cast<size_t>(t)]) {
      if (e < 0 || is_asked[static_cast<size_t>(e)]) continue;
      const bool boundary = edge_triangles_[static_cast<size_t>(e)][1] < 0;
      const bool box_moved = is_moved[static_cast<size_t>(edges_[static_cast<size_t>(e)][0])] ||
                             is_moved[static_cast<size_t>(edges_[static_cast<size_t>(e)][1])];
      const bool feature = boundary ? edge_edge_boundary_ : edge_edge_creases_;
      // An edge asks when its box has moved, or it has just become a feature edge.
      if (!box_moved && (!feature || edge_feature_[static_cast<size_t>(e)])) continue;
      is_asked[static_cast<size_t>(e)] = 1;
      asked_edges.push_back(e);
    }
  }
  std::sort(asked_edges.begin(), asked_edges.end());
  for (int e : asked_edges) {
    const bool boundary = edge_triangles_[static_cast<size_t>(e)][1] < 0;
    if (boundary ? edge_edge_boundary_ : edge_edge_creases_) edge_feature_[static_cast<size_t>(e)] = 1;
    Box bx = vertex_box_[static_cast<size_t>(edges_[static_cast<size_t>(e)][0])];
    grow(&bx, vertex_box_[static_cast<size_t>(edges_[static_cast<size_t>(e)][1])]);
    if (runaway(bx)) {
      edge_box_[static_cast<size_t>(e)] = empty;
      continue;
    }
    edge_box_[static_cast<size_t>(e)] = bx;
    if (!run_box_.empty()) grow(&run_box_[static_cast<size_t>(e / kEdgesPerRun)], bx);
    if (edge_feature_[static_cast<size_t>(e)]) grow(&patches_[static_cast<size_t>(edge_patch_[static_cast<size_t>(e)])].feature_edges, bx);
  }

  // The pairs listed already of the moved vertices, their triangles and
  // edges are let go (marked so, since the colours hold their places): the
  // repair finds them again with the side they are on now, as a search
  // would. Kept, a pair found where the vertex was beside the triangle
  // would, once the vertex had gone round the triangle's edge and come
  // under its face, push it back through (a strip dropped across another
  // fell through it so). The pairs of an edge that has only just become a
  // feature edge are kept, and not listed again.
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b); };
  for (auto& c : contacts_)
    if (is_moved[static_cast<size_t>(c.vertex)] || is_near[static_cast<size_t>(c.triangle)]) c.side = 0.0;
  std::unordered_set<std::uint64_t> known_edges;
  auto moved_end = [&](int e) {
    return is_moved[static_cast<size_t>(edges_[static_cast<size_t>(e)][0])] || is_moved[static_cast<size_t>(edges_[static_cast<size_t>(e)][1])];
  };
  for (auto& c : edge_contacts_) {
    if (moved_end(c.edge_a) || moved_end(c.edge_b))
      c.normal.setZero();
    else if (is_asked[static_cast<size_t>(c.edge_a)] || is_asked[static_cast<size_t>(c.edge_b)])
      known_edges.insert(key(std::min(c.edge_a, c.edge_b), std::max(c.edge_a, c.edge_b)));
  }

  // A vertex and a triangle not round it, as build() lists them: a triangle
  // round one of its neighbours only once it is over the face or clear of
  // the plane; the side it is on now. Returns the gap, or −1 for no pair.
  // Where each vertex is taken to be now and at the end of the step, in the
  // search's frame: on its path in time (a moved one at its new path's
  // start), so that every vertex of a pair strays at most the pad from
  // where it is taken to be, as at a search; without paths, where it is and
  // x_end.
  auto at_now = [&](int v) {
    return timed_ && !is_moved[static_cast<size_t>(v)] ? on_path(v, since_search) : Vec3(x[static_cast<size_t>(v)] - frame_offset);
  };
  auto motion = [&](int v) {
    if (!timed_) return Vec3(x_end[static_cast<size_t>(v)] - (x[static_cast<size_t>(v)] - frame_offset));
    return Vec3(on_path(v, path_end) - at_now(v));
  };
  auto vertex_pair = [&](int p, int t, double* side) {
    const auto& tri = triangles[static_cast<size_t>(t)];
    if (tri[0] == p || tri[1] == p || tri[2] == p) return -1.0;
    // As in build(): they can only meet if the gap now is less than their
    // relative motion, plus the pad each, plus the thickness.
    {
      const Vec3 pp = at_now(p), pa = at_now(tri[0]), pb = at_now(tri[1]), pc = at_now(tri[2]);
      const Eigen::Vector3d w = closest_point_barycentric(pp, pa, pb, pc);
      const double gap = (pp - (w[0] * pa + w[1] * pb + w[2] * pc)).norm();
      const Vec3 move_p = motion(p);
      double relative_motion = 0.0;
      for (int u : tri) relative_motion = std::max(relative_motion, (motion(u) - move_p).norm());
      if (gap > thickness + relative_motion + 2.0 * pad) return -1.0;
    }
    const Vec3& xp = x[static_cast<size_t>(p)];
    const Vec3& a = x[static_cast<size_t>(tri[0])];
    const Vec3& b = x[static_cast<size_t>(tri[1])];
    const Vec3& c3 = x[static_cast<size_t>(tri[2])];
    const Eigen::Vector3d bary = closest_point_barycentric(xp, a, b, c3);
    const double gap = (xp - (bary[0] * a + bary[1] * b + bary[2] * c3)).norm();
    const Vec3 n = (b - a).cross(c3 - a);
    const double plane = (xp - a).dot(n);
    const bool round_neighbour = neighbours(p, tri[0]) || neighbours(p, tri[1]) || neighbours(p, tri[2]);
    if (round_neighbour && bary.minCoeff() <= 1e-9 && plane * plane < thickness * thickness * n.squaredNorm()) return -1.0;
    *side = plane >= 0.0 ? 1.0 : -1.0;
    return gap;
  };
  std::vector<VertexTriangleContact> added;
  const int np = static_cast<int>(patches_.size());
  // Each moved vertex against every triangle whose box meets its own.
  struct Near {
    double gap;
    VertexTriangleContact pair;
  };
  std::vector<Near> near;
  for (int v : moved) {
    if (vertex_patch_[static_cast<size_t>(v)] < 0) continue;
    const Box q = grown_by(vertex_box_[static_cast<size_t>(v)], thickness);
    near.clear();
    for (int id = 0; id < np; ++id) {
      const Box& pb = patches_[static_cast<size_t>(id)].triangles;
      if (!overlaps(q.lo, q.hi, pb.lo, pb.hi)) continue;
      for (int k = patch_offsets_[static_cast<size_t>(id)]; k < patch_offsets_[static_cast<size_t>(id) + 1]; ++k) {
        const TriangleEntry& en = entries_[static_cast<size_t>(k)];
        if (!(q.lo.x() <= en.hi[0] && q.lo.y() <= en.hi[1] && q.lo.z() <= en.hi[2] && q.hi.x() >= en.lo[0] &&
              q.hi.y() >= en.lo[1] && q.hi.z() >= en.lo[2]))
          continue;
        double side = 1.0;
        const double gap = vertex_pair(v, en.triangle, &side);
        if (gap >= 0.0) near.push_back({gap, {v, en.triangle, side}});
      }
    }
    if (near.size() > kMaxPairsPerVertex) {
      std::nth_element(near.begin(), near.begin() + kMaxPairsPerVertex, near.end(), [](const Near& l, const Near& r) {
        return l.gap != r.gap ? l.gap < r.gap : l.pair.triangle < r.pair.triangle;
      });
      near.resize(kMaxPairsPerVertex);
    }
    std::sort(near.begin(), near.end(), [](const Near& l, const Near& r) { return l.pair.triangle < r.pair.triangle; });
    for (const Near& m : near) added.push_back(m.pair);
  }
  // Each of their triangles against every other vertex whose box meets it.
  for (int t : near_triangles) {
    const Box& tb = triangle_box_[static_cast<size_t>(t)];
    if (!(tb.lo.x() <= tb.hi.x())) continue;
    for (int id = 0; id < np; ++id) {
      const Box& pv = patches_[static_cast<size_t>(id)].vertices;
      if (!overlaps(tb.lo, tb.hi, pv.lo, pv.hi)) continue;
      for (int k = patch_vertex_offsets_[static_cast<size_t>(id)]; k < patch_vertex_offsets_[static_cast<size_t>(id) + 1]; ++k) {
        const int u = patch_vertices_[static_cast<size_t>(k)];
        if (is_moved[static_cast<size_t>(u)]) continue;
        const Box& ub = vertex_box_[static_cast<size_t>(u)];
        if (runaway(ub)) continue;
        const Box q = grown_by(ub, thickness);
        if (!overlaps(q.lo, q.hi, tb.lo, tb.hi)) continue;
        double side = 1.0;
        if (vertex_pair(u, t, &side) >= 0.0) added.push_back({u, t, side});
      }
    }
  }
  if (!tangles_.empty())
    std::erase_if(added, [&](const VertexTriangleContact& c) { return tangles_.holds(c.vertex, c.triangle); });

  // Each asked edge against every edge whose box meets its own: any edge
  // when it is a feature edge, feature edges only when not.
  std::vector<EdgeEdgeContact> added_edges;
  struct NearEdge {
    double gap;
    EdgeEdgeContact pair;
  };
  std::vector<NearEdge> near_edges;
  std::vector<int> ring(static_cast<size_t>(nv), -1);
  for (int e1 : asked_edges) {
    const Box& b1 = edge_box_[static_cast<size_t>(e1)];
    if (!(b1.lo.x() <= b1.hi.x())) continue;
    const bool any = edge_feature_[static_cast<size_t>(e1)] != 0;
    const Box q = grown_by(b1, thickness);
    const int a = edges_[static_cast<size_t>(e1)][0], b = edges_[static_cast<size_t>(e1)][1];
    for (int v : {a, b}) {
      ring[static_cast<size_t>(v)] = e1;
      for (int k = neighbour_offsets_[static_cast<size_t>(v)]; k < neighbour_offsets_[static_cast<size_t>(v) + 1]; ++k)
        ring[static_cast<size_t>(neighbours_[static_cast<size_t>(k)])] = e1;
    }
    const Vec3& xa = x[static_cast<size_t>(a)];
    const Vec3& xb = x[static_cast<size_t>(b)];
    const Vec3 d1 = xb - xa;
    near_edges.clear();
    for (int id = 0; id < np; ++id) {
      const Box& pb = any ? patches_[static_cast<size_t>(id)].triangles : patches_[static_cast<size_t>(id)].feature_edges;
      if (!overlaps(q.lo, q.hi, pb.lo, pb.hi)) continue;
      for (int e2 = patch_edge_offsets_[static_cast<size_t>(id)]; e2 < patch_edge_offsets_[static_cast<size_t>(id) + 1]; ++e2) {
        if (!any && !edge_feature_[static_cast<size_t>(e2)]) continue;
        const Box& b2 = edge_box_[static_cast<size_t>(e2)];
        if (!overlaps(q.lo, q.hi, b2.lo, b2.hi)) continue;
        const int c2 = edges_[static_cast<size_t>(e2)][0], d2 = edges_[static_cast<size_t>(e2)][1];
        if (ring[static_cast<size_t>(c2)] == e1 || ring[static_cast<size_t>(d2)] == e1) continue;
        if (known_edges.count(key(std::min(e1, e2), std::max(e1, e2)))) continue;
        // An asked edge against another asked one: from the lower only.
        if (is_asked[static_cast<size_t>(e2)] && e2 < e1) continue;
        const Vec3 &xc = x[static_cast<size_t>(c2)], &xd = x[static_cast<size_t>(d2)];
        double sa = 0, tb = 0;
        closest_points_of_segments(xa, xb, xc, xd, &sa, &tb);
        const Vec3 d = (xa + sa * d1) - (xc + tb * (xd - xc));
        {
          const Vec3 na = at_now(a), nb = at_now(b), nc = at_now(c2), nd = at_now(d2);
          double s_now = 0, t_now = 0;
          closest_points_of_segments(na, nb, nc, nd, &s_now, &t_now);
          const double gap_now = ((na + s_now * (nb - na)) - (nc + t_now * (nd - nc))).norm();
          double relative_motion = 0.0;
          for (int u : {a, b})
            for (int w : {c2, d2}) relative_motion = std::max(relative_motion, (motion(u) - motion(w)).norm());
          if (gap_now > thickness + relative_motion + 2.0 * pad) continue;
        }
        const Vec3 n = d1.cross(xd - xc);
        const double n_len = n.norm();
        // As in build(): no side along nearly parallel edges, nor between
        // closest points side by side.
        if (n_len < 0.1 * d1.norm() * (xd - xc).norm()) continue;
        const double stacked = d.dot(n) / n_len;
        if (std::abs(stacked) < 0.25 * d.norm()) continue;
        if (edges_cross_round(x, triangles, edges_, edge_triangles_, e1, e2)) continue;
        near_edges.push_back({d.norm(), {e1, e2, (stacked >= 0.0 ? 1.0 : -1.0) * n / n_len}});
      }
    }
    if (near_edges.size() > kMaxPairsPerEdge) {
      std::nth_element(near_edges.begin(), near_edges.begin() + kMaxPairsPerEdge, near_edges.end(),
                       [](const NearEdge& l, const NearEdge& r) {
                         return l.gap != r.gap ? l.gap < r.gap : l.pair.edge_b < r.pair.edge_b;
                       });
      near_edges.resize(kMaxPairsPerEdge);
    }
    std::sort(near_edges.begin(), near_edges.end(), [](const NearEdge& l, const NearEdge& r) { return l.pair.edge_b < r.pair.edge_b; });
    for (const NearEdge& m : near_edges) added_edges.push_back(m.pair);
  }
  if (!tangles_.empty())
    std::erase_if(added_edges, [&](const EdgeEdgeContact& c) {
      const auto& ea = edges_[static_cast<size_t>(c.edge_a)];
      const auto& eb = edges_[static_cast<size_t>(c.edge_b)];
      return tangles_.holds_edges(ea[0], ea[1], eb[0], eb[1]);
    });

  // The new pairs, last, in one serial group (the edge–edge pairs' indices,
  // after the vertex–triangle pairs', move up by as many as were added).
  const int old_vertex_pairs = static_cast<int>(contacts_.size());
  const int shift = static_cast<int>(added.size());
  if (shift > 0)
    for (int& k : colours_.order)
      if (k >= old_vertex_pairs) k += shift;
  std::vector<int> ids;
  for (int k = 0; k < shift; ++k) ids.push_back(old_vertex_pairs + k);
  contacts_.insert(contacts_.end(), added.begin(), added.end());
  const int first_edge = static_cast<int>(contacts_.size() + edge_contacts_.size());
  for (size_t k = 0; k < added_edges.size(); ++k) ids.push_back(first_edge + static_cast<int>(k));
  edge_contacts_.insert(edge_contacts_.end(), added_edges.begin(), added_edges.end());
  if (!ids.empty()) {
    if (!colours_.last_is_serial) {
      colours_.offsets.push_back(colours_.offsets.back());
      colours_.last_is_serial = true;
    }
    colours_.order.insert(colours_.order.end(), ids.begin(), ids.end());
    colours_.offsets.back() += static_cast<int>(ids.size());
  }
  repaired_pairs_ += ids.size();
  return true;
}

// A stray vertex is pushed to the side of the crossed triangle's plane that
// its edge's other end is on, a thickness clear, by at most `max_push` a
// pass: along the plane's normal, not to the closest point, since it may lie
// beyond the triangle's edges while its edge passes through the face. Few
// pairs (a crossing's rim): one after another, before the coloured pairs,
// which then settle the layers round them.
int SelfCollision::project_way_back(std::vector<Vec3>& x, const std::vector<double>& inv_mass,
                                    const std::vector<std::array<int, 3>>& triangles, double thickness,
                                    double max_push) const {
  int pushed = 0;
  for (const auto& w : tangles_.way_back) {
    const auto& tri = triangles[static_cast<size_t>(w.triangle)];
    Vec3& p = x[static_cast<size_t>(w.vertex)];
    Vec3& a = x[static_cast<size_t>(tri[0])];
    Vec3& b = x[static_cast<size_t>(tri[1])];
    Vec3& c = x[static_cast<size_t>(tri[2])];
    const Vec3 n_raw = (b - a).cross(c - a);
    const double n_len = n_raw.norm();
    if (!(n_len > 1e-18)) continue;
    const Vec3 n = w.side * n_raw / n_len;
    double value = (p - a).dot(n) - thickness;
    if (value >= 0.0) continue;
    value = std::max(value, -max_push);
    const Eigen::Vector3d bary = closest_point_barycentric(p, a, b, c);
    const double wp = inv_mass[static_cast<size_t>(w.vertex)];
    const double w0 = inv_mass[static_cast<size_t>(tri[0])], w1 = inv_mass[static_cast<size_t>(tri[1])],
                 w2 = inv_mass[static_cast<size_t>(tri[2])];
    const double wsum = wp + bary[0] * bary[0] * w0 + bary[1] * bary[1] * w1 + bary[2] * bary[2] * w2;
    if (wsum <= 0.0) continue;
    const Vec3 impulse = n * (-value / wsum);
    p += wp * impulse;
    a -= (bary[0] * w0) * impulse;
    b -= (bary[1] * w1) * impulse;
    c -= (bary[2] * w2) * impulse;
    ++pushed;
  }
  return pushed;
}

int SelfCollision::project(std::vector<Vec3>& x, const std::vector<Vec3>& x_prev,
                           const std::vector<double>& inv_mass,
                           const std::vector<std::array<int, 3>>& triangles, double thickness, double mu,
                           double max_push, ThreadPool& pool) {
  const int stray = project_way_back(x, inv_mass, triangles, thickness, max_push);
  if (contacts_.empty() && edge_contacts_.empty()) return stray;
  std::atomic<int> active{stray};
  const int vertex_pairs = static_cast<int>(contacts_.size());
  // An edge–edge pair: the closest points of the two edges' interiors are
  // pushed apart along the edges' common normal, to the side they were
  // found on, with friction as for a vertex and a face.
  auto solve_edges = [&](int k) {
    const auto& c = edge_contacts_[static_cast<size_t>(k)];
    if (c.normal.x() == 0.0 && c.normal.y() == 0.0 && c.normal.z() == 0.0) return false;  // let go by a repair
    const auto& ea = edges_[static_cast<size_t>(c.edge_a)];
    const auto& eb = edges_[static_cast<size_t>(c.edge_b)];
    Vec3& a = x[static_cast<size_t>(ea[0])];
    Vec3& b = x[static_cast<size_t>(ea[1])];
    Vec3& cc = x[static_cast<size_t>(eb[0])];
    Vec3& d = x[static_cast<size_t>(eb[1])];
    // Most pairs are apart: edge a a thickness beyond edge b along the
    // normal found at the search is at least that far from it.
    if (std::min(a.dot(c.normal), b.dot(c.normal)) - std::max(cc.dot(c.normal), d.dot(c.normal)) >= thickness)
      return false;
    const Vec3 n_raw = (b - a).cross(d - cc);
    const double n_len = n_raw.norm();
    if (n_len < 1e-18) return false;
    double s = 0, t = 0;
    closest_points_of_segments(a, b, cc, d, &s, &t);
    // At an end of either edge the nearest feature is a vertex: the
    // vertex–triangle pairs' business.
    if (s <= 0.0 || s >= 1.0 || t <= 0.0 || t >= 1.0) return false;
    const Vec3 n = (n_raw.dot(c.normal) >= 0.0 ? 1.0 : -1.0) * n_raw / n_len;
    double value = ((a + s * (b - a)) - (cc + t * (d - cc))).dot(n) - thickness;
    if (value >= 0.0) return false;
    value = std::max(value, -max_push);
    const double wa = inv_mass[static_cast<size_t>(ea[0])], wb = inv_mass[static_cast<size_t>(ea[1])];
    const double wc = inv_mass[static_cast<size_t>(eb[0])], wd = inv_mass[static_cast<size_t>(eb[1])];
    const double wsum = (1 - s) * (1 - s) * wa + s * s * wb + (1 - t) * (1 - t) * wc + t * t * wd;
    if (wsum <= 0.0) return false;
    // No vertex moves further than twice the overlap undone (see below).
    const double most = std::max({(1 - s) * wa, s * wb, (1 - t) * wc, t * wd}) / wsum;
    const double scale = most > kMostPushPerOverlap ? kMostPushPerOverlap / most : 1.0;
    Vec3 impulse = n * (-value / wsum);
    const Vec3 rel = ((1 - s) * (a - x_prev[static_cast<size_t>(ea[0])]) + s * (b - x_prev[static_cast<size_t>(ea[1])])) -
                     ((1 - t) * (cc - x_prev[static_cast<size_t>(eb[0])]) + t * (d - x_prev[static_cast<size_t>(eb[1])]));
    impulse += friction_correction(rel - rel.dot(n) * n, -value, mu) / wsum;
    impulse *= scale;
    a += ((1 - s) * wa) * impulse;
    b += (s * wb) * impulse;
    cc -= ((1 - t) * wc) * impulse;
    d -= (t * wd) * impulse;
    return true;
  };
  // Returns whether the pair touched (and was pushed apart).
  auto solve = [&](int k) {
    if (k >= vertex_pairs) return solve_edges(k - vertex_pairs);
    const auto& c = contacts_[static_cast<size_t>(k)];
    if (c.side == 0.0) return false;  // let go by a repair
    const auto& tri = triangles[static_cast<size_t>(c.triangle)];
    Vec3& p = x[static_cast<size_t>(c.vertex)];
    Vec3& a = x[static_cast<size_t>(tri[0])];
    Vec3& bb = x[static_cast<size_t>(tri[1])];
    Vec3& cc = x[static_cast<size_t>(tri[2])];
    const Vec3 n_raw = (bb - a).cross(cc - a);
    // Most pairs are apart: a vertex at least `thickness` in front of the
    // plane, on its side, is at least that far from every point of the
    // triangle, so the closest point is not needed.
    const double front = c.side * (p - a).dot(n_raw);
    const double n_len2 = n_raw.squaredNorm();
    if (front > 0.0 && front * front >= thickness * thickness * n_len2) return false;
    // Nor is it for a vertex beside the triangle in the cloth's surface (its
    // neighbour across an edge of its own triangles): outside the
    // triangle's bounding sphere grown by the thickness, and not more than
    // the thickness behind its plane (where a vertex that crossed is
    // pushed back), it is more than the thickness from every point.
    if (front >= -thickness * std::sqrt(n_len2)) {
      const Vec3 centre = (a + bb + cc) * (1.0 / 3.0);
      const double r2 = std::max({(a - centre).squaredNorm(), (bb - centre).squaredNorm(), (cc - centre).squaredNorm()});
      const double reach = std::sqrt(r2) + thickness;
      if ((p - centre).squaredNorm() > reach * reach) return false;
    }
    const double n_len = std::sqrt(n_len2);
    if (n_len < 1e-18) return false;
    const Vec3 n_side = c.side * n_raw / n_len;
    // Closest point: inside the face the constraint is along the face
    // normal; on an edge or a corner it is along p − q (vertex–edge
    // proximity), but only on the remembered side.
    const Eigen::Vector3d bary = closest_point_barycentric(p, a, bb, cc);
    const Vec3 q = bary[0] * a + bary[1] * bb + bary[2] * cc;
    const Vec3 d = p - q;
    const double along = d.dot(n_side);
    Vec3 dir;
    double value;
    if (bary.minCoeff() > 1e-9) {
      dir = n_side;
      value = along - thickness;
    } else {
      const double dl = d.norm();
      if (along < 0.0 || dl < 1e-15) return false;  // around the edge, not in front of the face
      dir = d / dl;
      value = dl - thickness;
    }
    if (value >= 0.0) return false;
    // No push is larger than one substep's motion could have made the
    // overlap: a vertex deep inside the prism of a badly stretched triangle
    // is pushed back over several substeps, not flung across the scene
    // (which stretches more triangles and feeds a blow-up).
    value = std::max(value, -max_push);
    const double wp = inv_mass[static_cast<size_t>(c.vertex)];
    const double w0 = inv_mass[static_cast<size_t>(tri[0])], w1 = inv_mass[static_cast<size_t>(tri[1])],
                 w2 = inv_mass[static_cast<size_t>(tri[2])];
    const double wsum = wp + bary[0] * bary[0] * w0 + bary[1] * bary[1] * w1 + bary[2] * bary[2] * w2;
    if (wsum <= 0.0) return false;
    // No vertex moves further than twice the overlap undone. Between free
    // vertices none would: each moves its weight's share of it. But where
    // the vertex and two corners are held (pinned, or resting on the body),
    // the closest point can only move with the free corner, by its
    // barycentric weight: a push through a weight of 0.01 would move that
    // corner a hundred times the overlap, and a vertex flung that far in one
    // substep (the toga's fold flung one 68 m) sets the next steps'
    // substeps and searches, and tangles the cloth it lands in. The rest of
    // the overlap is left to the next substeps, and to the hands that hold
    // the rest of the triangle.
    const double most = std::max({wp, bary[0] * w0, bary[1] * w1, bary[2] * w2}) / wsum;
    const double scale = most > kMostPushPerOverlap ? kMostPushPerOverlap / most : 1.0;
    Vec3 impulse = dir * (-value / wsum);
    // Friction against the relative tangential motion in this substep.
    const Vec3 rel = (p - x_prev[static_cast<size_t>(c.vertex)]) -
                     (bary[0] * (a - x_prev[static_cast<size_t>(tri[0])]) +
                      bary[1] * (bb - x_prev[static_cast<size_t>(tri[1])]) +
                      bary[2] * (cc - x_prev[static_cast<size_t>(tri[2])]));
    const Vec3 tangential = rel - rel.dot(dir) * dir;
    impulse += friction_correction(tangential, -value, mu) / wsum;
    impulse *= scale;
    p += wp * impulse;
    a -= (bary[0] * w0) * impulse;
    bb -= (bary[1] * w1) * impulse;
    cc -= (bary[2] * w2) * impulse;
    return true;
  };
  // Touching pairs are counted per run: an atomic per pair would bounce its
  // cache line between the cores.
  auto solve_run = [&](const int* ids, int count) {
    int touching = 0;
    for (int k = 0; k < count; ++k) touching += solve(ids[k]);
    if (touching > 0) active.fetch_add(touching, std::memory_order_relaxed);
  };
  const int groups = colours_.colours();
  for (int g = 0; g < groups; ++g) {
    const int b = colours_.offsets[static_cast<size_t>(g)], e = colours_.offsets[static_cast<size_t>(g) + 1];
    const int* ids = colours_.order.data() + b;
    if (colours_.last_is_serial && g == groups - 1) {
      solve_run(ids, e - b);
      continue;
    }
    // A pair costs 10 to 100 ns: colours of a thousand are worth sharing.
    pool.parallel_for(e - b, [&](int kb, int ke) { solve_run(ids + kb, ke - kb); }, 1024);
  }
  return active.load();
}

}  // namespace drape::runtime
