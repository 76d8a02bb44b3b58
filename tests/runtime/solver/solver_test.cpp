// Invariants of the cloth solver on small scenes.
#include "runtime/solver/cloth_solver.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include <gtest/gtest.h>

#include "runtime/solver/fabrics.h"
#include "runtime/solver/metrics.h"
#include "tests/runtime/solver/scenes.h"

namespace drape::runtime {
namespace {

using Eigen::Vector3d;

// Total mechanical energy without the elastic part: ½ m v² + m g y.
double energy(const ClothSolver& s, const std::vector<double>& masses, double g) {
  double e = s.kinetic_energy();
  for (size_t i = 0; i < masses.size(); ++i) e += masses[i] * -g * s.positions()[i].y();
  return e;
}

// A 0.5 m sheet, 16 × 16 nodes, hanging from two corners of one edge.
struct Hanging {
  explicit Hanging(SolverOptions opt = {}, double damping = test::cotton().damping) {
    mesh = test::make_sheet(n, n, 0.5, 0.5, Vector3d(-0.25, 1.0, 0.0), Vector3d::UnitX(), Vector3d::UnitZ());
    opt.ground = false;
    masses = lumped_masses(mesh.rest_uv, mesh.triangles, test::cotton().density);
    ClothMaterial mat = test::cotton();
    mat.damping = damping;
    solver = std::make_unique<ClothSolver>(mesh, mat, opt);
    const auto& p = solver->positions();
    solver->attach(0, p[0], p[0], 1.0);
    solver->attach(n - 1, p[n - 1], p[n - 1], 1.0);
  }
  static constexpr int n = 16;
  ClothMesh mesh;
  std::vector<double> masses;
  std::unique_ptr<ClothSolver> solver;
};

TEST(ClothSolver, SwingingSheetStaysFiniteAndLosesEnergy) {
  Hanging h;
  const double e0 = energy(*h.solver, h.masses, -9.81);
  double lowest = 1.0;
  for (int f = 0; f < 90; ++f) {
    h.solver->step(1.0 / 60);
    ASSERT_TRUE(test::all_finite(h.solver->positions())) << "frame " << f;
    // No input (the pins are still): kinetic plus gravitational energy can
    // only go down, apart from what the cloth stores elastically, which
    // stiff cloth keeps tiny.
    const double e = energy(*h.solver, h.masses, -9.81);
    EXPECT_LE(e, e0 + 1e-9) << "frame " << f;
    lowest = std::min(lowest, h.solver->positions().back().y());
  }
  EXPECT_LT(lowest, 1.0 - 0.4) << "the sheet swung down";
  EXPECT_GE(h.solver->stats().substeps, 90 * 4);
}

TEST(ClothSolver, HangingSheetSettlesWithinStrainLimit) {
  Hanging h(SolverOptions{}, 3.0);
  for (int f = 0; f < 150; ++f) h.solver->step(1.0 / 60);
  ASSERT_TRUE(test::all_finite(h.solver->positions()));
  const StrainStats st = edge_strain_stats(h.mesh.rest_uv, h.solver->positions(), h.mesh.triangles);
  EXPECT_LE(st.max, test::cotton().strain_limit * 1.02) << "mean " << st.mean;
  EXPECT_GT(st.max, 0.0);
  // It hangs: the far edge is below the pinned one by most of the sheet's depth.
  EXPECT_LT(h.solver->positions().back().y(), 1.0 - 0.4);
}

// Two pieces of cloth in one mesh, as the player makes of two garments,
// their patterns laid over each other: the piece with pinned corners hangs
// from them and the piece without pins falls freely. A tether to the other
// piece's pins would hold it up.
TEST(ClothSolver, ClothIsTetheredOnlyToPinsOfItsOwnPiece) {
  ClothMesh mesh = test::make_sheet(6, 6, 0.3, 0.3, Vector3d(-0.15, 1.0, 0.0), Vector3d::UnitX(), -Vector3d::UnitY());
  const ClothMesh loose = test::make_sheet(6, 6, 0.3, 0.3, Vector3d(0.5, 1.0, 0.0), Vector3d::UnitX(), -Vector3d::UnitY());
  const int first_loose = static_cast<int>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), loose.positions.begin(), loose.positions.end());
  mesh.rest_uv.insert(mesh.rest_uv.end(), loose.rest_uv.begin(), loose.rest_uv.end());
  for (const auto& t : loose.triangles) mesh.triangles.push_back({t[0] + first_loose, t[1] + first_loose, t[2] + first_loose});
  SolverOptions opt;
  opt.ground_height = -10.0;
  ClothSolver s(mesh, test::cotton(), opt);
  for (int corner : {0, 5}) s.attach(corner, mesh.positions[static_cast<size_t>(corner)], mesh.positions[static_cast<size_t>(corner)], 1.0);
  for (int f = 0; f < 30; ++f) s.step(1.0 / 60);
  ASSERT_TRUE(test::all_finite(s.positions()));
  // Half a second: the loose piece has fallen most of ½ g t² = 1.23 m (air
  // drag takes a little), the pinned one still hangs within its height.
  EXPECT_LT(s.positions()[static_cast<size_t>(first_loose)].y(), 1.0 - 0.8);
  EXPECT_GT(s.positions()[static_cast<size_t>(first_loose - 1)].y(), 1.0 - 0.4);
}

// A strip of plain cotton (the scarf's fabric) laid over a bar the size of a
// shoulder, both halves hanging: the cloth that rests on the bar carries the
// weight of both, and must still stay within its strain limit at rest.
// The strip of plain cotton over a 5 cm bar below, dropped from just above it.
struct StripOverBar {
  static constexpr double kRadius = 0.05, kLength = 0.8, kWidth = 0.2, kRes = 0.025;
  ClothMaterial m = to_material(*find_fabric("cotton_plain"));
  test::CylinderCollider bar{Vector3d(0, 1.0, 0), Vector3d::UnitZ(), kRadius};
  int nu = static_cast<int>(std::lround(kLength / kRes)) + 1, nv = static_cast<int>(std::lround(kWidth / kRes)) + 1;
  ClothMesh mesh = test::make_sheet(nu, nv, kLength, kWidth, Vector3d(-kLength / 2, 1.0 + kRadius + 0.01, -kWidth / 2),
                                    Vector3d::UnitX(), Vector3d::UnitZ());
  std::unique_ptr<ClothSolver> solver;
  StripOverBar() {
    SolverOptions opt;
    opt.ground = false;
    solver = std::make_unique<ClothSolver>(mesh, m, opt);
    solver->add_collider(&bar);
  }
};

TEST(ClothSolver, StripHungOverABarStaysWithinItsStrainLimit) {
  StripOverBar strip;
  const ClothMaterial& m = strip.m;
  const ClothMesh& mesh = strip.mesh;
  const int nu = strip.nu;
  ClothSolver& s = *strip.solver;
  double worst_late = 0;
  for (int f = 0; f < 240; ++f) {
    s.step(1.0 / 60);
    if (f >= 180) worst_late = std::max(worst_late, edge_strain_stats(mesh.rest_uv, s.positions(), mesh.triangles).max);
  }
  ASSERT_TRUE(test::all_finite(s.positions()));
  // Friction and the two balanced halves keep it on the bar.
  EXPECT_GT(s.positions()[static_cast<size_t>(nu / 2)].y(), 1.0);
  // Within one and a half times the limit, not the limit itself: over a
  // bar this tight (5 cm, two edges to a quarter turn) the clamp shortens an
  // edge along its chord, into the bar; the contact pushes both ends back
  // out and friction holds them, so some stretch made while the cloth fell
  // stays (measured 5.7 %; see docs/solver.md).
  EXPECT_LT(worst_late, 1.5 * m.strain_limit);
}

// The same strip at the end of a run: ClothSolver::settle_strain brings
// every edge within the limit (to 99 % of it) and leaves nothing in the bar.
// The contact projected after the clamp pushes the ends of the edges the
// clamp shortened into the bar back out, stretching them again, so the two
// take turns: with one clamp and one contact this strip ended over its limit.
TEST(ClothSolver, SettlingTheStrainAtTheEndBringsTheStripOverABarWithinItsLimit) {
  StripOverBar strip;
  const ClothMaterial& m = strip.m;
  const ClothMesh& mesh = strip.mesh;
  ClothSolver& s = *strip.solver;
  for (int f = 0; f < 240; ++f) s.step(1.0 / 60);
  const double before = edge_strain_stats(mesh.rest_uv, s.positions(), mesh.triangles).max;
  s.settle_strain();
  ASSERT_TRUE(test::all_finite(s.positions()));
  const double after = edge_strain_stats(mesh.rest_uv, s.positions(), mesh.triangles).max;
  EXPECT_GT(before, m.strain_limit) << "the strip is stretched past its limit before it is settled";
  EXPECT_LE(after, m.strain_limit) << "before settling: " << before;
  EXPECT_EQ(penetration_stats(s.positions(), strip.bar, m.thickness).count, 0);
}

// Coulomb friction against the body: plain cotton (friction 0.5) laid on
// an incline stays put below the angle whose tangent is 0.5 (26.6°) and
// slides above it. A sheet over a shoulder slides down the arm for that
// reason, not for want of friction: the default body's arms hang at 38°
// from its sides, and the top of the arm slopes at 55–63° (docs/solver.md).
double slide_down_incline(double degrees) {
  const ClothMaterial m = to_material(*find_fabric("cotton_plain"));
  const double th = degrees * M_PI / 180;
  const Vector3d normal(-std::sin(th), std::cos(th), 0), up_slope(std::cos(th), std::sin(th), 0);
  test::PlaneCollider plane(Vector3d(0, 1, 0), normal);
  const Vector3d corner = Vector3d(0, 1, 0) + normal * 1.01 * m.thickness - 0.1 * up_slope - Vector3d(0, 0, 0.1);
  const ClothMesh mesh = test::make_sheet(9, 9, 0.2, 0.2, corner, up_slope, Vector3d::UnitZ());
  SolverOptions opt;
  opt.ground = false;
  ClothSolver s(mesh, m, opt);
  s.add_collider(&plane);
  const Vector3d before = s.positions()[40];
  for (int f = 0; f < 120; ++f) s.step(1.0 / 60);
  EXPECT_TRUE(test::all_finite(s.positions()));
  return (before - s.positions()[40]).dot(up_slope);
}

TEST(ClothSolver, FrictionHoldsClothOnAnInclineBelowItsAngleAndNotAbove) {
  const double mu = to_material(*find_fabric("cotton_plain")).friction;
  ASSERT_NEAR(std::atan(mu) * 180 / M_PI, 26.6, 0.1) << "the angles below are chosen round 26.6°";
  for (double degrees : {10.0, 20.0, 24.0}) EXPECT_LT(std::abs(slide_down_incline(degrees)), 1e-4) << degrees << "°";
  // Above it, the sheet slides ½ g (sin θ − μ cos θ) t² in two seconds
  // (1.31 m at 30°, 5.10 m at 40°), less a little air drag.
  for (double degrees : {30.0, 40.0}) {
    const double th = degrees * M_PI / 180;
    const double coulomb = 0.5 * 9.81 * (std::sin(th) - mu * std::cos(th)) * 2.0 * 2.0;
    const double slid = slide_down_incline(degrees);
    EXPECT_LT(slid, coulomb) << degrees << "°";
    EXPECT_GT(slid, 0.95 * coulomb) << degrees << "°";
  }
}

TEST(ClothSolver, PinnedNodeFollowsItsPathAndReleasedNodeFalls) {
  Hanging h;
  const int corner = Hanging::n - 1;
  const Vector3d start = h.solver->positions()[static_cast<size_t>(corner)];
  // Carry the corner round a 10 cm circle in one second.
  auto path = [&](double t) {
    return Vector3d(start.x() + 0.1 * std::sin(2 * M_PI * t), start.y() + 0.1 * (1 - std::cos(2 * M_PI * t)), start.z());
  };
  const double dt = 1.0 / 60;
  for (int f = 0; f < 60; ++f) {
    h.solver->attach(corner, path(f * dt), path((f + 1) * dt), 1.0);
    h.solver->step(dt);
    EXPECT_LT((h.solver->positions()[static_cast<size_t>(corner)] - path((f + 1) * dt)).norm(), 1e-3);
  }
  // Hold a while, then let go: the corner falls.
  for (int f = 0; f < 30; ++f) h.solver->step(dt);
  EXPECT_LT((h.solver->positions()[static_cast<size_t>(corner)] - path(1.0)).norm(), 1e-3);
  const double y_before = h.solver->positions()[static_cast<size_t>(corner)].y();
  h.solver->detach(corner);
  EXPECT_FALSE(h.solver->attached(corner));
  EXPECT_TRUE(h.solver->attached(0));
  for (int f = 0; f < 20; ++f) h.solver->step(dt);
  EXPECT_LT(h.solver->positions()[static_cast<size_t>(corner)].y(), y_before - 0.05);
}

TEST(ClothSolver, SoftAttachmentFadesOut) {
  Hanging h;
  const int corner = Hanging::n - 1;
  const Vector3d p = h.solver->positions()[static_cast<size_t>(corner)];
  // A release fading the weight from 1 to 0 over ten frames: the corner
  // drops gradually, not at once.
  double prev_y = p.y();
  for (int f = 0; f < 10; ++f) {
    h.solver->attach(corner, p, p, 1.0 - 0.1 * (f + 1));
    h.solver->step(1.0 / 60);
    const double y = h.solver->positions()[static_cast<size_t>(corner)].y();
    EXPECT_LE(y, prev_y + 1e-9);
    prev_y = y;
  }
  EXPECT_LT(p.y() - prev_y, 0.1);
  h.solver->detach(corner);
  for (int f = 0; f < 60; ++f) h.solver->step(1.0 / 60);
  EXPECT_LT(h.solver->positions()[static_cast<size_t>(corner)].y(), p.y() - 0.1);
}

TEST(ClothSolver, SheetDroppedOnSphereComesToRestOnIt) {
  const double radius = 0.2;
  test::SphereCollider sphere(Vector3d::Zero(), radius);
  ClothMesh mesh = test::horizontal_sheet(20, 0.6, radius + 0.1);
  ClothSolver s(mesh, test::cotton(), SolverOptions{});
  s.add_collider(&sphere);
  for (int f = 0; f < 150; ++f) s.step(1.0 / 60);
  ASSERT_TRUE(test::all_finite(s.positions()));
  // At rest: the kinetic energy is tiny next to the drop's potential energy.
  const double mass = test::cotton().density * 0.36;
  EXPECT_LT(s.kinetic_energy(), 1e-4 * mass * 9.81 * 0.1);
  // Nothing inside the sphere beyond the tolerance, nothing below the ground.
  const PenetrationStats pen = penetration_stats(s.positions(), sphere, 1e-4);
  EXPECT_EQ(pen.count, 0);
  for (const auto& p : s.positions()) EXPECT_GE(p.y(), -1e-9);
  // It stayed draped on the sphere (friction holds it): the centre is on top.
  const Vector3d centre = s.positions()[static_cast<size_t>(10 * 20 + 10)];
  EXPECT_NEAR(centre.y(), radius, 0.01);
}

TEST(ClothSolver, ClothFallsOntoGroundAndStaysAbove) {
  ClothMesh mesh = test::horizontal_sheet(12, 0.3, 0.2);
  ClothSolver s(mesh, test::cotton(), SolverOptions{});
  for (int f = 0; f < 60; ++f) s.step(1.0 / 60);
  for (const auto& p : s.positions()) EXPECT_NEAR(p.y(), test::cotton().thickness, 1e-6);
}

std::vector<Vector3d> run_drop(int threads) {
  test::SphereCollider sphere(Vector3d::Zero(), 0.15);
  ClothMesh mesh = test::horizontal_sheet(24, 0.5, 0.25);
  SolverOptions opt;
  opt.threads = threads;
  ClothSolver s(mesh, test::cotton(), opt);
  s.add_collider(&sphere);
  s.attach(0, mesh.positions[0], mesh.positions[0], 1.0);
  for (int f = 0; f < 40; ++f) s.step(1.0 / 60);
  return s.positions();
}

bool same_bytes(const std::vector<Vector3d>& a, const std::vector<Vector3d>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vector3d)) == 0;
}

TEST(ClothSolver, DeterministicForSameThreadCountAndAcrossThreadCounts) {
  const auto a = run_drop(2), b = run_drop(2), c = run_drop(1);
  EXPECT_TRUE(same_bytes(a, b));
  EXPECT_TRUE(same_bytes(a, c));
}

}  // namespace
}  // namespace drape::runtime
