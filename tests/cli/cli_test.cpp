// End to end: the `drape` binary on the scarf example and on bad input.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "runtime/io/gltf_reader.h"
#include "tests/cli/run_drape.h"

namespace {

namespace fs = std::filesystem;

using drape::testing::drape;
using drape::testing::Result;

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("drape_cli_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

std::string src(const std::string& rel) { return std::string(DRAPE_SOURCE_DIR) + "/" + rel; }

// The whole pipeline once (one test, so the scarf is simulated once).
// Into a log (stderr not a terminal), a run says what it is playing, one
// line per statement, and -q keeps it silent.
TEST(Cli, ARunLogsItsProgressOneLinePerStatement) {
  fs::path dir = scratch("progress");
  Result run = drape("run " + src("examples/scarf.drape") + " --until 1.5 --no-png -o " + (dir / "scarf.glb").string());
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_EQ(run.out.find("\r"), std::string::npos) << "no terminal control codes in a log";
  std::istringstream lines(run.out);
  std::string line;
  int progress = 0;
  while (std::getline(lines, line))
    if (line.rfind("[", 0) == 0 && line.find(" s] ") != std::string::npos) {
      ++progress;
      EXPECT_NE(line.find("scarf.drape:"), std::string::npos) << line;
      EXPECT_NE(line.find("ETA"), std::string::npos) << line;
    }
  EXPECT_GE(progress, 1) << run.out;
  EXPECT_LE(progress, 6) << "one line per statement, not per frame:\n" << run.out;
  Result quiet = drape("run " + src("examples/scarf.drape") + " --until 1.5 -q --no-png -o " + (dir / "q.glb").string());
  ASSERT_EQ(quiet.code, 0) << quiet.out;
  EXPECT_EQ(quiet.out.find(" s] "), std::string::npos) << quiet.out;
}

TEST(Cli, ScarfRunsEndToEnd) {
  fs::path dir = scratch("scarf");
  Result run = drape("run " + src("examples/scarf.drape") + " -q -o " + (dir / "scarf.glb").string() + " --report " +
                     (dir / "report.json").string());
  // It completes and says where the files are.
  EXPECT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("wrote " + (dir / "scarf.glb").string()), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("wrote " + (dir / "scarf.png").string()), std::string::npos) << run.out;
  EXPECT_TRUE(fs::exists(dir / "scarf.png"));
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();

  // The glb reads back with the body and the scarf.
  drape::runtime::GlbSummary g;
  std::string err;
  ASSERT_TRUE(drape::runtime::read_glb_summary((dir / "scarf.glb").string(), &g, &err)) << err;
  ASSERT_EQ(g.meshes.size(), 2u);
  EXPECT_EQ(g.meshes[0].name, "body");
  EXPECT_EQ(g.meshes[1].name, "scarf");
  EXPECT_GT(g.meshes[0].vertices, 1000u);
  EXPECT_GT(g.meshes[1].vertices, 100u);
  EXPECT_TRUE(g.meshes[1].has_normals);
  EXPECT_TRUE(g.meshes[1].has_uvs);
  EXPECT_TRUE(g.positions_finite);
  ASSERT_TRUE(g.extras.contains("drape"));
  EXPECT_EQ(g.extras["drape"]["style"], "scarf");
  EXPECT_TRUE(g.extras["drape"]["landmarks"].contains("shoulder.left"));

  // The report holds the solver's invariants.
  std::ifstream in(dir / "report.json");
  ASSERT_TRUE(in);
  nlohmann::json r = nlohmann::json::parse(in);
  EXPECT_TRUE(r["completed"].get<bool>());
  EXPECT_GT(r["substeps"].get<long long>(), 0);
  // Where the solver's time went: each part timed, and together no more
  // than the whole run.
  double solver_total = 0;
  for (const char* part : {"predict", "stretch", "bending", "tethers", "strain_limit", "contact", "self_contact",
                           "self_contact_search"}) {
    ASSERT_TRUE(r["solver_seconds"].contains(part)) << part;
    EXPECT_GE(r["solver_seconds"][part].get<double>(), 0.0) << part;
    solver_total += r["solver_seconds"][part].get<double>();
  }
  EXPECT_GT(r["solver_seconds"]["stretch"].get<double>(), 0.0);
  EXPECT_LE(solver_total, r["wall_seconds"].get<double>());
  EXPECT_GE(r["self_contact_searches"].get<long long>(), 1);
  EXPECT_EQ(r["penetration"]["count"].get<int>(), 0);  // none deeper in the body than the cloth is thick
  EXPECT_GT(r["lowest_y_m"].get<double>(), 0.0);         // none below the ground
  // Issue 2's bar: no edge stretched more than 10 %.
  EXPECT_LT(r["strain"]["mean"].get<double>(), 0.05);
  EXPECT_LT(r["strain"]["max"].get<double>(), 0.10);
  EXPECT_EQ(r["strain"]["max_at_m"].size(), 3u);
  EXPECT_EQ(r["self_intersections"].get<int>(), 0);
  for (const auto& e : r["expectations"]) EXPECT_TRUE(e["passed"].get<bool>()) << e.dump();
  EXPECT_GE(r["expectations"].size(), 4u);
  fs::remove_all(dir);
}

TEST(Cli, CompileEmitsTheScheduleWithItsTracks) {
  Result r = drape("compile " + src("examples/scarf.drape") + " --emit schedule");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("drape schedule 1"), std::string::npos);
  EXPECT_NE(r.out.find("track 1 throw drive scarf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("place drive scarf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pin drive scarf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("placement flat at neck.back"), std::string::npos) << r.out;
  Result j = drape("compile " + src("examples/scarf.drape") + " --emit json");
  ASSERT_EQ(j.code, 0);
  auto parsed = nlohmann::json::parse(j.out);
  EXPECT_EQ(parsed["tracks"].size(), 5u);
  EXPECT_EQ(parsed["garments"][0]["name"], "scarf");
  // The tracks: nodes, times and targets, against the body's landmarks.
  Result body = drape("body --json");
  ASSERT_EQ(body.code, 0);
  auto lm = nlohmann::json::parse(body.out)["landmarks"];
  auto point = [&](const std::string& name) {
    auto p = lm.at(name).at("point");
    return Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  };
  auto last = [](const nlohmann::json& t) {
    auto w = t.at("waypoints").back();
    return Eigen::Vector3d(w[0].get<double>(), w[1].get<double>(), w[2].get<double>());
  };
  // 1.25 m x 20 cm at 2.5 cm: 51 x 9 nodes; an end is one column of 9.
  EXPECT_EQ(parsed["garments"][0]["initial_positions"].size(), 51u * 9u);
  int throws = 0, pins = 0;
  for (const auto& t : parsed["tracks"]) {
    const std::string verb = t["verb"];
    const bool left = t["nodes"][0].get<int>() == 0;
    if (verb == "throw") {
      ++throws;
      EXPECT_EQ(t["nodes"].size(), 9u);
      EXPECT_DOUBLE_EQ(t["start"].get<double>(), 0.0);
      EXPECT_DOUBLE_EQ(t["end"].get<double>(), 2.0);
      EXPECT_TRUE(t.contains("turn")) << "the end is turned over as it is thrown";
      // Over the top of the shoulder, down onto the chest in front.
      const Eigen::Vector3d top = point(left ? "shoulder.left.top" : "shoulder.right.top");
      double highest = -1;
      for (const auto& w : t["waypoints"]) highest = std::max(highest, w[1].get<double>());
      EXPECT_GT(highest, top.y() + 0.05);
      EXPECT_GT(last(t).z(), top.z() + 0.1);
    } else if (verb == "pin") {
      ++pins;
      EXPECT_EQ(t["nodes"].size(), 9u);
      EXPECT_DOUBLE_EQ(t["start"].get<double>(), 2.5);
      EXPECT_DOUBLE_EQ(t["end"].get<double>(), 4.0);
      EXPECT_TRUE(t["release"].is_null()) << "held to the end: " << t["release"].dump();
      EXPECT_LT((last(t) - point(left ? "chest.left" : "chest.right")).norm(), 0.02);
    }
  }
  EXPECT_EQ(throws, 2);
  EXPECT_EQ(pins, 2);
  EXPECT_DOUBLE_EQ(parsed["duration"].get<double>(), 8.5);  // 4 s of hands, 0.5 s between, settle 3 s, 1 s to rest
}

TEST(Cli, ScriptErrorsExitOneWithTheirPlace) {
  auto d = scratch("errors");
  auto f = write(d / "bad.drape", "garment s = rectangle(1 m, 30 cm)\npin s.end.left to sholder.left\n");
  Result r = drape("check " + f);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("bad.drape:2:19: error[D0202]: the body has no landmark `sholder.left`"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("did you mean `shoulder.left`?"), std::string::npos) << r.out;
  auto g = write(d / "syntax.drape", "garment s = rectangle(1 m, 30 cm\n");
  Result s = drape("run " + g + " -q");
  EXPECT_EQ(s.code, 1) << s.out;
  EXPECT_NE(s.out.find("syntax.drape:1:"), std::string::npos) << s.out;
  EXPECT_FALSE(fs::exists(d / "syntax.glb"));
  fs::remove_all(d);
}

TEST(Cli, UsageAndIoErrorsExitTwo) {
  EXPECT_EQ(drape("run no/such/file.drape").code, 2);
  EXPECT_EQ(drape("run no_such_style").code, 2);
  EXPECT_EQ(drape("frobnicate").code, 2);
  EXPECT_EQ(drape("run " + src("examples/scarf.drape") + " --set nonsense").code, 2);
  EXPECT_EQ(drape("check " + src("examples/scarf.drape") + " --body no/such/body.glb").code, 2);
  // An output folder that does not exist: a clear error and no file.
  auto d = scratch("io");
  Result r = drape("run " + src("examples/scarf.drape") + " -q -o " + (d / "missing/dir/out.glb").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(d / "missing"));
  fs::remove_all(d);
}

TEST(Cli, HelpAndVersionSucceed) {
  Result h = drape("--help");
  EXPECT_EQ(h.code, 0);
  for (const char* cmd : {"run", "check", "compile", "fmt", "diff", "body", "list", "new"})
    EXPECT_NE(h.out.find(cmd), std::string::npos) << cmd;
  Result v = drape("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("drape "), std::string::npos);
}

TEST(Cli, SetOverridesAreCheckedLikeSource) {
  Result ok = drape("compile " + src("examples/scarf.drape") + " --set length=1.4m");
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("width=1.4000"), std::string::npos) << ok.out;
  Result bad = drape("compile " + src("examples/scarf.drape") + " --set length=2s");
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find("D0304"), std::string::npos) << bad.out;
  Result unknown = drape("compile " + src("examples/scarf.drape") + " --set lenght=1m");
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.out.find("did you mean `length`?"), std::string::npos) << unknown.out;
}

// A draft is a preview: its cloth is meshed at 5 cm (a style's own is 2 or
// 3 cm), so that every style can be looked at in seconds, and the run says
// so. A resolution the user names is kept.
TEST(Cli, ADraftMeshesTheClothAtFiveCentimetresUnlessTheUserNamesAResolution) {
  const fs::path dir = scratch("draft");
  auto triangles = [&](const std::string& args, std::string* out) {
    const fs::path report = dir / "report.json";
    fs::remove(report);
    Result run = drape("run wrap_around --until 0.05 --no-png " + args + " -o " + (dir / "w.glb").string() +
                       " --report " + report.string());
    // Stopped after 0.05 s, the cloth is not round the waist yet: its
    // `expect` lines fail (exit 1). Only its mesh is looked at here.
    EXPECT_EQ(run.code, 1) << run.out;
    *out = run.out;
    std::ifstream in(report);
    return in ? nlohmann::json::parse(in)["triangles"].get<int>() : -1;
  };
  std::string draft_out, out;
  const int draft = triangles("--quality draft", &draft_out);
  EXPECT_EQ(draft, triangles("--quality normal --set resolution=5cm", &out));
  EXPECT_NE(draft_out.find("a draft: the cloth meshed at 5 cm or coarser"), std::string::npos) << draft_out;
  EXPECT_EQ(out.find("a draft"), std::string::npos) << out;
  const int own = triangles("--quality normal", &out);
  EXPECT_GT(own, 4 * draft);  // 2 cm against 5 cm: about 6 times as many
  EXPECT_EQ(triangles("--quality draft --set resolution=2cm", &out), own);
  EXPECT_EQ(out.find("a draft"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
