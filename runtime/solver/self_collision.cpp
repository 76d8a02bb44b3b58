#include "runtime/solver/self_collision.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

#include "runtime/solver/constraints.h"

namespace drape::runtime {

namespace {

inline std::uint32_t cell_hash(int ix, int iy, int iz) {
  const auto ux = static_cast<std::uint32_t>(ix), uy = static_cast<std::uint32_t>(iy),
             uz = static_cast<std::uint32_t>(iz);
  return (ux * 73856093u) ^ (uy * 19349663u) ^ (uz * 83492791u);
}

// Boxes of the mean size a single box may span (a 16 x 16 x 16 block), and
// the candidate triangles kept per vertex (the nearest): both bound the search's cost
// when the cloth is crumpled into a pile or something has gone wrong.
constexpr double kMaxCellsPerBox = 4096.0;
constexpr size_t kMaxPairsPerVertex = 48;
// The search's layout (see build()): how far triangle boxes are grown, as a
// multiple of the mean half-size of the vertices' query boxes; the cell
// size, as a multiple of a mean triangle box so grown; and the hash table's
// buckets per triangle.
constexpr double kReachOverMeanQuery = 1.0;
constexpr double kCellOverGrownBox = 1.5;
constexpr int kBucketsPerTriangle = 2;

inline int cell_of(double v, double inv_cell) { return static_cast<int>(std::floor(v * inv_cell)); }

}  // namespace

void SelfCollision::build(const std::vector<Vec3>& x, const std::vector<Vec3>& x_end,
                          const std::vector<std::array<int, 3>>& triangles, double pad, double thickness,
                          ThreadPool& pool) {
  ++builds_;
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
    neighbour_offsets_.assign(1, 0);
    neighbours_.clear();
    for (auto& list : around) {
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
      neighbours_.insert(neighbours_.end(), list.begin(), list.end());
      neighbour_offsets_.push_back(static_cast<int>(neighbours_.size()));
    }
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
  }
  });
  double extent_sum = 0;  // of the swept, padded boxes
  double size_sum = 0;    // of the triangles themselves, without motion or padding
  for (const auto& sz : triangle_sizes_) {
    if (std::isfinite(sz[0])) extent_sum += sz[0];
    size_sum += sz[1];
  }

  // Spatial hash of the triangle boxes: a counting sort into buckets, filled
  // in triangle order so that the lists (and the pairs) are deterministic.
  // Cells at least the size of a triangle: when most of the cloth rests, the
  // mean swept box is tiny, and the few boxes that move fast (a thrown end)
  // would otherwise cover thousands of cells each.
  const double box_size = std::max({extent_sum / nt, size_sum / nt, 1e-6});
  // Each triangle is listed in the cells of its box grown by `reach`, the
  // half-size of a typical vertex's query box: a vertex whose query box is
  // no larger than that finds every triangle box its own box overlaps in
  // the one cell holding its box's centre, and reads one bucket instead of
  // the two to eight its box spans. (A box overlaps another only if its
  // centre is within its half-size of it.) Larger query boxes read the
  // cells of their box shrunk by `reach`. The hits are tested against the
  // triangles' own boxes, so they are the same whatever `reach` is.
  // Cells 1.5 times a grown box: listing each triangle in more, smaller
  // cells costs more than the fewer boxes a query then reads (the 128²
  // bench, 124 searches: 1.7 s at 1.5, 1.7–1.9 s at 1, 2.1 s at 0.6; with
  // boxes grown by twice the mean query, 1.9–2.4 s; before, with cells
  // twice the mean box and queries reading every cell their box spans,
  // 1.8–2.1 s).
  // (A runaway vertex's box counts as at most a few triangles' size, so
  // that it cannot make every cell huge.)
  const double half_cap = 4.0 * std::max(size_sum / nt, 1e-6);
  double half_sum = 0;
  for (int p = 0; p < nv; ++p) {
    const Box& pb = vertex_box_[static_cast<size_t>(p)];
    const double half = 0.5 * (pb.hi - pb.lo).maxCoeff() + thickness;
    if (std::isfinite(half)) half_sum += std::min(half, half_cap);
  }
  const double reach = kReachOverMeanQuery * half_sum / nv;
  const double cell = kCellOverGrownBox * (box_size + 2.0 * reach);
  const double inv_cell = 1.0 / cell;
  size_t table = 1;
  while (table < static_cast<size_t>(kBucketsPerTriangle * nt)) table <<= 1;
  const std::uint32_t mask = static_cast<std::uint32_t>(table - 1);
  bucket_offsets_.resize(table + 1);
  // Visits the buckets of the cells a box, grown by `grow` (negative:
  // shrunk, to no less than its centre), overlaps; a box that is not
  // finite visits none.
  auto for_cells = [&](const Box& bx, double grow, auto&& fn) {
    if (!bx.lo.allFinite() || !bx.hi.allFinite()) return;
    // A box spanning more cells than a few triangles' worth belongs to a
    // runaway vertex (or a torn cloth): it takes no part in self-contact
    // this step, so one bad vertex cannot make the search quadratic.
    const double span = ((bx.hi - bx.lo).array() / box_size + 2.0).prod();
    if (span > kMaxCellsPerBox) return;
    const Vec3 mid = 0.5 * (bx.lo + bx.hi);
    const Vec3 lo = (bx.lo.array() - grow).min(mid.array()), hi = (bx.hi.array() + grow).max(mid.array());
    const int x0 = cell_of(lo.x(), inv_cell), x1 = cell_of(hi.x(), inv_cell);
    const int y0 = cell_of(lo.y(), inv_cell), y1 = cell_of(hi.y(), inv_cell);
    const int z0 = cell_of(lo.z(), inv_cell), z1 = cell_of(hi.z(), inv_cell);
    for (int ix = x0; ix <= x1; ++ix)
      for (int iy = y0; iy <= y1; ++iy)
        for (int iz = z0; iz <= z1; ++iz) fn(cell_hash(ix, iy, iz) & mask);
  };
  // Each thread counts, then lists, the triangles of its own contiguous
  // range; a bucket holds the first range's triangles, then the second's,
  // so its list is in triangle order whatever the thread count.
  const int hash_chunks = pool.chunks_for(nt);
  chunk_cursors_.resize(static_cast<size_t>(hash_chunks));
  pool.parallel_chunks(nt, [&](int c, int first, int last) {
    auto& count = chunk_cursors_[static_cast<size_t>(c)];
    count.assign(table, 0);
    for (int t = first; t < last; ++t)
      for_cells(triangle_box_[static_cast<size_t>(t)], reach, [&](std::uint32_t h) { ++count[h]; });
  });
  int listed = 0;
  for (size_t h = 0; h < table; ++h) {
    bucket_offsets_[h] = listed;
    for (auto& cursor : chunk_cursors_) {
      const int count = cursor[h];
      cursor[h] = listed;
      listed += count;
    }
  }
  bucket_offsets_[table] = listed;
  bucket_entries_.resize(static_cast<size_t>(listed));
  pool.parallel_chunks(nt, [&](int c, int first, int last) {
    auto& cursor = chunk_cursors_[static_cast<size_t>(c)];
    for (int t = first; t < last; ++t) {
      const Box& tb = triangle_box_[static_cast<size_t>(t)];
      const BucketEntry entry{{tb.lo.x(), tb.lo.y(), tb.lo.z()}, {tb.hi.x(), tb.hi.y(), tb.hi.z()}, t};
      for_cells(tb, reach, [&](std::uint32_t h) { bucket_entries_[static_cast<size_t>(cursor[h]++)] = entry; });
    }
  });

  // Query every vertex box (grown by the thickness) against the hash.
  const int chunks = pool.chunks_for(nv);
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
            const Box& pb = vertex_box_[static_cast<size_t>(p)];
            Box qb{pb.lo.array() - thickness, pb.hi.array() + thickness};
            const Vec3& xp = x[static_cast<size_t>(p)];
            const Vec3 move_p = x_end[static_cast<size_t>(p)] - xp;
            found.clear();
            // The boxes that overlap the query's, tested without branches
            // (which the pattern of hits makes unpredictable), gathering
            // hits into `overlapping`; a triangle listed in two of the
            // buckets read is taken once below.
            const double q_lo[3] = {qb.lo.x(), qb.lo.y(), qb.lo.z()};
            const double q_hi[3] = {qb.hi.x(), qb.hi.y(), qb.hi.z()};
            size_t hits = 0;
            for_cells(qb, -reach, [&](std::uint32_t h) {
              const int kb = bucket_offsets_[h], ke = bucket_offsets_[h + 1];
              const size_t room = hits + static_cast<size_t>(ke - kb);
              if (overlapping.size() < room) overlapping.resize(2 * room);
              for (int k = kb; k < ke; ++k) {
                const BucketEntry& en = bucket_entries_[static_cast<size_t>(k)];
                const bool hit = (q_lo[0] <= en.hi[0]) & (q_lo[1] <= en.hi[1]) & (q_lo[2] <= en.hi[2]) &
                                 (q_hi[0] >= en.lo[0]) & (q_hi[1] >= en.lo[1]) & (q_hi[2] >= en.lo[2]);
                overlapping[hits] = en.triangle;
                hits += hit;
              }
            });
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
            // In triangle order, whatever the order the cells were visited
            // in; once each (a triangle whose own cells share a bucket is
            // listed in that bucket twice).
            std::sort(found.begin(), found.end(), [](int l, int r) { return (l < 0 ? ~l : l) < (r < 0 ? ~r : r); });
            found.erase(std::unique(found.begin(), found.end()), found.end());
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
      });
  for (int c = 0; c < chunks; ++c) contacts_.insert(contacts_.end(), per_thread_[static_cast<size_t>(c)].begin(),
                                                   per_thread_[static_cast<size_t>(c)].end());

  // Colour the pairs: a colour's pairs share no vertex.
  std::vector<std::array<int, 4>> sets(contacts_.size());
  for (size_t k = 0; k < contacts_.size(); ++k) {
    const auto& tri = triangles[static_cast<size_t>(contacts_[k].triangle)];
    sets[k] = {contacts_[k].vertex, tri[0], tri[1], tri[2]};
  }
  colours_ = colour_constraints(sets, nv);
}

bool SelfCollision::valid(const std::vector<Vec3>& x, const Vec3& frame_offset, ThreadPool& pool) const {
  if (vertex_box_.size() != x.size()) return false;
  const int n = static_cast<int>(x.size());
  std::vector<char> ok(static_cast<size_t>(pool.chunks_for(n)), 1);
  pool.parallel_chunks(n, [&](int c, int b, int e) {
    for (int i = b; i < e; ++i) {
      const Box& bx = vertex_box_[static_cast<size_t>(i)];
      const Vec3 p = x[static_cast<size_t>(i)] - frame_offset;
      if ((p.array() < bx.lo.array()).any() || (p.array() > bx.hi.array()).any()) {
        ok[static_cast<size_t>(c)] = 0;
        return;
      }
    }
  });
  return std::all_of(ok.begin(), ok.end(), [](char c) { return c != 0; });
}

int SelfCollision::project(std::vector<Vec3>& x, const std::vector<Vec3>& x_prev,
                           const std::vector<double>& inv_mass,
                           const std::vector<std::array<int, 3>>& triangles, double thickness, double mu,
                           double max_push, ThreadPool& pool) {
  if (contacts_.empty()) return 0;
  std::atomic<int> active{0};
  // Returns whether the pair touched (and was pushed apart).
  auto solve = [&](int k) {
    const auto& c = contacts_[static_cast<size_t>(k)];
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
    Vec3 impulse = dir * (-value / wsum);
    // Friction against the relative tangential motion in this substep.
    const Vec3 rel = (p - x_prev[static_cast<size_t>(c.vertex)]) -
                     (bary[0] * (a - x_prev[static_cast<size_t>(tri[0])]) +
                      bary[1] * (bb - x_prev[static_cast<size_t>(tri[1])]) +
                      bary[2] * (cc - x_prev[static_cast<size_t>(tri[2])]));
    const Vec3 tangential = rel - rel.dot(dir) * dir;
    impulse += friction_correction(tangential, -value, mu) / wsum;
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
