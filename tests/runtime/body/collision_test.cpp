// The collision field and the ray caster: signs inside and outside, accuracy
// near the surface, graceful answers outside the grid, exact solids.
#include <cmath>

#include <gtest/gtest.h>

#include "runtime/body/body_library.h"
#include "runtime/body/bvh.h"
#include "runtime/body/mesh_ops.h"
#include "runtime/body/sdf.h"
#include "tests/runtime/body/body_fixture.h"

namespace drape::runtime {
namespace {

using Vec3 = Eigen::Vector3d;

// Points along every bone of the skeleton lie inside the body.
void expect_skeleton_inside(const Body& b, double margin) {
  int checked = 0;
  for (const auto& j : b.joints()) {
    if (j.parent < 0) continue;
    const Vec3 a = b.joints()[j.parent].position, c = j.position;
    for (double t : {0.25, 0.5, 0.75}) {
      Vec3 p = a + t * (c - a);
      EXPECT_LT(b.distance(p, nullptr), -margin) << j.name << " bone at t=" << t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 30);
}

// A shell 5 cm out along the vertex normals is outside, and the field
// agrees with the exact distance to the mesh there.
void expect_shell_outside(const Body& b) {
  const auto& v = b.vertices();
  const auto& n = b.vertex_normals();
  int outside = 0, checked = 0;
  for (size_t i = 0; i < v.size(); i += 37) {
    Vec3 p = v[i] + 0.05 * n[i];
    double exact = std::sqrt(b.bvh().closest(p).dist2);
    if (exact < 0.03) continue;  // the shell runs into another limb here
    double d = b.distance(p, nullptr);
    ++checked;
    outside += d > 0;
    // Trilinear on the 1.2 cm grid rounds the ridges between limbs.
    EXPECT_NEAR(d, exact, 0.008) << "shell point " << p.transpose();
  }
  EXPECT_GT(checked, 100);
  EXPECT_EQ(outside, checked);
}

TEST(CollisionTest, DefaultBodySignsAndAccuracy) {
  const Body* b = testing::preset("default");
  ASSERT_NE(b, nullptr);
  expect_skeleton_inside(*b, 0.005);
  expect_shell_outside(*b);
  // Close to the surface the field is accurate to a fraction of a millimetre
  // and its gradient is the surface normal.
  const auto& v = b->vertices();
  const auto& n = b->vertex_normals();
  for (size_t i = 0; i < v.size(); i += 211) {
    for (double t : {-0.004, -0.0015, 0.0015, 0.004}) {
      Vec3 p = v[i] + t * n[i];
      Vec3 grad;
      double d = b->distance(p, &grad);
      double exact = std::sqrt(b->bvh().closest(p).dist2);
      EXPECT_NEAR(std::abs(d), exact, 0.001) << "vertex " << i << " t " << t;
      if (exact > 0.001) {
        EXPECT_EQ(d > 0, t > 0) << "vertex " << i << " t " << t;
      }
      EXPECT_NEAR(grad.norm(), 1.0, 1e-6);
      if (std::abs(t) > 0.002) {
        EXPECT_GT(grad.dot(n[i]), 0.5) << "vertex " << i;
      }
    }
  }
  EXPECT_LE(b->field().fine_spacing(), 0.0031);
}

// The field's sign beside an edge or a corner comes from the mesh alone:
// the edges' pseudo-normals were summed into vectors the hash map had left
// uninitialised, so the sign near edges (and every run touching them)
// depended on what the heap held before. Here the heap holds large numbers
// in blocks the size of the map's nodes when the field is built.
TEST(CollisionTest, SignsBesideEdgesAndCornersDoNotDependOnTheHeap) {
  {
    std::vector<double*> blocks;
    for (int i = 0; i < 20000; ++i) {
      blocks.push_back(new double[5]);
      for (int k = 0; k < 5; ++k) blocks.back()[k] = 1e30 * (k % 2 ? -1 : 1);
    }
    for (double* b : blocks) delete[] b;
  }
  // A 20 cm cube round the origin, its faces counter-clockwise from outside.
  TriMesh cube;
  for (int i = 0; i < 8; ++i) cube.vertices.emplace_back(i & 1 ? 0.1 : -0.1, i & 2 ? 0.1 : -0.1, i & 4 ? 0.1 : -0.1);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    cube.triangles.push_back({q[0], q[1], q[2]});
    cube.triangles.push_back({q[0], q[2], q[3]});
  }
  TriangleBvh bvh(cube.vertices, cube.triangles);
  SdfOptions opt;
  opt.lazy = false;
  opt.threads = 1;
  SparseSdf field(cube, bvh, opt);
  int checked = 0;
  // Out from the middle of each of the 12 edges and each of the 8 corners,
  // 1 to 2 cm (where the closest point of the cube is on that edge or corner).
  for (int ix = -1; ix <= 1; ++ix)
    for (int iy = -1; iy <= 1; ++iy)
      for (int iz = -1; iz <= 1; ++iz) {
        const int zeros = (ix == 0) + (iy == 0) + (iz == 0);
        if (zeros > 1) continue;  // a face or the centre
        const Vec3 dir = Vec3(ix, iy, iz).normalized();
        const Vec3 on = 0.1 * Vec3(ix, iy, iz);
        for (double out : {0.01, 0.02}) {
          EXPECT_NEAR(field.distance(on + out * dir, nullptr), out, 0.004) << "outside " << ix << iy << iz;
          EXPECT_LT(field.distance(on - out * dir, nullptr), 0.0) << "inside " << ix << iy << iz;
          ++checked;
        }
      }
  EXPECT_EQ(checked, 40);
}

TEST(CollisionTest, FarPointsArePositiveWithOutwardNormal) {
  const Body* b = testing::preset("default");
  ASSERT_NE(b, nullptr);
  for (Vec3 p : {Vec3(5, 1, 0), Vec3(0, 10, 0), Vec3(0, 1, -7), Vec3(0, -3, 0)}) {
    Vec3 n;
    double d = b->distance(p, &n);
    EXPECT_GT(d, 1.0);
    EXPECT_GT(n.dot((p - Vec3(0, 1, 0)).normalized()), 0.3);
  }
}

TEST(CollisionTest, RayCastHitsTheSurface) {
  const Body* b = testing::preset("default");
  ASSERT_NE(b, nullptr);
  double t = 0;
  Vec3 n;
  // From the front towards the waist.
  const double wy = *b->measurement("waist_height");
  ASSERT_TRUE(b->ray_cast(Vec3(0, wy, 2), Vec3(0, 0, -1), 10, &t, &n));
  EXPECT_NEAR(2 - t, b->landmark("waist.front")->point.z(), 0.002);
  EXPECT_GT(n.z(), 0.9);
  // Missing a body that is not there.
  EXPECT_FALSE(b->ray_cast(Vec3(0, 1, 2), Vec3(0, 0, 1), 10, &t, &n));
  EXPECT_FALSE(b->ray_cast(Vec3(0, wy, 2), Vec3(0, 0, -1), 1.0, &t, &n));
}

TEST(SolidTest, SphereIsExact) {
  BodySpec s{"sphere", "", {{"radius", 0.25}, {"center_y", 1.0}}};
  const Body* b = testing::shared_body(s);
  ASSERT_NE(b, nullptr);
  EXPECT_FALSE(b->is_human());
  Vec3 n;
  EXPECT_NEAR(b->distance(Vec3(0, 1.5, 0), &n), 0.25, 1e-12);
  EXPECT_NEAR(n.y(), 1.0, 1e-12);
  EXPECT_NEAR(b->distance(Vec3(0, 1, 0), nullptr), -0.25, 1e-12);
  EXPECT_NEAR(b->landmark("top")->point.y(), 1.25, 1e-12);
  EXPECT_NEAR(b->landmark("center")->point.y(), 1.0, 1e-12);
  EXPECT_EQ(check_topology(b->mesh()).closed_manifold(), true);
  EXPECT_GT(check_topology(b->mesh()).signed_volume, 0.0);
}

TEST(SolidTest, BoxCylinderDiscPlane) {
  const Body* box = testing::shared_body({"box", "", {{"width", 0.4}, {"height", 0.2}, {"depth", 0.6}}});
  ASSERT_NE(box, nullptr);
  Vec3 n;
  EXPECT_NEAR(box->distance(Vec3(0, 0.5, 0), &n), 0.3, 1e-12);  // top at 0.2
  EXPECT_NEAR(n.y(), 1, 1e-12);
  EXPECT_NEAR(box->distance(Vec3(0.3, 0.1, 0), &n), 0.1, 1e-12);
  EXPECT_NEAR(box->distance(Vec3(0, 0.1, 0), nullptr), -0.1, 1e-12);
  EXPECT_NEAR(box->distance(Vec3(0.3, 0.3, 0), nullptr), std::sqrt(0.02), 1e-12);
  EXPECT_GT(check_topology(box->mesh()).signed_volume, 0.0);
  EXPECT_TRUE(check_topology(box->mesh()).closed_manifold());

  const Body* cyl = testing::shared_body({"cylinder", "", {{"radius", 0.1}, {"height", 1.0}}});
  ASSERT_NE(cyl, nullptr);
  EXPECT_NEAR(cyl->distance(Vec3(0.3, 0.5, 0), &n), 0.2, 1e-12);
  EXPECT_NEAR(n.x(), 1, 1e-12);
  EXPECT_NEAR(cyl->distance(Vec3(0, 1.2, 0), nullptr), 0.2, 1e-12);
  EXPECT_NEAR(cyl->distance(Vec3(0, -0.1, 0), nullptr), 0.1, 1e-12);  // stands on y = 0
  EXPECT_NEAR(cyl->landmark("top")->point.y(), 1.0, 1e-12);
  EXPECT_TRUE(check_topology(cyl->mesh()).closed_manifold());
  EXPECT_GT(check_topology(cyl->mesh()).signed_volume, 0.0);

  // The Cusick drape tester: an 18 cm disc on a thin stand.
  const Body* disc = testing::shared_body({"disc", "", {{"radius", 0.09}, {"height", 0.4}}});
  ASSERT_NE(disc, nullptr);
  EXPECT_NEAR(disc->landmark("top")->point.y(), 0.4, 1e-12);
  EXPECT_NEAR(disc->distance(Vec3(0, 0.45, 0), &n), 0.05, 1e-12);
  EXPECT_NEAR(disc->distance(Vec3(0.2, 0.4, 0), nullptr), 0.11, 1e-3);
  EXPECT_LT(disc->distance(Vec3(0, 0.2, 0), nullptr), 0.0);  // inside the stand
  EXPECT_GT(disc->distance(Vec3(0.05, 0.2, 0), nullptr), 0.0);  // under the plate, beside the stand

  const Body* plane = testing::shared_body({"plane", "", {{"height", 0.1}}});
  ASSERT_NE(plane, nullptr);
  EXPECT_NEAR(plane->distance(Vec3(3, 0.6, -8), &n), 0.5, 1e-12);
  EXPECT_NEAR(n.y(), 1, 1e-12);
}

TEST(SolidTest, BadSolidParamsAreErrors) {
  std::string err;
  EXPECT_EQ(make_body({"sphere", "", {{"radius", -1}}}, &err), nullptr);
  EXPECT_NE(err.find("positive"), std::string::npos) << err;
  EXPECT_EQ(make_body({"sphere", "", {{"radius_x", 1}}}, &err), nullptr);
  EXPECT_NE(err.find("radius_x"), std::string::npos) << err;
  EXPECT_EQ(make_body({"torus", "", {}}, &err), nullptr);
  EXPECT_NE(err.find("kinds"), std::string::npos) << err;
}

TEST(LibraryTest, BuildsOncePerSpecAndReportsErrors) {
  BodyLibrary lib;
  std::string err;
  BodySpec a{"sphere", "", {{"radius", 0.2}}};
  const Body* first = lib.body(a, &err);
  ASSERT_NE(first, nullptr) << err;
  EXPECT_EQ(lib.body(a, &err), first);
  EXPECT_EQ(lib.get(a, &err), static_cast<const BodyInfo*>(first));
  BodySpec b{"sphere", "", {{"radius", 0.3}}};
  EXPECT_NE(lib.body(b, &err), first);
  EXPECT_EQ(lib.body({"preset", "giant", {}}, &err), nullptr);
  EXPECT_NE(err.find("default"), std::string::npos) << err;
  EXPECT_EQ(lib.body({"preset", "default", {{"waist_grith", 0.8}}}, &err), nullptr);
  EXPECT_NE(err.find("waist_girth"), std::string::npos) << err;
}

}  // namespace
}  // namespace drape::runtime
