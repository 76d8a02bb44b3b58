#include "runtime/solver/cloth_solver.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>

#include <Eigen/Core>
#include <utility>

#include "runtime/solver/coloring.h"
#include "runtime/solver/constraints.h"
#include "runtime/solver/self_collision.h"
#include "runtime/solver/thread_pool.h"

namespace drape::runtime {

namespace {

struct Attachment {
  Vec3 from = Vec3::Zero();
  Vec3 to = Vec3::Zero();
  double weight = 1.0;
  bool active = false;
};

// A weight at or above this is a hard pin: the node is moved exactly onto
// its target and takes no corrections from other constraints.
constexpr double kHardWeight = 0.999;
// A soft attachment of weight w is a spring of stiffness
// k = m ω² w / (1 − w): at w = ½ the node alone would oscillate at 50 Hz
// about its target, i.e. it follows within a few substeps, and as w → 0 the
// pull fades smoothly to nothing.
constexpr double kSoftOmega = 2.0 * 3.14159265358979323846 * 50.0;
// The strain-driven substep factor stays within [1, kMaxBoost].
constexpr double kMaxBoost = 2.0;
// Parallel grains (constraints per colour below which a colour runs on one
// thread), by what a constraint costs: a triangle's stretch or a dihedral
// about 50 ns, a strain-limit check a few. The strain clamp's colours (a few
// thousand edges each at 128²) are worth sharing too: at a grain of 8192
// they all ran on one thread, 0.8 s of the bench's 4.4 s, against 0.44 s
// shared.
constexpr int kGrainStretch = 1024;
constexpr int kGrainBending = 1024;
constexpr int kGrainStrainLimit = 1024;
// Passes of the clamp in settle_strain(), per strain_limit_iterations: a
// column of cloth hanging from the friction of the layers round it (a
// wrap's first turn) is stretched again by contact along its whole length
// every substep, and a Gauss–Seidel pass shortens it only a few edges deep
// (wrap_around at draft quality ended at 4.18 % of a 4 % limit with the last
// substep's 16 passes; 32 more after contact gave 3.98 %).
constexpr int kSettlePasses = 8;
// settle_strain(): at most this many rounds of the clamp and the contacts
// after it (a strip over a 5 cm bar came within its limit after 64, from
// 5.6 %: 4.9 % after 4, 4.2 % after 16; one round left it at 5.6 %).
constexpr int kSettleRounds = 64;
// ... and no more once a round takes less than this off the worst edge's
// strain: where layers cross, the clamp and the self-contact pull against
// each other, and 64 rounds of it dragged the Kshatriya's front open at 6 cm
// (0.01 % stopped the strip over a bar at 4.05 %).
constexpr double kSettleGain = 1e-5;
// Inverse-mass scale, in the self-contact pass, of a vertex touching a collider.
constexpr double kSupportedMassScale = 0.01;
constexpr int kTangleLookEvery = 4;

// Adds the wall time since the last lap to a phase's total.
class PhaseClock {
 public:
  PhaseClock() : t_(std::chrono::steady_clock::now()) {}
  void lap(double* total) {
    const auto now = std::chrono::steady_clock::now();
    *total += std::chrono::duration<double>(now - t_).count();
    t_ = now;
  }

 private:
  std::chrono::steady_clock::time_point t_;
};

// Reorders each array of per-constraint data into the colouring's order and
// makes that order the identity.
template <class... Arrays>
void store_in_colour_order(ColouredOrder* order, Arrays&... arrays) {
  auto permute = [&](auto& array) {
    const auto copy = array;
    for (size_t k = 0; k < order->order.size(); ++k) array[k] = copy[static_cast<size_t>(order->order[k])];
  };
  (permute(arrays), ...);
  std::iota(order->order.begin(), order->order.end(), 0);
}

void atomic_max(std::atomic<double>& target, double value) {
  double cur = target.load(std::memory_order_relaxed);
  while (value > cur && !target.compare_exchange_weak(cur, value, std::memory_order_relaxed)) {
  }
}

}  // namespace

struct ClothSolver::Impl {
  Impl(ClothMesh m, ClothMaterial mt, SolverOptions o)
      : mesh(std::move(m)), mat(mt), opt(o), pool(o.threads) {}

  ClothMesh mesh;
  ClothMaterial mat;
  SolverOptions opt;
  ThreadPool pool;

  std::vector<Vec3> x, v, x_prev, x_end;
  // Each vertex's acceleration over the last step, and its velocity at that
  // step's start: the self-collision boxes extrapolate with them.
  std::vector<Vec3> accel, v_step_start;
  // The frame of the last self-collision search: it moves with the cloth's
  // mean velocity and acceleration then (a falling cloth's boxes stay the
  // size of its relative motion, a resting cloth's frame stands still), and
  // the search holds, across steps, until a vertex leaves its box.
  Vec3 frame_velocity = Vec3::Zero(), frame_accel = Vec3::Zero();
  double time = 0.0;        // simulated time at the start of the current step
  double search_time = 0.0;  // simulated time of the last search
  bool searched = false;
  std::vector<int> escaped;  // the vertices that left their search boxes, at the last look
  // Where the cloth has passed through itself (untangle.h), looked for at
  // the start of every step while the last look found a crossing, and every
  // kTangleLookEvery-th step while it did not.
  std::unique_ptr<TangleFinder> tangle_finder;
  long long tangle_look = 0;
  bool tangled = false;
  std::vector<Vec3> normal;  // unit vertex normals, refreshed each step (for air drag)
  std::vector<double> mass, inv_mass;
  std::vector<double> contact_inv_mass;  // inv_mass, scaled down where a collider supports the vertex

  std::vector<std::array<int, 3>> stretch_tris;  // the mesh's triangles, in colour order
  std::vector<TriangleRest> tri_rest;
  std::vector<double> alpha_u, alpha_v, alpha_s;  // compliances, m/N per unit area: 1/(k A)
  ColouredOrder tri_colours;

  std::vector<std::array<int, 2>> edges;
  std::vector<double> edge_rest;
  ColouredOrder edge_colours;

  std::vector<std::array<int, 4>> bends;  // (a, b, c, d): edge a–b, opposite corners c, d
  std::vector<IsometricStencil> bend_stencil;
  std::vector<double> bend_alpha;       // compliance of the model in use
  std::vector<double> bend_rest_angle;  // dihedral rest angle (0: flat)
  std::vector<double> bend_lambda;      // multipliers within a substep (3 per bend), when iterating
  ColouredOrder bend_colours;

  // Long-range attachments from each free vertex to its nearest hard pins
  // (CSR), rebuilt when the set of hard pins changes.
  static constexpr int kTethersPerVertex = 4;
  // The piece of cloth each vertex belongs to (triangles joined by a
  // vertex): a vertex is tethered only to pins of its own piece.
  std::vector<int> piece;
  std::vector<int> tether_offsets, tether_pin;
  std::vector<double> tether_length;
  bool tethers_dirty = true;

  std::vector<Attachment> attachments;
  std::vector<int> attached_nodes;  // the active ones, in attach() order
  std::vector<const Collider*> colliders;

  SelfCollision self;
  SolverStats stats;
  double mean_edge = 0.0;
  double strain_boost = 1.0;
  std::atomic<double> worst_strain{0.0};

  void build();
  void build_tethers();
  void update_normals();
  double substep_displacement() const;
  // The distance cloth keeps from itself: the material's thickness, but at
  // least a fraction of the mesh spacing, because a coarse mesh's edges can
  // cross between vertices that stay clear of each other's faces.
  double self_thickness() const { return std::max(mat.thickness, opt.self_thickness_fraction * mean_edge); }
  int choose_substeps(double dt);
  void substep(double h, double frac_end, bool last);
  // Gauss–Seidel passes of the strain clamp (edges longer than `limit` ×
  // rest are shortened), stopping early when a pass clamps none.
  void clamp_strain(double limit, int iterations, bool track_worst);
  // Pushes vertices out of the colliders and above the ground, with friction
  // against the motion since x_prev; flags the supported ones in contact_inv_mass.
  void body_contact();
  int settle_strain();
  // Projects constraints colour by colour: run(ids, count) gets runs of
  // constraint indices, the runs of one colour in parallel. A colour with
  // fewer than `grain` constraints is one run: below that, waking the other
  // thread costs more than it saves (cheap constraints want a larger grain).
  template <class Run>
  void for_colour_runs(const ColouredOrder& order, int grain, Run&& run);
  // Like for_colours, but two constraints of a colour at a time: pair(a, b)
  // for the constraints at 2j and 2j + 1 of the colour, one(a) for an odd
  // one out and for the serial colour, whose constraints may share
  // particles. The pairs are the same whatever the thread count.
  template <class Pair, class One>
  void for_colour_pairs(const ColouredOrder& order, int grain, Pair&& pair, One&& one);
  template <class Fn>
  void for_colours(const ColouredOrder& order, int grain, Fn&& fn) {
    for_colour_runs(order, grain, [&](const int* ids, int count) {
      for (int k = 0; k < count; ++k) fn(ids[k]);
    });
  }
};

void ClothSolver::Impl::build() {
  const int nv = static_cast<int>(mesh.positions.size());
  x = mesh.positions;
  v.assign(static_cast<size_t>(nv), Vec3::Zero());
  x_prev = x;
  x_end = x;
  accel.assign(static_cast<size_t>(nv), Vec3(0.0, opt.gravity, 0.0));
  v_step_start = v;
  mass.assign(static_cast<size_t>(nv), 0.0);
  attachments.assign(static_cast<size_t>(nv), Attachment{});

  // Triangles: rest frames, lumped masses, stretch compliances.
  const auto& tris = mesh.triangles;
  tri_rest.resize(tris.size());
  alpha_u.resize(tris.size());
  alpha_v.resize(tris.size());
  alpha_s.resize(tris.size());
  for (size_t t = 0; t < tris.size(); ++t) {
    const auto& tri = tris[t];
    const TriangleRest r = triangle_rest(mesh.rest_uv[static_cast<size_t>(tri[0])], mesh.rest_uv[static_cast<size_t>(tri[1])],
                                         mesh.rest_uv[static_cast<size_t>(tri[2])]);
    tri_rest[t] = r;
    for (int k = 0; k < 3; ++k) mass[static_cast<size_t>(tri[static_cast<size_t>(k)])] += mat.density * r.area / 3.0;
    const double area = std::max(r.area, 1e-12);
    alpha_u[t] = 1.0 / (std::max(mat.stretch_warp, 1e-9) * area);
    alpha_v[t] = 1.0 / (std::max(mat.stretch_weft, 1e-9) * area);
    alpha_s[t] = 1.0 / (std::max(mat.shear, 1e-9) * area);
  }
  inv_mass.resize(static_cast<size_t>(nv));
  contact_inv_mass.assign(static_cast<size_t>(nv), 0.0);
  for (int i = 0; i < nv; ++i) {
    // A vertex in no triangle gets a token mass so that it still falls.
    if (mass[static_cast<size_t>(i)] <= 0.0) mass[static_cast<size_t>(i)] = 1e-6;
    inv_mass[static_cast<size_t>(i)] = 1.0 / mass[static_cast<size_t>(i)];
  }
  tri_colours = colour_constraints(tris, nv);
  // The pieces: union-find over the triangles' corners, each piece named by
  // its lowest vertex.
  piece.resize(static_cast<size_t>(nv));
  for (int i = 0; i < nv; ++i) piece[static_cast<size_t>(i)] = i;
  auto root = [&](int i) {
    while (piece[static_cast<size_t>(i)] != i) i = piece[static_cast<size_t>(i)] = piece[static_cast<size_t>(piece[static_cast<size_t>(i)])];
    return i;
  };
  for (const auto& tri : tris)
    for (int k = 1; k < 3; ++k) {
      const int a = root(tri[0]), b = root(tri[static_cast<size_t>(k)]);
      if (a != b) piece[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
    }
  for (int i = 0; i < nv; ++i) piece[static_cast<size_t>(i)] = root(i);

  // Edges and the bending stencils across interior edges.
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> edge_faces;  // -> (triangle, opposite)
  for (size_t t = 0; t < tris.size(); ++t) {
    const auto& tri = tris[t];
    for (int k = 0; k < 3; ++k) {
      const int a = tri[static_cast<size_t>(k)], b = tri[static_cast<size_t>((k + 1) % 3)];
      const int c = tri[static_cast<size_t>((k + 2) % 3)];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back({static_cast<int>(t), c});
    }
  }
  edges.clear();
  edge_rest.clear();
  bends.clear();
  bend_alpha.clear();
  bend_stencil.clear();
  bend_rest_angle.clear();
  double edge_sum = 0.0;
  for (const auto& [key, faces] : edge_faces) {
    const int a = key.first, b = key.second;
    const double rest = (mesh.rest_uv[static_cast<size_t>(a)] - mesh.rest_uv[static_cast<size_t>(b)]).norm();
    edges.push_back({a, b});
    edge_rest.push_back(rest);
    edge_sum += rest;
    if (faces.size() >= 2) {
      const int c = faces[0].second, d = faces[1].second;
      const double area = tri_rest[static_cast<size_t>(faces[0].first)].area +
                          tri_rest[static_cast<size_t>(faces[1].first)].area;
      if (area <= 0.0 || rest <= 0.0) continue;
      auto uv3 = [&](int i) {
        return Vec3(mesh.rest_uv[static_cast<size_t>(i)].x(), mesh.rest_uv[static_cast<size_t>(i)].y(), 0.0);
      };
      const IsometricStencil st = isometric_stencil(uv3(a), uv3(b), uv3(c), uv3(d));
      const double k_edge = opt.bending_model == BendingModel::kIsometric
                                ? std::max(mat.bending, 1e-12) * 3.0 / area * kIsometricScale
                                : std::max(mat.bending, 1e-12) * kDihedralScale * rest * rest / area;
      bends.push_back({a, b, c, d});
      bend_stencil.push_back(st);
      bend_alpha.push_back(1.0 / k_edge);
      bend_rest_angle.push_back(0.0);
    }
  }
  mean_edge = edges.empty() ? 0.01 : edge_sum / static_cast<double>(edges.size());
  edge_colours = colour_constraints(edges, nv);
  bend_colours = colour_constraints(bends, nv);
  // Constraint data in colour order, so that each colour's pass reads it
  // front to back (the order of projection, and so the result, is the same).
  stretch_tris = tris;
  store_in_colour_order(&tri_colours, stretch_tris, tri_rest, alpha_u, alpha_v, alpha_s);
  store_in_colour_order(&edge_colours, edges, edge_rest);
  store_in_colour_order(&bend_colours, bends, bend_stencil, bend_alpha, bend_rest_angle);
  stats.colours = tri_colours.colours() + edge_colours.colours() + bend_colours.colours();
}

template <class Run>
void ClothSolver::Impl::for_colour_runs(const ColouredOrder& order, int grain, Run&& run) {
  const int groups = order.colours();
  for (int g = 0; g < groups; ++g) {
    const int b = order.offsets[static_cast<size_t>(g)], e = order.offsets[static_cast<size_t>(g) + 1];
    const int* ids = order.order.data() + b;
    if (order.last_is_serial && g == groups - 1) {
      run(ids, e - b);
      continue;
    }
    pool.parallel_for(e - b, [&](int kb, int ke) { run(ids + kb, ke - kb); }, grain);
  }
}

template <class Pair, class One>
void ClothSolver::Impl::for_colour_pairs(const ColouredOrder& order, int grain, Pair&& pair, One&& one) {
  const int groups = order.colours();
  for (int g = 0; g < groups; ++g) {
    const int b = order.offsets[static_cast<size_t>(g)], e = order.offsets[static_cast<size_t>(g) + 1];
    const int* ids = order.order.data() + b;
    const int n = e - b;
    if (order.last_is_serial && g == groups - 1) {
      for (int k = 0; k < n; ++k) one(ids[k]);
      continue;
    }
    pool.parallel_for(
        (n + 1) / 2,
        [&](int jb, int je) {
          for (int j = jb; j < je; ++j) {
            if (2 * j + 1 < n)
              pair(ids[2 * j], ids[2 * j + 1]);
            else
              one(ids[2 * j]);
          }
        },
        std::max(1, grain / 2));
  }
}

void ClothSolver::Impl::update_normals() {
  const int nv = static_cast<int>(x.size());
  normal.assign(static_cast<size_t>(nv), Vec3::Zero());
  for (const auto& t : mesh.triangles) {
    const Vec3 n = (x[static_cast<size_t>(t[1])] - x[static_cast<size_t>(t[0])])
                       .cross(x[static_cast<size_t>(t[2])] - x[static_cast<size_t>(t[0])]);
    for (int i : t) normal[static_cast<size_t>(i)] += n;
  }
  pool.parallel_for(nv, [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      const double len = normal[static_cast<size_t>(i)].norm();
      normal[static_cast<size_t>(i)] = len > 0.0 ? Vec3(normal[static_cast<size_t>(i)] / len) : Vec3::Zero();
    }
  });
}

void ClothSolver::Impl::build_tethers() {
  tethers_dirty = false;
  const int nv = static_cast<int>(x.size());
  std::vector<int> pins;
  for (int node : attached_nodes)
    if (attachments[static_cast<size_t>(node)].weight >= kHardWeight) pins.push_back(node);
  std::sort(pins.begin(), pins.end());
  tether_offsets.assign(static_cast<size_t>(nv) + 1, 0);
  tether_pin.clear();
  tether_length.clear();
  if (pins.empty()) return;
  const int k = std::min<int>(kTethersPerVertex, static_cast<int>(pins.size()));
  std::vector<int> pin_of(static_cast<size_t>(nv) * static_cast<size_t>(k), -1);
  std::vector<double> len_of(pin_of.size(), 0.0);
  // Half the strain limit of slack: cloth hanging from its pins stretches
  // by no more than that overall, so one edge's share of the solver's error
  // on top still stays within the limit.
  const double limit = 1.0 + 0.5 * std::max(0.0, mat.strain_limit);
  pool.parallel_for(nv, [&](int b, int e) {
    std::vector<std::pair<double, int>> best;
    for (int i = b; i < e; ++i) {
      if (inv_mass[static_cast<size_t>(i)] <= 0.0) continue;
      best.clear();
      const Vec2& ui = mesh.rest_uv[static_cast<size_t>(i)];
      for (int p : pins)
        if (piece[static_cast<size_t>(p)] == piece[static_cast<size_t>(i)])
          best.push_back({(mesh.rest_uv[static_cast<size_t>(p)] - ui).norm(), p});
      const int kept = std::min(k, static_cast<int>(best.size()));
      std::partial_sort(best.begin(), best.begin() + kept, best.end());
      for (int j = 0; j < kept; ++j) {
        pin_of[static_cast<size_t>(i * k + j)] = best[static_cast<size_t>(j)].second;
        len_of[static_cast<size_t>(i * k + j)] = best[static_cast<size_t>(j)].first * limit;
      }
    }
  }, 256);
  for (int i = 0; i < nv; ++i) {
    for (int j = 0; j < k; ++j)
      if (pin_of[static_cast<size_t>(i * k + j)] >= 0) {
        tether_pin.push_back(pin_of[static_cast<size_t>(i * k + j)]);
        tether_length.push_back(len_of[static_cast<size_t>(i * k + j)]);
      }
    tether_offsets[static_cast<size_t>(i) + 1] = static_cast<int>(tether_pin.size());
  }
}

double ClothSolver::Impl::substep_displacement() const {
  if (opt.max_substep_displacement > 0.0) return opt.max_substep_displacement;
  return std::max(mat.thickness, 0.35 * mean_edge);
}

int ClothSolver::Impl::choose_substeps(double dt) {
  // The fastest vertex (or attachment target) must not move more than the
  // allowed displacement in one substep.
  const int nv = static_cast<int>(x.size());
  std::atomic<double> vmax{0.0};
  pool.parallel_for(nv, [&](int b, int e) {
    double m = 0.0;
    for (int i = b; i < e; ++i) m = std::max(m, v[static_cast<size_t>(i)].squaredNorm());
    atomic_max(vmax, m);
  });
  double speed = std::sqrt(vmax.load());
  for (int node : attached_nodes) {
    const Attachment& a = attachments[static_cast<size_t>(node)];
    speed = std::max(speed, (a.to - a.from).norm() / dt);
  }
  // Add what gravity alone adds over the step.
  speed += std::abs(opt.gravity) * dt;
  const double n_speed = std::ceil(speed * dt / substep_displacement());
  const double n_strain = std::ceil(opt.min_substeps * strain_boost);
  const double n = std::max(n_speed, n_strain);
  return static_cast<int>(std::clamp(n, static_cast<double>(std::max(1, opt.min_substeps)),
                                     static_cast<double>(std::max(opt.min_substeps, opt.max_substeps))));
}

void ClothSolver::Impl::clamp_strain(double limit, int iterations, bool track_worst) {
  for (int it = 0; it < iterations; ++it) {
    std::atomic<int> clamped{0};
    for_colour_runs(edge_colours, kGrainStrainLimit, [&](const int* ids, int count) {
      // Counted per run: an atomic per clamped edge would bounce its cache
      // line between the cores.
      int run_clamped = 0;
      double run_worst = 0.0;
      for (int k = 0; k < count; ++k) {
        const int e = ids[k];
        const auto& ed = edges[static_cast<size_t>(e)];
        Vec3& xa = x[static_cast<size_t>(ed[0])];
        Vec3& xb = x[static_cast<size_t>(ed[1])];
        const double max_len = edge_rest[static_cast<size_t>(e)] * limit;
        // Most edges are within the limit: compare squared lengths first.
        if ((xa - xb).squaredNorm() <= max_len * max_len) continue;
        const double wa = inv_mass[static_cast<size_t>(ed[0])], wb = inv_mass[static_cast<size_t>(ed[1])];
        if (wa + wb <= 0.0) continue;
        Vec3 n;
        const double c = edge_length_value(xa, xb, max_len, &n);
        if (c <= 0.0) continue;
        ++run_clamped;
        if (track_worst && it == 0) run_worst = std::max(run_worst, (c + max_len) / edge_rest[static_cast<size_t>(e)] - 1.0);
        const double sc = c / (wa + wb);
        xa -= (wa * sc) * n;
        xb += (wb * sc) * n;
      }
      if (run_clamped > 0) clamped.fetch_add(run_clamped, std::memory_order_relaxed);
      if (run_worst > 0.0) atomic_max(worst_strain, run_worst);
    });
    // Stop once a pass found nothing to clamp (the count does not depend on
    // the thread count, so neither does the number of passes).
    if (clamped.load() == 0) break;
  }
}

void ClothSolver::Impl::body_contact() {
  const int nv = static_cast<int>(x.size());
  const double th = mat.thickness, mu = mat.friction;
  const bool ground = opt.ground && std::isfinite(opt.ground_height);
  const double ground_y = opt.ground_height + th;
  if (colliders.empty() && !ground) {
    contact_inv_mass = inv_mass;
  } else {
    pool.parallel_for(nv, [&](int b, int e) {
      for (int i = b; i < e; ++i) {
        contact_inv_mass[static_cast<size_t>(i)] = inv_mass[static_cast<size_t>(i)];
        if (inv_mass[static_cast<size_t>(i)] <= 0.0) continue;
        Vec3& p = x[static_cast<size_t>(i)];
        for (const Collider* col : colliders) {
          Vec3 n;
          const double d = col->distance(p, &n);
          if (d >= th) continue;
          contact_inv_mass[static_cast<size_t>(i)] = kSupportedMassScale * inv_mass[static_cast<size_t>(i)];
          const double pen = th - d;
          p += pen * n;
          const Vec3 motion = p - x_prev[static_cast<size_t>(i)];
          p += friction_correction(motion - motion.dot(n) * n, pen, mu);
        }
        if (ground && p.y() < ground_y) {
          contact_inv_mass[static_cast<size_t>(i)] = kSupportedMassScale * inv_mass[static_cast<size_t>(i)];
          const double pen = ground_y - p.y();
          p.y() = ground_y;
          Vec3 motion = p - x_prev[static_cast<size_t>(i)];
          motion.y() = 0.0;
          p += friction_correction(motion, pen, mu);
        }
      }
    });
  }
}

int ClothSolver::Impl::settle_strain() {
  // No motion to take friction against: the corrections are tiny and the
  // velocities are left as the last substep made them.
  // The contacts projected after the clamp stretch a few edges again (a
  // vertex pushed out of the body or off a layer pulls its neighbours), so
  // the two take turns, the contacts last, until no edge is over the limit
  // (or kSettleRounds rounds: where layers cross, the self-contact and the
  // clamp pull against each other for ever).
  const double limit = std::max(0.0, mat.strain_limit);
  auto worst_edge = [&] {
    double worst = 0.0;
    for (size_t e = 0; e < edges.size(); ++e)
      if (edge_rest[e] > 0.0)
        worst = std::max(worst, (x[static_cast<size_t>(edges[e][0])] - x[static_cast<size_t>(edges[e][1])]).norm() / edge_rest[e] - 1.0);
    return worst;
  };
  double last_worst = std::numeric_limits<double>::infinity();
  for (int round = 0; round < kSettleRounds; ++round) {
    x_prev = x;
    clamp_strain(1.0 + 0.99 * limit, opt.strain_limit_iterations * kSettlePasses, false);
    body_contact();
    if (opt.self_collision)
      self.project(x, x_prev, contact_inv_mass, mesh.triangles, self_thickness(), mat.friction,
                   self_thickness() + opt.self_contact_push_substeps * substep_displacement(), pool);
    const double worst = worst_edge();
    if (worst <= limit || worst > last_worst - kSettleGain) return round + 1;
    last_worst = worst;
  }
  return kSettleRounds;
}

void ClothSolver::Impl::substep(double h, double frac_end, bool last) {
  const int nv = static_cast<int>(x.size());
  const double air = std::max(0.0, 1.0 - mat.damping * h);
  const double g = opt.gravity;
  const double inv_h2 = 1.0 / (h * h);
  const double beta = opt.internal_damping;

  // Predict: gravity, air damping and drag on free vertices. The drag is
  // integrated implicitly (v_n ← v_n / (1 + c |v_n| h)) so it never reverses.
  const double v_cap = substep_displacement() / h;
  const double drag = opt.air_drag > 0.0 ? 0.5 * 1.2 * opt.air_drag / std::max(mat.density, 1e-6) : 0.0;
  PhaseClock clock;
  auto& sec = stats.seconds;
  pool.parallel_for(nv, [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      x_prev[static_cast<size_t>(i)] = x[static_cast<size_t>(i)];
      if (inv_mass[static_cast<size_t>(i)] <= 0.0) continue;
      Vec3& vi = v[static_cast<size_t>(i)];
      vi.y() += g * h;
      vi *= air;
      // No vertex moves more than the allowed displacement in one substep:
      // when the substep count is at its cap this bleeds energy rather
      // than let contacts tunnel and the cloth blow up.
      if (const double sq = vi.squaredNorm(); sq > v_cap * v_cap) vi *= v_cap / std::sqrt(sq);
      if (drag > 0.0) {
        const Vec3& n = normal[static_cast<size_t>(i)];
        const double vn = vi.dot(n);
        vi -= (vn - vn / (1.0 + drag * std::abs(vn) * h)) * n;
      }
      x[static_cast<size_t>(i)] += vi * h;
    }
  });

  // Attachments: hard pins sit on their target; soft ones pull towards it.
  for (int node : attached_nodes) {
    const Attachment& a = attachments[static_cast<size_t>(node)];
    const Vec3 target = a.from + (a.to - a.from) * frac_end;
    Vec3& p = x[static_cast<size_t>(node)];
    if (a.weight >= kHardWeight) {
      p = target;
    } else if (a.weight > 0.0) {
      const double m = mass[static_cast<size_t>(node)];
      const double k = m * kSoftOmega * kSoftOmega * a.weight / (1.0 - a.weight);
      const double alpha_tilde = inv_h2 / k;
      const double w = inv_mass[static_cast<size_t>(node)];
      p += (target - p) * (w / (w + alpha_tilde));
    }
  }

  clock.lap(&sec.predict);

  // Project stretch: warp, weft and shear of each triangle in its pattern
  // frame, two triangles of a colour at a time (they share no vertex).
  const auto& tris = mesh.triangles;
  auto stretch_one = [&](int t) {
    const auto& tri = stretch_tris[static_cast<size_t>(t)];
    const TriangleRest& r = tri_rest[static_cast<size_t>(t)];
    if (r.area <= 0.0) return;
    const double w[3] = {inv_mass[static_cast<size_t>(tri[0])], inv_mass[static_cast<size_t>(tri[1])],
                         inv_mass[static_cast<size_t>(tri[2])]};
    if (w[0] + w[1] + w[2] <= 0.0) return;
    Vec3& p0 = x[static_cast<size_t>(tri[0])];
    Vec3& p1 = x[static_cast<size_t>(tri[1])];
    Vec3& p2 = x[static_cast<size_t>(tri[2])];
    const Vec3& q0 = x_prev[static_cast<size_t>(tri[0])];
    const Vec3& q1 = x_prev[static_cast<size_t>(tri[1])];
    const Vec3& q2 = x_prev[static_cast<size_t>(tri[2])];
    const TriangleStrainCorrection d = triangle_strain_pass(
        r, w, r.wu[0] * p0 + r.wu[1] * p1 + r.wu[2] * p2, r.wv[0] * p0 + r.wv[1] * p1 + r.wv[2] * p2,
        r.wu[0] * q0 + r.wu[1] * q1 + r.wu[2] * q2, r.wv[0] * q0 + r.wv[1] * q1 + r.wv[2] * q2,
        alpha_u[static_cast<size_t>(t)], alpha_v[static_cast<size_t>(t)], alpha_s[static_cast<size_t>(t)], h, beta,
        opt.membrane_compression, opt.membrane_jam);
    p0 += w[0] * (r.wu[0] * d.u + r.wv[0] * d.v);
    p1 += w[1] * (r.wu[1] * d.u + r.wv[1] * d.v);
    p2 += w[2] * (r.wu[2] * d.u + r.wv[2] * d.v);
  };
  auto stretch_pair = [&](int ta, int tb) {
    const auto& ia = stretch_tris[static_cast<size_t>(ta)];
    const auto& ib = stretch_tris[static_cast<size_t>(tb)];
    const TriangleRest& ra = tri_rest[static_cast<size_t>(ta)];
    const TriangleRest& rb = tri_rest[static_cast<size_t>(tb)];
    double wa[3], wb[3];
    for (int k = 0; k < 3; ++k) {
      wa[k] = inv_mass[static_cast<size_t>(ia[static_cast<size_t>(k)])];
      wb[k] = inv_mass[static_cast<size_t>(ib[static_cast<size_t>(k)])];
    }
    if (ra.area <= 0.0 || rb.area <= 0.0 || wa[0] + wa[1] + wa[2] <= 0.0 || wb[0] + wb[1] + wb[2] <= 0.0) {
      stretch_one(ta);
      stretch_one(tb);
      return;
    }
    Lane2 w[3], wu[3], wv[3];
    Vec3x2 p[3], q[3];
    for (int k = 0; k < 3; ++k) {
      const auto ks = static_cast<size_t>(k);
      w[k] = Lane2::of(wa[k], wb[k]);
      wu[k] = Lane2::of(ra.wu[ks], rb.wu[ks]);
      wv[k] = Lane2::of(ra.wv[ks], rb.wv[ks]);
      p[k] = Vec3x2::of(x[static_cast<size_t>(ia[ks])], x[static_cast<size_t>(ib[ks])]);
      q[k] = Vec3x2::of(x_prev[static_cast<size_t>(ia[ks])], x_prev[static_cast<size_t>(ib[ks])]);
    }
    const StrainCorrection<Vec3x2> d = triangle_strain_pass_t<Lane2, Vec3x2>(
        wu, wv, w, wu[0] * p[0] + wu[1] * p[1] + wu[2] * p[2], wv[0] * p[0] + wv[1] * p[1] + wv[2] * p[2],
        wu[0] * q[0] + wu[1] * q[1] + wu[2] * q[2], wv[0] * q[0] + wv[1] * q[1] + wv[2] * q[2],
        Lane2::of(alpha_u[static_cast<size_t>(ta)], alpha_u[static_cast<size_t>(tb)]),
        Lane2::of(alpha_v[static_cast<size_t>(ta)], alpha_v[static_cast<size_t>(tb)]),
        Lane2::of(alpha_s[static_cast<size_t>(ta)], alpha_s[static_cast<size_t>(tb)]), h, beta,
        opt.membrane_compression, opt.membrane_jam);
    for (int k = 0; k < 3; ++k) {
      const Vec3x2 dx = w[k] * (wu[k] * d.u + wv[k] * d.v);
      x[static_cast<size_t>(ia[static_cast<size_t>(k)])] += dx.lane(0);
      x[static_cast<size_t>(ib[static_cast<size_t>(k)])] += dx.lane(1);
    }
  };
  for_colour_pairs(tri_colours, kGrainStretch, stretch_pair, stretch_one);

  clock.lap(&sec.stretch);

  // Project bending. Several XPBD iterations (multipliers accumulated over
  // them) can be asked for: bending corrections spread along the cloth one
  // stencil per pass, so a long free overhang needs more passes (or
  // substeps) than stretch does to reach its true stiffness.
  const int bend_iterations = std::max(1, opt.bending_iterations);
  if (bend_iterations > 1) bend_lambda.assign(bends.size() * 3, 0.0);
  for (int bit = 0; bit < bend_iterations; ++bit) {
  if (opt.bending_model == BendingModel::kDihedral && bend_iterations == 1) {
    // The dihedral angle towards its rest angle, two edges of a colour at a
    // time. No XPBD damping here: with bending's large compliance it would
    // swamp the restoring term and leave the cloth limp.
    auto bend_one = [&](int e) {
      const auto& s4 = bends[static_cast<size_t>(e)];
      double w[4];
      Vec3 p[4];
      for (int k = 0; k < 4; ++k) {
        w[k] = inv_mass[static_cast<size_t>(s4[static_cast<size_t>(k)])];
        p[k] = x[static_cast<size_t>(s4[static_cast<size_t>(k)])];
      }
      if (w[0] + w[1] + w[2] + w[3] <= 0.0) return;
      dihedral_bending_pass<double, Vec3>(p, w, bend_rest_angle[static_cast<size_t>(e)],
                                          bend_alpha[static_cast<size_t>(e)] * inv_h2);
      for (int k = 0; k < 4; ++k) x[static_cast<size_t>(s4[static_cast<size_t>(k)])] = p[k];
    };
    auto bend_pair = [&](int ea, int eb) {
      const auto& sa = bends[static_cast<size_t>(ea)];
      const auto& sb = bends[static_cast<size_t>(eb)];
      double wa[4], wb[4];
      for (int k = 0; k < 4; ++k) {
        wa[k] = inv_mass[static_cast<size_t>(sa[static_cast<size_t>(k)])];
        wb[k] = inv_mass[static_cast<size_t>(sb[static_cast<size_t>(k)])];
      }
      if (wa[0] + wa[1] + wa[2] + wa[3] <= 0.0 || wb[0] + wb[1] + wb[2] + wb[3] <= 0.0) {
        bend_one(ea);
        bend_one(eb);
        return;
      }
      Lane2 w[4];
      Vec3x2 p[4];
      for (int k = 0; k < 4; ++k) {
        w[k] = Lane2::of(wa[k], wb[k]);
        p[k] = Vec3x2::of(x[static_cast<size_t>(sa[static_cast<size_t>(k)])], x[static_cast<size_t>(sb[static_cast<size_t>(k)])]);
      }
      dihedral_bending_pass<Lane2, Vec3x2>(
          p, w, Lane2::of(bend_rest_angle[static_cast<size_t>(ea)], bend_rest_angle[static_cast<size_t>(eb)]),
          Lane2::of(bend_alpha[static_cast<size_t>(ea)] * inv_h2, bend_alpha[static_cast<size_t>(eb)] * inv_h2));
      for (int k = 0; k < 4; ++k) {
        x[static_cast<size_t>(sa[static_cast<size_t>(k)])] = p[k].lane(0);
        x[static_cast<size_t>(sb[static_cast<size_t>(k)])] = p[k].lane(1);
      }
    };
    for_colour_pairs(bend_colours, kGrainBending, bend_pair, bend_one);
  } else if (opt.bending_model == BendingModel::kDihedral) {
    // The dihedral angle towards its rest angle, with multipliers
    // accumulated over the passes.
    for_colours(bend_colours, kGrainBending, [&](int e) {
      const auto& s4 = bends[static_cast<size_t>(e)];
      double w[4];
      for (int k = 0; k < 4; ++k) w[k] = inv_mass[static_cast<size_t>(s4[static_cast<size_t>(k)])];
      if (w[0] + w[1] + w[2] + w[3] <= 0.0) return;
      Vec3* p[4];
      for (int k = 0; k < 4; ++k) p[k] = &x[static_cast<size_t>(s4[static_cast<size_t>(k)])];
      std::array<Vec3, 4> grad;
      const double theta = dihedral_angle(*p[0], *p[1], *p[2], *p[3], &grad);
      const double c = theta - bend_rest_angle[static_cast<size_t>(e)];
      double sw = 0.0;
      for (int k = 0; k < 4; ++k) sw += w[k] * grad[static_cast<size_t>(k)].squaredNorm();
      // No XPBD damping here: with bending's large compliance it would
      // swamp the restoring term and leave the cloth limp.
      double* lambda = bend_iterations > 1 ? &bend_lambda[static_cast<size_t>(e) * 3] : nullptr;
      const double dl = xpbd_delta_lambda(c, lambda ? *lambda : 0.0, sw, bend_alpha[static_cast<size_t>(e)] * inv_h2,
                                          0.0, 0.0);
      if (lambda) *lambda += dl;
      for (int k = 0; k < 4; ++k) *p[k] += (w[k] * dl) * grad[static_cast<size_t>(k)];
    });
  } else {
  // The isometric model's curvature vector towards zero.
  for_colours(bend_colours, kGrainBending, [&](int e) {
    const auto& s4 = bends[static_cast<size_t>(e)];
    const IsometricStencil& st = bend_stencil[static_cast<size_t>(e)];
    double w[4];
    double sw = 0.0;
    for (int k = 0; k < 4; ++k) {
      w[k] = inv_mass[static_cast<size_t>(s4[static_cast<size_t>(k)])];
      sw += w[k] * st.k[static_cast<size_t>(k)] * st.k[static_cast<size_t>(k)];
    }
    if (sw <= 0.0) return;
    Vec3* p[4];
    for (int k = 0; k < 4; ++k) p[k] = &x[static_cast<size_t>(s4[static_cast<size_t>(k)])];
    const Vec3 c = isometric_bending_value(st, *p[0], *p[1], *p[2], *p[3]);
    const double alpha = bend_alpha[static_cast<size_t>(e)];
    const double at = alpha * inv_h2;
    Vec3 dl;
    if (bend_iterations > 1) {
      Eigen::Map<Vec3> lambda(&bend_lambda[static_cast<size_t>(e) * 3]);
      dl = (-c - at * lambda) / (sw + at);
      lambda += dl;
    } else {
      dl = -c / (sw + at);
    }
    for (int k = 0; k < 4; ++k) *p[k] += (w[k] * st.k[static_cast<size_t>(k)]) * dl;
  });
  }
  }

  clock.lap(&sec.bending);

  // Long-range attachments to the hard pins.
  if (!tether_pin.empty()) {
    pool.parallel_for(nv, [&](int b, int e) {
      for (int i = b; i < e; ++i)
        for (int k = tether_offsets[static_cast<size_t>(i)]; k < tether_offsets[static_cast<size_t>(i) + 1]; ++k)
          tether_project(x[static_cast<size_t>(tether_pin[static_cast<size_t>(k)])], tether_length[static_cast<size_t>(k)],
                         &x[static_cast<size_t>(i)]);
    });
  }

  clock.lap(&sec.tethers);

  // Strain limit: no edge longer than (1 + strain_limit) × its rest length.
  // The last substep of a step clamps harder: its state is what the caller
  // sees (and writes out). It clamps to 99% of the limit: contact,
  // projected after it, may stretch an edge by a hair again.
  const double limit = 1.0 + (last ? 0.99 : 1.0) * std::max(0.0, mat.strain_limit);
  const int clamp_iterations = opt.strain_limit_iterations * (last ? 4 : 1);
  clamp_strain(limit, clamp_iterations, true);

  clock.lap(&sec.strain_limit);

  body_contact();

  clock.lap(&sec.contact);

  // Self-contact, last, so that layers stay in order whatever the other
  // projections did. Vertices resting on a collider are made 100× heavier
  // here, so a stack is pushed up from what supports it rather than into it.
  if (opt.self_collision) {
    int active = 0;
    for (int it = 0; it < std::max(1, opt.self_collision_iterations); ++it)
      active = self.project(x, x_prev, contact_inv_mass, tris, self_thickness(), mat.friction,
                            self_thickness() + opt.self_contact_push_substeps * substep_displacement(), pool);
    stats.active_self_contacts = active;
  }
  clock.lap(&sec.self_contact);

  // Velocities from the positions.
  const double inv_h = 1.0 / h;
  pool.parallel_for(nv, [&](int b, int e) {
    for (int i = b; i < e; ++i)
      v[static_cast<size_t>(i)] = (x[static_cast<size_t>(i)] - x_prev[static_cast<size_t>(i)]) * inv_h;
  });
  clock.lap(&sec.predict);
}

ClothSolver::ClothSolver(ClothMesh mesh, ClothMaterial material, SolverOptions options)
    : impl_(std::make_unique<Impl>(std::move(mesh), material, options)) {
  impl_->build();
}

ClothSolver::~ClothSolver() = default;

void ClothSolver::add_collider(const Collider* collider) {
  if (collider) impl_->colliders.push_back(collider);
}

void ClothSolver::attach(int node, const Eigen::Vector3d& from, const Eigen::Vector3d& to, double weight) {
  if (node < 0 || node >= static_cast<int>(impl_->x.size())) return;
  Attachment& a = impl_->attachments[static_cast<size_t>(node)];
  if (!a.active) impl_->attached_nodes.push_back(node);
  const bool was_hard = a.active && a.weight >= kHardWeight;
  if (was_hard != (weight >= kHardWeight)) impl_->tethers_dirty = true;
  a.active = true;
  a.from = from;
  a.to = to;
  a.weight = std::clamp(weight, 0.0, 1.0);
  impl_->inv_mass[static_cast<size_t>(node)] = a.weight >= kHardWeight ? 0.0 : 1.0 / impl_->mass[static_cast<size_t>(node)];
}

void ClothSolver::detach(int node) {
  if (node < 0 || node >= static_cast<int>(impl_->x.size())) return;
  Attachment& a = impl_->attachments[static_cast<size_t>(node)];
  if (!a.active) return;
  if (a.weight >= kHardWeight) impl_->tethers_dirty = true;
  a.active = false;
  auto& list = impl_->attached_nodes;
  list.erase(std::find(list.begin(), list.end(), node));
  impl_->inv_mass[static_cast<size_t>(node)] = 1.0 / impl_->mass[static_cast<size_t>(node)];
}

bool ClothSolver::attached(int node) const {
  if (node < 0 || node >= static_cast<int>(impl_->x.size())) return false;
  return impl_->attachments[static_cast<size_t>(node)].active;
}

void ClothSolver::step(double dt) {
  Impl& s = *impl_;
  if (!(dt > 0.0)) return;
  if (s.tethers_dirty) s.build_tethers();
  if (s.opt.air_drag > 0.0) s.update_normals();
  const int n = s.choose_substeps(dt);
  const double h = dt / n;
  s.worst_strain.store(0.0);
  const int nv = static_cast<int>(s.x.size());

  // Self-collision candidates: each vertex's box spans where it is and where
  // it would be at the end of the step if it kept the acceleration it had
  // over the last step, padded by what one substep may add. The boxes are
  // taken in a frame moving with the cloth's mean velocity and acceleration
  // at the search: a sheet falling as a whole has boxes the size of its
  // relative motion, not of its fall, and a resting cloth's frame stands
  // still, so its search holds over many steps. A search is made again only
  // when a vertex has left its box.
  auto frame_shift = [&](double since_search) {
    return Vec3(s.frame_velocity * since_search + 0.5 * since_search * since_search * s.frame_accel);
  };
  auto search = [&](double elapsed) {
    PhaseClock clock;
    const double remaining = dt - elapsed;
    s.search_time = s.time + elapsed;
    s.searched = true;
    s.frame_velocity = Vec3::Zero();
    s.frame_accel = Vec3::Zero();
    long long free_count = 0;
    for (int i = 0; i < nv; ++i)
      if (s.inv_mass[static_cast<size_t>(i)] > 0.0) {
        s.frame_velocity += s.v[static_cast<size_t>(i)];
        s.frame_accel += s.accel[static_cast<size_t>(i)];
        ++free_count;
      }
    if (free_count > 0) {
      s.frame_velocity /= static_cast<double>(free_count);
      s.frame_accel /= static_cast<double>(free_count);
    }
    const Vec3 shift = frame_shift(remaining);
    const double half_t2 = 0.5 * remaining * remaining;
    s.pool.parallel_for(nv, [&](int b, int e) {
      for (int i = b; i < e; ++i)
        s.x_end[static_cast<size_t>(i)] = s.x[static_cast<size_t>(i)] + s.v[static_cast<size_t>(i)] * remaining +
                                          half_t2 * s.accel[static_cast<size_t>(i)] - shift;
    });
    for (int node : s.attached_nodes)
      s.x_end[static_cast<size_t>(node)] = s.attachments[static_cast<size_t>(node)].to - shift;
    s.self.set_edge_edge(s.opt.edge_edge_at_boundary, s.opt.edge_edge_at_creases);
    // Paths in time only for repairs (SelfCollision::build says why).
    const bool repairing = s.opt.self_contact_repair_most > 0;
    s.self.build(s.x, s.x_end, s.mesh.triangles, 2.0 * s.self_thickness(), s.self_thickness(), s.pool,
                 repairing ? remaining : 0.0);
    clock.lap(&s.stats.seconds.self_search);
  };
  // Whether the last search still holds: no vertex has left its box (with
  // repairs on: or strayed from its path in time), or only a few have and
  // the search is repaired for them (each given a box and a path from where
  // it is to where it is now predicted to be at the end of the step, in the
  // search's frame).
  auto still_valid = [&](double elapsed) {
    PhaseClock clock;
    const Vec3 now_shift = frame_shift(s.time + elapsed - s.search_time);
    const int most = std::max(0, s.opt.self_contact_repair_most);
    const double since_search = s.time + elapsed - s.search_time;
    const int count = s.self.escaped(s.x, now_shift, s.pool, most, &s.escaped, since_search);
    bool valid = count == 0;
    if (!valid && count <= most) {
      const double remaining = dt - elapsed;
      const double half_t2 = 0.5 * remaining * remaining;
      const Vec3 end_shift = frame_shift(s.time + dt - s.search_time);
      for (int i : s.escaped) {
        const auto k = static_cast<size_t>(i);
        s.x_end[k] = s.attachments[k].active ? Vec3(s.attachments[k].to - end_shift)
                                             : Vec3(s.x[k] + s.v[k] * remaining + half_t2 * s.accel[k] - end_shift);
      }
      // An escaped vertex has usually just been kicked (by a push, a hand,
      // the body): its predicted path is long (tens of centimetres in a
      // step) and would pair it with half the cloth. Its new box follows
      // the path no further than twice the search's pad; should it go on,
      // it escapes again and is repaired again.
      const double reach = 4.0 * s.self_thickness();
      for (int i : s.escaped) {
        const auto k = static_cast<size_t>(i);
        const Vec3 from = s.x[k] - now_shift;
        const Vec3 path = s.x_end[k] - from;
        if (path.norm() > reach) s.x_end[k] = from + path * (reach / path.norm());
      }
      valid = s.self.repair(s.x, now_shift, s.x_end, s.escaped, s.mesh.triangles, since_search, since_search + remaining);
    }
    clock.lap(&s.stats.seconds.self_search);
    return valid;
  };

  // Untangling: a crossing found at the start of the step is undone from
  // this step's search on (the pairs that would hold it are left out, and
  // the stray rim is pushed back through): a search is made at the start of
  // every step while anything is tangled, and once more when nothing is.
  if (s.opt.self_collision && s.opt.untangle && (s.tangled || s.tangle_look % kTangleLookEvery == 0)) {
    PhaseClock clock;
    if (!s.tangle_finder) s.tangle_finder = std::make_unique<TangleFinder>(s.mesh.triangles, nv);
    Tangles found = s.tangle_finder->find(s.x, s.inv_mass);
    const bool was = s.tangled;
    s.tangled = !found.empty();
    s.stats.stray_vertices = found.stray_vertices;
    s.stats.crossing_pairs = found.crossing_pairs;
    if (s.tangled || was) {
      s.self.set_tangles(std::move(found));
      s.searched = false;
    }
    clock.lap(&s.stats.seconds.untangle);
  }
  ++s.tangle_look;

  for (int k = 0; k < n; ++k) {
    if (s.opt.self_collision && (!s.searched || !still_valid(k * h))) search(k * h);
    s.substep(h, static_cast<double>(k + 1) / n, k == n - 1);
  }
  s.time += dt;

  // The acceleration each vertex had over this step predicts the next.
  const double inv_dt = 1.0 / dt;
  s.pool.parallel_for(nv, [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      s.accel[static_cast<size_t>(i)] = (s.v[static_cast<size_t>(i)] - s.v_step_start[static_cast<size_t>(i)]) * inv_dt;
      s.v_step_start[static_cast<size_t>(i)] = s.v[static_cast<size_t>(i)];
    }
  });

  // Attachments not renewed by the next attach() hold where they arrived.
  for (int node : s.attached_nodes) s.attachments[static_cast<size_t>(node)].from = s.attachments[static_cast<size_t>(node)].to;

  // Adapt: if the strain clamp had a lot to correct, take more substeps next time.
  const double worst = s.worst_strain.load();
  const double lim = std::max(s.mat.strain_limit, 1e-4);
  if (worst > 1.5 * lim) {
    s.strain_boost = std::min(kMaxBoost, s.strain_boost * 1.25);
  } else if (worst < 1.1 * lim) {
    s.strain_boost = std::max(1.0, s.strain_boost / 1.1);
  }
  s.stats.substeps += n;
  s.stats.last_substeps = n;
  s.stats.steps += 1;
  s.stats.collision_builds = s.self.builds();
  s.stats.collision_repairs = s.self.repairs();
  s.stats.self_contact_pairs = static_cast<int>(s.self.contacts().size());
  s.stats.edge_edge_pairs = static_cast<int>(s.self.edge_contacts().size());
  s.stats.max_strain_before_limit = worst;
}

int ClothSolver::settle_strain() { return impl_->settle_strain(); }

const std::vector<Eigen::Vector3d>& ClothSolver::positions() const { return impl_->x; }
const std::vector<Eigen::Vector3d>& ClothSolver::velocities() const { return impl_->v; }
const std::vector<std::array<int, 3>>& ClothSolver::triangles() const { return impl_->mesh.triangles; }
const SolverStats& ClothSolver::stats() const { return impl_->stats; }

double ClothSolver::kinetic_energy() const {
  double e = 0.0;
  for (size_t i = 0; i < impl_->x.size(); ++i) e += 0.5 * impl_->mass[i] * impl_->v[i].squaredNorm();
  return e;
}

}  // namespace drape::runtime
