#include "runtime/body/sdf.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <thread>
#include <unordered_map>

namespace drape::runtime {
namespace {

}  // namespace

// Angle-weighted pseudo-normals of faces, edges and vertices.
struct SdfPseudoNormals {
  std::vector<Eigen::Vector3d> face, vertex;
  std::vector<Eigen::Vector3d> edge;  // 3 per triangle: ab, bc, ca

  explicit SdfPseudoNormals(const TriMesh& m) {
    const int nt = static_cast<int>(m.triangles.size());
    face.resize(nt);
    vertex.assign(m.vertices.size(), Eigen::Vector3d::Zero());
    edge.assign(3 * static_cast<size_t>(nt), Eigen::Vector3d::Zero());
    std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_sum;
    edge_sum.reserve(nt * 2);
    auto key = [](int a, int b) {
      if (a > b) std::swap(a, b);
      return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
    };
    for (int i = 0; i < nt; ++i) {
      const auto& t = m.triangles[i];
      Eigen::Vector3d n = (m.vertices[t[1]] - m.vertices[t[0]])
                              .cross(m.vertices[t[2]] - m.vertices[t[0]]);
      double len = n.norm();
      face[i] = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d& p = m.vertices[t[k]];
        Eigen::Vector3d e1 = m.vertices[t[(k + 1) % 3]] - p;
        Eigen::Vector3d e2 = m.vertices[t[(k + 2) % 3]] - p;
        double c = e1.normalized().dot(e2.normalized());
        double angle = std::acos(std::clamp(c, -1.0, 1.0));
        if (std::isfinite(angle)) vertex[t[k]] += angle * face[i];
        // try_emplace with an explicit zero: Eigen's default-constructed
        // vector (what operator[] would insert) is uninitialised, and the
        // edges' pseudo-normals, so the distance field's sign near the
        // body's edges, came out of whatever the heap held.
        edge_sum.try_emplace(key(t[k], t[(k + 1) % 3]), Eigen::Vector3d::Zero()).first->second += face[i];
      }
    }
    for (int i = 0; i < nt; ++i) {
      const auto& t = m.triangles[i];
      for (int k = 0; k < 3; ++k) edge[3 * i + k] = edge_sum.at(key(t[k], t[(k + 1) % 3]));
    }
  }

  const Eigen::Vector3d& at(const TriMesh& m, int tri, int region) const {
    if (region == 0) return face[tri];
    if (region <= 3) return edge[3 * tri + (region - 1)];
    return vertex[m.triangles[tri][region - 4]];
  }
};

namespace {

template <class F>
void parallel_for(int n, int threads, F&& f) {
  if (threads <= 1 || n < 2) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<int> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (int i = next++; i < n; i = next++) f(i);
    });
  for (auto& th : pool) th.join();
}

}  // namespace

SparseSdf::SparseSdf(const TriMesh& mesh, const TriangleBvh& bvh, const SdfOptions& opt) {
  auto t_start = std::chrono::steady_clock::now();
  if (bvh.empty()) return;
  int threads = opt.threads > 0 ? opt.threads
                                : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  threads = std::min(threads, 16);
  h_ = opt.coarse_spacing;
  inv_h_ = 1.0 / h_;
  refine_ = std::max(1, opt.refine);
  Eigen::Vector3d lo = bvh.box_min().array() - opt.margin;
  Eigen::Vector3d hi = bvh.box_max().array() + opt.margin;
  origin_ = lo;
  nx_ = static_cast<int>(std::ceil((hi.x() - lo.x()) / h_)) + 1;
  ny_ = static_cast<int>(std::ceil((hi.y() - lo.y()) / h_)) + 1;
  nz_ = static_cast<int>(std::ceil((hi.z() - lo.z()) / h_)) + 1;
  grid_max_ = Eigen::Vector3d(nx_ - 1, ny_ - 1, nz_ - 1);
  auto pn_owner = std::make_shared<SdfPseudoNormals>(mesh);
  const SdfPseudoNormals& pn = *pn_owner;
  normals_ = pn_owner;
  mesh_ = &mesh;
  bvh_ = &bvh;
  auto node_index = [&](int i, int j, int k) {
    return (static_cast<size_t>(k) * ny_ + j) * nx_ + i;
  };

  // Unsigned coarse distances and pseudo-normal signs. First on a lattice
  // of every 4th node; blocks of the lattice whose corners are all far from
  // the surface are filled by interpolation (the surface cannot cross them),
  // the rest exactly, each row warm-started from its previous node.
  std::vector<float> dist(static_cast<size_t>(nx_) * ny_ * nz_, -1.0f);
  std::vector<signed char> sign(dist.size(), 1);
  const int S = 4;
  const int lx = (nx_ + S - 2) / S + 1, ly = (ny_ + S - 2) / S + 1, lz = (nz_ + S - 2) / S + 1;
  std::vector<float> lattice(static_cast<size_t>(lx) * ly * lz);
  auto lattice_index = [&](int i, int j, int k) { return (static_cast<size_t>(k) * ly + j) * lx + i; };
  parallel_for(ly * lz, threads, [&](int row) {
    int j = row % ly, k = row / ly;
    TriangleBvh::Closest hint;
    for (int i = 0; i < lx; ++i) {
      Eigen::Vector3d p = origin_ + h_ * S * Eigen::Vector3d(i, j, k);
      hint = bvh.closest_near(p, hint);
      lattice[lattice_index(i, j, k)] = static_cast<float>(std::sqrt(hint.dist2));
    }
  });
  const double block_diag = std::sqrt(3.0) * S * h_;
  const int bx = lx - 1, by = ly - 1, bz = lz - 1;
  parallel_for(by * bz, threads, [&](int row) {
    int bj = row % by, bk = row / by;
    TriangleBvh::Closest hint;
    for (int bi = 0; bi < bx; ++bi) {
      float c[8];
      float cmin = std::numeric_limits<float>::infinity();
      for (int q = 0; q < 8; ++q) {
        c[q] = lattice[lattice_index(bi + (q & 1), bj + ((q >> 1) & 1), bk + (q >> 2))];
        cmin = std::min(cmin, c[q]);
      }
      const bool far = cmin > block_diag + 2 * h_;
      for (int k = bk * S; k <= std::min(bk * S + S, nz_ - 1); ++k)
        for (int j = bj * S; j <= std::min(bj * S + S, ny_ - 1); ++j)
          for (int i = bi * S; i <= std::min(bi * S + S, nx_ - 1); ++i) {
            size_t n = node_index(i, j, k);
            if (dist[n] >= 0) continue;  // shared with a neighbour block
            Eigen::Vector3d p = origin_ + h_ * Eigen::Vector3d(i, j, k);
            if (far) {
              double fx = (i - bi * S) / double(S), fy = (j - bj * S) / double(S),
                     fz = (k - bk * S) / double(S);
              double c00 = c[0] + (c[1] - c[0]) * fx, c10 = c[2] + (c[3] - c[2]) * fx;
              double c01 = c[4] + (c[5] - c[4]) * fx, c11 = c[6] + (c[7] - c[6]) * fx;
              double c0 = c00 + (c10 - c00) * fy, c1 = c01 + (c11 - c01) * fy;
              dist[n] = static_cast<float>(c0 + (c1 - c0) * fz);
              continue;
            }
            hint = bvh.closest_near(p, hint);
            dist[n] = static_cast<float>(std::sqrt(hint.dist2));
            sign[n] = (p - hint.point).dot(pn.at(mesh, hint.triangle, hint.region)) < 0 ? -1 : 1;
          }
    }
  });

  // Flood fill from the border through nodes clear of the surface.
  const float blocked = static_cast<float>(0.75 * h_);
  std::vector<char> outside(dist.size(), 0);
  std::deque<size_t> queue;
  for (int k = 0; k < nz_; ++k)
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) {
        bool border = i == 0 || j == 0 || k == 0 || i == nx_ - 1 || j == ny_ - 1 || k == nz_ - 1;
        size_t n = node_index(i, j, k);
        if (border && dist[n] >= blocked) {
          outside[n] = 1;
          queue.push_back(n);
        }
      }
  const long long strides[3] = {1, nx_, static_cast<long long>(nx_) * ny_};
  while (!queue.empty()) {
    size_t n = queue.front();
    queue.pop_front();
    int i = static_cast<int>(n % nx_), j = static_cast<int>((n / nx_) % ny_),
        k = static_cast<int>(n / (static_cast<size_t>(nx_) * ny_));
    const int idx[3] = {i, j, k}, dims[3] = {nx_, ny_, nz_};
    for (int a = 0; a < 3; ++a)
      for (int s = -1; s <= 1; s += 2) {
        int c = idx[a] + s;
        if (c < 0 || c >= dims[a]) continue;
        size_t m = static_cast<size_t>(static_cast<long long>(n) + s * strides[a]);
        if (!outside[m] && dist[m] >= blocked) {
          outside[m] = 1;
          queue.push_back(m);
        }
      }
  }
  coarse_.resize(dist.size());
  for (size_t n = 0; n < dist.size(); ++n) {
    float s = dist[n] < blocked ? sign[n] : (outside[n] ? 1.0f : -1.0f);
    coarse_[n] = s * dist[n];
  }

  // Cells near the surface get a slot for a fine brick (computed now, or
  // on first touch).
  const int cx = nx_ - 1, cy = ny_ - 1, cz = nz_ - 1;
  slot_.assign(static_cast<size_t>(cx) * cy * cz, -1);
  std::vector<size_t> cells;
  const float band = static_cast<float>(opt.refine_band * h_);
  for (int k = 0; k < cz; ++k)
    for (int j = 0; j < cy; ++j)
      for (int i = 0; i < cx; ++i) {
        float m = std::numeric_limits<float>::infinity();
        for (int c = 0; c < 8; ++c)
          m = std::min(m, dist[node_index(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2))]);
        if (m < band) {
          size_t cell = (static_cast<size_t>(k) * cy + j) * cx + i;
          slot_[cell] = static_cast<std::int32_t>(cells.size());
          cells.push_back(cell);
        }
      }
  const size_t per_brick = static_cast<size_t>(refine_ + 1) * (refine_ + 1) * (refine_ + 1);
  brick_stride_ = (per_brick + 31) / 32 * 32;
  slots_ = cells.size();
  pool_.assign(slots_ * brick_stride_, 0);
  state_ = std::make_unique<std::atomic<unsigned char>[]>(slots_);
  for (size_t s = 0; s < slots_; ++s) state_[s].store(0, std::memory_order_relaxed);
  if (!opt.lazy)
    parallel_for(static_cast<int>(cells.size()), threads, [&](int b) {
      compute_brick(cells[b], pool_.data() + b * brick_stride_);
      state_[b].store(2, std::memory_order_relaxed);
    });

  stats_.coarse_nodes = static_cast<int>(coarse_.size());
  stats_.refinable_cells = static_cast<int>(cells.size());
  stats_.bricks = bricks_computed();
  stats_.bytes = coarse_.size() * sizeof(float) + slot_.size() * sizeof(std::int32_t) +
                 pool_.size() * sizeof(std::int16_t) + slots_;
  stats_.build_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
}

SparseSdf::~SparseSdf() = default;

int SparseSdf::bricks_computed() const {
  int n = 0;
  for (size_t s = 0; s < slots_; ++s) n += state_[s].load(std::memory_order_relaxed) == 2;
  return n;
}

void SparseSdf::compute_brick(size_t cell, std::int16_t* out) const {
  const int cx = nx_ - 1, cy = ny_ - 1;
  const int ci = static_cast<int>(cell % cx), cj = static_cast<int>((cell / cx) % cy),
            ck = static_cast<int>(cell / (static_cast<size_t>(cx) * cy));
  const int r1 = refine_ + 1;
  const double hf = h_ / refine_;
  Eigen::Vector3d base = origin_ + h_ * Eigen::Vector3d(ci, cj, ck);
  TriangleBvh::Closest c;
  for (int k = 0; k < r1; ++k)
    for (int j = 0; j < r1; ++j)
      for (int i0 = 0; i0 < r1; ++i0) {
        // Serpentine order keeps consecutive samples adjacent.
        int i = (j + k) % 2 ? r1 - 1 - i0 : i0;
        Eigen::Vector3d p = base + hf * Eigen::Vector3d(i, j, k);
        c = bvh_->closest_near(p, c);
        double d = std::sqrt(c.dist2);
        double s = (p - c.point).dot(normals_->at(*mesh_, c.triangle, c.region)) < 0 ? -1 : 1;
        const double q = std::clamp(std::round(s * d / kBrickQuantum), -32767.0, 32767.0);
        out[(static_cast<size_t>(k) * r1 + j) * r1 + i] = static_cast<std::int16_t>(q);
      }
}

const std::int16_t* SparseSdf::brick(size_t cell) const {
  const std::int32_t s = slot_[cell];
  if (s < 0) return nullptr;
  std::int16_t* out = const_cast<std::int16_t*>(pool_.data()) + static_cast<size_t>(s) * brick_stride_;
  if (state_[s].load(std::memory_order_acquire) == 2) [[likely]] return out;
  // First touch: the thread that claims the slot computes into the pool and
  // publishes it; one that finds it being computed computes its own copy
  // (the same values) rather than wait.
  unsigned char expected = 0;
  if (state_[s].compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
    compute_brick(cell, out);
    state_[s].store(2, std::memory_order_release);
    return out;
  }
  if (expected == 2) return out;
  thread_local std::vector<std::int16_t> scratch;
  scratch.resize(brick_stride_);
  compute_brick(cell, scratch.data());
  return scratch.data();
}

namespace {
// Trilinear value and gradient (in cell units) from 8 corner values
// v[c], c = i + 2 j + 4 k, at fractions (fx, fy, fz).
template <class T>
inline double trilinear(const T v[8], double fx, double fy, double fz, Eigen::Vector3d* g) {
  const double x0 = v[1] - v[0], x1 = v[3] - v[2], x2 = v[5] - v[4], x3 = v[7] - v[6];
  double c00 = v[0] + x0 * fx, c10 = v[2] + x1 * fx;
  double c01 = v[4] + x2 * fx, c11 = v[6] + x3 * fx;
  double c0 = c00 + (c10 - c00) * fy, c1 = c01 + (c11 - c01) * fy;
  if (g) {
    double dx0 = x0 + (x1 - x0) * fy;
    double dx1 = x2 + (x3 - x2) * fy;
    (*g)[0] = dx0 + (dx1 - dx0) * fz;
    (*g)[1] = (c10 - c00) + ((c11 - c01) - (c10 - c00)) * fz;
    (*g)[2] = c1 - c0;
  }
  return c0 + (c1 - c0) * fz;
}
}  // namespace

double SparseSdf::distance(const Eigen::Vector3d& p, Eigen::Vector3d* normal) const {
  if (coarse_.empty()) {
    if (normal) *normal = Eigen::Vector3d::UnitY();
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::Vector3d u = (p - origin_) * inv_h_;
  const Eigen::Vector3d c = u.cwiseMax(0.0).cwiseMin(grid_max_);
  const int i = std::min(static_cast<int>(c.x()), nx_ - 2);
  const int j = std::min(static_cast<int>(c.y()), ny_ - 2);
  const int k = std::min(static_cast<int>(c.z()), nz_ - 2);
  const double fx = c.x() - i, fy = c.y() - j, fz = c.z() - k;
  const size_t cell = (static_cast<size_t>(k) * (ny_ - 1) + j) * (nx_ - 1) + i;
  Eigen::Vector3d g;
  Eigen::Vector3d* grad = normal ? &g : nullptr;
  double d;
  if (const std::int16_t* b = brick(cell)) {
    const int r = refine_, r1 = refine_ + 1;
    const double sx = fx * r, sy = fy * r, sz = fz * r;
    const int a = std::min(static_cast<int>(sx), r - 1);
    const int bb = std::min(static_cast<int>(sy), r - 1);
    const int cc = std::min(static_cast<int>(sz), r - 1);
    const std::int16_t* o = b + (cc * r1 + bb) * r1 + a;
    const int dy = r1, dz = r1 * r1;
    const std::int16_t v[8] = {o[0],      o[1],      o[dy],      o[dy + 1],
                               o[dz],     o[dz + 1], o[dz + dy], o[dz + dy + 1]};
    d = trilinear(v, sx - a, sy - bb, sz - cc, grad) * kBrickQuantum;
  } else {
    const float* o = coarse_.data() + (static_cast<size_t>(k) * ny_ + j) * nx_ + i;
    const size_t dy = nx_, dz = static_cast<size_t>(nx_) * ny_;
    const float v[8] = {o[0],      o[1],      o[dy],      o[dy + 1],
                        o[dz],     o[dz + 1], o[dz + dy], o[dz + dy + 1]};
    d = trilinear(v, fx, fy, fz, grad);
  }
  if (u == c) {  // inside the grid: the common case
    if (normal) {
      const double len2 = g.squaredNorm();
      *normal = len2 > 0 ? Eigen::Vector3d(g / std::sqrt(len2)) : Eigen::Vector3d::UnitY();
    }
    return d;
  }
  const Eigen::Vector3d out = u - c;
  if (normal) {
    g = out + g.normalized() * 1e-9;
    *normal = g.normalized();
  }
  return d + out.norm() * h_;
}

}  // namespace drape::runtime
