#include "sketch/interpret.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace drape::sketch {

namespace {

double ramp(double v, double lo, double hi) { return std::clamp((v - lo) / (hi - lo), 0.0, 1.0); }

double round_to(double v, double step) { return std::round(v / step) * step; }

// How far `p` lies outside `box` (0 inside).
double outside(const Eigen::AlignedBox2d& box, const Eigen::Vector2d& p) {
  return (p - p.cwiseMax(box.min()).cwiseMin(box.max())).norm();
}

Polyline distinct(const Polyline& points) {
  Polyline out;
  for (const auto& p : points)
    if (out.empty() || (p - out.back()).norm() > 1e-6) out.push_back(p);
  return out;
}

std::string cm(double metres) { return fmt::format("{:.0f} cm", metres * 100); }

std::string straight_or_curved(double curved) {
  return curved >= 0.5 ? "curved, the hem picked up" : "straight, the hem left as it falls";
}

}  // namespace

const std::vector<StyleRule>& decision_table() {
  // length_girths: the style's default length over the default body's waist
  // girth (0.90 m), so the default waist gives the style's default length.
  static const std::vector<StyleRule> table = {
      {.style = "wrap_around",
       .title = "Simple wrap-around",
       .length_girths = 3.5 / 0.9,
       .kept = {"turns"},
       .reading = "one bottom boundary, straight; the garment stops at the waist"},
      {.style = "lungi",
       .title = "Lungi, household style",
       .curved_min = 1,
       .curved_max = 1,
       .length_girths = 2.0 / 0.9,
       .breadth_heights = 2,
       .kept = {},
       .reading = "one bottom boundary, curved (the hem picked up and tucked at the waist, so the cloth hangs double)"},
      {.style = "sari_monk",
       .title = "Sari, monk style",
       .shoulder = 1,
       .length_girths = 5.5 / 0.9,
       .kept = {"turns"},
       .reading =
           "one bottom boundary, straight; the height stroke goes on up to the shoulder (the end thrown over it)"},
      {.style = "dhoti_pleated",
       .title = "Simple pleated dhoti",
       .two = 1,
       .length_girths = 4.5 / 0.9,
       .kept = {"pleats", "pleat_depth"},
       .reading = "two bottom boundaries, both straight (both legs' hems fall as they hang)"},
      {.style = "dhoti_tucked_back",
       .title = "Pleated dhoti, tucked at the back",
       .two = 1,
       .curved_max = 1,
       .length_girths = 4.5 / 0.9,
       .kept = {"pleats", "pleat_depth"},
       .reading = "two bottom boundaries, one straight (the pleated end hangs) and one curved (the other end taken "
                  "between the legs)"},
      {.style = "kshatriya",
       .title = "Dhoti, Kshatriya style",
       .two = 1,
       .curved_min = 1,
       .curved_max = 1,
       .length_girths = 4.5 / 0.9,
       .kept = {},
       .reading = "two bottom boundaries, both curved (both ends taken between the legs and tucked behind)"},
  };
  return table;
}

std::optional<Features> measure(const StrokeSet& set, const SketchBody& body, const std::string& source_name,
                                std::vector<std::string>* errors) {
  const size_t before = errors->size();
  auto fail = [&](std::string msg) { errors->push_back(fmt::format("{}: error: {}", source_name, msg)); };
  auto named = [](const Stroke& s) { return fmt::format("stroke {} (`{}`)", s.index, kind_name(s.kind)); };

  // Every required stroke is there.
  for (StrokeKind k : {StrokeKind::Width, StrokeKind::Depth, StrokeKind::Height, StrokeKind::FirstBottom})
    if (!set.find(k))
      fail(fmt::format("no `{}` stroke: choose it on the sketch page's toolbar and draw it {}", kind_name(k),
                       kind_hint(k)));

  // Each stroke is a line, on its view, over the body.
  for (const Stroke& s : set.strokes) {
    const Polyline pts = distinct(s.points);
    if (pts.size() < 2) {
      fail(fmt::format("{} has {} point{}: a stroke is a line; draw it again {}", named(s),
                       s.points.empty() ? "no" : "only one", s.points.size() > 1 ? "s, all at one place" : "",
                       kind_hint(s.kind)));
      continue;
    }
    if (const double l = arc_length(pts); l < 0.02) {
      fail(fmt::format("{} is only {:.1f} cm long: draw it {}", named(s), l * 100, kind_hint(s.kind)));
      continue;
    }
    if (s.view != expected_view(s.kind)) {
      fail(fmt::format("{} is drawn on the {} view; draw it {}", named(s), view_name(s.view), kind_hint(s.kind)));
      continue;
    }
    const Eigen::AlignedBox2d& box = s.view == View::Front ? body.front : body.side;
    double nearest = std::numeric_limits<double>::infinity();
    size_t worst = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      nearest = std::min(nearest, outside(box, pts[i]));
      if (outside(box, pts[i]) > outside(box, pts[worst])) worst = i;
    }
    const char axis = s.view == View::Front ? 'x' : 'z';
    if (nearest > 0.10) {
      fail(
          fmt::format("{} lies off the body: its nearest point is {:.2f} m outside the body in the {} view; draw "
                      "it over the body, {}",
                      named(s), nearest, view_name(s.view), kind_hint(s.kind)));
    } else if (outside(box, pts[worst]) > 0.30) {
      // Name the point as it is in the file (the first point at that place).
      size_t in_file = 0;
      while (in_file < s.points.size() && (s.points[in_file] - pts[worst]).norm() > 1e-6) ++in_file;
      fail(fmt::format(
          "{}, point {} at ({} = {:.2f}, y = {:.2f}) m is {:.2f} m off the body; draw the stroke "
          "again over the body, {}",
          named(s), in_file + 1, axis, pts[worst].x(), pts[worst].y(), outside(box, pts[worst]), kind_hint(s.kind)));
    }
  }
  if (errors->size() > before) return std::nullopt;

  Features f;
  auto even = [](const Stroke& s) { return smooth(resample(distinct(s.points), 64), 2); };
  auto lo_hi = [](const Polyline& p, int axis) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& q : p) {
      lo = std::min(lo, q[axis]);
      hi = std::max(hi, q[axis]);
    }
    return std::pair{lo, hi};
  };
  auto mean_y = [](const Polyline& p) {
    double s = 0;
    for (const auto& q : p) s += q.y();
    return s / static_cast<double>(p.size());
  };
  auto near_waist = [&](const Stroke& s, double y) {
    if (std::abs(y - body.waist_height) <= 0.25) return true;
    fail(
        fmt::format("{} runs at y = {:.2f} m, {:.2f} m {} the body's waist ({:.2f} m): move the picture so its "
                    "waistline meets the body's waist (the dashed line) and draw it {}",
                    named(s), y, std::abs(y - body.waist_height), y > body.waist_height ? "above" : "below",
                    body.waist_height, kind_hint(s.kind)));
    return false;
  };

  // Waist ellipse: its width from the width stroke, its depth from the depth stroke.
  const Stroke& ws = *set.find(StrokeKind::Width);
  const Polyline w = even(ws);
  auto [x_lo, x_hi] = lo_hi(w, 0);
  f.waist_a = (x_hi - x_lo) / 2;
  f.waist_x = (x_hi + x_lo) / 2;
  f.waist_y = mean_y(w);
  if (near_waist(ws, f.waist_y)) {
    if (2 * f.waist_a < 0.7 * body.waist_width)
      fail(fmt::format("{} is {} across, much narrower than the body's waist ({}): draw it {}", named(ws),
                       cm(2 * f.waist_a), cm(body.waist_width), kind_hint(ws.kind)));
    else if (2 * f.waist_a > 2.5 * body.waist_width)
      fail(fmt::format("{} is {} across, more than twice the body's waist ({}): draw it {}", named(ws),
                       cm(2 * f.waist_a), cm(body.waist_width), kind_hint(ws.kind)));
  }
  const Stroke& ds = *set.find(StrokeKind::Depth);
  const Polyline d = even(ds);
  auto [z_lo, z_hi] = lo_hi(d, 0);
  f.waist_b = (z_hi - z_lo) / 2;
  f.waist_z = (z_hi + z_lo) / 2;
  if (near_waist(ds, mean_y(d))) {
    if (2 * f.waist_b < 0.7 * body.waist_depth)
      fail(fmt::format("{} is {} from back to front, much less than the body's waist ({}): draw it {}", named(ds),
                       cm(2 * f.waist_b), cm(body.waist_depth), kind_hint(ds.kind)));
    else if (2 * f.waist_b > 3 * body.waist_depth)
      fail(fmt::format("{} is {} from back to front, three times the body's waist ({}): draw it {}", named(ds),
                       cm(2 * f.waist_b), cm(body.waist_depth), kind_hint(ds.kind)));
  }
  f.perimeter = ellipse_perimeter(f.waist_a, f.waist_b);

  // Garment height: from the waistline down the height stroke.
  const Stroke& hs = *set.find(StrokeKind::Height);
  const Polyline h = even(hs);
  auto [y_lo, y_hi] = lo_hi(h, 1);
  f.garment_height = f.waist_y - y_lo;
  f.height_top = y_hi;
  if (f.garment_height < 0.10)
    fail(fmt::format("{} reaches down only to y = {:.2f} m, not below the waistline ({:.2f} m): draw it {}", named(hs),
                     y_lo, f.waist_y, kind_hint(hs.kind)));
  f.reach = (y_hi - f.waist_y) / std::max(0.05, body.shoulder_height - f.waist_y);
  f.shoulder = ramp(f.reach, kWaistReach, kShoulderReach);

  // Bottom boundaries: straight or curved, one or two.
  for (StrokeKind k : {StrokeKind::FirstBottom, StrokeKind::SecondBottom}) {
    const Stroke* bs = set.find(k);
    if (!bs) continue;
    BottomMeasure m;
    m.kind = k;
    m.fit = fit_bend(distinct(bs->points));
    m.curved = ramp(m.fit.bend, kStraightBend, kCurvedBend);
    const Polyline b = even(*bs);
    std::tie(m.x_min, m.x_max) = lo_hi(b, 0);
    std::tie(m.y_min, m.y_max) = lo_hi(b, 1);
    if (mean_y(b) > f.waist_y - 0.10)
      fail(fmt::format("{} runs at y = {:.2f} m, not below the waistline ({:.2f} m): draw it {}", named(*bs), mean_y(b),
                       f.waist_y, kind_hint(k)));
    f.bottoms.push_back(m);
  }
  if (errors->size() > before) return std::nullopt;
  double x_min = f.bottoms[0].x_min, x_max = f.bottoms[0].x_max;
  if (f.bottoms.size() == 2) {
    const BottomMeasure &p = f.bottoms[0], &q = f.bottoms[1];
    const double overlap = std::min(p.x_max, q.x_max) - std::max(p.x_min, q.x_min);
    const double shorter = std::max(1e-3, std::min(p.x_max - p.x_min, q.x_max - q.x_min));
    f.two = ramp(kOneOverlap - std::max(0.0, overlap) / shorter, 0, kOneOverlap - kTwoOverlap);
    f.leg_gap = std::max(0.0, -overlap);
    x_min = std::min(x_min, q.x_min);
    x_max = std::max(x_max, q.x_max);
  }
  f.hem_width = x_max - x_min;
  return f;
}

double rule_distance(const Features& f, const StyleRule& rule) {
  double d = std::abs(f.two - rule.two) + std::abs(f.shoulder - rule.shoulder);
  const double c1 = f.bottoms.empty() ? 0 : f.bottoms[0].curved;
  const bool has2 = f.bottoms.size() == 2;
  const double c2 = has2 ? f.bottoms[1].curved : c1;
  if (rule.two < 0.5) {
    // One boundary: a second stroke along the same hem counts with the first.
    d += std::abs((c1 + c2) / 2 - rule.curved_min);
  } else if (has2) {
    d += std::abs(std::min(c1, c2) - rule.curved_min) + std::abs(std::max(c1, c2) - rule.curved_max);
  } else {
    d += (std::abs(c1 - rule.curved_min) + std::abs(c1 - rule.curved_max)) / 2;
  }
  return d;
}

Interpretation interpret(const Features& f, const SketchBody& body, const std::optional<std::string>& forced_style) {
  Interpretation r;
  r.features = f;
  for (const auto& rule : decision_table()) r.ranking.push_back({rule.style, rule_distance(f, rule)});
  std::stable_sort(r.ranking.begin(), r.ranking.end(),
                   [](const StyleScore& a, const StyleScore& b) { return a.distance < b.distance; });
  r.confident = r.ranking[0].distance < kConfident && r.ranking[1].distance - r.ranking[0].distance >= kMargin;
  r.style = forced_style.value_or(r.ranking[0].style);
  r.forced = forced_style.has_value();
  const StyleRule* rule = nullptr;
  for (const auto& row : decision_table())
    if (row.style == r.style) rule = &row;
  if (!rule) return r;

  r.params.push_back({"length", round_to(rule->length_girths * f.perimeter, 0.05), false});
  // A cloth deeper than the waist is high piles on the floor at the start;
  // the stdlib styles keep 8 cm clear, and so does the sketch.
  const double drawn_breadth = rule->breadth_heights * f.garment_height;
  const double breadth = std::min(drawn_breadth, body.waist_height - kFloorClearance);
  r.params.push_back({"breadth", round_to(breadth, 0.01), true});

  r.inferred.push_back(
      fmt::format("waist ellipse {} by {} ({} round) at y = {:.2f} m, from the width and depth strokes",
                  cm(2 * f.waist_a), cm(2 * f.waist_b), cm(f.perimeter), f.waist_y));
  r.inferred.push_back(
      fmt::format("garment height {}, waistline to hem, from the height stroke", cm(f.garment_height)));
  if (f.shoulder >= 0.5)
    r.inferred.push_back(
        fmt::format("the height stroke goes on up to y = {:.2f} m, over the body to the shoulder", f.height_top));
  if (f.bottoms.size() == 2 && f.two >= 0.5) {
    const bool first_is_left = (f.bottoms[0].x_min + f.bottoms[0].x_max) > (f.bottoms[1].x_min + f.bottoms[1].x_max);
    const BottomMeasure& left = first_is_left ? f.bottoms[0] : f.bottoms[1];
    const BottomMeasure& right = first_is_left ? f.bottoms[1] : f.bottoms[0];
    r.inferred.push_back(
        fmt::format("two bottom boundaries, the legs wrapped separately: the left leg's {} (bend "
                    "{:.3f}), the right leg's {} (bend {:.3f})",
                    straight_or_curved(left.curved), left.fit.bend, straight_or_curved(right.curved), right.fit.bend));
  } else {
    r.inferred.push_back(fmt::format("one bottom boundary, {} (bend {:.3f})", straight_or_curved(f.bottoms[0].curved),
                                     f.bottoms[0].fit.bend));
  }
  r.inferred.push_back(fmt::format("length {:.2f} × the waist's round; breadth {} × the garment height",
                                   rule->length_girths, rule->breadth_heights));
  if (breadth < drawn_breadth)
    r.inferred.push_back(
        fmt::format("breadth kept to {}, {} less than the waist's height, as the stdlib styles do "
                    "(the sketch's {} would pile on the floor)",
                    cm(breadth), cm(kFloorClearance), cm(drawn_breadth)));

  r.not_in_style.push_back(fmt::format("the waist ellipse itself (the style wraps the body's own waist, {} by {})",
                                       cm(body.waist_width), cm(body.waist_depth)));
  if (f.bottoms.size() == 2 && f.two >= 0.5)
    r.not_in_style.push_back(fmt::format("the leg spread: the hems are {} apart (the body's legs: {} at the ankles)",
                                         cm(f.leg_gap), cm(body.leg_spread)));
  else
    r.not_in_style.push_back(fmt::format("the hem's width, {}", cm(f.hem_width)));
  for (const auto& k : rule->kept) r.not_in_style.push_back(fmt::format("`{}`: the style's own value", k));
  return r;
}

std::vector<std::string> doubts(const Features& f) {
  std::vector<std::string> out;
  for (const auto& b : f.bottoms)
    if (b.curved > 0 && b.curved < 1)
      out.push_back(
          fmt::format("the `{}` stroke is neither clearly straight nor clearly curved (bend {:.3f}: straight "
                      "below {:.3f}, curved above {:.3f})",
                      kind_name(b.kind), b.fit.bend, kStraightBend, kCurvedBend));
  if (f.shoulder > 0 && f.shoulder < 1)
    out.push_back(
        fmt::format("the `height` stroke stops between the waist and the shoulder (its top at y = {:.2f} m "
                    "is {:.0f} % of the way up; below {:.0f} % it stops at the waist, above {:.0f} % it goes "
                    "over the shoulder)",
                    f.height_top, 100 * f.reach, 100 * kWaistReach, 100 * kShoulderReach));
  if (f.bottoms.size() == 2 && f.two > 0 && f.two < 1)
    out.push_back(
        fmt::format("the two bottom strokes overlap too much for two legs and too little for one hem "
                    "(draw one per leg, side by side, or only the first along the whole hem)"));
  if (out.empty())
    out.push_back(fmt::format(
        "no style shows these together: {} bottom boundar{}{}, {}", f.two >= 0.5 ? "two" : "one",
        f.two >= 0.5 ? "ies" : "y", f.bottoms.empty() ? "" : (f.bottoms[0].curved >= 0.5 ? ", curved" : ", straight"),
        f.shoulder >= 0.5 ? "the height stroke up to the shoulder" : "the garment stopping at the waist"));
  return out;
}

}  // namespace drape::sketch
