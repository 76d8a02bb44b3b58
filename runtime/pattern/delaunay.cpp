#include "runtime/pattern/delaunay.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace drape::runtime {
namespace {

// Twice the signed area of (a, b, c): > 0 when counter-clockwise.
double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  const long double abx = b.x() - a.x(), aby = b.y() - a.y();
  const long double acx = c.x() - a.x(), acy = c.y() - a.y();
  return static_cast<double>(abx * acy - aby * acx);
}

// > 0 when d lies strictly inside the circumcircle of the counter-clockwise
// triangle (a, b, c).
double incircle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const long double adx = a.x() - d.x(), ady = a.y() - d.y();
  const long double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const long double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const long double ad = adx * adx + ady * ady;
  const long double bd = bdx * bdx + bdy * bdy;
  const long double cd = cdx * cdx + cdy * cdy;
  return static_cast<double>(adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) +
                             ad * (bdx * cdy - bdy * cdx));
}

// Bookkeeping of a triangulation with adjacency: n[k] is the triangle across
// the edge opposite v[k] (the edge v[k+1] -> v[k+2]), or -1 on the boundary.
struct Tri {
  std::array<int, 3> v;
  std::array<int, 3> n;
};

class Triangulation {
 public:
  explicit Triangulation(std::vector<Vec2>* points) : p_(*points) {}

  std::vector<Tri>& tris() { return t_; }

  void build_adjacency() {
    std::unordered_map<long long, std::pair<int, int>> edges;
    edges.reserve(t_.size() * 3);
    const long long n = static_cast<long long>(p_.size());
    for (int t = 0; t < static_cast<int>(t_.size()); ++t) {
      for (int k = 0; k < 3; ++k) {
        t_[t].n[k] = -1;
        const int a = t_[t].v[(k + 1) % 3], b = t_[t].v[(k + 2) % 3];
        edges[a * n + b] = {t, k};
      }
    }
    for (int t = 0; t < static_cast<int>(t_.size()); ++t) {
      for (int k = 0; k < 3; ++k) {
        const int a = t_[t].v[(k + 1) % 3], b = t_[t].v[(k + 2) % 3];
        auto it = edges.find(b * n + a);
        if (it != edges.end()) t_[t].n[k] = it->second.first;
      }
    }
  }

  // Flips the edge opposite v[k] of t. Afterwards t = (a, b, d) and the
  // neighbour u = (a, d, c), with a = old t.v[k] at index 0 of both.
  void flip(int t, int k) {
    const int u = t_[t].n[k];
    const int a = t_[t].v[k], b = t_[t].v[(k + 1) % 3], c = t_[t].v[(k + 2) % 3];
    const int j = index_of_neighbour(u, t);
    const int d = t_[u].v[j];
    const int n_ab = t_[t].n[(k + 2) % 3];
    const int n_ca = t_[t].n[(k + 1) % 3];
    const int n_bd = t_[u].n[(j + 1) % 3];
    const int n_dc = t_[u].n[(j + 2) % 3];
    t_[t].v = {a, b, d};
    t_[t].n = {n_bd, u, n_ab};
    t_[u].v = {a, d, c};
    t_[u].n = {n_dc, n_ca, t};
    replace_neighbour(n_bd, u, t);
    replace_neighbour(n_ca, t, u);
  }

  // Lawson legalisation: each entry is (triangle, index of the new point).
  void legalize(std::vector<std::pair<int, int>>& stack) {
    while (!stack.empty()) {
      auto [t, k] = stack.back();
      stack.pop_back();
      const int u = t_[t].n[k];
      if (locally_illegal(t, k)) {
        flip(t, k);
        stack.push_back({t, 0});
        stack.push_back({u, 0});
      }
    }
  }

  // Inserts point index p (strictly inside the hull). `hint` speeds the walk.
  bool insert(int p, int* hint) {
    int t = *hint;
    int on_edge = -1;
    if (!locate(p, &t, &on_edge)) return false;
    std::vector<std::pair<int, int>>& stack = stack_;  // reused: one insert per point
    stack.clear();
    if (on_edge < 0) {
      split_triangle(t, p, &stack);
    } else {
      if (t_[t].n[on_edge] < 0) return false;  // on the hull: not an interior point
      split_edge(t, on_edge, p, &stack);
    }
    legalize(stack);
    *hint = t;
    return true;
  }

  // Flips every non-Delaunay edge until none is left (after nodes moved).
  // With `seeds`, only the edges of those triangles are checked first (the
  // ones a move can have made illegal); flips spread from there.
  void make_delaunay(const std::vector<int>* seeds = nullptr) {
    std::vector<std::pair<int, int>> stack;
    if (seeds) {
      stack.reserve(seeds->size() * 3);
      for (int t : *seeds)
        for (int k = 0; k < 3; ++k) stack.push_back({t, k});
    } else {
      stack.reserve(t_.size() * 3);
      for (int t = 0; t < static_cast<int>(t_.size()); ++t)
        for (int k = 0; k < 3; ++k) stack.push_back({t, k});
    }
    size_t budget = 200 * t_.size() + 1000;  // Lawson terminates; this only guards rounding
    while (!stack.empty() && budget-- > 0) {
      auto [t, k] = stack.back();
      stack.pop_back();
      if (!locally_illegal(t, k)) continue;
      const int u = t_[t].n[k];
      flip(t, k);
      for (int j = 0; j < 3; ++j) {
        stack.push_back({t, j});
        stack.push_back({u, j});
      }
    }
  }

 private:
  // True when the edge opposite v[k] of t is not locally Delaunay and can be
  // flipped. Near-cocircular quads (within rounding) count as legal.
  bool locally_illegal(int t, int k) const {
    const int u = t_[t].n[k];
    if (u < 0) return false;
    const int d = t_[u].v[index_of_neighbour(u, t)];
    const int a = t_[t].v[k], b = t_[t].v[(k + 1) % 3], c = t_[t].v[(k + 2) % 3];
    const double l2 = (p_[c] - p_[b]).squaredNorm();
    return incircle(p_[a], p_[b], p_[c], p_[d]) > 1e-10 * l2 * l2 && flippable(t, k, d);
  }

  int index_of_neighbour(int u, int t) const {
    for (int j = 0; j < 3; ++j)
      if (t_[u].n[j] == t) return j;
    return 0;
  }
  void replace_neighbour(int t, int from, int to) {
    if (t < 0) return;
    for (int j = 0; j < 3; ++j)
      if (t_[t].n[j] == from) t_[t].n[j] = to;
  }
  // The quad (a, b, d, c) must be strictly convex for the flip to be valid.
  bool flippable(int t, int k, int d) const {
    const int a = t_[t].v[k], b = t_[t].v[(k + 1) % 3], c = t_[t].v[(k + 2) % 3];
    return orient(p_[a], p_[b], p_[d]) > 0 && orient(p_[a], p_[d], p_[c]) > 0;
  }

  // Visibility walk from *t to the triangle containing p. *on_edge is set to
  // k when p lies on the edge opposite v[k] (within rounding).
  bool locate(int p, int* t, int* on_edge) const {
    const Vec2& q = p_[p];
    int cur = *t;
    int start = 0;
    for (size_t steps = 0; steps < 4 * t_.size() + 16; ++steps) {
      bool moved = false;
      for (int s = 0; s < 3; ++s) {
        const int k = (start + s) % 3;
        const Vec2& a = p_[t_[cur].v[(k + 1) % 3]];
        const Vec2& b = p_[t_[cur].v[(k + 2) % 3]];
        const double o = orient(a, b, q);
        const double scale = (b - a).squaredNorm();
        if (o < -1e-12 * scale) {
          if (t_[cur].n[k] < 0) return false;
          cur = t_[cur].n[k];
          moved = true;
          break;
        }
      }
      start = (start + 1) % 3;
      if (!moved) {
        *t = cur;
        *on_edge = -1;
        for (int k = 0; k < 3; ++k) {
          const Vec2& a = p_[t_[cur].v[(k + 1) % 3]];
          const Vec2& b = p_[t_[cur].v[(k + 2) % 3]];
          if (std::abs(orient(a, b, q)) <= 1e-12 * (b - a).squaredNorm()) *on_edge = k;
        }
        return true;
      }
    }
    return false;
  }

  void split_triangle(int t, int p, std::vector<std::pair<int, int>>* stack) {
    const auto [a, b, c] = t_[t].v;
    const auto [na, nb, nc] = t_[t].n;
    const int t1 = static_cast<int>(t_.size());
    const int t2 = t1 + 1;
    t_[t] = Tri{{p, b, c}, {na, t1, t2}};
    t_.push_back(Tri{{p, c, a}, {nb, t2, t}});
    t_.push_back(Tri{{p, a, b}, {nc, t, t1}});
    replace_neighbour(nb, t, t1);
    replace_neighbour(nc, t, t2);
    stack->push_back({t, 0});
    stack->push_back({t1, 0});
    stack->push_back({t2, 0});
  }

  void split_edge(int t, int k, int p, std::vector<std::pair<int, int>>* stack) {
    const int u = t_[t].n[k];
    const int a = t_[t].v[k], b = t_[t].v[(k + 1) % 3], c = t_[t].v[(k + 2) % 3];
    const int j = index_of_neighbour(u, t);
    const int d = t_[u].v[j];
    const int nt_b = t_[t].n[(k + 1) % 3];  // across (c, a)
    const int nt_c = t_[t].n[(k + 2) % 3];  // across (a, b)
    const int nu_c = t_[u].n[(j + 1) % 3];  // across (b, d)
    const int nu_b = t_[u].n[(j + 2) % 3];  // across (d, c)
    const int tn = static_cast<int>(t_.size());
    const int un = tn + 1;
    t_[t] = Tri{{a, b, p}, {un, tn, nt_c}};
    t_.push_back(Tri{{a, p, c}, {u, nt_b, t}});
    t_[u] = Tri{{d, c, p}, {tn, un, nu_b}};
    t_.push_back(Tri{{d, p, b}, {t, nu_c, u}});
    replace_neighbour(nt_b, t, tn);
    replace_neighbour(nu_c, u, un);
    stack->push_back({t, 2});
    stack->push_back({tn, 1});
    stack->push_back({u, 2});
    stack->push_back({un, 1});
  }

  std::vector<Vec2>& p_;
  std::vector<Tri> t_;
  std::vector<std::pair<int, int>> stack_;
};

}  // namespace

DelaunayResult delaunay_convex(const DelaunayInput& input) {
  DelaunayResult result;
  result.points = input.points;
  const int nb = input.boundary_count;
  const int np = static_cast<int>(result.points.size());
  if (nb < 3 || nb > np) return result;
  auto& pts = result.points;

  // Fan apex: the boundary vertex whose fan has the least degenerate
  // triangle (never a vertex inside a collinear run).
  int apex = 0;
  double best = -1;
  for (int a = 0; a < nb; ++a) {
    double worst = std::numeric_limits<double>::infinity();
    for (int i = 1; i + 1 < nb; ++i) {
      const int b = (a + i) % nb, c = (a + i + 1) % nb;
      worst = std::min(worst, orient(pts[a], pts[b], pts[c]) / (pts[c] - pts[b]).squaredNorm());
      if (worst <= best) break;
    }
    if (worst > best) {
      best = worst;
      apex = a;
    }
  }
  if (best <= 0) return result;

  Triangulation tri(&pts);
  for (int i = 1; i + 1 < nb; ++i) {
    tri.tris().push_back(Tri{{apex, (apex + i) % nb, (apex + i + 1) % nb}, {-1, -1, -1}});
  }
  tri.build_adjacency();
  tri.make_delaunay();

  int hint = 0;
  for (int p = nb; p < np; ++p) {
    if (!tri.insert(p, &hint)) return result;
  }

  if (input.smoothing_sweeps > 0) {
    std::vector<char> movable(static_cast<size_t>(np), 1);
    for (int i = 0; i < nb; ++i) movable[static_cast<size_t>(i)] = 0;
    for (int f : input.fixed) movable[static_cast<size_t>(f)] = 0;
    // One-ring sums and incident triangles, as flat arrays (offsets into
    // one list), refilled each sweep: the flips change the triangles.
    std::vector<Vec2> sum(static_cast<size_t>(np));
    std::vector<int> count(static_cast<size_t>(np)), first(static_cast<size_t>(np) + 1), incident;
    std::vector<int> moved_tris;
    std::vector<char> touched;
    for (int sweep = 0; sweep < input.smoothing_sweeps; ++sweep) {
      const auto& ts = tri.tris();
      std::fill(sum.begin(), sum.end(), Vec2::Zero());
      std::fill(count.begin(), count.end(), 0);
      std::fill(first.begin(), first.end(), 0);
      for (const auto& t : ts)
        for (int k = 0; k < 3; ++k) {
          const int a = t.v[k], b = t.v[(k + 1) % 3];
          ++first[static_cast<size_t>(a) + 1];
          // Each interior edge is seen twice (once per side): fine for a mean.
          sum[static_cast<size_t>(a)] += pts[static_cast<size_t>(b)];
          sum[static_cast<size_t>(b)] += pts[static_cast<size_t>(a)];
          count[static_cast<size_t>(a)] += 1;
          count[static_cast<size_t>(b)] += 1;
        }
      for (int i = 0; i < np; ++i) first[static_cast<size_t>(i) + 1] += first[static_cast<size_t>(i)];
      incident.resize(static_cast<size_t>(first[static_cast<size_t>(np)]));
      {
        std::vector<int> fill(first.begin(), first.end() - 1);
        for (int t = 0; t < static_cast<int>(ts.size()); ++t)
          for (int k = 0; k < 3; ++k) incident[static_cast<size_t>(fill[static_cast<size_t>(ts[t].v[k])]++)] = t;
      }
      touched.assign(ts.size(), 0);
      moved_tris.clear();
      for (int i = nb; i < np; ++i) {
        const auto si = static_cast<size_t>(i);
        if (!movable[si] || count[si] == 0) continue;
        const Vec2 old = pts[si];
        pts[si] = sum[si] / count[si];
        // Keep the move only if no incident triangle flips over.
        bool kept = true;
        for (int q = first[si]; q < first[si + 1]; ++q) {
          const auto& v = ts[static_cast<size_t>(incident[static_cast<size_t>(q)])].v;
          if (orient(pts[static_cast<size_t>(v[0])], pts[static_cast<size_t>(v[1])],
                     pts[static_cast<size_t>(v[2])]) <= 0) {
            pts[si] = old;
            kept = false;
            break;
          }
        }
        if (!kept) continue;
        for (int q = first[si]; q < first[si + 1]; ++q) {
          const int t = incident[static_cast<size_t>(q)];
          if (!touched[static_cast<size_t>(t)]) {
            touched[static_cast<size_t>(t)] = 1;
            moved_tris.push_back(t);
          }
        }
      }
      // Only triangles round a moved point can have become non-Delaunay
      // (their edges and the edges across from them: the flips spread).
      tri.make_delaunay(&moved_tris);
    }
  }

  result.triangles.reserve(tri.tris().size());
  for (const auto& t : tri.tris()) result.triangles.push_back(t.v);
  result.ok = true;
  return result;
}

}  // namespace drape::runtime
