#include <map>
#include "runtime/body/mesh_ops.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace drape::runtime {
namespace {

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

// Joins segments whose ends are keyed by the mesh (or grid) edge they lie on
// into polylines. Each key is shared by at most two segments on a manifold.
struct SegmentChainer {
  struct Seg {
    std::uint64_t key[2];
    Eigen::Vector2d p[2];
  };
  std::vector<Seg> segs;

  std::vector<Loop2> chain() const {
    std::unordered_multimap<std::uint64_t, int> at;
    at.reserve(segs.size() * 2);
    for (int i = 0; i < static_cast<int>(segs.size()); ++i) {
      at.emplace(segs[i].key[0], i);
      at.emplace(segs[i].key[1], i);
    }
    std::vector<char> used(segs.size(), 0);
    std::vector<Loop2> loops;
    auto next_from = [&](std::uint64_t key, int current) {
      auto range = at.equal_range(key);
      for (auto it = range.first; it != range.second; ++it)
        if (it->second != current && !used[it->second]) return it->second;
      return -1;
    };
    for (int start = 0; start < static_cast<int>(segs.size()); ++start) {
      if (used[start]) continue;
      used[start] = 1;
      // Walk forwards from key[1], then backwards from key[0] for open chains.
      std::vector<Eigen::Vector2d> fwd{segs[start].p[0], segs[start].p[1]};
      std::uint64_t key = segs[start].key[1];
      int cur = start;
      bool closed = false;
      while (true) {
        if (key == segs[start].key[0]) { closed = true; break; }
        int n = next_from(key, cur);
        if (n < 0) break;
        used[n] = 1;
        int side = segs[n].key[0] == key ? 1 : 0;
        fwd.push_back(segs[n].p[side]);
        key = segs[n].key[side];
        cur = n;
      }
      if (closed) {
        fwd.pop_back();  // the last point repeats the first
      } else {
        std::vector<Eigen::Vector2d> back;
        key = segs[start].key[0];
        cur = start;
        while (true) {
          int n = next_from(key, cur);
          if (n < 0) break;
          used[n] = 1;
          int side = segs[n].key[0] == key ? 1 : 0;
          back.push_back(segs[n].p[side]);
          key = segs[n].key[side];
          cur = n;
        }
        std::reverse(back.begin(), back.end());
        back.insert(back.end(), fwd.begin(), fwd.end());
        fwd = std::move(back);
      }
      if (fwd.size() >= 3) loops.push_back(std::move(fwd));
    }
    return loops;
  }
};

}  // namespace

std::vector<Eigen::Vector3d> vertex_normals(const TriMesh& mesh) {
  std::vector<Eigen::Vector3d> n(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    Eigen::Vector3d fn = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    for (int k = 0; k < 3; ++k) n[t[k]] += fn;
  }
  for (auto& v : n) {
    double len = v.norm();
    if (len > 0) v /= len;
  }
  return n;
}

MeshTopology check_topology(const TriMesh& mesh) {
  MeshTopology topo;
  // Directed edge counts: an interior edge of an oriented manifold is used
  // once in each direction.
  std::unordered_map<std::uint64_t, std::array<int, 2>> edges;  // [a<b dir, b<a dir]
  edges.reserve(mesh.triangles.size() * 2);
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) ++topo.degenerate_triangles;
    for (int k = 0; k < 3; ++k) {
      int a = t[k], b = t[(k + 1) % 3];
      auto& e = edges[edge_key(a, b)];
      ++e[a < b ? 0 : 1];
    }
  }
  for (const auto& [key, e] : edges) {
    int total = e[0] + e[1];
    if (total == 1) ++topo.boundary_edges;
    else if (total > 2) ++topo.nonmanifold_edges;
    else if (e[0] != 1) ++topo.misoriented_edges;
  }
  // Vertex fans: the triangles round a vertex must form one edge-connected fan.
  const int nv = static_cast<int>(mesh.vertices.size());
  std::vector<std::vector<int>> vt(nv);
  for (int i = 0; i < static_cast<int>(mesh.triangles.size()); ++i)
    for (int k = 0; k < 3; ++k) vt[mesh.triangles[i][k]].push_back(i);
  for (int v = 0; v < nv; ++v) {
    const auto& fan = vt[v];
    if (fan.size() < 2) continue;
    std::vector<int> parent(fan.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    // Two triangles of the fan are joined when they share an edge at v.
    std::unordered_map<int, int> other_at;  // other vertex -> fan index seen
    for (int i = 0; i < static_cast<int>(fan.size()); ++i) {
      const auto& t = mesh.triangles[fan[i]];
      for (int k = 0; k < 3; ++k) {
        int o = t[k];
        if (o == v) continue;
        auto [it, inserted] = other_at.emplace(o, i);
        if (!inserted) parent[find(i)] = find(it->second);
      }
    }
    int roots = 0;
    for (int i = 0; i < static_cast<int>(fan.size()); ++i) roots += find(i) == i;
    if (roots > 1) ++topo.nonmanifold_vertices;
  }
  // Components over shared edges.
  {
    const int nt = static_cast<int>(mesh.triangles.size());
    std::vector<int> parent(nt);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::unordered_map<std::uint64_t, int> first;
    first.reserve(nt * 2);
    for (int i = 0; i < nt; ++i)
      for (int k = 0; k < 3; ++k) {
        auto [it, inserted] =
            first.emplace(edge_key(mesh.triangles[i][k], mesh.triangles[i][(k + 1) % 3]), i);
        if (!inserted) parent[find(i)] = find(it->second);
      }
    for (int i = 0; i < nt; ++i) topo.components += find(i) == i;
  }
  double vol = 0;
  for (const auto& t : mesh.triangles)
    vol += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  topo.signed_volume = vol / 6.0;
  return topo;
}

std::vector<Loop2> cross_section(const TriMesh& mesh, double y) {
  SegmentChainer chainer;
  const auto& v = mesh.vertices;
  for (const auto& t : mesh.triangles) {
    // A vertex at exactly y counts as above, so every crossing edge has one
    // end strictly below and one at or above.
    bool above[3];
    int n_above = 0;
    for (int k = 0; k < 3; ++k) n_above += (above[k] = v[t[k]].y() >= y);
    if (n_above == 0 || n_above == 3) continue;
    SegmentChainer::Seg seg{};
    int found = 0;
    for (int k = 0; k < 3 && found < 2; ++k) {
      int a = t[k], b = t[(k + 1) % 3];
      if (above[k] == above[(k + 1) % 3]) continue;
      const Eigen::Vector3d& pa = v[a];
      const Eigen::Vector3d& pb = v[b];
      double s = (y - pa.y()) / (pb.y() - pa.y());
      Eigen::Vector3d p = pa + s * (pb - pa);
      seg.key[found] = edge_key(a, b);
      seg.p[found] = Eigen::Vector2d(p.x(), p.z());
      ++found;
    }
    if (found == 2) chainer.segs.push_back(seg);
  }
  return chainer.chain();
}

double polygon_area(const Loop2& loop) {
  double a = 0;
  for (size_t i = 0, n = loop.size(); i < n; ++i) {
    const auto& p = loop[i];
    const auto& q = loop[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return std::abs(a) * 0.5;
}

Eigen::Vector2d polygon_centroid(const Loop2& loop) {
  double a = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (size_t i = 0, n = loop.size(); i < n; ++i) {
    const auto& p = loop[i];
    const auto& q = loop[(i + 1) % n];
    double w = p.x() * q.y() - q.x() * p.y();
    a += w;
    c += w * (p + q);
  }
  if (std::abs(a) < 1e-14) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& p : loop) m += p;
    return loop.empty() ? m : Eigen::Vector2d(m / static_cast<double>(loop.size()));
  }
  return c / (3.0 * a);
}

bool point_in_polygon(const Loop2& loop, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, n = loop.size(), j = n - 1; i < n; j = i++) {
    const auto& a = loop[i];
    const auto& b = loop[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

Loop2 convex_hull(Loop2 pts) {
  if (pts.size() < 3) return pts;
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  Loop2 hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

double closed_perimeter(const Loop2& loop) {
  double s = 0;
  for (size_t i = 0, n = loop.size(); i < n; ++i) s += (loop[(i + 1) % n] - loop[i]).norm();
  return s;
}

int weld_vertices(TriMesh* mesh, double tolerance) {
  std::map<std::array<long long, 3>, int> first;
  std::vector<int> target(mesh->vertices.size());
  int merged = 0;
  for (size_t i = 0; i < mesh->vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh->vertices[i];
    const std::array<long long, 3> key{std::llround(v.x() / tolerance), std::llround(v.y() / tolerance),
                                       std::llround(v.z() / tolerance)};
    auto [it, inserted] = first.try_emplace(key, static_cast<int>(i));
    target[i] = it->second;
    if (!inserted) ++merged;
  }
  if (merged == 0) return 0;
  std::vector<std::array<int, 3>> kept;
  kept.reserve(mesh->triangles.size());
  for (auto t : mesh->triangles) {
    for (int& k : t) k = target[static_cast<size_t>(k)];
    if (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) kept.push_back(t);
  }
  mesh->triangles = std::move(kept);
  return merged;
}

const Loop2* loop_around(const std::vector<Loop2>& loops, const Eigen::Vector2d& center) {
  const Loop2* best = nullptr;
  double best_area = -1;
  for (const auto& l : loops)
    if (point_in_polygon(l, center)) {
      // Nested loops (a hole) are rare on bodies; keep the largest container.
      double a = polygon_area(l);
      if (a > best_area) best_area = a, best = &l;
    }
  if (best) return best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& l : loops) {
    double d = (polygon_centroid(l) - center).squaredNorm();
    if (d < best_d) best_d = d, best = &l;
  }
  return best;
}

std::vector<Loop2> contour_grid(const std::vector<double>& f, int nx, int nz, double x0,
                                double z0, double h) {
  SegmentChainer chainer;
  auto node = [nx](int i, int k) { return k * nx + i; };
  auto inside = [&](int n) { return f[n] < 0; };
  auto point_on = [&](int na, int nb) {
    double fa = f[na], fb = f[nb];
    double s = fa / (fa - fb);
    Eigen::Vector2d pa(x0 + (na % nx) * h, z0 + (na / nx) * h);
    Eigen::Vector2d pb(x0 + (nb % nx) * h, z0 + (nb / nx) * h);
    return Eigen::Vector2d(pa + s * (pb - pa));
  };
  for (int k = 0; k + 1 < nz; ++k)
    for (int i = 0; i + 1 < nx; ++i) {
      int c[4] = {node(i, k), node(i + 1, k), node(i + 1, k + 1), node(i, k + 1)};
      int code = 0;
      for (int q = 0; q < 4; ++q) code |= inside(c[q]) << q;
      if (code == 0 || code == 15) continue;
      // Crossing edges in cyclic order; a saddle (two opposite corners in)
      // is split by the centre value.
      std::vector<int> cross_edges;
      for (int q = 0; q < 4; ++q)
        if (inside(c[q]) != inside(c[(q + 1) % 4])) cross_edges.push_back(q);
      auto add = [&](int e0, int e1) {
        SegmentChainer::Seg s{};
        s.key[0] = edge_key(c[e0], c[(e0 + 1) % 4]);
        s.key[1] = edge_key(c[e1], c[(e1 + 1) % 4]);
        s.p[0] = point_on(c[e0], c[(e0 + 1) % 4]);
        s.p[1] = point_on(c[e1], c[(e1 + 1) % 4]);
        chainer.segs.push_back(s);
      };
      if (cross_edges.size() == 2) {
        add(cross_edges[0], cross_edges[1]);
      } else {
        double centre = 0.25 * (f[c[0]] + f[c[1]] + f[c[2]] + f[c[3]]);
        bool centre_in = centre < 0;
        // Corner 0 in and centre agrees: corner 0 and 2 are joined, cut the
        // other two corners off.
        if (inside(c[0]) == centre_in) {
          add(0, 1);
          add(2, 3);
        } else {
          add(3, 0);
          add(1, 2);
        }
      }
    }
  return chainer.chain();
}

}  // namespace drape::runtime
