// Loaded bodies: the real meshes in ../shared/bodies (skipped when absent),
// their skeletons recognised without a sidecar, landmarks on the surface,
// plausible measurements, the field's sign; and clear errors on bad input.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "runtime/body/body_library.h"
#include "runtime/body/body_report.h"
#include "runtime/body/loaders.h"
#include "runtime/body/mesh_ops.h"
#include "tests/runtime/body/body_fixture.h"

namespace drape::runtime {
namespace {

using Vec3 = Eigen::Vector3d;
namespace fs = std::filesystem;

const Body* load_shared(const std::string& file) {
  if (!fs::exists(testing::shared_dir() + file)) return nullptr;
  return testing::shared_body({"file", testing::shared_dir() + file, {}});
}

#define REQUIRE_SHARED(file)                                                  \
  if (!fs::exists(testing::shared_dir() + file)) GTEST_SKIP() << "no " file;

void expect_plausible_person(const Body& b) {
  EXPECT_TRUE(b.is_human());
  double sw = *b.measurement("shoulder_width");
  EXPECT_GT(sw, 0.25) << b.describe();
  EXPECT_LT(sw, 0.55);
  EXPECT_GT(*b.measurement("height"), 1.3);
  EXPECT_LT(*b.measurement("height"), 2.0);
  EXPECT_GT(*b.measurement("waist_girth"), 0.45);
  EXPECT_LT(*b.measurement("waist_girth"), 1.3);
  EXPECT_GT(*b.measurement("hip_girth"), *b.measurement("waist_girth") * 0.9);
  for (const auto& n : b.landmark_names()) {
    double d = std::sqrt(b.bvh().closest(b.landmark(n)->point).dist2);
    EXPECT_LT(d, 0.002) << n;
  }
}

void expect_field_signs(const Body& b) {
  // Inside along the torso and legs (bones of a loaded skeleton can run
  // outside thin arms, so the arms are left out).
  for (const char* a : {"pelvis", "hip.left", "hip.right", "knee.left", "knee.right", "neck", "chest"})
    for (const auto& j : b.joints()) {
      if (j.name == a) {
        EXPECT_LT(b.distance(j.position, nullptr), 0.0) << a;
      }
    }
  const auto& v = b.vertices();
  const auto& n = b.vertex_normals();
  int bad = 0, checked = 0;
  for (size_t i = 0; i < v.size(); i += 53) {
    Vec3 p = v[i] + 0.05 * n[i];
    if (std::sqrt(b.bvh().closest(p).dist2) < 0.03) continue;
    ++checked;
    bad += b.distance(p, nullptr) <= 0;
  }
  EXPECT_GT(checked, 50);
  EXPECT_EQ(bad, 0);
}

TEST(LoadTest, QuaterniusUnrealSkeleton) {
  REQUIRE_SHARED("Quaternius_Superhero_Male_FullBody_notex.glb");
  const Body* b = load_shared("Quaternius_Superhero_Male_FullBody_notex.glb");
  ASSERT_NE(b, nullptr);
  EXPECT_NE(b->describe().find("Unreal"), std::string::npos) << b->describe();
  EXPECT_TRUE(b->warnings().empty());
  EXPECT_NEAR(*b->measurement("height"), 1.82, 0.01);
  // Only the skin collides: the eyes are left out.
  EXPECT_LT(b->triangles().size(), 14318u);
  expect_plausible_person(*b);
  expect_field_signs(*b);
}

TEST(LoadTest, QuaterniusFemale) {
  REQUIRE_SHARED("Quaternius_Superhero_Female_FullBody_notex.glb");
  const Body* b = load_shared("Quaternius_Superhero_Female_FullBody_notex.glb");
  ASSERT_NE(b, nullptr);
  EXPECT_NE(b->describe().find("Unreal"), std::string::npos);
  EXPECT_EQ(b->triangles().size(), 12812u);
  expect_plausible_person(*b);
}

// The Quaternius meshes repeat their vertices along UV seams (down the
// front and back, round the waist): welded, their cross-sections go round
// the whole body. Unwelded, the waist ring was the back half of the waist
// (7.8 cm deep for 16 cm front to back), the hips ring one thigh (centred
// 9.6 cm to the left) and the neck 9 mm round, so that a wrap laid round
// the waist stood 14 cm off it and slid down once let go.
TEST(LoadTest, QuaterniusRingsGoRoundTheWholeBody) {
  for (const char* file : {"Quaternius_Superhero_Female_FullBody_notex.glb", "Quaternius_Superhero_Male_FullBody_notex.glb"}) {
    if (!fs::exists(testing::shared_dir() + file)) GTEST_SKIP() << "no " << file;
    const Body* b = load_shared(file);
    ASSERT_NE(b, nullptr);
    EXPECT_NE(b->describe().find("seam vertices welded"), std::string::npos) << b->describe();
    for (const char* ring : {"waist", "hips", "chest"}) {
      const auto lm = b->landmark(ring);
      ASSERT_TRUE(lm) << ring;
      EXPECT_LT(std::abs(lm->ring_center.x()), 0.02) << file << " " << ring;
      EXPECT_GT(lm->ring_radius_z, 0.5 * lm->ring_radius_x) << file << " " << ring;
    }
    EXPECT_GT(*b->measurement("neck_girth"), 0.25) << file;
    EXPECT_GT(*b->measurement("hip_girth"), *b->measurement("waist_girth")) << file;
  }
}

TEST(WeldTest, MergesRepeatedVerticesAndDropsCollapsedTriangles) {
  // Two triangles of a square, the diagonal's ends given twice (a seam),
  // and a sliver whose two corners are the same place.
  TriMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}, {0.5, 0.5, 1e-8}, {0.5, 0.5, 0}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}, {0, 6, 7}};
  EXPECT_EQ(weld_vertices(&m), 3);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<int, 3>{2, 4, 0}));
  EXPECT_EQ(m.vertices.size(), 8u);  // unreferenced ones are kept
  // A mesh without repeats is left as it is.
  TriMesh single;
  single.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  single.triangles = {{0, 1, 2}, {2, 3, 0}};
  const TriMesh before = single;
  EXPECT_EQ(weld_vertices(&single), 0);
  EXPECT_EQ(single.triangles, before.triangles);
}

TEST(LoadTest, KhronosSkeletons) {
  REQUIRE_SHARED("CesiumMan.glb");
  const Body* cesium = load_shared("CesiumMan.glb");
  ASSERT_NE(cesium, nullptr);
  EXPECT_NE(cesium->describe().find("CesiumMan"), std::string::npos) << cesium->describe();
  EXPECT_NEAR(*cesium->measurement("height"), 1.5066, 0.005);
  EXPECT_GT(cesium->landmark("shoulder.left")->point.x(), 0.0);
  REQUIRE_SHARED("RiggedFigure.glb");
  const Body* fig = load_shared("RiggedFigure.glb");
  ASSERT_NE(fig, nullptr);
  EXPECT_NE(fig->describe().find("Khronos"), std::string::npos) << fig->describe();
  EXPECT_NEAR(*fig->measurement("height"), 1.4499, 0.005);
}

TEST(LoadTest, MakeHumanObjWithAndWithoutSkeleton) {
  REQUIRE_SHARED("makehuman_base.obj");
  REQUIRE_SHARED("makehuman_default.mhskel");
  const Body* est = load_shared("makehuman_base.obj");
  ASSERT_NE(est, nullptr);
  // Decimetres detected, helper geometry left out, a warning about estimation.
  EXPECT_NEAR(*est->measurement("height"), 1.666, 0.005);
  EXPECT_EQ(est->triangles().size(), 26756u);
  ASSERT_FALSE(est->warnings().empty());
  EXPECT_NE(est->warnings()[0].find("estimated"), std::string::npos);
  const Body* skel = testing::shared_body(
      {"file", testing::shared_dir() + "makehuman_base.obj#skeleton=" + testing::shared_dir() + "makehuman_default.mhskel", {}});
  ASSERT_NE(skel, nullptr);
  EXPECT_TRUE(skel->warnings().empty());
  expect_plausible_person(*skel);
  expect_field_signs(*skel);
  // Estimated from the shape vs. given by the .mhskel: within 3 cm (the
  // shoulders half-way through the shoulder's depth, the wrists by
  // proportion along the bent arm's centre line, the elbows where the upper
  // arm's and the forearm's centre lines meet).
  for (const char* n : {"head", "neck.front", "neck.back", "chest.left", "chest.right", "back.upper",
                        "back.lower", "waist.front", "waist.back", "waist.left", "waist.right", "navel",
                        "hip.left", "hip.right", "crotch", "knee.left", "knee.right", "ankle.left",
                        "ankle.right", "wrist.left", "wrist.right", "shoulder.left", "shoulder.right",
                        "shoulder.left.top", "shoulder.right.top", "elbow.left", "elbow.right", "hand.left",
                        "hand.right", "arm.left.upper", "arm.right.upper", "arm.left.lower",
                        "arm.right.lower"})
    EXPECT_LT((est->landmark(n)->point - skel->landmark(n)->point).norm(), 0.03) << n;
  EXPECT_NEAR(*est->measurement("waist_girth"), *skel->measurement("waist_girth"), 0.01);
}

class BadInputTest : public ::testing::Test {
 protected:
  // One folder per test: ctest runs the tests of this fixture in parallel,
  // and one's TearDown must not delete another's files.
  fs::path dir_ = fs::temp_directory_path() /
                  (std::string("drape_body_bad_input_") +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return (dir_ / name).string();
  }
  std::string error_for(const std::string& path, std::map<std::string, double> params = {}) {
    std::string err;
    auto b = load_body(path, params, &err);
    EXPECT_EQ(b, nullptr) << path;
    EXPECT_NE(err.find(path), std::string::npos) << "the error must name the file: " << err;
    return err;
  }
};

// A closed box (or sphere-like octahedron) mesh as OBJ text, `size` units.
std::string cube_obj(double s) {
  std::string t;
  for (int i = 0; i < 8; ++i)
    t += "v " + std::to_string((i & 1) * s) + " " + std::to_string(((i >> 1) & 1) * s) + " " +
         std::to_string(((i >> 2) & 1) * s) + "\n";
  t += "f 1 5 7 3\nf 2 4 8 6\nf 1 2 6 5\nf 3 7 8 4\nf 1 3 4 2\nf 5 6 8 7\n";
  return t;
}

TEST_F(BadInputTest, MissingFile) {
  std::string err = error_for((dir_ / "nobody.glb").string());
  EXPECT_NE(err.find("no such"), std::string::npos) << err;
}

TEST_F(BadInputTest, TruncatedGlb) {
  REQUIRE_SHARED("CesiumMan.glb");
  std::ifstream in(testing::shared_dir() + "CesiumMan.glb", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string path = write("cut.glb", bytes.substr(0, bytes.size() / 3));
  std::string err = error_for(path);
  EXPECT_FALSE(err.empty());
}

TEST_F(BadInputTest, ObjWithoutFaces) {
  std::string err = error_for(write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"));
  EXPECT_NE(err.find("no faces"), std::string::npos) << err;
}

TEST_F(BadInputTest, HundredMetreMesh) {
  std::string err = error_for(write("tower.obj", cube_obj(100.0)), {{"scale", 1.0}});
  EXPECT_NE(err.find("100 m tall"), std::string::npos) << err;
  EXPECT_NE(err.find("scale"), std::string::npos) << err;
}

TEST_F(BadInputTest, CubeIsNotAPerson) {
  std::string err = error_for(write("cube.obj", cube_obj(1.7)));
  EXPECT_NE(err.find("sidecar"), std::string::npos) << err;
  EXPECT_NE(err.find("cube.landmarks.json"), std::string::npos) << err;
}

TEST_F(BadInputTest, UnknownFormatAndParams) {
  EXPECT_NE(error_for(write("body.stl", "solid x")).find(".glb"), std::string::npos);
  std::string err = error_for(write("c.obj", cube_obj(1.7)), {{"height", 1.7}});
  EXPECT_NE(err.find("scale"), std::string::npos) << err;
}

TEST_F(BadInputTest, SidecarGivesJoints) {
  // Any mesh becomes a body when the sidecar names its joints: here a block
  // figure made of the mannequin's own mesh written as OBJ.
  const Body* m = testing::preset("default");
  ASSERT_NE(m, nullptr);
  std::string obj;
  for (const auto& v : m->vertices()) obj += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
  for (const auto& t : m->triangles()) obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";
  std::string path = write("figure.obj", obj);
  nlohmann::json side;
  for (const auto& j : m->joints()) side["joints"][j.name] = {j.position.x(), j.position.y(), j.position.z()};
  side["landmarks"]["brooch"] = {0.1, 1.25, 0.3};
  write("figure.landmarks.json", side.dump());
  std::string err;
  auto b = load_body(path, {}, &err);
  ASSERT_NE(b, nullptr) << err;
  EXPECT_TRUE(b->warnings().empty());
  EXPECT_NEAR(*b->measurement("waist_girth"), *m->measurement("waist_girth"), 0.005);
  // A sidecar landmark lands on the surface.
  EXPECT_LT(std::sqrt(b->bvh().closest(b->landmark("brooch")->point).dist2), 1e-6);
}

TEST(ReportTest, JsonUsesTheLanguageNames) {
  const Body* b = testing::preset("default");
  ASSERT_NE(b, nullptr);
  nlohmann::json j = describe_body_json(*b);
  EXPECT_TRUE(j["human"].get<bool>());
  EXPECT_NEAR(j["measurements"]["body.height"].get<double>(), 1.69, 0.01);
  EXPECT_FALSE(j["measurements"].contains("height"));
  EXPECT_EQ(j["landmarks"]["waist"]["kind"], "ring");
  EXPECT_EQ(j["landmarks"]["left_arm"]["chain"].size(), 4u);
  EXPECT_EQ(j["landmarks"]["shoulder.left"]["point"].size(), 3u);
  EXPECT_GT(j["joints"].size(), 20u);
}

}  // namespace
}  // namespace drape::runtime
