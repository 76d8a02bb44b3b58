// The cloth solver: XPBD with small substeps (Macklin et al. 2019) on a
// triangle mesh, with anisotropic stretch, bending, strain limiting, body and
// ground contact, self-collision, and per-node attachments that the schedule
// player moves every frame. Constraint mathematics live as free functions in
// runtime/solver/constraints.h; this class is the bookkeeping.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "runtime/solver/collider.h"

namespace drape::runtime {

struct ClothMaterial {
  double density = 0.2;         // kg/m²
  double stretch_warp = 2.0e4;  // N/m (along pattern u)
  double stretch_weft = 2.0e4;  // N/m (along pattern v)
  double shear = 1.0e3;         // N/m
  double bending = 1.0e-5;      // N·m
  double strain_limit = 0.05;
  double friction = 0.4;
  double damping = 0.02;        // 1/s
  double thickness = 0.002;     // m
};

struct ClothMesh {
  std::vector<Eigen::Vector3d> positions;      // world, t = 0
  std::vector<Eigen::Vector2d> rest_uv;        // flat pattern coordinates (m): the rest shape
  std::vector<std::array<int, 3>> triangles;
};

// How bending is measured (runtime/solver/constraints.h): by the dihedral
// angle at each interior edge (default: every fold costs energy), or by
// the isometric model's linear curvature vector (cheaper, but blind to
// saddle-shaped, anticlastic bending, so narrow strips come out too soft).
enum class BendingModel { kDihedral, kIsometric };

struct SolverOptions {
  double gravity = -9.81;        // along y
  double ground_height = 0.0;    // the ground plane y; set -inf to drop it
  bool ground = true;
  bool self_collision = true;
  int min_substeps = 4;          // per step(dt) call
  int max_substeps = 64;
  int threads = 0;               // 0: all hardware threads
  // Added by the solver: the largest distance a vertex may move in one
  // substep (m); 0 picks max(thickness, 0.35 × the mean edge length).
  double max_substep_displacement = 0.0;
  int strain_limit_iterations = 4;  // Gauss–Seidel passes of the strain clamp per substep
  double internal_damping = 0.002;  // s: XPBD damping β on stretch and shear (Macklin 2016, eq. 26)
  // Quadratic air drag on the velocity normal to the cloth: a pressure
  // ½ ρ_air C_d |v_n| v_n (N/m²), ρ_air = 1.2 kg/m³; 0 turns it off.
  double air_drag = 1.0;
  int self_collision_iterations = 1;  // Jacobi passes of the self-contact projection per substep
  // The deepest overlap one self-contact pair undoes in a substep: the
  // thickness and this many substeps' largest motion (the allowed
  // displacement); the rest is left to the next substeps. A vertex moves at
  // most twice that. `drape run` takes 2 at normal and high quality, where
  // the extra reach only flung cloth (the monk sari at its own 2 cm: 448
  // crossing pairs and 110–129 s with 4, 191 and 71 s with 2), and keeps 4
  // at draft, whose few substeps a step leave more undone (with 2 the
  // Kshatriya's and the tucked-back dhoti's fronts came open at 5–6 cm);
  // docs/solver.md, "How far one pair pushes".
  double self_contact_push_substeps = 4.0;
  BendingModel bending_model = BendingModel::kDihedral;
  int bending_iterations = 1;  // XPBD passes of the bending constraints per substep
  // Self-contact keeps layers max(thickness, this × mean edge length) apart.
  double self_thickness_fraction = 0.15;
  // Edge–edge self-contact pairs (runtime/solver/self_collision.h) for the
  // edges of the cloth's free boundary, and for its sharp creases.
  bool edge_edge_at_boundary = true;
  bool edge_edge_at_creases = true;
  // Where the cloth has passed through itself, the part that went through
  // is brought back (runtime/solver/untangle.h). Off: in the draped styles
  // it blew the monk sari up (docs/solver.md, "Untangling").
  bool untangle = false;
  // When no more than this many vertices have left the boxes of the last
  // self-contact search (or, with repairs on, strayed from their paths in
  // time), their pairs are repaired instead of searching the whole cloth
  // again (SelfCollision::repair); 0, the default, searches every time.
  // Off: in the toga at draft it saved a third of the searches and cost
  // as much in repairs, and its layers crossed more (docs/solver.md,
  // "Repairing a search").
  int self_contact_repair_most = 0;
  // The membrane's stiffness along warp and weft where the cloth is shorter
  // than its pattern, as a fraction of its stiffness in tension (real cloth
  // buckles rather than shortens), until it is `membrane_jam` short (its
  // yarns jammed), and its full stiffness beyond. 1 and 1: as stiff short
  // as long. Off: at 0.01 and 0.5 the Kshatriya passed its expect lines on
  // seven bodies of nine at draft instead of two, but the scarf no longer
  // covered the back of the neck and the tucked-back dhoti not the crotch
  // (docs/solver.md, "A membrane soft in compression").
  double membrane_compression = 1.0;
  double membrane_jam = 1.0;
};

struct SolverStats {
  long long substeps = 0;        // total substeps taken so far
  int last_substeps = 0;         // substeps in the last step()
  // Added by the solver:
  long long steps = 0;                // step() calls
  long long collision_builds = 0;     // self-collision candidate searches
  long long collision_repairs = 0;    // repairs of the last search for a few vertices that left its boxes
  int self_contact_pairs = 0;         // candidate vertex–triangle pairs in the last step
  int edge_edge_pairs = 0;            // candidate edge–edge pairs in the last step
  int active_self_contacts = 0;       // pairs touching at the last substep
  double max_strain_before_limit = 0.0;  // worst edge strain the clamp corrected in the last step
  int colours = 0;                    // colours of stretch + bending + strain-limit constraints
  int crossing_pairs = 0;             // triangle pairs through each other at the last look (untangle.h)
  int stray_vertices = 0;             // vertices on the wrong side of a layer then
  // Wall time spent in each part of the work so far (seconds): where the
  // time goes, for benchmarks and DRAPE_TRACE.
  struct Phases {
    double predict = 0, stretch = 0, bending = 0, tethers = 0, strain_limit = 0, contact = 0,
           self_contact = 0, self_search = 0, untangle = 0;
  } seconds;
};

class ClothSolver {
 public:
  ClothSolver(ClothMesh mesh, ClothMaterial material, SolverOptions options);
  ~ClothSolver();
  ClothSolver(const ClothSolver&) = delete;
  ClothSolver& operator=(const ClothSolver&) = delete;

  // Colliders are not owned and must outlive the solver.
  void add_collider(const Collider* collider);

  // Attachments: node i is pulled to a target moving linearly from `from` to
  // `to` during the next step(dt). `weight` in [0, 1] scales the attachment's
  // stiffness (1 = hard pin; a release fades it to 0 over a few steps).
  void attach(int node, const Eigen::Vector3d& from, const Eigen::Vector3d& to, double weight);
  void detach(int node);
  bool attached(int node) const;

  // Advances by dt seconds, with an adaptive number of substeps.
  void step(double dt);

  // Before the cloth is read out at the end of a run: clamps the strain
  // until no edge is over 99% of its limit (or 32 passes), then projects
  // body contact and self-contact once more. Contact stretches a hanging
  // cloth a little every substep, more than one substep's clamp takes out.
  // Returns the rounds of clamp and contacts it took.
  int settle_strain();

  const std::vector<Eigen::Vector3d>& positions() const;
  const std::vector<Eigen::Vector3d>& velocities() const;
  const std::vector<std::array<int, 3>>& triangles() const;
  const SolverStats& stats() const;
  double kinetic_energy() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drape::runtime
