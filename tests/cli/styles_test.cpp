// The standard library's styles, each draped for real on the default body at
// draft quality, at a coarse resolution (fast enough for CI) and, where that
// is fast enough too, at the style's own: it completes, its own `expect`
// lines pass, no cloth triangles cross, no cloth vertex is deeper than the
// thickness in the body, and no edge is stretched past the material's limit.
// One also drapes on a real body from ../shared/bodies (skipped without it).
//
// Only the styles that drape are listed; the others are the open part of
// issue 7 (see docs/gallery.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/cli/run_drape.h"

namespace {

namespace fs = std::filesystem;

// Runs `drape run STYLE -q --quality draft ARGS` in a fresh folder and reads
// its report (empty if there is none); the run's exit code in *code.
nlohmann::json run_draft(const std::string& style, const std::string& args, const std::string& folder, int* code,
                         std::string* out) {
  const fs::path dir = fs::temp_directory_path() / folder;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path report = dir / "report.json";
  const auto run = drape::testing::drape("run " + style + " -q --quality draft" + args + " -o " +
                                         (dir / (style + ".glb")).string() + " --report " + report.string());
  *code = run.code;
  *out = run.out;
  std::ifstream in(report);
  nlohmann::json r = in ? nlohmann::json::parse(in) : nlohmann::json();
  fs::remove_all(dir);
  return r;
}

struct StyleRun {
  std::string style;
  std::string resolution;  // empty: the style's own
};

class StyleDrapes : public ::testing::TestWithParam<StyleRun> {};

TEST_P(StyleDrapes, OnTheDefaultBodyWithItsExpectationsAndNoCrossingPenetrationOrOverstretch) {
  const std::string style = GetParam().style;
  const std::string resolution = GetParam().resolution;
  const std::string set = resolution.empty() ? "" : " --set resolution=" + resolution;
  int code = 0;
  std::string out;
  const nlohmann::json r = run_draft(style, set, "drape_style_test_" + style + "_" + resolution, &code, &out);
  EXPECT_EQ(code, 0) << out;
  ASSERT_FALSE(r.is_null()) << "no report: " << out;
  EXPECT_TRUE(r.at("completed").get<bool>());
  EXPECT_EQ(r.at("style").get<std::string>(), style);
  ASSERT_FALSE(r.at("expectations").empty()) << "a style states what a correct result looks like";
  for (const auto& e : r.at("expectations"))
    EXPECT_TRUE(e.at("passed").get<bool>()) << e.at("text").get<std::string>() << ": " << e.at("detail").get<std::string>();
  EXPECT_EQ(r.at("self_intersections").get<int>(), 0);
  EXPECT_EQ(r.at("penetration").at("count").get<int>(), 0) << "deepest " << r.at("penetration").at("max_depth_m");
  EXPECT_LE(r.at("strain").at("max").get<double>(), r.at("strain").at("limit").get<double>());
  EXPECT_TRUE(r.at("problems").empty()) << r.at("problems").dump(2);
  // It settled.
  EXPECT_LT(r.at("kinetic_energy_end").get<double>(), 0.01);
}

// wrap_around at its own 2 cm takes about 10 s here: the strain at the end
// of a run is settled within the limit (ClothSolver::settle_strain), which
// at draft quality's few substeps it was not (4.18 % of 4 %).
INSTANTIATE_TEST_SUITE_P(Stdlib, StyleDrapes,
                         ::testing::Values(StyleRun{"wrap_around", "5cm"}, StyleRun{"wrap_around", ""}),
                         [](const ::testing::TestParamInfo<StyleRun>& i) {
                           return i.param.style + "_" + (i.param.resolution.empty() ? std::string("own") : i.param.resolution);
                         });

// For a style that does not meet that bar yet: runs it at draft and
// `resolution`, and checks that it completes without blowing up and passes
// each of its `expectations` own `expect` lines. Its report in *report.
void completes_with_its_expectations(const std::string& style, const std::string& resolution, size_t expectations,
                                     nlohmann::json* report) {
  int code = 0;
  std::string out;
  *report = run_draft(style, " --set resolution=" + resolution, "drape_style_progress_" + style, &code, &out);
  const nlohmann::json& r = *report;
  EXPECT_EQ(code, 0) << out;
  ASSERT_FALSE(r.is_null()) << "no report: " << out;
  EXPECT_TRUE(r.at("completed").get<bool>());
  EXPECT_TRUE(r.at("blew_up_at_s").is_null()) << r.at("blew_up_at_s");
  ASSERT_EQ(r.at("expectations").size(), expectations);
  for (const auto& e : r.at("expectations"))
    EXPECT_TRUE(e.at("passed").get<bool>()) << e.at("text").get<std::string>() << ": " << e.at("detail").get<std::string>();
}

// The lungi does not meet the bar above yet (its two hem turns cross where
// they overlap, and it is stretched past the limit there), but what it does
// is held here: it completes, its hem is folded up to the waist so that it
// hangs above the knee (its own `expect` lines), and no cloth is in the
// body. Before the hem was folded over the cloth at the waist turn by turn
// it stopped at the shin (lowest cloth 0.20 m, the knee at 0.48 m).
TEST(StyleProgress, TheLungiFoldsItsHemUpAboveTheKnee) {
  nlohmann::json r;
  completes_with_its_expectations("lungi", "5cm", 2, &r);
  if (r.is_null()) return;
  EXPECT_EQ(r.at("penetration").at("count").get<int>(), 0);
}

// The pleated dhoti does not meet the bar above yet: at draft its wrap is
// laid through the other end, which stands out in front, in the first half
// second, and its pleats cross one another along the top edge where they
// are tucked in at the navel (323 crossing pairs at the end, the cloth
// stretched 26 % there). What it does is held here: it completes, the
// waist is wrapped and both knees are covered (its own `expect` lines), and
// no cloth is in the body.
TEST(StyleProgress, ThePleatedDhotiWrapsTheWaistAndCoversBothKnees) {
  nlohmann::json r;
  completes_with_its_expectations("dhoti_pleated", "5cm", 3, &r);
  if (r.is_null()) return;
  EXPECT_EQ(r.at("penetration").at("count").get<int>(), 0);
}

// The tucked-back dhoti does not meet the bar above yet either (its layers
// cross where the end goes between the legs, and it is stretched there),
// but what it does is held here: it completes, the end taken between the
// legs comes up behind and is tucked in at the back of the waist, and the
// waist is covered all round (its own `expect` lines). Before the pass drew
// the end through top first, the top of the gathered end went into the
// pelvis under the crotch and the end stayed there.
TEST(StyleProgress, TheTuckedBackDhotiTakesItsEndBetweenTheLegsAndTucksItBehind) {
  nlohmann::json r;
  completes_with_its_expectations("dhoti_tucked_back", "5cm", 5, &r);
}

// The Kshatriya dhoti does not meet the bar above yet (its two ends crowd
// each other between the legs: some 600 crossing pairs at 6 cm), but what
// it does is held here: it completes, its front is closed at the waist
// (`wraps waist`), and both ends, passed between the legs, come up behind
// and are tucked there (its own `expect` lines). Before its top edge was
// tucked in at the front from both sides, the front stayed open in a V.
TEST(StyleProgress, TheKshatriyaDhotiClosesItsFrontAndTakesBothEndsBetweenTheLegs) {
  nlohmann::json r;
  completes_with_its_expectations("kshatriya", "6cm", 6, &r);
}

// The toga does not meet the bar above either (its cloth crosses itself
// where the rest piles on the floor, and it is stretched at the left
// shoulder), but what it does is held here, at a coarse 10 cm (about 2 500
// triangles; some 100 s): it completes and passes its own `expect` lines,
// the left shoulder, the left breast and the upper back covered and the
// right forearm free. Dropped from 2.55 m at the start instead of let down
// by its straight edge, it took 8 times as long at 5 cm.
TEST(StyleProgress, TheTogaCoversTheLeftShoulderChestAndBackAndLeavesTheRightArmFree) {
  nlohmann::json r;
  completes_with_its_expectations("toga_virilis", "10cm", 4, &r);
}

// The monk-style sari does not meet the bar above yet (its cloth starts to
// cross itself as it is thrown up across the wrapped layers, some 30 pairs
// at the end, and it is stretched 52 % at the left upper arm), but what it does is held here: it
// completes, the waist is wrapped twice and the cloth brought up over the
// left shoulder falls down the back (its own `expect` lines). Before the
// pallu was pinned at the shoulder it was let go there and slid off down the
// arm, 9.6 cm from the upper back.
TEST(StyleProgress, TheMonkSariGoesOverTheLeftShoulderAndFallsDownTheBack) {
  nlohmann::json r;
  completes_with_its_expectations("sari_monk", "5cm", 3, &r);
}

// On a real body whose calves stand behind its waist (the Quaternius male,
// from ../shared/bodies): the band round the waist leans back with the legs
// instead of widening until it clears them, so the cloth is enough for the
// wrap's turns, and the wrap-around wraps the waist twice and covers both
// knees (its own `expect` lines; the run's crossings and strain are not
// held here). Widened instead, 1.46 times, its 3.5 m went 1.3 turns round
// and one layer was left somewhere round the waist.
TEST(StyleOnARealBody, TheWrapAroundLeansWithTheQuaterniusMalesLegsAndWrapsHisWaistTwice) {
  const std::string body = std::string(DRAPE_SOURCE_DIR) + "/../shared/bodies/Quaternius_Superhero_Male_FullBody_notex.glb";
  if (!fs::exists(body)) GTEST_SKIP() << "no " << body;
  const auto plan = drape::testing::drape("compile wrap_around --body " + body + " --emit schedule");
  EXPECT_EQ(plan.code, 0) << plan.out;
  EXPECT_NE(plan.out.find("leaning (0.000, 0.000, -"), std::string::npos) << plan.out;
  EXPECT_EQ(plan.out.find("D0508"), std::string::npos) << plan.out;
  int code = 0;
  std::string out;
  const nlohmann::json r = run_draft("wrap_around", " --body " + body, "drape_style_real_body_wrap_around", &code, &out);
  EXPECT_EQ(code, 0) << out;
  ASSERT_FALSE(r.is_null()) << "no report: " << out;
  ASSERT_EQ(r.at("expectations").size(), 3u);
  for (const auto& e : r.at("expectations"))
    EXPECT_TRUE(e.at("passed").get<bool>()) << e.at("text").get<std::string>() << ": " << e.at("detail").get<std::string>();
  EXPECT_EQ(r.at("penetration").at("count").get<int>(), 0);
}

// On the real bodies whose waist is far narrower than the hips below it
// (the Quaternius female: 0.63 m round the waist, 1.06 m round the hips 24 cm
// lower; MakeHuman: 0.67 m and 0.98 m): a band hung as a tube wide enough
// for the hips stood 6 to 11 cm off the waist, slid down to the hips, and
// the lungi's and the wrap-around's waist was bare at the front left or the
// left (the lungi's hem at 0.25 m and 0.06 m, below the knee). Wrapped and
// tucked in, the band is now drawn in to the waist (the compiler's fitted
// band, `fitted` in the schedule) and the tuck holds it there: both pass
// their own `expect` lines at draft (crossings and strain not held here).
TEST(StyleOnARealBody, AWrapTuckedInStaysUpRoundAWaistNarrowerThanTheHips) {
  for (const std::string mesh : {"Quaternius_Superhero_Female_FullBody_notex.glb", "makehuman_base_body_tri.obj"}) {
    const std::string body = std::string(DRAPE_SOURCE_DIR) + "/../shared/bodies/" + mesh;
    if (!fs::exists(body)) GTEST_SKIP() << "no " << body;
    for (const std::string style : {"lungi", "wrap_around"}) {
      const auto plan = drape::testing::drape("compile " + style + " --body " + body + " --emit schedule");
      EXPECT_EQ(plan.code, 0) << plan.out;
      EXPECT_NE(plan.out.find("    fitted 0.000:0."), std::string::npos) << style << " on " << mesh << ": " << plan.out;
      int code = 0;
      std::string out;
      const nlohmann::json r = run_draft(style, " --body " + body, "drape_style_real_body_fit_" + style, &code, &out);
      EXPECT_EQ(code, 0) << out;
      ASSERT_FALSE(r.is_null()) << "no report: " << out;
      ASSERT_FALSE(r.at("expectations").empty());
      for (const auto& e : r.at("expectations"))
        EXPECT_TRUE(e.at("passed").get<bool>())
            << style << " on " << mesh << ": " << e.at("text").get<std::string>() << ": " << e.at("detail").get<std::string>();
      EXPECT_EQ(r.at("penetration").at("count").get<int>(), 0) << style << " on " << mesh;
    }
  }
}

}  // namespace
