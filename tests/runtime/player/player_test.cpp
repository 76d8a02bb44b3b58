// The schedule player on small scenes: tracks drive nodes along their paths,
// holds stay, releases let go (and the cloth falls), and the report says so.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "compiler/schedule.h"
#include "compiler/schedule_io.h"
#include "runtime/pattern/pattern_library.h"
#include "runtime/player/expectations.h"
#include "runtime/player/player.h"

namespace drape::runtime {
namespace {

// A solid sphere as the body.
class Sphere final : public Collider {
 public:
  Sphere(Eigen::Vector3d c, double r) : c_(c), r_(r) {}
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* n) const override {
    Eigen::Vector3d d = p - c_;
    double l = d.norm();
    if (n) *n = l > 1e-12 ? Eigen::Vector3d(d / l) : Eigen::Vector3d::UnitY();
    return l - r_;
  }

 private:
  Eigen::Vector3d c_;
  double r_;
};

// A 60 x 60 cm cloth, flat and level at height h, centred on x = z = 0.
sched::Schedule flat_cloth(double h) {
  sched::Schedule s;
  s.style = "test";
  sched::Garment g;
  g.name = "cloth";
  g.pattern = {"rectangle", {{"width", 0.6}, {"height", 0.6}, {"resolution", 0.06}}};
  PatternLibrary lib;
  std::string err;
  auto pat = lib.make(g.pattern, &err);
  EXPECT_TRUE(pat) << err;
  for (size_t i = 0; i < pat->node_count(); ++i) {
    Eigen::Vector2d uv = pat->node_uv(i);
    g.initial_positions.emplace_back(uv.x() - 0.3, h, uv.y() - 0.3);
  }
  g.material.density = 0.15;
  s.garments.push_back(g);
  return s;
}

std::vector<int> part(const sched::Schedule& s, const std::string& name) {
  PatternLibrary lib;
  std::string err;
  auto pat = lib.make(s.garments[0].pattern, &err);
  return *pat->part(name);
}

// A drive track of the cloth's part `name`, from `start` to `end`.
sched::Track drive(const sched::Schedule& s, const std::string& name, const std::string& verb, double start,
                   double end) {
  sched::Track t;
  t.id = static_cast<int>(s.tracks.size()) + 1;
  t.garment = "cloth";
  t.nodes = part(s, name);
  t.start = start;
  t.end = end;
  t.verb = verb;
  return t;
}

// Plays `s` on `body`.
::testing::AssertionResult play_on(const Collider& body, const sched::Schedule& s, DrapeResult* r,
                                   const PlayOptions& po = {}) {
  PatternLibrary lib;
  std::string err;
  if (Play(s, body, lib, po, r, &err)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << err;
}

// Plays `s` on a far-away body (the cloth hangs in the air).
::testing::AssertionResult play_in_air(const sched::Schedule& s, DrapeResult* r, const PlayOptions& po = {}) {
  Sphere far_away(Eigen::Vector3d(0, -10, 0), 0.1);
  return play_on(far_away, s, r, po);
}

TEST(Player, DrivenNodesFollowTheirPathAndHold) {
  sched::Schedule s = flat_cloth(1.0);
  sched::Track t = drive(s, "corner.top_left", "pin", 0.2, 1.2);
  t.waypoints = {Eigen::Vector3d(-0.3, 1.4, -0.3)};
  s.tracks.push_back(t);
  s.duration = 2.0;
  DrapeResult r;
  PlayOptions po;
  po.threads = 1;
  ASSERT_TRUE(play_in_air(s, &r, po));
  const auto& p = r.garments[0].positions[static_cast<size_t>(t.nodes[0])];
  EXPECT_NEAR((p - Eigen::Vector3d(-0.3, 1.4, -0.3)).norm(), 0.0, 1e-3);
  for (const auto& q : r.garments[0].positions) EXPECT_TRUE(q.allFinite());
  EXPECT_TRUE(r.problems.empty());
  EXPECT_GT(r.substeps, 0);
}

// The compiler plans a path from where it thinks the nodes are; cloth that
// another statement pulled along is elsewhere. Nodes that start nearer a
// later point of the path join it there rather than go back to its start
// (the toga's P_S was sent up to where the folded line had been, above the
// head, before going to the right shoulder).
TEST(Player, NodesJoinAPathWhereItPassesNearestThem) {
  sched::Schedule s = flat_cloth(1.0);
  sched::Track t = drive(s, "corner.top_left", "pin", 0.2, 1.2);
  // The corner is at (-0.3, 1.0, -0.3); the plan starts 60 cm above it.
  t.waypoints = {Eigen::Vector3d(-0.3, 1.6, -0.3), Eigen::Vector3d(-0.2, 1.05, -0.3),
                 Eigen::Vector3d(0.0, 1.05, -0.3)};
  s.tracks.push_back(t);
  s.duration = 1.6;
  DrapeResult r;
  PlayOptions po;
  po.threads = 1;
  po.record_fps = 30;
  ASSERT_TRUE(play_in_air(s, &r, po));
  double highest = 0;
  for (const auto& frame : r.garments[0].frames) highest = std::max(highest, frame[static_cast<size_t>(t.nodes[0])].y());
  EXPECT_LT(highest, 1.1) << "the corner went back up to the path's start";
  const auto& p = r.garments[0].positions[static_cast<size_t>(t.nodes[0])];
  EXPECT_NEAR((p - Eigen::Vector3d(0.0, 1.05, -0.3)).norm(), 0.0, 1e-3) << "and still ends at the target";
  // A path whose first point is the nearest is followed from its start.
  sched::Schedule s2 = flat_cloth(1.0);
  sched::Track t2 = drive(s2, "corner.top_left", "pin", 0.2, 1.2);
  t2.waypoints = {Eigen::Vector3d(-0.3, 1.3, -0.3), Eigen::Vector3d(0.0, 1.6, -0.3)};
  s2.tracks.push_back(t2);
  s2.duration = 1.6;
  DrapeResult r2;
  ASSERT_TRUE(play_in_air(s2, &r2, po));
  double highest2 = 0, where_x = 0;
  for (const auto& frame : r2.garments[0].frames) {
    const auto& q = frame[static_cast<size_t>(t2.nodes[0])];
    if (q.y() > 1.25 && where_x == 0) where_x = q.x();
    highest2 = std::max(highest2, q.y());
  }
  EXPECT_GT(highest2, 1.55);
  EXPECT_LT(where_x, -0.2) << "it rose first, through the first point, before going across";
}

// The leg from where the nodes really are to where the compiler's path
// begins is one the compiler never saw: a corner carried to a point on the
// far side of a ball goes round the ball, not through it (the toga's P_S was
// dragged through the left shoulder on its way to the right one).
TEST(Player, ACornerTakenToAPlannedPathGoesRoundTheBodyNotThroughIt) {
  sched::Schedule s = flat_cloth(1.0);
  sched::Track t = drive(s, "corner.top_left", "pin", 0.2, 1.2);
  // The corner is at (-0.3, 1.0, -0.3); the path begins 60 cm behind it,
  // past a ball of 10 cm radius.
  const Eigen::Vector3d target(-0.3, 1.0, -0.9), centre(-0.3, 1.0, -0.6);
  t.waypoints = {target};
  s.tracks.push_back(t);
  s.duration = 1.6;
  Sphere ball(centre, 0.1);
  DrapeResult r;
  PlayOptions po;
  po.threads = 1;
  po.record_fps = 60;
  ASSERT_TRUE(play_on(ball, s, &r, po));
  double nearest = 1e9;
  for (const auto& frame : r.garments[0].frames)
    nearest = std::min(nearest, (frame[static_cast<size_t>(t.nodes[0])] - centre).norm());
  EXPECT_GT(nearest, 0.1 + 0.02) << "the corner went through the ball";
  const auto& p = r.garments[0].positions[static_cast<size_t>(t.nodes[0])];
  EXPECT_NEAR((p - target).norm(), 0.0, 1e-3) << "and it still ends where the path begins";
  // A whole edge (a set wider than a hand) keeps its straight path.
  sched::Schedule s2 = flat_cloth(1.0);
  sched::Track t2 = drive(s2, "edge.top", "pin", 0.2, 1.2);
  t2.waypoints = {Eigen::Vector3d(0.0, 1.0, -0.9)};
  s2.tracks.push_back(t2);
  s2.duration = 1.6;
  Sphere ball2(Eigen::Vector3d(0.0, 1.0, -0.6), 0.05);
  DrapeResult r2;
  ASSERT_TRUE(play_on(ball2, s2, &r2, po));
  // Its centre goes straight from where the edge was when the track began
  // (it fell for 0.2 s before) to where the path begins.
  const auto& frames = r2.garments[0].frames;
  auto centre_of = [&](size_t f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int n : t2.nodes) c += frames[f][static_cast<size_t>(n)];
    return Eigen::Vector3d(c / static_cast<double>(t2.nodes.size()));
  };
  ASSERT_GT(frames.size(), 80u);
  const Eigen::Vector3d from = centre_of(12), to(0.0, 1.0, -0.9), along = (to - from).normalized();
  double centre_off_line = 0;
  for (size_t f = 13; f <= 72; ++f) {
    const Eigen::Vector3d d = centre_of(f) - from;
    centre_off_line = std::max(centre_off_line, (d - d.dot(along) * along).norm());
  }
  EXPECT_LT(centre_off_line, 0.01);
}

TEST(Player, ReleasedNodesFall) {
  sched::Schedule s = flat_cloth(1.0);
  sched::Track t = drive(s, "edge.top", "pin", 0, 0.1);
  t.release = 0.5;
  t.release_fade = 0.1;
  t.waypoints = {Eigen::Vector3d(0, 1.0, -0.3)};
  s.tracks.push_back(t);
  s.duration = 1.2;
  DrapeResult r;
  ASSERT_TRUE(play_in_air(s, &r));
  // Held for 0.5 s then free for about 0.6 s: it has fallen well below where it was held.
  for (int n : t.nodes) EXPECT_LT(r.garments[0].positions[static_cast<size_t>(n)].y(), 0.5);
}

TEST(Player, ClothDroppedOnASphereRestsOnItWithoutPenetration) {
  sched::Schedule s = flat_cloth(0.55);
  s.duration = 2.5;
  Sphere ball(Eigen::Vector3d(0, 0.3, 0), 0.2);
  DrapeResult r;
  ASSERT_TRUE(play_on(ball, s, &r));
  EXPECT_EQ(r.penetration_count, 0);
  EXPECT_EQ(r.self_intersections, 0);
  EXPECT_LT(r.strain_max, s.garments[0].material.strain_limit + 0.01);
  // The middle of the cloth rests on top of the ball.
  auto mid = part(s, "middle");
  EXPECT_NEAR(r.garments[0].positions[static_cast<size_t>(mid[0])].y(), 0.5, 0.02);
  for (const auto& q : r.garments[0].positions) EXPECT_GE(q.y(), -1e-6);
}

// A track with a turn carries its nodes round their centre as it goes: an
// edge along x, turned a quarter round y, ends along z.
TEST(Player, ATurningTrackTurnsWhatItHolds) {
  sched::Schedule s = flat_cloth(1.0);
  sched::Track t = drive(s, "edge.top", "throw", 0.0, 1.0);
  t.turn = Eigen::Vector3d(0, std::numbers::pi / 2, 0);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int n : t.nodes) centre += s.garments[0].initial_positions[static_cast<size_t>(n)];
  centre /= static_cast<double>(t.nodes.size());
  t.waypoints = {centre + Eigen::Vector3d(0, 0.2, 0)};
  s.tracks.push_back(t);
  s.duration = 1.2;
  DrapeResult r;
  ASSERT_TRUE(play_in_air(s, &r));
  const auto& p = r.garments[0].positions;
  const Eigen::Vector3d a = p[static_cast<size_t>(t.nodes.front())], b = p[static_cast<size_t>(t.nodes.back())];
  const Eigen::Vector3d a0 = s.garments[0].initial_positions[static_cast<size_t>(t.nodes.front())];
  const Eigen::Vector3d b0 = s.garments[0].initial_positions[static_cast<size_t>(t.nodes.back())];
  ASSERT_GT(std::abs((b0 - a0).x()), 0.5);
  // Same length, now along z (a quarter turn about +y takes +x to -z).
  EXPECT_NEAR((b - a).norm(), (b0 - a0).norm(), 1e-3);
  EXPECT_NEAR((b - a).z(), -(b0 - a0).x(), 1e-3);
  EXPECT_NEAR((b - a).x(), 0.0, 1e-3);
  // Round the raised centre.
  EXPECT_LT((0.5 * (a + b) - (centre + Eigen::Vector3d(0, 0.2, 0))).norm(), 1e-3);
}

// The turn goes through the schedule's JSON form and back.
TEST(Player, ATurnSurvivesTheScheduleFile) {
  sched::Schedule s = flat_cloth(1.0);
  sched::Track t = drive(s, "edge.top", "throw", 0.0, 1.0);
  t.turn = Eigen::Vector3d(0.1, 2.0, -0.3);
  s.tracks.push_back(t);
  std::string err;
  auto back = sched::from_json(sched::to_json(s), &err);
  ASSERT_TRUE(back) << err;
  EXPECT_LT((back->tracks[0].turn - t.turn).norm(), 1e-9);
  EXPECT_NE(sched::to_text(s).find("turn "), std::string::npos);
}

TEST(Player, UnreachableTargetIsReportedWithItsStatement) {
  sched::Schedule s = flat_cloth(1.0);
  // Pull two opposite corners 3 m apart: the cloth would have to tear.
  for (auto [corner, x] : {std::pair{"corner.top_left", -1.5}, std::pair{"corner.bottom_right", 1.5}}) {
    sched::Track t = drive(s, corner, "pin", 0, 0.3);
    t.waypoints = {Eigen::Vector3d(x, 1.0, 0)};
    t.source = {"tear.drape", 3 + t.id, 1, "pin ..."};
    s.tracks.push_back(t);
  }
  s.duration = 0.7;
  DrapeResult r;
  ASSERT_TRUE(play_in_air(s, &r));
  ASSERT_FALSE(r.problems.empty());
  EXPECT_EQ(r.problems[0].source.file, "tear.drape");
  EXPECT_NE(r.problems[0].message.find("farther than the cloth can reach"), std::string::npos) << r.problems[0].message;
}

// A set of nodes brought round the body (a band, a hem taken up all round)
// has its centre inside it by design: only a node's own target inside the
// body is reported.
TEST(Player, ATargetInsideTheBodyIsReportedNodeByNodeNotByTheCentre) {
  const Eigen::Vector3d centre(0, 0.5, 0);
  Sphere ball(centre, 0.15);
  auto play = [&](double ring_radius) {
    sched::Schedule s = flat_cloth(1.0);
    sched::Track t = drive(s, "edge.top", "lift", 0.0, 0.5);
    t.source = {"ring.drape", 3, 1, "lift cloth.edge.top to waist"};
    t.waypoints = {centre};
    for (size_t k = 0; k < t.nodes.size(); ++k) {
      const double a = 2 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(t.nodes.size());
      t.target_offsets.emplace_back(ring_radius * std::sin(a), 0, ring_radius * std::cos(a));
    }
    s.tracks.push_back(t);
    s.duration = 0.1;
    DrapeResult r;
    EXPECT_TRUE(play_on(ball, s, &r));
    return r;
  };
  DrapeResult round_it = play(0.25);
  for (const auto& p : round_it.problems) EXPECT_EQ(p.message.find("inside the body"), std::string::npos) << p.message;
  DrapeResult into_it = play(0.05);
  ASSERT_FALSE(into_it.problems.empty());
  EXPECT_EQ(into_it.problems[0].source.file, "ring.drape");
  EXPECT_NE(into_it.problems[0].message.find("the target of `lift` is 10.0 cm inside the body"), std::string::npos)
      << into_it.problems[0].message;
}

TEST(Player, HandsGiveRatherThanStretchTheCloth) {
  // One edge held where it is, the opposite edge pulled 1 m away over 2 s:
  // the cloth is 60 cm wide and cannot follow. The pulling hands wait
  // while the cloth at them is taut, so the cloth stays near its strain
  // limit instead of being pulled as long as the target asks.
  sched::Schedule s = flat_cloth(1.0);
  sched::Track hold = drive(s, "edge.left", "pin", 0, 0);
  hold.source = {"give.drape", 2, 1, "pin ..."};
  s.tracks.push_back(hold);
  sched::Track pull = hold;
  pull.id = 2;
  pull.nodes = part(s, "edge.right");
  pull.end = 2.0;
  pull.waypoints = {Eigen::Vector3d(1.3, 1.0, 0)};
  pull.source = {"give.drape", 3, 1, "move ..."};
  s.tracks.push_back(pull);
  s.duration = 2.5;
  DrapeResult r;
  ASSERT_TRUE(play_in_air(s, &r));
  // The hands wait once the pull passes 2 x limit + 2%; one frame's motion
  // (0.8 cm over 6 cm edges) may come on top of that.
  const double limit = s.garments[0].material.strain_limit;
  EXPECT_LT(r.strain_max, 2 * limit + 0.02 + 0.14) << "the hands pulled on";
  bool told = false;
  for (const auto& p : r.problems)
    told = told || (p.source.line == 3 && p.message.find("hands waited") != std::string::npos);
  EXPECT_TRUE(told) << "the report says the pull stopped short";
}

// Hands that take hold of cloth already taut (the toga's band, gathered on
// line C, carries the whole toga's weight) wait only for what their own
// move adds: a cloth held 15 % long between its two side edges (more than
// the 2 × 5 % + 2 % at which hands give) has its right edge carried 10 cm
// up, which stretches it 1 % more. Measured against the cloth's slack rest, the
// hands would wait the whole second and never get there.
TEST(Player, HandsThatTakeHoldOfTautClothStillMoveIt) {
  sched::Schedule s = flat_cloth(1.0);
  for (auto& p : s.garments[0].initial_positions) p.x() *= 1.15;
  sched::Track hold = drive(s, "edge.left", "pin", 0, 0);
  hold.source = {"taut.drape", 2, 1, "pin ..."};
  s.tracks.push_back(hold);
  sched::Track lift = drive(s, "edge.right", "lift", 0, 1.0);
  lift.id = 2;
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  for (int n : lift.nodes) from += s.garments[0].initial_positions[static_cast<size_t>(n)];
  from /= static_cast<double>(lift.nodes.size());
  const Eigen::Vector3d to = from + Eigen::Vector3d(0, 0.1, 0);
  lift.waypoints = {to};
  lift.source = {"taut.drape", 3, 1, "lift ..."};
  s.tracks.push_back(lift);
  s.duration = 1.5;
  DrapeResult r;
  ASSERT_TRUE(play_in_air(s, &r));
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  for (int n : lift.nodes) at += r.garments[0].positions[static_cast<size_t>(n)];
  at /= static_cast<double>(lift.nodes.size());
  EXPECT_LT((at - to).norm(), 0.02) << "the right edge stayed at " << at.transpose() << ", for " << to.transpose();
  for (const auto& p : r.problems)
    EXPECT_EQ(p.message.find("hands waited"), std::string::npos) << p.message;
}

// Cloth slid along a limb rides on it: a slide whose path runs 1 cm inside
// the body (a ball here) holds its nodes on the surface, a thickness out,
// instead of pinning them inside where the body's contact cannot reach.
TEST(Player, ASlideHoldsItsClothOnTheLimbNotInIt) {
  const Eigen::Vector3d centre(0, 0.5, 0);
  const double radius = 0.15;
  Sphere ball(centre, radius);
  sched::Schedule s = flat_cloth(1.0);
  sched::Track slide = drive(s, "corner.top_left", "slide", 0, 0.5);
  slide.waypoints = {centre + Eigen::Vector3d(0, radius - 0.01, 0)};
  s.tracks.push_back(slide);
  s.duration = 0.8;
  DrapeResult r;
  ASSERT_TRUE(play_on(ball, s, &r));
  const double thickness = s.garments[0].material.thickness;
  for (int n : slide.nodes) {
    const Eigen::Vector3d& p = r.garments[0].positions[static_cast<size_t>(n)];
    EXPECT_GT(ball.distance(p, nullptr), 0.9 * thickness) << "node " << n << " at " << p.transpose();
  }
}

TEST(Player, SameInputsGiveIdenticalOutput) {
  sched::Schedule s = flat_cloth(0.55);
  s.duration = 0.8;
  Sphere ball(Eigen::Vector3d(0, 0.3, 0), 0.2);
  DrapeResult a, b;
  ASSERT_TRUE(play_on(ball, s, &a));
  ASSERT_TRUE(play_on(ball, s, &b));
  ASSERT_EQ(a.garments[0].positions.size(), b.garments[0].positions.size());
  for (size_t i = 0; i < a.garments[0].positions.size(); ++i)
    EXPECT_EQ(a.garments[0].positions[i], b.garments[0].positions[i]) << i;
}

TEST(Expectations, WrapsCountsLayersRoundTheRing) {
  // A strip wound twice round a vertical axis at radius 0.2 to 0.22.
  std::vector<Eigen::Vector3d> pos;
  std::vector<std::array<int, 3>> tris;
  int n = 200;
  for (int i = 0; i <= n; ++i) {
    double a = 2.2 * 2 * M_PI * i / n;
    double r = 0.2 + 0.01 * a / (2 * M_PI);
    pos.emplace_back(r * std::sin(a), 0.9, r * std::cos(a));
    pos.emplace_back(r * std::sin(a), 1.1, r * std::cos(a));
  }
  for (int i = 0; i < n; ++i) {
    tris.push_back({2 * i, 2 * i + 2, 2 * i + 1});
    tris.push_back({2 * i + 1, 2 * i + 2, 2 * i + 3});
  }
  sched::Expectation e;
  e.kind = sched::Expectation::Kind::Wraps;
  e.text = "wraps waist at least 2";
  e.landmark = "waist";
  e.target.kind = Landmark::Kind::Ring;
  e.target.ring_center = Eigen::Vector3d(0, 1.0, 0);
  e.at_least = 2;
  Sphere far_away(Eigen::Vector3d(0, -10, 0), 0.1);
  EXPECT_EQ(min_layers_around(e, pos, tris), 2);
  EXPECT_TRUE(evaluate_expectation(e, pos, tris, far_away).passed);
  e.at_least = 3;
  EXPECT_FALSE(evaluate_expectation(e, pos, tris, far_away).passed);
}

// A band round a vertical axis, its top edge `top` m above the ring's
// height (negative: below), going round from the back by `sweep` radians
// (2π: all round; less leaves an opening at the front).
static void band_round(double top, double sweep, std::vector<Eigen::Vector3d>* pos, std::vector<std::array<int, 3>>* tris) {
  pos->clear();
  tris->clear();
  const int n = 120;
  for (int i = 0; i <= n; ++i) {
    const double a = M_PI - sweep / 2 + sweep * i / n;  // from the back (+π is -z) round
    pos->emplace_back(0.2 * std::sin(a), 1.0 + top, -0.2 * std::cos(a + M_PI));
    pos->emplace_back(0.2 * std::sin(a), 1.0 + top - 0.5, -0.2 * std::cos(a + M_PI));
  }
  for (int i = 0; i < n; ++i) {
    tris->push_back({2 * i, 2 * i + 2, 2 * i + 1});
    tris->push_back({2 * i + 1, 2 * i + 2, 2 * i + 3});
  }
}

TEST(Expectations, WrapsCountsTheWaistbandJustUnderTheRing) {
  sched::Expectation e;
  e.kind = sched::Expectation::Kind::Wraps;
  e.landmark = "waist";
  e.target.kind = Landmark::Kind::Ring;
  e.target.ring_center = Eigen::Vector3d(0, 1.0, 0);
  std::vector<Eigen::Vector3d> pos;
  std::vector<std::array<int, 3>> tris;
  // Placed with its top edge at the ring, and sagged a centimetre there:
  // still round the waist.
  band_round(-0.01, 2 * M_PI, &pos, &tris);
  EXPECT_EQ(min_layers_around(e, pos, tris), 1);
  band_round(0.0, 2 * M_PI, &pos, &tris);
  EXPECT_EQ(min_layers_around(e, pos, tris), 1);
  // Hung from the hips, 6 cm under the waist line: not round the waist.
  band_round(-0.06, 2 * M_PI, &pos, &tris);
  EXPECT_EQ(min_layers_around(e, pos, tris), 0);
  // Open at the front (the canonical start's opening, 15% of the way round).
  band_round(-0.01, 0.85 * 2 * M_PI, &pos, &tris);
  double bare_at = -1.0;
  EXPECT_EQ(min_layers_around(e, pos, tris, 10, &bare_at), 0);
  EXPECT_EQ(bearing_words(bare_at), "front") << bare_at << "°";
}

TEST(Expectations, ABearingIsNamedAsTheWearerSeesIt) {
  EXPECT_EQ(bearing_words(0), "front");
  EXPECT_EQ(bearing_words(350), "front");
  EXPECT_EQ(bearing_words(90), "left");
  EXPECT_EQ(bearing_words(135), "back left");
  EXPECT_EQ(bearing_words(180), "back");
  EXPECT_EQ(bearing_words(270), "right");
  EXPECT_EQ(bearing_words(-45), "front right");
  EXPECT_EQ(bearing_words(400), "front left");
}

// A 60 cm cloth laid on round a vertical axis as a wrap lays it: every
// node follows the lay, so at the end each is where the spiral puts it,
// and the whole lay goes through the schedule's JSON form and back.
TEST(Player, ALayPutsEveryNodeOnItsSpiral) {
  sched::Schedule s = flat_cloth(1.0);
  // Hanging in the x-y plane from its top edge, in front of the axis.
  PatternLibrary lib;
  std::string err;
  auto pat = lib.make(s.garments[0].pattern, &err);
  ASSERT_TRUE(pat) << err;
  sched::Lay lay;
  lay.centre = Eigen::Vector3d(0, 1.0, 0);
  lay.rx = lay.rz = 0.15;
  lay.start_angle = std::numbers::pi;  // at the front (+z)
  lay.direction = 1;
  lay.gap = 0.01;
  lay.length = 0.6;
  sched::Track t;
  t.id = 1;
  t.garment = "cloth";
  t.verb = "wrap";
  t.start = 0;
  t.end = 1.0;
  const sched::LayPath path(lay);
  for (size_t i = 0; i < pat->node_count(); ++i) {
    const Eigen::Vector2d uv = pat->node_uv(i);
    t.nodes.push_back(static_cast<int>(i));
    lay.distance.push_back(uv.x());
    lay.drop.push_back(uv.y());
    // Held out at 40 degrees from the spiral's tangent: the lay swings it round.
    s.garments[0].initial_positions[i] = path.at(0, uv.x(), uv.y(), 40 * std::numbers::pi / 180);
  }
  t.lay = lay;
  s.tracks.push_back(t);
  s.duration = 1.2;
  auto back = sched::from_json(sched::to_json(s), &err);
  ASSERT_TRUE(back) << err;
  ASSERT_TRUE(back->tracks[0].lay.has_value());
  EXPECT_EQ(back->tracks[0].lay->distance, lay.distance);
  EXPECT_NE(sched::to_text(s).find("  lay 0.600 m round"), std::string::npos) << sched::to_text(s);
  DrapeResult r;
  ASSERT_TRUE(play_in_air(*back, &r));
  double worst = 0;
  for (size_t k = 0; k < t.nodes.size(); ++k)
    worst = std::max(worst, (r.garments[0].positions[k] - path.at(0.6, lay.distance[k], lay.drop[k])).norm());
  EXPECT_LT(worst, 1e-3);
  // Wound on, not stretched.
  EXPECT_LT(r.strain_max, 0.01);
  // A lay whose per-node lists do not match its nodes is a malformed schedule.
  nlohmann::json j = sched::to_json(s);
  j["tracks"][0]["lay"]["drop"].erase(0);
  EXPECT_FALSE(sched::from_json(j, &err));
  EXPECT_NE(err.find("its lay has"), std::string::npos) << err;
}

// A skirt hanging over a knee covers it though no cloth touches it.
TEST(Expectations, ClothHangingOverALandmarkCoversIt) {
  std::vector<Eigen::Vector3d> pos = {{-0.2, 0.3, 0.15}, {0.2, 0.3, 0.15}, {0.0, 0.7, 0.15}};
  std::vector<std::array<int, 3>> tris = {{0, 1, 2}};
  sched::Expectation e;
  e.kind = sched::Expectation::Kind::Covers;
  e.text = "covers knee.left";
  e.landmark = "knee.left";
  e.target.point = Eigen::Vector3d(0, 0.45, 0.05);
  e.target.normal = Eigen::Vector3d(0, 0, 1);
  Sphere far_away(Eigen::Vector3d(0, -10, 0), 0.1);
  auto res = evaluate_expectation(e, pos, tris, far_away);
  EXPECT_TRUE(res.passed) << res.detail;
  EXPECT_NE(res.detail.find("hangs over knee.left, 10.0 cm out"), std::string::npos) << res.detail;
  // Behind the knee it does not.
  e.target.normal = Eigen::Vector3d(0, 0, -1);
  res = evaluate_expectation(e, pos, tris, far_away);
  EXPECT_FALSE(res.passed) << res.detail;
  EXPECT_NE(res.detail.find("none hangs over it"), std::string::npos) << res.detail;
  e.kind = sched::Expectation::Kind::Bare;
  EXPECT_TRUE(evaluate_expectation(e, pos, tris, far_away).passed);
}

// The ETA follows the pace of the last seconds: a run whose first 6 s of
// cloth time took 6 s of wall time, and whose next second took 10 s, has
// about 10 s of wall time per simulated second left, not 2.
TEST(EtaEstimator, FollowsTheRecentPaceNotTheAverage) {
  EtaEstimator eta(5.0);
  double wall = 0, sim = 0, last = 0;
  for (int k = 0; k < 24; ++k) {  // fast: 1 simulated s per wall s
    wall += 0.25;
    sim += 0.25;
    last = eta.update(wall, sim, 10.0);
  }
  EXPECT_NEAR(last, 4.0, 1e-9);  // 4 s of cloth left at 1 s a second
  for (int k = 0; k < 40; ++k) {  // slow: 0.1 simulated s per wall s
    wall += 0.25;
    sim += 0.025;
    last = eta.update(wall, sim, 10.0);
  }
  ASSERT_NEAR(sim, 7.0, 1e-9);
  EXPECT_NEAR(last, 30.0, 1e-6);  // 3 s of cloth at 10 s each
  // The whole run's average would have said about 7.
  EXPECT_GT(last, 4.0 * wall * (10.0 - sim) / sim);
}

TEST(EtaEstimator, UsesTheWholeRunUntilTheWindowFills) {
  EtaEstimator eta(5.0);
  EXPECT_DOUBLE_EQ(eta.update(0.0, 0.0, 10.0), 0.0);
  EXPECT_NEAR(eta.update(1.0, 2.0, 10.0), 4.0, 1e-12);  // 2 s of cloth a second, 8 s left
  EXPECT_DOUBLE_EQ(eta.update(2.0, 10.0, 10.0), 0.0);   // done
}

// A run is called blown up only when some edge stays stretched past 300 %
// in every step for 0.1 s on end (or past 150 % with the cloth crushed into
// itself, more touching pairs than vertices): a step or two of it (a hard
// pull that the clamp takes out) is not enough, and a step back under the
// bar starts the count again.
TEST(RunawayWatch, NeedsTheStrainInEveryStepForAWhile) {
  RunawayWatch watch(3.0, 1.5, 0.1);
  const double dt = 1.0 / 60.0;
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(watch.update(3.5, 0.1, dt)) << k;  // 0.083 s
  EXPECT_FALSE(watch.update(0.5, 0.1, dt));                                   // back under: starts again
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(watch.update(8.0, 0.1, dt)) << k;
  EXPECT_TRUE(watch.update(8.0, 0.1, dt));  // the sixth step on end: 0.1 s
  RunawayWatch hard_but_sound(3.0, 1.5, 0.1);
  for (int k = 0; k < 600; ++k) EXPECT_FALSE(hard_but_sound.update(2.9, 0.5, dt));  // 10 s just under the bar
  // Crushed: more touching pairs than vertices, and edges past 150 %.
  RunawayWatch crushed(3.0, 1.5, 0.1);
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(crushed.update(2.0, 3.0, dt)) << k;
  EXPECT_TRUE(crushed.update(1.8, 14.0, dt));
  // A stack pressed together touches a lot but is not stretched.
  RunawayWatch stack(3.0, 1.5, 0.1);
  for (int k = 0; k < 600; ++k) EXPECT_FALSE(stack.update(0.2, 4.0, dt));
}

// A blow-up is blamed on the statement begun last; while the cloth settles,
// on the one before the settling, whose hands left the cloth as it is.
TEST(BlamedStatement, IsTheLastBegunOrTheOneBeforeASettle) {
  auto phase = [](double start, double end, int line, const std::string& text) {
    return sched::Phase{start, end, sched::SourceRef{"lungi.drape", line, 1, text}, text.rfind("settle", 0) == 0};
  };
  const std::vector<sched::Phase> phases = {phase(0, 2.5, 19, "wrap lungi.corner.top_left around waist"),
                                            phase(3.5, 7.5, 20, "lift lungi.edge.bottom to waist then tuck"),
                                            phase(7.5, 9.5, 21, "settle 2 s")};
  bool settling = true;
  EXPECT_EQ(blamed_statement(phases, -0.1, &settling), nullptr);
  EXPECT_FALSE(settling);
  EXPECT_EQ(blamed_statement(phases, 1.0, &settling)->line, 19);
  EXPECT_EQ(blamed_statement(phases, 3.0, &settling)->line, 19);  // between statements: the one before
  EXPECT_EQ(blamed_statement(phases, 7.0, &settling)->line, 20);
  EXPECT_FALSE(settling);
  EXPECT_EQ(blamed_statement(phases, 8.1, &settling)->line, 20);  // settling after the tuck
  EXPECT_TRUE(settling);
  // A script that only settles blames its settle.
  const std::vector<sched::Phase> only = {phase(0, 2, 5, "settle 2 s")};
  EXPECT_EQ(blamed_statement(only, 1.0, &settling)->line, 5);
  EXPECT_FALSE(settling);
}

}  // namespace
}  // namespace drape::runtime
