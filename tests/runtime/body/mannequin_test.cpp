// The built-in mannequin: every preset is a closed, outward 2-manifold that
// measures what was asked, with every landmark on its surface and mirrored.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "runtime/body/landmarks.h"
#include "runtime/body/mannequin.h"
#include "tests/runtime/body/body_fixture.h"

namespace drape::runtime {
namespace {

using testing::mirror_name;
using testing::preset;

class PresetTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PresetTest, IsClosedOrientedManifold) {
  const Body* b = preset(GetParam());
  ASSERT_NE(b, nullptr);
  MeshTopology topo = check_topology(b->mesh());
  EXPECT_EQ(topo.boundary_edges, 0);
  EXPECT_EQ(topo.nonmanifold_edges, 0);
  EXPECT_EQ(topo.misoriented_edges, 0);
  EXPECT_EQ(topo.nonmanifold_vertices, 0);
  EXPECT_EQ(topo.degenerate_triangles, 0);
  EXPECT_EQ(topo.components, 1);
  EXPECT_GT(topo.signed_volume, 0.0) << "normals must point outwards";
  // A person, not a box: between 20 and 150 litres.
  EXPECT_GT(topo.signed_volume, 0.02);
  EXPECT_LT(topo.signed_volume, 0.15);
  EXPECT_TRUE(b->is_human());
  EXPECT_FALSE(b->describe().empty());
}

TEST_P(PresetTest, MeasuresWhatWasAsked) {
  MannequinParams want;
  ASSERT_TRUE(mannequin_preset(GetParam(), &want));
  const Body* b = preset(GetParam());
  ASSERT_NE(b, nullptr);
  EXPECT_NEAR(*b->measurement("height"), want.height, 0.01);
  auto within = [&](const char* name, double target, double rel) {
    auto got = b->measurement(name);
    ASSERT_TRUE(got.has_value()) << name;
    EXPECT_NEAR(*got / target, 1.0, rel) << name << ": measured " << *got << ", asked " << target;
  };
  within("chest_girth", want.chest_girth, 0.02);
  within("waist_girth", want.waist_girth, 0.02);
  within("hip_girth", want.hip_girth, 0.02);
  within("neck_girth", want.neck_girth, 0.02);
  within("chest_depth", want.chest_depth, 0.03);
  within("shoulder_width", want.shoulder_width, 0.02);
  // Legs apart for drapes that pass between them, arms clear of the torso.
  EXPECT_GT(*b->measurement("leg_spread"), 0.06);
  EXPECT_LT(*b->measurement("leg_spread"), 0.2);
  for (const auto& n : human_measurement_names()) EXPECT_TRUE(b->measurement(n).has_value()) << n;
  // Proportions a person has.
  double h = want.height;
  EXPECT_GT(*b->measurement("crotch_height"), 0.40 * h);
  EXPECT_LT(*b->measurement("crotch_height"), 0.52 * h);
  EXPECT_GT(*b->measurement("waist_height"), *b->measurement("hip_height"));
  EXPECT_GT(*b->measurement("shoulder_height"), *b->measurement("waist_height"));
}

TEST_P(PresetTest, LandmarksOnSurfaceAndMirrored) {
  const Body* b = preset(GetParam());
  ASSERT_NE(b, nullptr);
  std::set<std::string> have;
  for (const auto& n : b->landmark_names()) have.insert(n);
  for (const auto& n : human_landmark_names()) EXPECT_TRUE(have.count(n)) << "missing " << n;
  for (const auto& n : b->landmark_names()) {
    Landmark lm = *b->landmark(n);
    double d = std::sqrt(b->bvh().closest(lm.point).dist2);
    EXPECT_LT(d, 0.002) << n << " is off the surface";
    EXPECT_NEAR(lm.normal.norm(), 1.0, 1e-6) << n;
    if (lm.kind == Landmark::Kind::Point) {
      // The normal points out of the body: it agrees with the outward face
      // normal of the triangle the point lies on.
      auto c = b->bvh().closest(lm.point);
      const auto& t = b->triangles()[c.triangle];
      const auto& v = b->vertices();
      Eigen::Vector3d face = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).normalized();
      EXPECT_GT(lm.normal.dot(face), 0.3) << n;
    }
    std::string m = mirror_name(n);
    if (m.empty()) {
      EXPECT_NEAR(lm.point.x(), 0.0, 0.003) << n << " should lie on the mid-plane";
      continue;
    }
    auto other = b->landmark(m);
    ASSERT_TRUE(other.has_value()) << m;
    Eigen::Vector3d mirrored(-other->point.x(), other->point.y(), other->point.z());
    EXPECT_LT((lm.point - mirrored).norm(), 0.004) << n << " vs " << m;
  }
  // Left is +X.
  EXPECT_GT(b->landmark("shoulder.left")->point.x(), 0.1);
  EXPECT_GT(b->landmark("waist.front")->point.z(), b->landmark("waist.back")->point.z());
  // Rings and chains carry their shape.
  Landmark waist = *b->landmark("waist");
  EXPECT_EQ(waist.kind, Landmark::Kind::Ring);
  EXPECT_GE(waist.ring_loop.size(), 32u);
  EXPECT_GT(waist.ring_radius_x, waist.ring_radius_z);
  Landmark arm = *b->landmark("left_arm");
  EXPECT_EQ(arm.kind, Landmark::Kind::Chain);
  ASSERT_EQ(arm.chain.size(), 4u);
  ASSERT_EQ(arm.chain_radius.size(), 4u);
  for (double r : arm.chain_radius) {
    EXPECT_GT(r, 0.01);
    EXPECT_LT(r, 0.08);
  }
  EXPECT_EQ(b->landmark("right_leg")->chain.size(), 3u);
  // Arms hang away from the torso (A-pose): cloth can pass under them.
  Eigen::Vector3d elbow = b->landmark("elbow.left")->point;
  EXPECT_GT(elbow.x(), b->landmark("waist.left")->point.x() + 0.08);
}

// The line from the neck to the shoulder slopes down, as a trapezius does:
// the top of the shoulder, half-way out, is no lower than the shoulder
// point itself (a dip there once let a scarf slide out onto the arm).
TEST_P(PresetTest, ShoulderTopLiesOnTheSlopeFromNeckToShoulder) {
  const Body* b = preset(GetParam());
  ASSERT_NE(b, nullptr);
  for (const char* side : {"left", "right"}) {
    const Landmark top = *b->landmark(std::string("shoulder.") + side + ".top");
    const Landmark tip = *b->landmark(std::string("shoulder.") + side);
    const Landmark neck = *b->landmark("neck.back");
    EXPECT_GT(std::abs(top.point.x()), 0.3 * std::abs(tip.point.x())) << side;
    EXPECT_LT(std::abs(top.point.x()), 0.85 * std::abs(tip.point.x())) << side;
    EXPECT_GT(top.point.y(), tip.point.y() - 0.005) << side;
    EXPECT_LT(top.point.y(), neck.point.y()) << side;
    EXPECT_GT(top.normal.y(), 0.5) << side << ": the top faces up";
  }
}

INSTANTIATE_TEST_SUITE_P(AllPresets, PresetTest,
                         ::testing::Values("default", "slim", "broad", "tall", "short", "child"));

TEST(MannequinTest, SetMeasurementsAreMet) {
  BodySpec spec;
  spec.params = {{"height", 1.62}, {"waist_girth", 0.78}, {"hip_girth", 0.96}};
  const Body* b = testing::shared_body(spec);
  ASSERT_NE(b, nullptr);
  EXPECT_NEAR(*b->measurement("height"), 1.62, 0.01);
  EXPECT_NEAR(*b->measurement("waist_girth") / 0.78, 1.0, 0.02);
  EXPECT_NEAR(*b->measurement("hip_girth") / 0.96, 1.0, 0.02);
}

TEST(MannequinTest, SkeletonIsInsideAndNamed) {
  const Body* b = preset("default");
  ASSERT_NE(b, nullptr);
  std::set<std::string> names;
  for (const auto& j : b->joints()) {
    names.insert(j.name);
    if (j.parent >= 0) {
      ASSERT_LT(j.parent, static_cast<int>(b->joints().size()));
    }
  }
  for (const char* n : {"pelvis", "spine", "chest", "neck", "head", "shoulder.left", "elbow.right",
                        "wrist.left", "hand.right", "hip.left", "knee.right", "ankle.left"})
    EXPECT_TRUE(names.count(n)) << n;
  EXPECT_EQ(b->joints().front().parent, -1);
}

TEST(MannequinTest, RejectsUnknownAndImplausibleMeasurements) {
  MannequinParams p;
  std::string err;
  EXPECT_FALSE(set_mannequin_param(&p, "wasit_girth", 0.8, &err));
  EXPECT_NE(err.find("waist_girth"), std::string::npos) << err;
  EXPECT_FALSE(set_mannequin_param(&p, "height", 17.0, &err));
  EXPECT_NE(err.find("plausible"), std::string::npos) << err;
  EXPECT_TRUE(set_mannequin_param(&p, "height", 1.5, &err));
}

}  // namespace
}  // namespace drape::runtime
