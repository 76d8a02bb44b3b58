#include "compiler/schedule.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "compiler/schedule_io.h"

namespace drape::sched {

double track_progress(const Track& track, double t) {
  if (t <= track.start) return 0;
  if (t >= track.end || track.end <= track.start) return 1;
  double x = (t - track.start) / (track.end - track.start);
  // Quintic smootherstep: zero velocity and acceleration at both ends, so an
  // action never jerks the cloth.
  return x * x * x * (x * (x * 6 - 15) + 10);
}

TrackPath::TrackPath(const Track& track, const Vec3& start_centre) {
  pts_.reserve(track.waypoints.size() + 1);
  if (track.from_current || track.waypoints.empty()) pts_.push_back(start_centre);
  for (const auto& w : track.waypoints) {
    if (pts_.empty() || (w - pts_.back()).norm() > 1e-9) pts_.push_back(w);
  }
  cum_.assign(pts_.size(), 0.0);
  for (size_t i = 1; i < pts_.size(); ++i) cum_[i] = cum_[i - 1] + (pts_[i] - pts_[i - 1]).norm();
}

Vec3 TrackPath::at(double along) const {
  if (pts_.size() == 1) return pts_[0];
  // Arc length along the polyline; Catmull-Rom within each segment so the
  // path has no corners.
  const double s = std::clamp(along, 0.0, cum_.back());
  size_t i = 1;
  while (i + 1 < pts_.size() && cum_[i] < s) ++i;
  double seg = cum_[i] - cum_[i - 1];
  double u = seg > 0 ? (s - cum_[i - 1]) / seg : 1.0;
  const Vec3& p1 = pts_[i - 1];
  const Vec3& p2 = pts_[i];
  Vec3 p0 = i >= 2 ? pts_[i - 2] : p1 - (p2 - p1);
  Vec3 p3 = i + 1 < pts_.size() ? pts_[i + 1] : p2 + (p2 - p1);
  // Tangents scaled to the segment length keep the curve from overshooting.
  Vec3 m1 = (p2 - p0) * 0.5;
  Vec3 m2 = (p3 - p1) * 0.5;
  double l0 = (p1 - p0).norm(), l2 = (p3 - p2).norm();
  if (l0 > 0) m1 *= std::min(1.0, 2 * seg / (l0 + seg));
  if (l2 > 0) m2 *= std::min(1.0, 2 * seg / (l2 + seg));
  double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p1 + (u3 - 2 * u2 + u) * m1 + (-2 * u3 + 3 * u2) * p2 + (u3 - u2) * m2;
}

Vec3 track_centre_at(const Track& track, const Vec3& start_centre, double t) {
  const TrackPath path(track, start_centre);
  return path.at(track_progress(track, t) * path.length());
}

Vec3 trail_point(const Track& track, const TrackPath& path, size_t node, const Vec3& spread, double s) {
  const double lead = s * path.length();
  // The spread is drawn in smoothly while the lead goes its first
  // `gather_length` (and, with `trail_grows`, the line drawn out as it
  // goes). A node further behind than the lead has gone waits where the
  // path begins.
  const double x = track.gather_length > 0 ? std::min(1.0, lead / track.gather_length) : 1.0;
  const double keep = 1 - x * x * (3 - 2 * x);
  const double behind = track.trail_grows ? (1 - keep) * track.trail[node] : track.trail[node];
  return path.at(lead - behind) + keep * spread;
}

BandRow band_row_at(const std::vector<BandRow>& fit, double depth) {
  if (fit.empty()) return BandRow{depth, 1, depth};
  if (depth <= fit.front().depth) return BandRow{depth, fit.front().scale, fit.front().fall - (fit.front().depth - depth)};
  if (depth >= fit.back().depth) return BandRow{depth, fit.back().scale, fit.back().fall + (depth - fit.back().depth)};
  const auto it = std::lower_bound(fit.begin(), fit.end(), depth, [](const BandRow& r, double d) { return r.depth < d; });
  const BandRow& b = *it;
  const BandRow& a = *(it - 1);
  const double f = (depth - a.depth) / std::max(1e-12, b.depth - a.depth);
  return BandRow{depth, a.scale + f * (b.scale - a.scale), a.fall + f * (b.fall - a.fall)};
}

LayPath::LayPath(const Lay& lay) : lay_(lay) {
  // Half a degree a sample; far enough round for ten turns or the whole length.
  const double step = std::numbers::pi / 360;
  psi_.push_back(0);
  cum_.push_back(0);
  Vec3 prev = point(0);
  while (psi_.back() < 2 * std::numbers::pi * 10 + lay_.opening || cum_.back() < lay_.length + 0.01) {
    const double psi = psi_.back() + step;
    const Vec3 p = point(psi);
    cum_.push_back(cum_.back() + (p - prev).norm());
    psi_.push_back(psi);
    prev = p;
    if (psi > 2 * std::numbers::pi * 40) break;  // a degenerate ellipse: never loop for ever
  }
}

double LayPath::growth(double psi) const {
  const double two_pi = 2 * std::numbers::pi;
  if (lay_.opening > 0 && psi < lay_.opening) return lay_.gap * psi / lay_.opening;
  return lay_.gap * (1 + (psi - lay_.opening) / two_pi);
}

Vec3 LayPath::point(double psi, double scale) const {
  const double th = lay_.start_angle + lay_.direction * psi;
  const double g = growth(psi);
  return lay_.centre - Vec3((scale * lay_.rx + g) * std::sin(th), 0, (scale * lay_.rz + g) * std::cos(th));
}

double LayPath::psi_at(double s) const {
  if (s <= 0) return 0;
  if (s >= cum_.back()) return psi_.back();
  const size_t k = static_cast<size_t>(std::lower_bound(cum_.begin(), cum_.end(), s) - cum_.begin());
  const double f = (s - cum_[k - 1]) / std::max(1e-12, cum_[k] - cum_[k - 1]);
  return psi_[k - 1] + f * (psi_[k] - psi_[k - 1]);
}

double LayPath::length_for_turns(double turns) const {
  const double psi = 2 * std::numbers::pi * turns;
  if (psi >= psi_.back()) return cum_.back();
  const size_t k = static_cast<size_t>(std::lower_bound(psi_.begin(), psi_.end(), psi) - psi_.begin());
  if (k == 0) return 0;
  const double f = (psi - psi_[k - 1]) / (psi_[k] - psi_[k - 1]);
  return cum_[k - 1] + f * (cum_[k] - cum_[k - 1]);
}

Vec3 LayPath::carry_direction(double laid) const {
  const double psi = psi_at(std::clamp(laid, 0.0, cum_.back()));
  const double h = std::numbers::pi / 720;
  Vec3 tangent = point(psi + h) - point(std::max(0.0, psi - h));
  tangent.y() = 0;
  return tangent.normalized();
}

Vec3 LayPath::at(double laid, double distance, double drop, double swing) const {
  const double front = std::clamp(laid, 0.0, cum_.back());
  // Each row on its own ellipse (the fitted band's), at the angle the
  // straight tube's top row gives its distance: the columns stay upright
  // and a row narrower than the tube is gathered in.
  const BandRow row = band_row_at(lay_.fit, drop);
  Vec3 p;
  if (distance <= front) {
    p = point(psi_at(distance), row.scale);
  } else {
    // Carried flat, on along the spiral's tangent where the laying has got to.
    Vec3 dir = carry_direction(front);
    if (swing != 0) {
      const double c = std::cos(swing), s = std::sin(swing);
      dir = Vec3(c * dir.x() + s * dir.z(), 0, -s * dir.x() + c * dir.z());
    }
    p = point(psi_at(front), row.scale) + dir * (distance - front);
  }
  p.y() -= row.fall;
  p += lay_.lean * drop;
  return p;
}

std::string format_nodes(const std::vector<int>& nodes) {
  std::string s;
  for (size_t i = 0; i < nodes.size();) {
    size_t j = i;
    while (j + 1 < nodes.size() && nodes[j + 1] == nodes[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += j > i ? fmt::format("{}-{}", nodes[i], nodes[j]) : fmt::format("{}", nodes[i]);
    i = j + 1;
  }
  return s;
}

}  // namespace drape::sched
