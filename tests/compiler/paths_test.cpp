// Path planners against the toy body: wraps wind, throws clear, slides follow the arm.
#include <gtest/gtest.h>

#include <numbers>

#include "compiler/paths.h"
#include "compiler/schedule.h"
#include "tests/compiler/toy.h"

namespace drape {
namespace {

using compiler::paths::along_chain;
using compiler::paths::onto_ring;
using compiler::paths::straight;
using compiler::paths::throw_over;
using compiler::paths::winding_turns;
using compiler::paths::wrap;

TEST(Paths, WrapOfNTurnsWindsNTimesRoundTheRing) {
  testing::ToyBody body;
  Landmark waist = *body.landmark("waist");
  for (double turns : {1.0, 2.0, 3.0}) {
    Vec3 from(0, 1.0, 0.4);  // in front of the body
    auto pts = wrap(waist, from, turns, true, 0.02, 0.005);
    std::vector<Vec3> with_start{from};
    with_start.insert(with_start.end(), pts.begin(), pts.end());
    EXPECT_NEAR(winding_turns(with_start, waist.ring_center), turns, 0.02) << turns;
    // Every point stays outside the body with its clearance, at the ring's height.
    for (const auto& p : pts) {
      EXPECT_GT(body.signed_distance(p, nullptr), 0.015);
      EXPECT_NEAR(p.y(), 1.0, 1e-9);
    }
    auto cw = wrap(waist, from, turns, false, 0.02, 0.005);
    std::vector<Vec3> cw_start{from};
    cw_start.insert(cw_start.end(), cw.begin(), cw.end());
    EXPECT_NEAR(winding_turns(cw_start, waist.ring_center), -turns, 0.02);
  }
}

// A hem that winds twice round the legs, lifted to the waist: each point at
// its own bearing, the inner turn just outside the waist, the outer turn a
// layer further out, and no point of one turn where a point of the other is.
TEST(Paths, OntoARingKeepsEachBearingAndTheLayersInOrder) {
  testing::ToyBody body;
  Landmark waist = *body.landmark("waist");  // a 15 cm circle at 1 m
  std::vector<Vec3> hem;
  for (int k = 0; k < 48; ++k) {
    const double a = 2 * std::numbers::pi * k / 24.0;  // two turns, anticlockwise from above
    const double r = 0.25 + 0.02 * k / 24.0;           // the second turn outside the first
    hem.emplace_back(r * std::sin(a), 0.3, r * std::cos(a));
  }
  const double out = 0.01, gap = 0.008;
  auto to = onto_ring(waist, hem, out, gap);
  ASSERT_EQ(to.size(), hem.size());
  for (size_t k = 0; k < hem.size(); ++k) {
    EXPECT_NEAR(to[k].y(), 1.0, 1e-12);
    EXPECT_NEAR(std::atan2(to[k].x(), to[k].z()), std::atan2(hem[k].x(), hem[k].z()), 1e-9) << k;
    const double r = std::hypot(to[k].x(), to[k].z());
    EXPECT_NEAR(r, k < 24 ? 0.15 + out : 0.15 + out + gap, 1e-9) << k;
  }
  // Wound the other way round with the first turn outside: the order follows
  // the radii, not the direction.
  std::vector<Vec3> reversed(hem.rbegin(), hem.rend());
  auto back = onto_ring(waist, reversed, out, gap);
  for (size_t k = 0; k < reversed.size(); ++k)
    EXPECT_NEAR(std::hypot(back[k].x(), back[k].z()), k < 24 ? 0.15 + out + gap : 0.15 + out, 1e-9) << k;
  // Less than a turn: one layer.
  std::vector<Vec3> part(hem.begin(), hem.begin() + 20);
  for (const auto& q : onto_ring(waist, part, out, gap)) EXPECT_NEAR(std::hypot(q.x(), q.z()), 0.15 + out, 1e-9);
}

// The same hem folded up outside the cloth above it: the fold turns the
// stack over, so the turn that hung inside comes up outermost.
TEST(Paths, OntoARingFoldedUpTurnsTheLayersOver) {
  testing::ToyBody body;
  Landmark waist = *body.landmark("waist");
  std::vector<Vec3> hem;
  for (int k = 0; k < 48; ++k) {
    const double a = 2 * std::numbers::pi * k / 24.0;
    const double r = 0.25 + 0.02 * k / 24.0;  // the second turn outside the first
    hem.emplace_back(r * std::sin(a), 0.3, r * std::cos(a));
  }
  const double out = 0.01, gap = 0.008;
  auto to = onto_ring(waist, hem, out, gap, /*folded_up=*/true);
  for (size_t k = 0; k < hem.size(); ++k)
    EXPECT_NEAR(std::hypot(to[k].x(), to[k].z()), k < 24 ? 0.15 + out + gap : 0.15 + out, 1e-9) << k;
}

// An edge too short to go round outside the ring at every point's own
// bearing is drawn together round its middle until it fits, its points in
// their order; one long enough is left at its bearings.
TEST(Paths, OntoARingDrawsAnEdgeTogetherUntilItFits) {
  testing::ToyBody body;
  Landmark waist = *body.landmark("waist");  // a 15 cm circle
  std::vector<Vec3> hem;
  for (int k = 0; k <= 40; ++k) {
    const double a = 1.5 * std::numbers::pi * k / 40.0;  // three quarters of a turn
    hem.emplace_back(0.25 * std::sin(a), 0.3, 0.25 * std::cos(a));
  }
  const double out = 0.01;
  const double free_length = drape::compiler::paths::length(onto_ring(waist, hem, out, 0.0));
  EXPECT_NEAR(free_length, 0.75 * 2 * std::numbers::pi * 0.16, 0.005);
  auto loose = onto_ring(waist, hem, out, 0.0, false, 2 * free_length);
  for (size_t k = 0; k < hem.size(); ++k)
    EXPECT_NEAR(std::atan2(loose[k].x(), loose[k].z()), std::atan2(hem[k].x(), hem[k].z()), 1e-9) << k;
  const double max_length = 0.5 * free_length;
  auto to = onto_ring(waist, hem, out, 0.0, false, max_length);
  EXPECT_LE(drape::compiler::paths::length(to), max_length + 1e-9);
  EXPECT_GT(drape::compiler::paths::length(to), 0.8 * max_length) << "drawn together no more than it needs";
  double previous = std::atan2(to[0].x(), to[0].z());
  for (size_t k = 1; k < to.size(); ++k) {
    EXPECT_NEAR(std::hypot(to[k].x(), to[k].z()), 0.15 + out, 1e-9) << k;
    const double a = std::atan2(to[k].x(), to[k].z());
    EXPECT_GT(std::remainder(a - previous, 2 * std::numbers::pi), 0.0) << "in order, node " << k;
    previous = a;
  }
  // Round its middle: the middle point keeps (about) its bearing.
  EXPECT_NEAR(std::atan2(to[20].x(), to[20].z()), std::atan2(hem[20].x(), hem[20].z()), 0.02);
}

TEST(Paths, WrapLayersGrowOutward) {
  testing::ToyBody body;
  Landmark waist = *body.landmark("waist");
  auto pts = wrap(waist, Vec3(0, 1, 0.3), 2, true, 0.02, 0.01);
  double r_first = (pts.front() - waist.ring_center).norm();
  double r_last = (pts.back() - waist.ring_center).norm();
  EXPECT_NEAR(r_last - r_first, 0.02, 0.003);  // two turns of 1 cm each
}

TEST(Paths, ThrowPassesOverTheLandmarkWithClearance) {
  testing::ToyBody body;
  Landmark shoulder = *body.landmark("shoulder.left");
  Vec3 from(0.25, 1.2, 0.35);  // in front, below the shoulder
  double clearance = 0.08;
  auto t = throw_over(body, from, shoulder, clearance);
  ASSERT_FALSE(t.points.empty());
  // The highest point lies above the shoulder by at least the clearance.
  double top = -1e9;
  for (const auto& p : t.points) top = std::max(top, p.y());
  EXPECT_GE(top, shoulder.point.y() + clearance - 1e-9);
  // It ends on the far side (behind the body, since it started in front).
  EXPECT_LT(t.points.back().z(), shoulder.point.z());
  // The path clears the body everywhere, sampled densely along the eased curve.
  sched::Track tr;
  tr.start = 0;
  tr.end = 1;
  tr.waypoints = t.points;
  for (int i = 0; i <= 200; ++i) {
    Vec3 p = sched::track_centre_at(tr, from, i / 200.0);
    EXPECT_GT(body.signed_distance(p, nullptr), 0.0) << i;
  }
  EXPECT_GT(t.pass_fraction, 0.2);
  EXPECT_LT(t.pass_fraction, 0.9);
}

TEST(Paths, SlideAlongLeftArmStaysWithinClearanceOfTheArm) {
  testing::ToyBody body;
  Landmark arm = *body.landmark("left_arm");
  double clearance = 0.03;
  auto pts = along_chain(arm, clearance, Vec3::UnitY());
  ASSERT_EQ(pts.size(), arm.chain.size());
  // From the hand up to the shoulder.
  EXPECT_LT(pts.front().y(), pts.back().y());
  sched::Track tr;
  tr.start = 0;
  tr.end = 1;
  tr.from_current = false;
  tr.waypoints = pts;
  for (int i = 0; i <= 100; ++i) {
    Vec3 p = sched::track_centre_at(tr, pts.front(), i / 100.0);
    // Distance to the arm's surface (capsule of radius 4.5 cm along the chain).
    Vec3 q;
    double d = testing::segment_distance(p, arm.chain.front(), arm.chain.back(), &q) - 0.045;
    EXPECT_NEAR(d, clearance, 0.01) << i;
  }
}

TEST(Paths, StraightPathGoesRoundTheBodyNotThroughIt) {
  testing::ToyBody body;
  Vec3 from(0.1, 1.3, -0.35), to(0.1, 1.3, 0.2);  // from behind the back to the chest
  auto pts = straight(body, from, to, 0.03);
  ASSERT_GT(pts.size(), 1u);
  sched::Track tr;
  tr.start = 0;
  tr.end = 1;
  tr.waypoints = pts;
  for (int i = 0; i <= 200; ++i) EXPECT_GT(body.signed_distance(sched::track_centre_at(tr, from, i / 200.0), nullptr), 0.0) << i;
  // An unobstructed move is a single waypoint.
  EXPECT_EQ(straight(body, Vec3(1, 1, 1), Vec3(1, 0.5, 1), 0.03).size(), 1u);
}

TEST(Paths, EasedTrackStartsAndEndsAtRest) {
  sched::Track tr;
  tr.start = 1;
  tr.end = 3;
  tr.waypoints = {Vec3(1, 0, 0)};
  Vec3 s = Vec3::Zero();
  double h = 1e-4;
  double v_start = (sched::track_centre_at(tr, s, 1 + h) - sched::track_centre_at(tr, s, 1)).norm() / h;
  double v_end = (sched::track_centre_at(tr, s, 3) - sched::track_centre_at(tr, s, 3 - h)).norm() / h;
  double v_mid = (sched::track_centre_at(tr, s, 2 + h) - sched::track_centre_at(tr, s, 2)).norm() / h;
  EXPECT_LT(v_start, 1e-3);
  EXPECT_LT(v_end, 1e-3);
  EXPECT_GT(v_mid, 0.5);
  EXPECT_NEAR((sched::track_centre_at(tr, s, 3) - Vec3(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(sched::track_centre_at(tr, s, 0.5).norm(), 0, 1e-12);
}

// A hem wound one and a half times round: the half turn it starts with is
// under the half turn it ends with (which is further out), the half turn
// between lies under nothing, and the weight ramps down from the one to the
// other along the hem.
TEST(Paths, UnderAnotherTurnFindsTheTurnUnderneath) {
  testing::ToyBody body;
  Landmark waist = *body.landmark("waist");
  std::vector<Vec3> hem;
  for (int k = 0; k <= 36; ++k) {
    const double a = 3 * std::numbers::pi * k / 36.0;  // one and a half turns
    const double r = 0.25 + 0.02 * k / 24.0;          // winding outwards
    hem.emplace_back(r * std::sin(a), 0.3, r * std::cos(a));
  }
  const auto under = compiler::paths::under_another_turn(waist, hem, 0.3);
  ASSERT_EQ(under.size(), hem.size());
  // Node 12 is at the bearing of the last node, 36; 13 is 15 degrees past it.
  for (int k = 0; k <= 12; ++k) EXPECT_EQ(under[static_cast<size_t>(k)], 1.0) << k;
  for (int k = 19; k <= 36; ++k) EXPECT_EQ(under[static_cast<size_t>(k)], 0.0) << k;  // over it, or beside
  for (int k = 14; k <= 17; ++k) {
    EXPECT_GT(under[static_cast<size_t>(k)], 0.0) << k;
    EXPECT_LT(under[static_cast<size_t>(k)], under[static_cast<size_t>(k - 1)]) << k;
  }
  // Not wound: nothing is under anything.
  std::vector<Vec3> part(hem.begin(), hem.begin() + 20);
  for (double w : compiler::paths::under_another_turn(waist, part, 0.3)) EXPECT_EQ(w, 0.0);
}

}  // namespace
}  // namespace drape
