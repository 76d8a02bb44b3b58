// The starting position round a ring (the Indian paper's canonical start),
// the direction a wrap takes by default, and `min`/`max` in expressions.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <numbers>
#include <sstream>

#include "compiler/compile.h"
#include "compiler/paths.h"
#include "compiler/schedule_io.h"
#include "lang/parse.h"
#include "tests/compiler/toy.h"

namespace drape {
namespace {

struct Compiled {
  std::optional<sched::Schedule> schedule;
  std::string diagnostics;
};

Compiled compile_text(const std::string& text) {
  SourceFile src("test.drape", text);
  Diagnostics diags;
  ast::File tree = lang::Parse(src, diags);
  testing::ToyBodies bodies;
  testing::ToyPatterns patterns;
  Compiled out;
  if (!diags.has_errors()) out.schedule = compiler::Compile(tree, src, bodies, patterns, {}, diags);
  std::ostringstream ds;
  diags.render(ds);
  out.diagnostics = ds.str();
  return out;
}

// The first track of a verb in a schedule, or nullptr.
const sched::Track* first_track(const sched::Schedule& s, const std::string& verb) {
  for (const auto& t : s.tracks)
    if (t.verb == verb) return &t;
  return nullptr;
}

// Every track of a verb, in schedule order.
std::vector<const sched::Track*> tracks_of(const sched::Schedule& s, const std::string& verb) {
  std::vector<const sched::Track*> out;
  for (const auto& t : s.tracks)
    if (t.verb == verb) out.push_back(&t);
  return out;
}

// Largest stretch of a grid edge of the W x H toy pattern (nodes every
// `step`) in the garment's starting position.
double worst_start_stretch(const sched::Garment& g, double w, double h, double step) {
  const int nu = static_cast<int>(std::lround(w / step)) + 1, nv = static_cast<int>(std::lround(h / step)) + 1;
  const double du = w / (nu - 1), dv = h / (nv - 1);
  const auto& p = g.initial_positions;
  double worst = 0;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const size_t k = static_cast<size_t>(j * nu + i);
      if (i + 1 < nu) worst = std::max(worst, (p[k + 1] - p[k]).norm() / du - 1);
      if (j + 1 < nv) worst = std::max(worst, (p[k + static_cast<size_t>(nu)] - p[k]).norm() / dv - 1);
    }
  return worst;
}

TEST(Placement, AroundTheWaistTheClothStartsUnstretched) {
  // The band hangs as a tube (or, with `flare`, a cone); each row keeps its
  // length, so the hem is not stretched and the free end stays flat.
  for (const std::string flare : {"", " flare 4 deg"}) {
    auto c = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                          "place sari around waist leaving sari.end.left free" + flare + "\n"
                          "settle 1 s\n");
    ASSERT_TRUE(c.schedule) << c.diagnostics;
    EXPECT_LT(worst_start_stretch(c.schedule->garments.front(), 3.0, 0.8, 0.1), 0.05) << flare;
  }
  // A cloth shorter than the band goes part of the way round, not stretched round it.
  auto short_one = compile_text("garment sari = rectangle(0.6 m, 0.8 m)\nplace sari around waist\nsettle 1 s\n");
  ASSERT_TRUE(short_one.schedule) << short_one.diagnostics;
  EXPECT_LT(worst_start_stretch(short_one.schedule->garments.front(), 0.6, 0.8, 0.1), 0.05);
  // No node starts in the toy body (its legs widen the tube).
  {
    testing::ToyBody toy;
    const BodyInfo* body = &toy;
    auto c = compile_text("garment sari = rectangle(3 m, 0.9 m)\nplace sari around waist leaving sari.end.left free\n");
    ASSERT_TRUE(c.schedule) << c.diagnostics;
    for (const auto& p : c.schedule->garments.front().initial_positions) EXPECT_GT(body->signed_distance(p, nullptr), 0.0);
  }
  auto c = compile_text(
      "garment sari = rectangle(3 m, 0.8 m)\n"
      "place sari around waist leaving sari.end.left free\n"
      "settle 1 s\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  EXPECT_LT(worst_start_stretch(c.schedule->garments.front(), 3.0, 0.8, 0.1), 0.05);
  // The free end is held out in front until the first action, the band's top for good.
  int holds = 0;
  for (const auto& t : c.schedule->tracks) holds += t.verb == "place";
  EXPECT_EQ(holds, 2);
}

// Legs that stand behind the waist: the band round the waist leans back
// with them, row by row, instead of widening until it clears them, so its
// top stays as close round the waist as on a body that stands straight, and
// a wrap laid on round it leans with it. The lean travels in the schedule's
// text and its JSON.
TEST(Placement, AroundTheWaistTheBandLeansBackWithLegsThatStandBehind) {
  auto compile_on = [](double feet_back, sched::Schedule* out) {
    SourceFile src("test.drape",
                   "garment sari = rectangle(3 m, 0.9 m)\n"
                   "place sari around waist leaving sari.end.left free\n"
                   "wrap sari.end.left around waist turns 1\n");
    Diagnostics diags;
    ast::File tree = lang::Parse(src, diags);
    testing::ToyBodies bodies;
    bodies.body_.set_feet_back(feet_back);
    testing::ToyPatterns patterns;
    auto s = compiler::Compile(tree, src, bodies, patterns, {}, diags);
    ASSERT_TRUE(s.has_value());
    for (const auto& p : s->garments.front().initial_positions)
      EXPECT_GT(bodies.body_.signed_distance(p, nullptr), 0.0) << "feet " << feet_back << " m back";
    *out = *s;
  };
  sched::Schedule straight, back;
  compile_on(0.0, &straight);
  compile_on(0.15, &back);
  const sched::Track* lay_straight = first_track(straight, "wrap");
  const sched::Track* lay_back = first_track(back, "wrap");
  ASSERT_TRUE(lay_straight && lay_straight->lay && lay_back && lay_back->lay);
  EXPECT_EQ(lay_straight->lay->lean, Vec3::Zero());
  EXPECT_LT(lay_back->lay->lean.z(), -0.05);
  EXPECT_GE(lay_back->lay->lean.z(), -0.2);
  EXPECT_NEAR(lay_back->lay->rx, lay_straight->lay->rx, 0.01);
  EXPECT_NEAR(lay_back->lay->rz, lay_straight->lay->rz, 0.01);
  // The laid cloth leans too: a node 0.8 m down lies behind the same node at the top.
  const sched::LayPath path(*lay_back->lay);
  EXPECT_NEAR((path.at(0.5, 0.2, 0.8) - path.at(0.5, 0.2, 0)).z(), 0.8 * lay_back->lay->lean.z(), 1e-9);
  EXPECT_NE(sched::to_text(back).find("leaning (0.000, 0.000, "), std::string::npos);
  EXPECT_EQ(sched::to_text(straight).find("leaning"), std::string::npos);
  std::string error;
  auto again = sched::from_json(sched::to_json(back), &error);
  ASSERT_TRUE(again) << error;
  const sched::Track* lay_again = first_track(*again, "wrap");
  ASSERT_TRUE(lay_again && lay_again->lay);
  EXPECT_EQ(lay_again->lay->lean, lay_back->lay->lean);
}

TEST(Placement, AFlatStartBesideAHangingArmStandsClearOfItAndStaysFlat) {
  // The toy's left hand hangs 0.445 m out from the middle; 20 cm out from
  // hip.left (0.15 m) the sheet would pass through the forearm.
  auto c = compile_text("garment cloth = rectangle(2 m, 1.5 m)\n"
                        "place cloth at hip.left clearance 20 cm\n"
                        "settle 1 s\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto& p = c.schedule->garments.front().initial_positions;
  testing::ToyBody toy;
  double lo = p.front().x(), hi = lo, nearest = 1e9;
  for (const auto& q : p) {
    lo = std::min(lo, q.x());
    hi = std::max(hi, q.x());
    nearest = std::min(nearest, toy.signed_distance(q, nullptr));
  }
  // Flat (one plane across the hip's normal), and clear of the hand.
  EXPECT_LT(hi - lo, 1e-9) << "the sheet was creased round the arm";
  EXPECT_GT(lo, 0.445) << "the sheet did not stand out past the hand";
  EXPECT_GT(nearest, 0.0);
  // Where nothing reaches through it, the clearance is what was asked for.
  auto free = compile_text("garment cloth = rectangle(2 m, 0.5 m)\n"
                           "place cloth at waist.front clearance 20 cm\n"
                           "settle 1 s\n");
  ASSERT_TRUE(free.schedule) << free.diagnostics;
  for (const auto& q : free.schedule->garments.front().initial_positions) EXPECT_NEAR(q.z(), 0.35, 1e-9);
}

TEST(Placement, AFoldGathersTowardsItsFirstNodeOrTheNodeNearestALandmark) {
  // The toy toga (3 m x 1.5 m) hangs beside the hip with line C down it,
  // its top at 1.52 m; the toy's left shoulder is at 1.48 m, its hip at 0.92 m.
  // The heights the gathered line spans (lowest, highest).
  auto gathered = [](const std::string& fold) {
    auto c = compile_text("garment toga = toga_pattern(diameter: 6 m, fraction: 2 / 5)\n"
                          "select C = toga.line_c\n"
                          "place C at hip.left clearance 40 cm\n" +
                          fold + "\nsettle 1 s\n");
    EXPECT_TRUE(c.schedule) << c.diagnostics;
    if (!c.schedule) return std::pair<double, double>{0, 0};
    auto folds = tracks_of(*c.schedule, "fold");
    EXPECT_EQ(folds.size(), 2u);
    // The gather is the second step.
    const sched::Track& gather = *folds.back();
    double lo = 1e9, hi = -1e9;
    for (const auto& o : gather.target_offsets) {
      lo = std::min(lo, gather.waypoints.back().y() + o.y());
      hi = std::max(hi, gather.waypoints.back().y() + o.y());
    }
    return std::pair<double, double>{lo, hi};
  };
  const auto [top_lo, top_hi] = gathered("fold C every 2 over 2 s");
  const auto [hip_lo, hip_hi] = gathered("fold C every 2 toward hip.left over 2 s");
  EXPECT_NEAR(top_hi, 1.52, 0.02) << "the paper's fold gathers towards C's first node, at the top";
  EXPECT_LT(hip_lo, 0.92 + 0.06) << "`toward hip.left` gathers round the node of C nearest the hip";
  EXPECT_GT(hip_hi, 0.92 - 0.06) << "`toward hip.left` gathers round the node of C nearest the hip";
  // Either way the folds lie `step` (1 cm) apart: a line of 16 nodes spans 15 cm.
  EXPECT_LT(top_hi - top_lo, 0.16);
  EXPECT_LT(hip_hi - hip_lo, 0.16);
  // `toward` needs a landmark.
  auto bad = compile_text("garment toga = toga_pattern(diameter: 6 m, fraction: 2 / 5)\n"
                          "select C = toga.line_c\nplace C at hip.left\nfold C every 2 toward 3 s\n");
  EXPECT_FALSE(bad.schedule);
  EXPECT_NE(bad.diagnostics.find("landmark"), std::string::npos) << bad.diagnostics;
}

// A band that a wrap will hold in (`wrap ... then tuck`) is drawn in to the
// body above its widest part, as a dresser draws a wrap in at the waist:
// the toy's legs stand wider than its waist, so the straight tube (wide
// enough for them) stands off the waist, and a band hung that way on a real
// body with a narrow waist slid down to the hips. Its rows are the tube's
// ellipse scaled (no row narrower than one above, the tube from the widest
// row down), each column keeps its length as it slopes in, the wrap's
// layers are laid on the same rows, and no cloth starts in the body. A band
// no tuck holds stays the tube (drawn in and let go it springs back out).
TEST(Placement, ABandWrappedAndTuckedIsDrawnInToTheWaistAndHangsStraightBelow) {
  const std::string place = "garment lungi = rectangle(2 m, 0.9 m)\nplace lungi around waist leaving lungi.end.left free\n";
  auto tucked = compile_text(place + "wrap lungi.corner.top_left around waist then tuck\n");
  auto loose = compile_text(place + "wrap lungi.corner.top_left around waist turns 1\n");
  ASSERT_TRUE(tucked.schedule && loose.schedule) << tucked.diagnostics << loose.diagnostics;
  auto lay_of = [](const sched::Schedule& s) -> const sched::Lay* {
    for (const auto* t : tracks_of(s, "wrap"))
      if (t->lay) return &*t->lay;
    return nullptr;
  };
  const sched::Lay* lay = lay_of(*tucked.schedule);
  const sched::Lay* tube = lay_of(*loose.schedule);
  ASSERT_TRUE(lay && tube);
  EXPECT_TRUE(tube->fit.empty()) << "no tuck holds it: the tube";
  // The wrapped end may be named by a selection declared after the `place`.
  auto named = compile_text(place + "select end = lungi.corner.top_left\nwrap end around waist then tuck\n");
  ASSERT_TRUE(named.schedule) << named.diagnostics;
  ASSERT_TRUE(lay_of(*named.schedule));
  EXPECT_FALSE(lay_of(*named.schedule)->fit.empty());
  EXPECT_NE(named.schedule->garments.front().placement.find("drawn in"), std::string::npos);
  EXPECT_EQ(loose.schedule->garments.front().placement, "around waist");
  ASSERT_GE(lay->fit.size(), 2u);
  const auto& fit = lay->fit;
  EXPECT_LT(fit.front().scale, 0.95) << "drawn in at the waist";
  EXPECT_EQ(fit.back().scale, 1.0) << "the tube at the hem";
  EXPECT_NEAR(fit.back().depth, 0.9, 1e-9);
  const double mean_r = 0.5 * (lay->rx + lay->rz);
  for (size_t i = 1; i < fit.size(); ++i) {
    EXPECT_GE(fit[i].scale, fit[i - 1].scale) << "row " << i;
    const double in = mean_r * (fit[i].scale - fit[i - 1].scale), down = fit[i].fall - fit[i - 1].fall;
    const double step = fit[i].depth - fit[i - 1].depth;
    EXPECT_LE(in, 0.6 * step + 1e-9) << "row " << i;
    EXPECT_NEAR(std::hypot(in, down), step, 1e-9) << "a column keeps its length, row " << i;
  }
  // No cloth starts in the body, and the band's top edge (the nodes at the
  // waist's height, round it) is nearer the waist than the tube's.
  testing::ToyBody body;
  auto top_gap = [&](const sched::Schedule& s) {
    double sum = 0;
    int count = 0;
    for (const auto& p : s.garments.front().initial_positions) {
      const double d = body.signed_distance(p, nullptr);
      EXPECT_GT(d, 0.0);
      if (std::abs(p.y() - 1.0) < 1e-9 && std::hypot(p.x(), p.z()) < 0.3) {
        sum += d;
        ++count;
      }
    }
    EXPECT_GT(count, 8);
    return sum / std::max(count, 1);
  };
  const double fitted_gap = top_gap(*tucked.schedule), tube_gap = top_gap(*loose.schedule);
  EXPECT_LT(fitted_gap, 0.02) << "within the clearance of the waist";
  EXPECT_GT(tube_gap, fitted_gap + 0.01);
  // The laid layers go on over the fitted band, on the same rows: the first
  // layer's top row lies just outside the band's (one gap out, drawn in as
  // much), and its rows keep the column's fall.
  const sched::LayPath path(*lay);
  const Vec3 laid_top = path.at(lay->length, 0.3, 0), laid_low = path.at(lay->length, 0.3, 0.9);
  EXPECT_NEAR(laid_top.y() - laid_low.y(), fit.back().fall, 1e-9);
  EXPECT_GT(body.signed_distance(laid_top, nullptr), 0.0);
  EXPECT_LT(body.signed_distance(laid_top, nullptr), fitted_gap + 2 * lay->gap + 0.01);
  // The fit travels in the schedule's text and its JSON.
  EXPECT_NE(sched::to_text(*tucked.schedule).find("    fitted 0.000:"), std::string::npos);
  EXPECT_EQ(sched::to_text(*loose.schedule).find("fitted"), std::string::npos);
  std::string error;
  auto again = sched::from_json(sched::to_json(*tucked.schedule), &error);
  ASSERT_TRUE(again) << error;
  const sched::Lay* lay_again = lay_of(*again);
  ASSERT_TRUE(lay_again);
  ASSERT_EQ(lay_again->fit.size(), fit.size());
  for (size_t i = 0; i < fit.size(); ++i) {
    EXPECT_DOUBLE_EQ(lay_again->fit[i].scale, fit[i].scale);
    EXPECT_DOUBLE_EQ(lay_again->fit[i].fall, fit[i].fall);
  }
}

TEST(Placement, AClothDeeperThanTheWaistIsHighWarnsOfThePile) {
  auto c = compile_text(
      "garment sari = rectangle(3 m, 1.2 m)\n"
      "place sari around waist\n"
      "settle 1 s\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  EXPECT_NE(c.diagnostics.find("test.drape:2:1: warning[D0507]: `sari` is 1.20 m deep but the waist is only 1.00 m "
                               "above the ground"),
            std::string::npos)
      << c.diagnostics;
}

// The top row of a lay, when it is all on, from the band's end outwards.
std::vector<Vec3> laid_top_row(const sched::Track& wrap) {
  const sched::LayPath path(*wrap.lay);
  std::vector<Vec3> row;
  for (double d = 0; d <= wrap.lay->length; d += 0.01) row.push_back(path.at(wrap.lay->length, d, 0));
  return row;
}

TEST(Placement, AWrapGoesRoundTheWayItsBandAlreadyRuns) {
  // The band runs anticlockwise (seen from above) from the left end to the
  // right: the left end winds on clockwise, the right end anticlockwise.
  for (const auto& [end, sign] : {std::pair<std::string, double>{"left", -1}, {"right", +1}}) {
    auto c = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                          "place sari around waist leaving sari.end." + end + " free\n"
                          "wrap sari.end." + end + " around waist turns 1\n");
    ASSERT_TRUE(c.schedule) << c.diagnostics;
    const sched::Track* wrap = first_track(*c.schedule, "wrap");
    ASSERT_NE(wrap, nullptr);
    ASSERT_TRUE(wrap->lay.has_value()) << "a free end round the band it was placed with is laid on";
    const double turns = compiler::paths::winding_turns(laid_top_row(*wrap), Vec3(0, 1.0, 0));
    EXPECT_NEAR(turns, sign, 0.05) << end;
  }
}

TEST(Placement, AWrapLaysEachLayerClearOfTheOneBeneathWithoutStretchingARow) {
  auto c = compile_text("garment sari = rectangle(5 m, 0.8 m)\n"
                        "place sari around waist leaving sari.end.left free\n"
                        "wrap sari.end.left around waist turns 2\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const sched::Track* wrap = first_track(*c.schedule, "wrap");
  ASSERT_NE(wrap, nullptr);
  ASSERT_TRUE(wrap->lay.has_value());
  const sched::Lay& lay = *wrap->lay;
  const sched::LayPath path(lay);
  // Two turns' worth of cloth is laid; 5 m leaves enough for it.
  EXPECT_NEAR(lay.length, path.length_for_turns(2), 1e-9);
  EXPECT_EQ(c.diagnostics.find("D0508"), std::string::npos) << c.diagnostics;
  // Along a row, laid cloth keeps its length: 1 cm of cloth is 1 cm of spiral.
  const auto row = laid_top_row(*wrap);
  for (size_t k = 1; k < row.size(); ++k) EXPECT_NEAR((row[k] - row[k - 1]).norm(), 0.01, 2e-4) << k;
  // Each row lies directly under the one above: a column of the cloth hangs straight.
  const Vec3 top = path.at(lay.length, 1.0, 0), low = path.at(lay.length, 1.0, 0.5);
  EXPECT_NEAR((top - low).norm(), 0.5, 1e-9);
  EXPECT_NEAR(top.x(), low.x(), 1e-12);
  // A turn later, at the same bearing, the cloth is one gap further out, and
  // the gap is wider than twice what the solver keeps cloth apart by.
  EXPECT_GE(lay.gap, 0.004);
  int compared = 0;
  for (double d = 0.2; d + 0.01 < path.length_for_turns(1); d += 0.1) {
    const Vec3 p = path.at(lay.length, d, 0);
    const double bearing = std::atan2(p.x(), p.z());
    // The next lap's point at this bearing: search along the spiral one turn on.
    double best = 1e9, radius_then = 0;
    for (double e = d + 0.5; e < lay.length; e += 0.002) {
      const Vec3 q = path.at(lay.length, e, 0);
      const double diff = std::abs(std::remainder(std::atan2(q.x(), q.z()) - bearing, 2 * std::numbers::pi));
      if (diff < best) {
        best = diff;
        radius_then = std::hypot(q.x(), q.z());
      }
    }
    if (best > 0.01) continue;
    ++compared;
    EXPECT_NEAR(radius_then - std::hypot(p.x(), p.z()), lay.gap, 0.002) << d;
  }
  EXPECT_GE(compared, 5);
  // What is laid stays held at the top edge after the wrap.
  bool top_held = false;
  for (const auto& t : c.schedule->tracks)
    if (t.verb == "wrap" && !t.lay && t.start == wrap->end && std::isinf(t.release)) top_held = !t.nodes.empty();
  EXPECT_TRUE(top_held);
}

TEST(Placement, AWrapThatNeedsMoreClothThanIsFreeWarns) {
  // Round the toy waist (a 15 cm circle), widened to clear the toy's legs:
  // the band takes 85% of the tube and leaves 2.01 m of a 3 m cloth free.
  // Its coarse mesh lays the turns far apart, so 1.5 turns take 2.25 m and
  // two 3.11 m.
  auto one = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                          "place sari around waist leaving sari.end.left free\n"
                          "wrap sari.end.left around waist turns 1.2\n");
  ASSERT_TRUE(one.schedule) << one.diagnostics;
  EXPECT_EQ(one.diagnostics.find("D0508"), std::string::npos) << one.diagnostics;
  auto two = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                          "place sari around waist leaving sari.end.left free\n"
                          "wrap sari.end.left around waist turns 2\n");
  ASSERT_TRUE(two.schedule) << two.diagnostics;
  EXPECT_NE(two.diagnostics.find("test.drape:3:1: warning[D0508]: 2 turns round the waist take about 3.11 m of "
                                 "cloth, but only 2.01 m is free beyond the band: it goes about 1.3 turns round"),
            std::string::npos)
      << two.diagnostics;
  // The lay takes what there is.
  const sched::Track* wrap = first_track(*two.schedule, "wrap");
  ASSERT_NE(wrap, nullptr);
  ASSERT_TRUE(wrap->lay.has_value());
  EXPECT_NEAR(wrap->lay->length, 2.01, 0.01);
}

// Chained to a tuck, a wrap may leave out `turns`: it goes on as far as the
// cloth goes (the 2.01 m free of the toy's 3 m cloth, as above), with no
// warning, over 2.5 s a turn; without the tuck, or on an end that is not
// laid onto a band round the same ring, `turns` is still needed.
TEST(Placement, AWrapChainedToATuckGoesAsFarAsTheClothGoes) {
  auto c = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                        "place sari around waist leaving sari.end.left free\n"
                        "wrap sari.end.left around waist then tuck at waist.front\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  EXPECT_EQ(c.diagnostics.find("D0508"), std::string::npos) << c.diagnostics;
  const sched::Track* wrap = first_track(*c.schedule, "wrap");
  ASSERT_NE(wrap, nullptr);
  ASSERT_TRUE(wrap->lay.has_value());
  EXPECT_NEAR(wrap->lay->length, 2.01, 0.01);
  const double turns = wrap->lay->length / sched::LayPath(*wrap->lay).length_for_turns(1.0);
  EXPECT_NEAR(wrap->end - wrap->start, 2.5 * turns, 1e-9);

  auto untucked = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                               "place sari around waist leaving sari.end.left free\n"
                               "wrap sari.end.left around waist\n");
  EXPECT_FALSE(untucked.schedule);
  EXPECT_NE(untucked.diagnostics.find("test.drape:3:1: error[D0503]: `wrap` needs `turns`"), std::string::npos)
      << untucked.diagnostics;

  auto not_laid = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                               "wrap sari.end.left around waist then tuck at waist.front\n");
  EXPECT_FALSE(not_laid.schedule);
  EXPECT_NE(not_laid.diagnostics.find("test.drape:2:1: error[D0503]: `wrap` needs `turns` here"), std::string::npos)
      << not_laid.diagnostics;
  EXPECT_NE(not_laid.diagnostics.find("only a free end of a band placed round the waist is wrapped on as far as it goes"),
            std::string::npos)
      << not_laid.diagnostics;
}

// A schedule's text without the lines that quote the source.
std::string without_sources(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line))
    if (line.find("  from test.drape:") == std::string::npos) out += line + "\n";
  return out;
}

// A wrapped end is tucked in where it comes round; a tuck `at` a place
// farther than 15 cm from there says so (D0509), at the place it names.
TEST(Placement, ATuckAtAPlaceAWrappedEndDoesNotComeRoundToWarns) {
  auto plain = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                            "place sari around waist leaving sari.end.left free\n"
                            "wrap sari.end.left around waist turns 1 then tuck\n");
  ASSERT_TRUE(plain.schedule) << plain.diagnostics;
  EXPECT_EQ(plain.diagnostics.find("D0509"), std::string::npos) << plain.diagnostics;
  // Where does the end come round? Tucked at each side of the toy's waist in turn,
  // it is far from one of them.
  int warned = 0;
  for (const char* at : {"waist.front", "waist.back", "waist.left", "waist.right"}) {
    auto c = compile_text(std::string("garment sari = rectangle(3 m, 0.8 m)\n"
                                      "place sari around waist leaving sari.end.left free\n"
                                      "wrap sari.end.left around waist turns 1 then tuck at ") +
                          at + "\n");
    ASSERT_TRUE(c.schedule) << c.diagnostics;
    if (c.diagnostics.find("test.drape:3:54: warning[D0509]: the wrapped end is tucked in where it comes round, ") !=
        std::string::npos) {
      ++warned;
      EXPECT_NE(c.diagnostics.find(std::string(" cm from ") + at), std::string::npos) << c.diagnostics;
    }
    // The schedule is the same whatever `at` says (but for the quoted source).
    EXPECT_EQ(without_sources(sched::to_text(*c.schedule)), without_sources(sched::to_text(*plain.schedule)));
  }
  EXPECT_GE(warned, 2);
  EXPECT_LE(warned, 3);
}

TEST(Placement, AHandGripsTheClothRoundACorner) {
  auto c = compile_text("garment sari = rectangle(3 m, 0.8 m)\n"
                        "  resolution 2.5 cm\n"
                        "place sari around waist leaving sari.end.left free\n"
                        "lift sari.corner.top_left to waist.front\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const sched::Track* lift = first_track(*c.schedule, "lift");
  ASSERT_NE(lift, nullptr);
  // Nodes every 2.5 cm, 121 to a row: a fist (5 cm) round the corner.
  EXPECT_EQ(lift->nodes, (std::vector<int>{0, 1, 2, 121, 122, 242}));
}

// A hand that throws an end over a shoulder turns it over on the way: an
// end held upright out behind the back lies flat on the chest after. The
// two ends of a scarf turn by mirrored rotations; a grip wider than two
// hands (the long edge of the same cloth) is carried flat.
TEST(Placement, AThrownEndIsTurnedOverOnTheWay) {
  auto c = compile_text("garment scarf = rectangle(1.2 m, 0.2 m)\n  resolution 2.5 cm\n"
                        "place scarf at back.upper clearance 8 cm\n"
                        "together {\n  throw scarf.end.left over shoulder.left over 2 s\n"
                        "  throw scarf.end.right over shoulder.right over 2 s\n}\n"
                        "throw scarf.edge.top over shoulder.left over 2 s\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto throws = tracks_of(*c.schedule, "throw");
  ASSERT_EQ(throws.size(), 3u);
  const sched::Track& left = *throws[0];
  const sched::Track& right = *throws[1];
  ASSERT_GT(left.turn.norm(), 0.0);
  ASSERT_GT(right.turn.norm(), 0.0);
  EXPECT_NEAR(left.turn.norm(), right.turn.norm(), 5 * std::numbers::pi / 180);
  // Mirrored in x: the rotation axis (a pseudovector) maps (x, y, z) -> (x, -y, -z).
  const Eigen::Vector3d mirrored(right.turn.x(), -right.turn.y(), -right.turn.z());
  EXPECT_LT((left.turn - mirrored).norm(), 0.1) << left.turn.transpose() << " vs " << right.turn.transpose();
  // The end's face, turned to the back at the start, faces forward after.
  const Eigen::Vector3d face = Eigen::AngleAxisd(left.turn.norm(), left.turn.normalized()) * -Eigen::Vector3d::UnitZ();
  EXPECT_GT(face.z(), 0.5) << face.transpose();
  // The whole 1.2 m top edge is not turned.
  EXPECT_EQ(throws[2]->turn.norm(), 0.0);
  // The schedule says so.
  EXPECT_NE(sched::to_text(*c.schedule).find("turn "), std::string::npos);
}

// Where each node of a track is at its end: the path's last point plus the
// node's final offset (nodes in the track's order).
std::vector<Eigen::Vector3d> track_end(const sched::Track& t) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& o : t.target_offsets) out.push_back(t.waypoints.back() + o);
  return out;
}

double bearing(const Eigen::Vector3d& p) { return std::atan2(p.x(), p.z()); }

TEST(Placement, AHemLiftedToTheWaistComesUpAllRoundOutsideAndIsTuckedWhereItLies) {
  auto c = compile_text("garment lungi = rectangle(1.2 m, 0.8 m)\n  resolution 5 cm\n"
                        "place lungi around waist\n"
                        "lift lungi.edge.bottom to waist then tuck\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto lifts = tracks_of(*c.schedule, "lift");
  const sched::Track* tuck = first_track(*c.schedule, "tuck");
  ASSERT_EQ(lifts.size(), 2u);
  ASSERT_NE(tuck, nullptr);
  EXPECT_EQ(lifts[0]->nodes, tuck->nodes);
  EXPECT_LE(lifts[0]->end, lifts[1]->start);
  EXPECT_LE(lifts[1]->end, tuck->start);
  // Where the hem hangs now, node by node.
  const auto& placed = c.schedule->garments[0].initial_positions;
  const double th = c.schedule->garments[0].material.thickness;
  const auto up = track_end(*lifts[1]), mid = track_end(*lifts[0]);
  ASSERT_EQ(up.size(), tuck->nodes.size());
  double spread = 0, previous = 0, turned = 0;
  int beside = 0;  // cloth nodes checked against the hem half-way
  for (size_t k = 0; k < up.size(); ++k) {
    const Eigen::Vector3d hem = placed[static_cast<size_t>(tuck->nodes[k])];
    // Each hem node comes up to just under the waist (a 15 cm circle at
    // 1 m here), a centimetre and three layers out, in the order it hangs
    // round.
    EXPECT_NEAR(up[k].y(), 0.96, 1e-9) << k;
    EXPECT_GE(std::hypot(up[k].x(), up[k].z()), 0.15 + 3 * th + 0.01 - 1e-9) << k;
    if (k > 0) {
      const double step = std::remainder(bearing(up[k]) - previous, 2 * std::numbers::pi);
      EXPECT_GT(step * turned, -1e-12) << "the hem comes up in the order it hangs, node " << k;
      if (turned == 0) turned = step;
    }
    previous = bearing(up[k]);
    // Half-way, it is half-way up and 6 cm out beyond the cloth that hangs
    // there at its bearing: it comes up outside it.
    EXPECT_NEAR(mid[k].y(), 0.5 * (hem.y() + 1.0), 0.01) << k;
    for (size_t j = 0; j < placed.size(); ++j)
      if (std::abs(placed[j].y() - mid[k].y()) < 0.05 &&
          std::abs(std::remainder(bearing(placed[j]) - bearing(mid[k]), 2 * std::numbers::pi)) < 0.1) {
        EXPECT_GT(std::hypot(mid[k].x(), mid[k].z()), std::hypot(placed[j].x(), placed[j].z()) + 0.06) << k;
        ++beside;
      }
    spread = std::max(spread, (up[k] - up[0]).norm());
  }
  EXPECT_GT(beside, 20);
  // Round outside the waist it would need more than its 1.2 m: it is drawn
  // together to fit, so the hands do not stretch it.
  EXPECT_LE(drape::compiler::paths::length(up), 0.95 * 1.2 + 1e-9);
  // Not gathered to one point: the hem still goes round the waist.
  EXPECT_GT(spread, 0.25);
  // The tuck holds it where it is when the lift is done, as it lies over
  // the waistband: pushed in to the body it would go through the layers
  // there.
  EXPECT_EQ(tuck->end, tuck->start);
  EXPECT_TRUE(tuck->waypoints.empty());
  EXPECT_TRUE(tuck->target_offsets.empty());
  EXPECT_EQ(tuck->release, sched::kForever);
}

// Pleats made over a wrap stand out from the wrap, not from the body (the
// pleated dhoti's wrap lies 5 cm off the waist at the front: from the
// body, the inner folds were under it and the outer ones over it), and a
// tuck chained after them holds them where they lie over it. Pleats with
// no cloth under them are still tucked in to the body.
TEST(Placement, PleatsOverAWrapStandOutsideItAndAreTuckedWhereTheyLie) {
  auto over = compile_text("garment dhoti = rectangle(4.5 m, 1 m)\n  resolution 5 cm\n"
                           "place dhoti around waist\n"
                           "wrap dhoti.corner.top_right around waist turns 1 then tuck at waist.left\n"
                           "pleat dhoti.end.left count 6 depth 10 cm at waist.front then tuck\n");
  ASSERT_TRUE(over.schedule) << over.diagnostics;
  const sched::Track* wrap = first_track(*over.schedule, "wrap");
  ASSERT_TRUE(wrap && wrap->lay);
  // Where the wrap lies at the front: the lay's ellipse there.
  const double wrap_front = wrap->lay->centre.z() + wrap->lay->rz;
  const sched::Track* pleat = first_track(*over.schedule, "pleat");
  ASSERT_NE(pleat, nullptr);
  for (const auto& p : track_end(*pleat)) EXPECT_GT(p.z(), wrap_front) << p.transpose();
  const auto tucks = tracks_of(*over.schedule, "tuck");
  ASSERT_FALSE(tucks.empty());
  const sched::Track* tuck = tucks.back();
  EXPECT_EQ(tuck->nodes, pleat->nodes);
  EXPECT_EQ(tuck->end, tuck->start);
  EXPECT_TRUE(tuck->waypoints.empty());
  EXPECT_EQ(tuck->release, sched::kForever);

  auto bare = compile_text("garment dhoti = rectangle(3 m, 1 m)\n  resolution 5 cm\n"
                           "place dhoti at hip.left clearance 40 cm\n"
                           "pleat dhoti.end.left count 4 depth 10 cm at waist.front then tuck\n");
  ASSERT_TRUE(bare.schedule) << bare.diagnostics;
  const sched::Track* bare_tuck = first_track(*bare.schedule, "tuck");
  ASSERT_NE(bare_tuck, nullptr);
  EXPECT_GT(bare_tuck->end, bare_tuck->start);
  ASSERT_FALSE(bare_tuck->waypoints.empty());
  // In, towards the body, from where the pleats were made.
  EXPECT_LT(bare_tuck->waypoints.back().z(), first_track(*bare.schedule, "pleat")->waypoints.back().z());
}

// Two knots tucked in at one place go in side by side, not on top of each
// other (two grips pinned at one point hold two layers where there is room
// for one): the second a tuck's spacing from the first, on its own cloth's
// side, at the body. A knot tucked in alone goes where it is told.
TEST(Placement, ASecondTuckAtOnePlaceGoesInBesideTheFirst) {
  const std::string start =
      "garment dhoti = rectangle(4.5 m, 0.8 m)\n  resolution 5 cm\n"
      "place dhoti around waist\n"
      "select left_knot = dhoti.node(along: dhoti.edge.top, from: dhoti.corner.top_left, distance: 1.5 m)\n"
      "select right_knot = dhoti.node(along: dhoti.edge.top, from: dhoti.corner.top_right, distance: 1.5 m)\n"
      "tuck left_knot at waist.front\n";
  auto one = compile_text(start);
  auto two = compile_text(start + "tuck right_knot at waist.front\n");
  ASSERT_TRUE(one.schedule) << one.diagnostics;
  ASSERT_TRUE(two.schedule) << two.diagnostics;
  const auto alone = tracks_of(*one.schedule, "tuck");
  const auto both = tracks_of(*two.schedule, "tuck");
  ASSERT_EQ(alone.size(), 1u);
  ASSERT_EQ(both.size(), 2u);
  ASSERT_FALSE(alone[0]->waypoints.empty());
  ASSERT_FALSE(both[0]->waypoints.empty());
  ASSERT_FALSE(both[1]->waypoints.empty());
  const Eigen::Vector3d first = both[0]->waypoints.back(), second = both[1]->waypoints.back();
  // The first is where a tuck alone goes: at the front of the waist.
  EXPECT_EQ(first, alone[0]->waypoints.back());
  EXPECT_NEAR(first.x(), 0.0, 1e-9);
  // The second is 5 cm round the waist from it (the toy's waist is a
  // cylinder of radius 15 cm: along the chord, a hair less), on the side its
  // cloth comes from, at the body.
  EXPECT_NEAR((second - first).norm(), 0.05, 0.002);
  EXPECT_NEAR(second.y(), first.y(), 1e-3);
  Eigen::Vector3d cloth = Eigen::Vector3d::Zero();
  for (int n : both[1]->nodes) cloth += two.schedule->garments[0].initial_positions[static_cast<size_t>(n)];
  cloth /= static_cast<double>(both[1]->nodes.size());
  EXPECT_GT((second.x() - first.x()) * (cloth.x() - first.x()), 0.0) << cloth.transpose();
  testing::ToyBody body;
  EXPECT_NEAR(body.signed_distance(second, nullptr), body.signed_distance(first, nullptr), 1e-4);
  // It comes in to it straight, as the first comes in to its place.
  ASSERT_GE(both[1]->waypoints.size(), 2u);
  const Eigen::Vector3d in = both[1]->waypoints.back() - both[1]->waypoints[both[1]->waypoints.size() - 2];
  const Eigen::Vector3d in_first = both[0]->waypoints.back() - both[0]->waypoints[both[0]->waypoints.size() - 2];
  EXPECT_NEAR(in.normalized().dot(in_first.normalized()), 1.0, 0.05);
}

// Cloth tucked in at a point goes in as it lies when it is a handful (at
// most 15 cm across), and a wider grip is drawn together to a handful.
// Pinched to a quarter of its size whatever its size (until 2026-12-25),
// the Kshatriya's knots held a patch squeezed to a quarter, and at normal
// quality the row under each was pulled 50-90 % long round it.
TEST(Placement, ATuckAtAPointKeepsTheSpreadOfWhatItTucksIn) {
  auto r = compile_text("garment dhoti = rectangle(4.5 m, 0.8 m)\n  resolution 2 cm\n"
                        "place dhoti around waist\n"
                        "select knot = dhoti.node(along: dhoti.edge.top, from: dhoti.corner.top_left, distance: 1.5 m)\n"
                        "tuck knot at waist.front\n");
  ASSERT_TRUE(r.schedule) << r.diagnostics;
  const auto tucks = tracks_of(*r.schedule, "tuck");
  ASSERT_EQ(tucks.size(), 1u);
  const sched::Track& tuck = *tucks[0];
  // More than the one node: the hand takes a handful round it.
  ASSERT_GT(tuck.nodes.size(), 4u);
  ASSERT_EQ(tuck.target_offsets.size(), tuck.nodes.size());
  const auto& start = r.schedule->garments[0].initial_positions;
  double spread_then = 0, spread_tucked = 0;
  for (size_t i = 0; i < tuck.nodes.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      const auto a = static_cast<size_t>(tuck.nodes[i]), b = static_cast<size_t>(tuck.nodes[j]);
      spread_then = std::max(spread_then, (start[a] - start[b]).norm());
      spread_tucked = std::max(spread_tucked, (tuck.target_offsets[i] - tuck.target_offsets[j]).norm());
    }
  EXPECT_GT(spread_then, 0.03);
  EXPECT_NEAR(spread_tucked, spread_then, 1e-9);

  // A whole end (80 cm) is drawn together to a handful, 15 cm across.
  auto wide = compile_text("garment dhoti = rectangle(4.5 m, 0.8 m)\n  resolution 5 cm\n"
                           "place dhoti around waist\n"
                           "tuck dhoti.end.left at waist.front\n");
  ASSERT_TRUE(wide.schedule) << wide.diagnostics;
  const auto wide_tucks = tracks_of(*wide.schedule, "tuck");
  ASSERT_EQ(wide_tucks.size(), 1u);
  double across = 0;
  for (const auto& o : wide_tucks[0]->target_offsets) across = std::max(across, 2.0 * o.norm());
  EXPECT_NEAR(across, 0.15, 1e-9);
}

// A hem wound round one and a half times (the lungi's: its end wrapped on
// over the band) folds up without one turn passing through the other. The
// turn outside goes up first while the turn under it waits; that one then
// goes out under the first one's fold, beyond it; at the waist the stack is
// turned over (the turn that hung inside is outermost) and its hem, which
// went round the other's bend, ends a bend's length lower.
TEST(Placement, AWoundHemFoldsUpTurnByTurnWithoutPassingThroughItself) {
  auto c = compile_text("garment lungi = rectangle(2 m, 0.8 m)\n  resolution 5 cm\n"
                        "place lungi around waist leaving lungi.end.left free\n"
                        "wrap lungi.corner.top_left around waist turns 1\n"
                        "lift lungi.edge.bottom to waist then tuck\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto lifts = tracks_of(*c.schedule, "lift");
  ASSERT_EQ(lifts.size(), 4u);
  for (size_t s = 1; s < lifts.size(); ++s) EXPECT_LE(lifts[s - 1]->end, lifts[s]->start);
  const auto first = track_end(*lifts[0]), second = track_end(*lifts[1]), up = track_end(*lifts[3]);
  // Where the compiler has the hem when the lift starts: the first track's
  // captured centre is not known here, so compare the stages with each
  // other. In the first stage some nodes wait (the turn underneath) and
  // some rise 10 cm.
  const size_t n = first.size();
  ASSERT_EQ(n, lifts[0]->nodes.size());
  double lowest = 1e9, highest = -1e9;
  for (const auto& p : first) {
    lowest = std::min(lowest, p.y());
    highest = std::max(highest, p.y());
  }
  EXPECT_NEAR(highest - lowest, 0.10, 1e-6);
  std::vector<size_t> waiting, risen;
  for (size_t k = 0; k < n; ++k) {
    if (first[k].y() < lowest + 1e-9) waiting.push_back(k);
    if (first[k].y() > highest - 1e-9) risen.push_back(k);
  }
  ASSERT_FALSE(waiting.empty());
  ASSERT_FALSE(risen.empty());
  // In the second, each waiting node goes out (at the same height) beyond
  // every risen node at its bearing: under their fold, not through it.
  int beyond = 0;
  for (size_t k : waiting) {
    EXPECT_NEAR(second[k].y(), first[k].y(), 1e-9) << k;
    for (size_t j : risen)
      if (std::abs(std::remainder(bearing(first[j]) - bearing(second[k]), 2 * std::numbers::pi)) < 0.15) {
        EXPECT_GT(std::hypot(second[k].x(), second[k].z()), std::hypot(first[j].x(), first[j].z()) + 0.01) << k;
        ++beyond;
      }
  }
  EXPECT_GT(beyond, 0);
  // The risen turn holds still meanwhile.
  for (size_t k : risen) EXPECT_LT((second[k] - first[k]).norm(), 1e-9) << k;
  // At the waist: the nodes that waited are outermost, and lower by the
  // bend they went round.
  int over = 0;
  for (size_t k : waiting)
    for (size_t j : risen)
      if (std::abs(std::remainder(bearing(up[j]) - bearing(up[k]), 2 * std::numbers::pi)) < 0.1) {
        EXPECT_GT(std::hypot(up[k].x(), up[k].z()), std::hypot(up[j].x(), up[j].z())) << k << " over " << j;
        EXPECT_LT(up[k].y(), up[j].y() - 0.02) << k;
        ++over;
      }
  EXPECT_GT(over, 0);
}

// Each statement's span of cloth time is in the schedule; a `settle`'s is
// marked, so the runtime can blame a blow-up while the cloth settles on the
// statement whose hands left it so, and the mark survives the JSON form.
TEST(Placement, ASettleIsMarkedAmongTheStatementsPhases) {
  auto c = compile_text("garment lungi = rectangle(1.2 m, 0.8 m)\n  resolution 5 cm\n"
                        "place lungi around waist\n"
                        "lift lungi.edge.bottom by 10 cm\n"
                        "settle 2 s\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto& phases = c.schedule->phases;
  ASSERT_GE(phases.size(), 2u);
  EXPECT_EQ(phases.back().source.line, 5);
  EXPECT_TRUE(phases.back().settling);
  EXPECT_NEAR(phases.back().end - phases.back().start, 2.0, 1e-9);
  for (size_t k = 0; k + 1 < phases.size(); ++k) EXPECT_FALSE(phases[k].settling) << phases[k].source.text;
  std::string err;
  auto back = sched::from_json(sched::to_json(*c.schedule), &err);
  ASSERT_TRUE(back) << err;
  ASSERT_EQ(back->phases.size(), phases.size());
  for (size_t k = 0; k < phases.size(); ++k) EXPECT_EQ(back->phases[k].settling, phases[k].settling) << k;
}

TEST(Placement, AFlatStartLoweredByTheEdgeItHangsFromCarriesTheWholeClothDown) {
  // The toy toga hangs beside the hip from its top edge at 1.52 m. Lowered
  // by that edge first of all, the whole cloth comes down with it, so the
  // first step of a fold after it lifts each node of C out of the cloth
  // where C now hangs, not back up to where the cloth started.
  auto lift_top = [](const std::string& first) {
    auto c = compile_text("garment toga = toga_pattern(diameter: 6 m, fraction: 2 / 5)\n"
                          "select C = toga.line_c\n"
                          "place C at hip.left clearance 40 cm\n" +
                          first + "\nfold C every 2 over 2 s\nsettle 1 s\n");
    EXPECT_TRUE(c.schedule) << c.diagnostics;
    if (!c.schedule) return 0.0;
    const sched::Track& lift = *tracks_of(*c.schedule, "fold").front();
    double hi = -1e9;
    for (const auto& o : lift.target_offsets) hi = std::max(hi, lift.waypoints.back().y() + o.y());
    return hi;
  };
  EXPECT_NEAR(lift_top("lift toga.edge.top by -40 cm over 2 s"), 1.12, 0.02);
  // Lowered further than the cloth hangs, the rest lies on the ground: C's
  // highest node is its first, where the edge went.
  EXPECT_NEAR(lift_top("lift toga.edge.top by -1.3 m over 2 s"), 0.22, 0.02);
  // A corner lowered does not carry the cloth: C is lifted where it started.
  EXPECT_NEAR(lift_top("lift toga.corner.top_left by -40 cm over 2 s\nrelease"), 1.52, 0.02);
}

TEST(Placement, AFreeEndLetGoFallsAndIsTakenUpFromWhereItLies) {
  // Both ends of a band round the waist stand out in front, held, until the
  // first action. That one takes the left end between the legs; the right
  // end, let go, falls to hang from the band's end and lie on the ground in
  // front. The second pass picks it up from there, not from where the
  // dresser held it out at the start (which pulled it back out a metre and
  // more in front of the body before it went between the legs).
  auto c = compile_text("garment dhoti = rectangle(3 m, 1 m)\n"
                        "place dhoti around waist\n"
                        "pass dhoti.end.left between legs to waist.back over 3 s then tuck\n"
                        "pass dhoti.end.right between legs to waist.back over 3 s then tuck\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto passes = tracks_of(*c.schedule, "pass");
  ASSERT_EQ(passes.size(), 2u);
  const Vec3 first = passes[0]->waypoints.front(), second = passes[1]->waypoints.front();
  EXPECT_GT(first.y(), 0.4) << "the left end is taken as it is held out, half-way down the cloth";
  EXPECT_LT(second.y(), 0.3) << "the right end is taken up from the ground";
  EXPECT_LT(second.z(), first.z() - 0.1) << "it lies nearer the body than it was held out";
  // Drawn through top first: the top (the lowest v, first in the track) leads.
  for (const auto* p : passes) {
    ASSERT_EQ(p->trail.size(), p->nodes.size());
    EXPECT_EQ(p->trail.front(), 0.0);
    EXPECT_GT(p->trail.back(), 0.2);
  }
}

// Where each node of a trailing track (a pass, a wide throw) is at progress
// s, starting from where the placement put it.
std::vector<Vec3> trailing_nodes_at(const sched::Schedule& sc, const sched::Track& t, double s) {
  const auto& start = sc.garments.front().initial_positions;
  Vec3 centre = Vec3::Zero();
  for (int n : t.nodes) centre += start[static_cast<size_t>(n)];
  centre /= static_cast<double>(t.nodes.size());
  const sched::TrackPath path(t, centre);
  std::vector<Vec3> at;
  for (size_t i = 0; i < t.nodes.size(); ++i)
    at.push_back(sched::trail_point(t, path, i, start[static_cast<size_t>(t.nodes[i])] - centre, s));
  return at;
}

TEST(Placement, APassDrawsTheEndThroughBetweenTheLegsClearOfTheBodyAndHangsItFromItsTop) {
  // The whole end, not only its centre, stays out of the body all the way:
  // a bunch that stood upright under the crotch put its top in the pelvis.
  auto c = compile_text("garment dhoti = rectangle(3 m, 1 m)\n"
                        "place dhoti around waist\n"
                        "pass dhoti.end.left between legs to waist.back over 3 s\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto* pass = first_track(*c.schedule, "pass");
  ASSERT_NE(pass, nullptr);
  ASSERT_EQ(pass->trail.size(), pass->nodes.size());
  testing::ToyBody toy;
  const BodyInfo* body = &toy;
  double lowest_under = 1e9;
  for (int k = 0; k <= 100; ++k) {
    const double s = k / 100.0;
    for (const Vec3& p : trailing_nodes_at(*c.schedule, *pass, s)) {
      EXPECT_GT(body->signed_distance(p, nullptr), 0.0) << "at progress " << s;
      if (std::abs(p.z()) < 0.02) lowest_under = std::min(lowest_under, p.y());
    }
  }
  EXPECT_LT(lowest_under, 0.86) << "it went under the crotch";
  // At the end the top is at the back of the waist, and the rest hangs under it.
  const std::vector<Vec3> end = trailing_nodes_at(*c.schedule, *pass, 1.0);
  EXPECT_LT(end.front().z(), -0.05);
  for (size_t i = 1; i < end.size(); ++i) EXPECT_LT(end[i].y(), end.front().y() + 1e-9) << i;
}

TEST(Placement, AWideEndThrownOverTheShoulderGoesOverTopFirstUnstretchedAndClearOfTheBody) {
  // A sari's end, a metre wide, held upright out in front: gathered upright
  // it went over the shoulder with its lower half in it; drawn out into a
  // line over the whole way it was stretched as the hand lifted it along
  // itself.
  auto c = compile_text("garment sari = rectangle(3 m, 1 m)\n"
                        "place sari around waist leaving sari.end.right free\n"
                        "throw sari.end.right over shoulder.left over 3 s\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto* t = first_track(*c.schedule, "throw");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->trail.size(), t->nodes.size());
  EXPECT_TRUE(t->trail_grows);
  const auto& start = c.schedule->garments.front().initial_positions;
  testing::ToyBody toy;
  const BodyInfo* body = &toy;
  double worst_stretch = 0;
  for (int k = 0; k <= 100; ++k) {
    const double s = k / 100.0;
    const std::vector<Vec3> at = trailing_nodes_at(*c.schedule, *t, s);
    for (size_t i = 0; i < at.size(); ++i) {
      EXPECT_GT(body->signed_distance(at[i], nullptr), 0.0) << "node " << i << " at progress " << s;
      if (i == 0) continue;
      const double rest = (start[static_cast<size_t>(t->nodes[i])] - start[static_cast<size_t>(t->nodes[i - 1])]).norm();
      worst_stretch = std::max(worst_stretch, (at[i] - at[i - 1]).norm() / rest - 1);
    }
  }
  EXPECT_LT(worst_stretch, 0.05);
  // At the end the bunch lies along the way over the shoulder: the lead is
  // down behind it, the last of it 40 cm back along the way.
  const std::vector<Vec3> end = trailing_nodes_at(*c.schedule, *t, 1.0);
  EXPECT_GT(end.back().y(), end.front().y());
  EXPECT_GT(end.back().z(), end.front().z());
}

TEST(Placement, ALiftGathersAHandfulButRaisesAWholeEdgeAsItLies) {
  auto c = compile_text("garment cloth = rectangle(1.2 m, 0.8 m)\n  resolution 5 cm\n"
                        "place cloth around waist\n"
                        "lift cloth.corner.bottom_left by 20 cm\nrelease\n"
                        "lift cloth.edge.bottom by 20 cm\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  const auto lifts = tracks_of(*c.schedule, "lift");
  ASSERT_EQ(lifts.size(), 2u);
  EXPECT_FALSE(lifts[0]->target_offsets.empty()) << "a corner is gathered in the hand";
  EXPECT_TRUE(lifts[1]->target_offsets.empty()) << "a whole edge keeps its shape";
  EXPECT_NE(sched::to_text(*c.schedule).find("keeping shape"), std::string::npos);
}

TEST(Placement, ALiftToALimbIsAnErrorThatNamesWhatFits) {
  auto c = compile_text("garment cloth = rectangle(1.2 m, 0.8 m)\nplace cloth around waist\n"
                        "lift cloth.edge.bottom to left_arm\n");
  EXPECT_FALSE(c.schedule);
  EXPECT_NE(c.diagnostics.find("D0212"), std::string::npos) << c.diagnostics;
  EXPECT_NE(c.diagnostics.find("a point on the body or a ring"), std::string::npos) << c.diagnostics;
  EXPECT_NE(c.diagnostics.find("test.drape:3:"), std::string::npos) << c.diagnostics;
}

TEST(Garments, AResolutionFinerThanThreeMillimetresOrCoarserThanHalfAMetreIsAnError) {
  // As an argument (the standard styles pass their `resolution` parameter
  // on, so `--set resolution=...` lands here) as well as a property.
  for (const std::string bad : {"1 mm", "60 cm"}) {
    auto c = compile_text("garment sari = rectangle(3 m, 0.8 m, " + bad + ")\n");
    EXPECT_FALSE(c.schedule);
    EXPECT_NE(c.diagnostics.find("test.drape:1:16: error[D0305]: `resolution` must be between 3 mm and 50 cm, found " + bad),
              std::string::npos)
        << c.diagnostics;
  }
  auto ok = compile_text("garment sari = rectangle(3 m, 0.8 m, 5 cm)\n");
  ASSERT_TRUE(ok.schedule) << ok.diagnostics;
  EXPECT_NEAR(ok.schedule->garments.front().pattern.args.at("resolution"), 0.05, 1e-12);
}

TEST(Expressions, MinAndMaxPickAQuantityOfOneKind) {
  auto c = compile_text(
      "param breadth = min(1.1 m, body.height - 80 cm, 95 cm)\n"
      "param length = max(2 m, 250 cm)\n"
      "garment cloth = rectangle(length, breadth)\n"
      "place cloth around waist\n"
      "settle 1 s\n");
  ASSERT_TRUE(c.schedule) << c.diagnostics;
  EXPECT_NEAR(c.schedule->garments.front().pattern.args.at("height"), 1.71 - 0.80, 1e-9);
  EXPECT_NEAR(c.schedule->garments.front().pattern.args.at("width"), 2.5, 1e-9);

  auto bad = compile_text("param breadth = min(1 m, 2 s)\n");
  EXPECT_FALSE(bad.schedule);
  EXPECT_NE(bad.diagnostics.find("test.drape:1:26: error[D0301]: `min` cannot compare a length (`1 m`) with a time (`2 s`)"),
            std::string::npos)
      << bad.diagnostics;
  auto one = compile_text("param breadth = max(1 m)\n");
  EXPECT_NE(one.diagnostics.find("error[D0207]: `max` needs two or more quantities"), std::string::npos)
      << one.diagnostics;
}

}  // namespace
}  // namespace drape
