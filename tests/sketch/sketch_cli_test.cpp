// `drape sketch` end to end: the page, the strokes read as a script that
// `drape fmt --check` and `drape check` accept, and bad strokes files that
// say which stroke is wrong and what to do, exit non-zero and write nothing.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/cli/run_drape.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using drape::testing::drape;
using drape::testing::Result;

std::string src(const std::string& rel) { return std::string(DRAPE_SOURCE_DIR) + "/" + rel; }

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A folder of its own for each test (ctest runs them in parallel).
class SketchCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("drape_sketch_test_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return path(name);
  }
  json lungi() const { return json::parse(read(src("tests/sketch/cases/lungi.json"))); }
  // `drape sketch` on `doc`; checks that it failed and wrote nothing.
  Result fails(const json& doc, int code = 1) const {
    const std::string in = write("bad.json", doc.dump(1));
    Result r = drape("sketch " + in + " -o " + path("out.drape"));
    EXPECT_EQ(r.code, code) << r.out;
    EXPECT_FALSE(fs::exists(path("out.drape"))) << "nothing is written";
    EXPECT_NE(r.out.find("nothing was written"), std::string::npos) << r.out;
    return r;
  }
  fs::path dir_;
};

TEST_F(SketchCli, EveryCaseBecomesAFormattedScriptThatCompiles) {
  std::string scripts;
  for (const char* style : {"wrap_around", "lungi", "sari_monk", "dhoti_pleated", "dhoti_tucked_back", "kshatriya"}) {
    const std::string out = path(std::string("my_") + style + ".drape");
    const std::string png = path(std::string(style) + ".png");
    Result r =
        drape("sketch " + src(std::string("tests/sketch/cases/") + style + ".json") + " -o " + out + " --png " + png);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(read(png).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << "--png draws the strokes";
    EXPECT_NE(r.out.find(std::string("(") + style + ": length = "), std::string::npos) << r.out;
    const std::string text = read(out);
    EXPECT_NE(text.find(std::string("use ") + style + " with length = "), std::string::npos) << text;
    EXPECT_NE(text.find("# Drawn as a sketch"), std::string::npos) << text;
    EXPECT_NE(text.find("body preset(default)"), std::string::npos) << text;
    EXPECT_NE(text.find(std::string("style my_") + style + " "), std::string::npos) << text;
    EXPECT_EQ(text.find(DRAPE_SOURCE_DIR), std::string::npos) << "no machine paths in the script";
    scripts += " " + out;
  }
  Result fmt = drape("fmt --check" + scripts);
  EXPECT_EQ(fmt.code, 0) << fmt.out;
  Result check = drape("check" + scripts);
  EXPECT_EQ(check.code, 0) << check.out;
  EXPECT_NE(check.out.find("6 scripts ok"), std::string::npos) << check.out;
}

TEST_F(SketchCli, ThePageIsOneFileWithTheBodyAndTheScale) {
  Result r = drape("sketch new --preset slim -o " + path("sketch.html"));
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string html = read(path("sketch.html"));
  EXPECT_NE(html.find("data:image/png;base64,iVBOR"), std::string::npos) << "the views are inline PNGs";
  EXPECT_NE(html.find("\"pixels_per_metre\":300"), std::string::npos);
  EXPECT_NE(html.find("\"body\":{\"preset\":\"slim\"}"), std::string::npos);
  EXPECT_NE(html.find("touch-action: none"), std::string::npos);
  EXPECT_NE(html.find("pointerdown"), std::string::npos);
  // Self-contained: nothing fetched from anywhere.
  for (const char* ext : {"src=\"http", "href=\"http", "<link", "import(", "fetch("})
    EXPECT_EQ(html.find(ext), std::string::npos) << ext;
}

TEST_F(SketchCli, AMissingStrokeIsNamed) {
  json doc = lungi();
  doc["strokes"].erase(2);  // the height stroke
  Result r = fails(doc);
  EXPECT_NE(r.out.find("bad.json: error: no `height` stroke: choose it on the sketch page's toolbar and draw it down"),
            std::string::npos)
      << r.out;
}

TEST_F(SketchCli, AOnePointStrokeIsNamed) {
  json doc = lungi();
  doc["strokes"][2]["points"] = json::array({json::array({0.2, 0.8})});
  Result r = fails(doc);
  EXPECT_NE(r.out.find("stroke 3 (`height`) has only one point: a stroke is a line; draw it again down"),
            std::string::npos)
      << r.out;
}

TEST_F(SketchCli, StrokesOffTheBodyAreNamed) {
  json doc = lungi();
  for (auto& p : doc["strokes"][3]["points"]) p[0] = p[0].get<double>() + 2.0;  // the bottom, 2 m to the side
  doc["strokes"][2]["points"][3] = json::array({1.4, 0.7});                     // one point of the height stroke
  Result r = fails(doc);
  EXPECT_NE(r.out.find("stroke 4 (`first_bottom`) lies off the body: its nearest point is"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("stroke 3 (`height`), point 4 at (x = 1.40, y = 0.70) m is"), std::string::npos) << r.out;
}

TEST_F(SketchCli, AStrokeOnTheWrongViewOrHeightIsNamed) {
  json doc = lungi();
  doc["strokes"][1]["view"] = "front";                      // the depth stroke
  for (auto& p : doc["strokes"][0]["points"]) p[1] = 1.40;  // the width stroke at the shoulders
  Result r = fails(doc);
  EXPECT_NE(r.out.find("stroke 2 (`depth`) is drawn on the front view; draw it across the side view"),
            std::string::npos)
      << r.out;
}

TEST_F(SketchCli, AWidthStrokeAwayFromTheWaistIsNamed) {
  json doc = lungi();
  for (auto& p : doc["strokes"][0]["points"]) p[1] = 1.40;
  Result r = fails(doc);
  EXPECT_NE(
      r.out.find("stroke 1 (`width`) runs at y = 1.40 m, 0.37 m above the body's waist (1.03 m): move the picture"),
      std::string::npos)
      << r.out;
}

TEST_F(SketchCli, MalformedJsonSaysWhereAndWhatToDo) {
  const std::string in = write("bad.json", read(src("tests/sketch/cases/lungi.json")).substr(0, 300));
  Result r = drape("sketch " + in + " -o " + path("out.drape"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("bad.json:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("error: malformed JSON"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("save the strokes again from the sketch page"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("out.drape")));
}

TEST_F(SketchCli, AnAmbiguousSketchNamesTheTwoNearestAndStyleChooses) {
  json doc = lungi();
  for (auto& p : doc["strokes"][3]["points"])
    p[1] = 0.50 + 0.20 * (p[1].get<double>() - 0.50);  // a flatter arch, bend ≈ 0.015
  Result r = fails(doc);
  EXPECT_NE(r.out.find("the sketch fits no style well: the nearest are `"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("`lungi`"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("`wrap_around`"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("neither clearly straight nor clearly curved"), std::string::npos) << r.out;
  Result chosen = drape("sketch " + path("bad.json") + " --style lungi -o " + path("out.drape"));
  ASSERT_EQ(chosen.code, 0) << chosen.out;
  EXPECT_NE(read(path("out.drape")).find("chosen with `--style lungi`"), std::string::npos);
  Result unknown = drape("sketch " + path("bad.json") + " --style toga_virilis -o " + path("other.drape"));
  EXPECT_EQ(unknown.code, 2) << unknown.out;
  EXPECT_FALSE(fs::exists(path("other.drape")));
}

TEST_F(SketchCli, UnreadableInputAndMissingFoldersExitTwo) {
  Result r = drape("sketch " + path("none.json") + " -o " + path("out.drape"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("cannot read"), std::string::npos) << r.out;
  r = drape("sketch " + src("tests/sketch/cases/lungi.json") + " -o " + path("no/such/out.drape"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("the folder"), std::string::npos) << r.out;
  r = drape("sketch new -o " + path("no/such/sketch.html"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(path("no")));
}

}  // namespace
