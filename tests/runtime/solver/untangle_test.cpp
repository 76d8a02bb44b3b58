// Untangling: cloth that has passed through itself is brought back.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "runtime/solver/cloth_solver.h"
#include "runtime/solver/metrics.h"
#include "runtime/solver/untangle.h"
#include "tests/runtime/solver/scenes.h"

namespace drape::runtime {
namespace {

using Eigen::Vector3d;

constexpr int kN = 17;  // vertices a side of each sheet
constexpr double kSize = 0.32;

// Two sheets, one over the other (the upper one first in the mesh), with a
// square patch of the upper sheet's middle pushed down through the lower
// one: a crossing that runs round the patch, as when a fold has been pushed
// through the layer under it in one fast substep.
struct PushedThrough {
  ClothMesh mesh;
  std::set<int> patch;  // the pushed-through vertices of the upper sheet
};

PushedThrough pushed_through(double lower_y, double upper_y, double patch_y) {
  PushedThrough s;
  s.mesh = test::horizontal_sheet(kN, kSize, upper_y, 0.003, 0.002);
  const ClothMesh lower = test::horizontal_sheet(kN, kSize, lower_y);
  const int base = static_cast<int>(s.mesh.positions.size());
  s.mesh.positions.insert(s.mesh.positions.end(), lower.positions.begin(), lower.positions.end());
  s.mesh.rest_uv.insert(s.mesh.rest_uv.end(), lower.rest_uv.begin(), lower.rest_uv.end());
  for (auto t : lower.triangles) s.mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  for (int j = 6; j <= 10; ++j)
    for (int i = 6; i <= 10; ++i) {
      s.patch.insert(j * kN + i);
      s.mesh.positions[static_cast<size_t>(j * kN + i)].y() = patch_y;
    }
  return s;
}

TEST(Untangle, APatchPushedThroughTheLayerBelowIsFoundAndToldToGoBackUp) {
  const PushedThrough s = pushed_through(0.03, 0.04, 0.02);
  ASSERT_GT(count_self_intersections(s.mesh.positions, s.mesh.triangles), 0);
  const TangleFinder finder(s.mesh.triangles, static_cast<int>(s.mesh.positions.size()));
  const Tangles t = finder.find(s.mesh.positions);
  EXPECT_GT(t.crossing_pairs, 0);
  EXPECT_FALSE(t.empty());
  // The patch of the upper sheet is stray (it is ringed by the crossing, and
  // its sheet's larger part is the rest); nothing outside the patch of the
  // upper sheet is (the lower sheet's disc over the patch may be: it is on
  // the wrong side of the upper sheet's walls).
  for (int v : s.patch) EXPECT_GE(t.vertex_part[static_cast<size_t>(v)], 0) << v;
  for (int v = 0; v < kN * kN; ++v) {
    if (!s.patch.count(v)) {
      EXPECT_EQ(t.vertex_part[static_cast<size_t>(v)], -1) << v;
    }
  }
  // Each way back of a patch vertex goes up through a triangle of the lower
  // sheet: to the side its edge's other end, above the lower sheet, is on.
  int up = 0;
  for (const auto& w : t.way_back) {
    if (!s.patch.count(w.vertex)) continue;
    const auto& tri = s.mesh.triangles[static_cast<size_t>(w.triangle)];
    EXPECT_GE(tri[0], kN * kN) << "a patch vertex goes back through its own sheet";
    const Vector3d& a = s.mesh.positions[static_cast<size_t>(tri[0])];
    const Vector3d n = (s.mesh.positions[static_cast<size_t>(tri[1])] - a).cross(s.mesh.positions[static_cast<size_t>(tri[2])] - a);
    EXPECT_GT(w.side * n.y(), 0.0) << "vertex " << w.vertex << " is sent down";
    ++up;
  }
  EXPECT_GT(up, 0);
  // The pairs that would hold the patch under the lower sheet are left out;
  // those of the upper sheet's rest with the lower sheet's rim are not.
  const int centre_patch = 8 * kN + 8;
  int held = 0;
  for (size_t tri = static_cast<size_t>(2 * (kN - 1) * (kN - 1)); tri < s.mesh.triangles.size(); ++tri)
    held += t.holds(centre_patch + 0, static_cast<int>(tri));
  EXPECT_GT(held, 0);
  EXPECT_FALSE(t.holds(0, static_cast<int>(s.mesh.triangles.size()) - 1));
}

TEST(Untangle, ASheetWithNoCrossingHasNothingToUndo) {
  ClothMesh mesh = test::horizontal_sheet(kN, kSize, 0.04);
  const TangleFinder finder(mesh.triangles, static_cast<int>(mesh.positions.size()));
  const Tangles t = finder.find(mesh.positions);
  EXPECT_EQ(t.crossing_pairs, 0);
  EXPECT_TRUE(t.empty());
  EXPECT_EQ(t.stray_parts, 0);
}

// The same scene dropped onto the ground: without untangling the
// self-contact pairs, each found on the side its vertex was on, hold the
// patch under the lower sheet; with it the patch comes back up and the two
// sheets lie on the ground in order, with no crossing.
int crossings_after_drop(bool untangle, Vector3d* patch_centre, Vector3d* lower_centre) {
  const PushedThrough s = pushed_through(0.03, 0.04, 0.02);
  SolverOptions opt;
  opt.untangle = untangle;
  ClothSolver solver(s.mesh, test::cotton(), opt);
  for (int f = 0; f < 90; ++f) {
    solver.step(1.0 / 60);
    EXPECT_TRUE(test::all_finite(solver.positions()));
  }
  *patch_centre = solver.positions()[static_cast<size_t>(8 * kN + 8)];
  *lower_centre = solver.positions()[static_cast<size_t>(kN * kN + 8 * kN + 8)];
  return count_self_intersections(solver.positions(), s.mesh.triangles);
}

TEST(Untangle, APatchPushedThroughTheLayerBelowComesBackAsTheSheetsFall) {
  Vector3d patch, lower;
  EXPECT_GT(crossings_after_drop(false, &patch, &lower), 0) << "the scene no longer needs untangling";
  EXPECT_LT(patch.y(), lower.y());
  EXPECT_EQ(crossings_after_drop(true, &patch, &lower), 0);
  EXPECT_GT(patch.y(), lower.y());
}

}  // namespace
}  // namespace drape::runtime
