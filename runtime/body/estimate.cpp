#include "runtime/body/estimate.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/body/bvh.h"

namespace drape::runtime {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

struct LoopInfo {
  Vec2 centroid;
  double area;
  Vec2 lo, hi;
  const Loop2* loop;
};

std::vector<LoopInfo> infos(const std::vector<Loop2>& loops) {
  std::vector<LoopInfo> out;
  for (const auto& l : loops) {
    LoopInfo i{polygon_centroid(l), polygon_area(l), l.front(), l.front(), &l};
    for (const auto& q : l) i.lo = i.lo.cwiseMin(q), i.hi = i.hi.cwiseMax(q);
    if (i.area > 1e-6) out.push_back(i);
  }
  return out;
}

// Moves p to the middle of the limb around it along two directions across
// the limb (when both rays from p hit, p is inside).
Vec3 recenter(const TriangleBvh& bvh, Vec3 p, const Vec3& axis) {
  Vec3 a = axis.normalized();
  {
    // A point that fell outside a bent limb steps 2 cm inside it first.
    TriangleBvh::RayHit h;
    int hits = 0;
    Vec3 probe = Vec3(0.31, 0.83, 0.46).normalized();
    for (double t0 = 1e-6; bvh.ray_cast(p + t0 * probe, probe, 5.0, &h) && hits < 64; ++hits) t0 += h.t + 1e-6;
    if (hits % 2 == 0) {
      auto c = bvh.closest(p);
      Vec3 in = c.point - p;
      if (in.norm() > 1e-9) p = c.point + 0.02 * in.normalized();
    }
  }
  Vec3 u = a.cross(Vec3::UnitZ());
  if (u.norm() < 1e-6) u = a.cross(Vec3::UnitX());
  u.normalize();
  Vec3 w = a.cross(u).normalized();
  for (int pass = 0; pass < 2; ++pass)
    for (const Vec3& d : {u, w}) {
      TriangleBvh::RayHit h1, h2;
      if (bvh.ray_cast(p, d, 0.5, &h1) && bvh.ray_cast(p, -d, 0.5, &h2)) p += 0.5 * (h1.t - h2.t) * d;
    }
  return p;
}

}  // namespace

bool estimate_skeleton(const TriMesh& mesh, JointMap* J, std::string* why) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double H = hi.y() - lo.y();
  const double cx = 0.5 * (lo.x() + hi.x());
  if (H <= 0) {
    *why = "the mesh is flat";
    return false;
  }
  TriangleBvh bvh(mesh.vertices, mesh.triangles);

  // Crotch: scanning up from the knees, the first height where a section
  // contains the mid-line point between the legs.
  double crotch_y = -1;
  Vec2 leg_c[2];
  for (double y = lo.y() + 0.25 * H; y < lo.y() + 0.65 * H; y += 0.005) {
    auto loops = cross_section(mesh, y);
    auto li = infos(loops);
    // The two legs: the largest loops on either side of the mid-line.
    const LoopInfo* side[2] = {nullptr, nullptr};
    bool joined = false;
    for (const auto& i : li) {
      if (i.lo.x() < cx && i.hi.x() > cx && point_in_polygon(*i.loop, Vec2(cx, i.centroid.y()))) joined = true;
      int s = i.centroid.x() > cx ? 0 : 1;
      if (!side[s] || i.area > side[s]->area) side[s] = &i;
    }
    if (joined) {
      crotch_y = y;
      break;
    }
    if (side[0] && side[1]) leg_c[0] = side[0]->centroid, leg_c[1] = side[1]->centroid;
  }
  if (crotch_y < 0 || leg_c[0].x() <= cx || leg_c[1].x() >= cx) {
    *why = "no two legs joining at a crotch were found (is this a person, standing upright?)";
    return false;
  }
  // Legs: centres of the two leg sections at hip, knee and ankle heights.
  auto leg_at = [&](double y, int s, Vec2 near) {
    auto loops = cross_section(mesh, y);
    auto li = infos(loops);
    const LoopInfo* best = nullptr;
    for (const auto& i : li) {
      if ((s == 0) != (i.centroid.x() > cx)) continue;
      if (!best || (i.centroid - near).norm() < (best->centroid - near).norm()) best = &i;
    }
    return best ? Vec3(best->centroid.x(), y, best->centroid.y()) : Vec3(near.x(), y, near.y());
  };
  const double knee_y = lo.y() + 0.285 * H, ankle_y = lo.y() + 0.045 * H;
  const double hip_y = crotch_y + 0.05 * H;
  const char* sides[2] = {".left", ".right"};
  for (int s = 0; s < 2; ++s) {
    Vec3 upper = leg_at(crotch_y - 0.03 * H, s, leg_c[s]);
    Vec3 knee = leg_at(knee_y, s, Vec2(upper.x(), upper.z()));
    Vec3 ankle = leg_at(ankle_y, s, Vec2(knee.x(), knee.z()));
    (*J)[std::string("hip") + sides[s]] = Vec3(upper.x(), hip_y, upper.z());
    (*J)[std::string("knee") + sides[s]] = knee;
    (*J)[std::string("ankle") + sides[s]] = ankle;
  }
  // Neck: the narrowest single section around the mid-line under the head.
  double neck_y = -1, neck_w = std::numeric_limits<double>::infinity();
  Vec2 neck_c(cx, 0);
  for (double y = lo.y() + 0.78 * H; y < lo.y() + 0.92 * H; y += 0.004) {
    auto loops = cross_section(mesh, y);
    const Loop2* l = loop_around(loops, Vec2(cx, 0.5 * (lo.z() + hi.z())));
    if (!l) continue;
    double g = tape_girth(*l);
    if (g < neck_w) neck_w = g, neck_y = y, neck_c = polygon_centroid(*l);
  }
  if (neck_y < 0) {
    *why = "no neck was found under the top of the mesh";
    return false;
  }
  (*J)["neck"] = Vec3(neck_c.x(), neck_y, neck_c.y());
  {
    // The skull's centre: the middle of the head's section half-way up it.
    const double head_y = 0.5 * (neck_y + hi.y()) + 0.02 * H;
    auto loops = cross_section(mesh, head_y);
    const Loop2* l = loop_around(loops, neck_c);
    Vec2 c = neck_c;
    if (l) {
      Vec2 a = l->front(), b = a;
      for (const auto& q : *l) a = a.cwiseMin(q), b = b.cwiseMax(q);
      c = 0.5 * (a + b);
    }
    (*J)["head"] = Vec3(c.x(), head_y, c.y());
  }
  // Chest width just under the armpits gives the shoulders.
  const double sh_y = neck_y - 0.06 * H;
  const double chest_y = sh_y - 0.3 * (sh_y - hip_y);
  auto chest_loops = cross_section(mesh, chest_y);
  const Loop2* chest = loop_around(chest_loops, neck_c);
  if (!chest) {
    *why = "no chest section was found";
    return false;
  }
  Vec2 clo = chest->front(), chi = clo;
  for (const auto& q : *chest) clo = clo.cwiseMin(q), chi = chi.cwiseMax(q);
  const double half = 0.5 * (chi.x() - clo.x());
  if (half > 0.35 * H) {
    *why = "the chest section is as wide as the arms (arms against the body?)";
    return false;
  }
  for (int s = 0; s < 2; ++s) {
    const double sx = s == 0 ? 1.0 : -1.0;
    Vec3 shoulder(cx + sx * 1.12 * half, sh_y, 0.5 * (clo.y() + chi.y()));
    {
      // The joint is half-way through the shoulder from front to back, not
      // at the depth of the chest's middle (the chest bulges forward).
      TriangleBvh::RayHit front, back;
      if (bvh.ray_cast(shoulder, Vec3::UnitZ(), 0.5, &front) && bvh.ray_cast(shoulder, -Vec3::UnitZ(), 0.5, &back))
        shoulder.z() += 0.5 * (front.t - back.t);
    }
    // The hand tip: the outermost point of the mesh above the crotch.
    Vec3 tip = shoulder;
    for (const auto& v : mesh.vertices)
      if (v.y() > crotch_y - 0.1 * H && sx * (v.x() - cx) > sx * (tip.x() - cx)) tip = v;
    Vec3 d = tip - shoulder;
    if (d.norm() < 0.2 * H) {
      *why = "no arms reaching out from the shoulders were found";
      return false;
    }
    // Segment proportions (Drillis & Contini): upper arm 0.186 H, forearm
    // 0.146 H, hand 0.108 H of the 0.44 H from shoulder to fingertip, taken
    // along the arm's centre line (a bent arm is longer than the straight
    // line from the shoulder to the fingertip, and its elbow is off it).
    std::vector<Vec3> line{shoulder};
    for (int k = 1; k < 10; ++k) line.push_back(recenter(bvh, shoulder + (k / 10.0) * d, d));
    line.push_back(tip);
    std::vector<double> arc{0.0};
    for (size_t k = 1; k < line.size(); ++k) arc.push_back(arc.back() + (line[k] - line[k - 1]).norm());
    auto along = [&](double fraction) {
      const double want = fraction * arc.back();
      for (size_t k = 1; k < line.size(); ++k)
        if (arc[k] >= want) {
          const double t = (want - arc[k - 1]) / std::max(arc[k] - arc[k - 1], 1e-9);
          return Vec3(line[k - 1] + t * (line[k] - line[k - 1]));
        }
      return line.back();
    };
    // Each joint re-centred across the centre line's own direction there.
    auto joint = [&](double fraction) {
      const Vec3 tangent = along(std::min(fraction + 0.05, 1.0)) - along(std::max(fraction - 0.05, 0.0));
      return recenter(bvh, along(fraction), tangent);
    };
    // A bent elbow's cross-section is centred towards the inside of the
    // bend (the flexors bulge there), so the elbow is where the upper arm's
    // and the forearm's centre lines meet, when they do so near it.
    Vec3 elbow = joint(0.186 / 0.44);
    {
      const Vec3 a0 = along(0.10), a1 = along(0.30), b0 = along(0.55), b1 = along(0.70);
      const Vec3 u = (a1 - a0).normalized(), v = (b1 - b0).normalized(), w = a0 - b0;
      const double uv = u.dot(v), denom = 1 - uv * uv;
      if (denom > 0.01) {  // bent by more than about 6 degrees
        const double ta = (uv * v.dot(w) - u.dot(w)) / denom, tb = (v.dot(w) - uv * u.dot(w)) / denom;
        const Vec3 meet = 0.5 * (a0 + ta * u + b0 + tb * v);
        if ((meet - elbow).norm() < 0.05) elbow = meet;
      }
    }
    Vec3 wrist = joint(0.332 / 0.44);
    Vec3 hand = joint(0.386 / 0.44);
    (*J)[std::string("shoulder") + sides[s]] = shoulder;
    (*J)[std::string("elbow") + sides[s]] = elbow;
    (*J)[std::string("wrist") + sides[s]] = wrist;
    (*J)[std::string("hand") + sides[s]] = hand;
  }
  return true;
}

}  // namespace drape::runtime
