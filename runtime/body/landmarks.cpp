#include "runtime/body/landmarks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/format.h>

namespace drape::runtime {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

struct Surface {
  const TriMesh& mesh;
  const TriangleBvh& bvh;
  const std::vector<Vec3>& normals;

  Vec3 normal_at(int tri, double u, double v) const {
    const auto& t = mesh.triangles[tri];
    Vec3 n = (1 - u - v) * normals[t[0]] + u * normals[t[1]] + v * normals[t[2]];
    if (n.norm() < 1e-12) {
      n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    }
    return n.normalized();
  }

  // Where a ray from `origin` along `dir` meets the surface; the closest
  // surface point when it meets nothing.
  Landmark cast(const Vec3& origin, const Vec3& dir) const {
    Landmark lm;
    TriangleBvh::RayHit hit;
    if (bvh.ray_cast(origin, dir.normalized(), 5.0, &hit)) {
      lm.point = origin + hit.t * dir.normalized();
      lm.normal = normal_at(hit.triangle, hit.u, hit.v);
    } else {
      auto c = bvh.closest(origin);
      lm.point = c.point;
      const auto& t = mesh.triangles[c.triangle];
      lm.normal = ((normals[t[0]] + normals[t[1]] + normals[t[2]]) / 3.0).normalized();
    }
    return lm;
  }
};

// The torso's centre line through the spine joints, as (x, z) at height y.
struct SpineLine {
  std::vector<Vec3> pts;  // sorted by y
  Vec2 at(double y) const {
    if (y <= pts.front().y()) return Vec2(pts.front().x(), pts.front().z());
    if (y >= pts.back().y()) return Vec2(pts.back().x(), pts.back().z());
    for (size_t i = 0; i + 1 < pts.size(); ++i)
      if (y <= pts[i + 1].y()) {
        double t = (y - pts[i].y()) / std::max(pts[i + 1].y() - pts[i].y(), 1e-9);
        Vec3 p = pts[i] + t * (pts[i + 1] - pts[i]);
        return Vec2(p.x(), p.z());
      }
    return Vec2(pts.back().x(), pts.back().z());
  }
};

struct Section {
  double y = 0;
  Loop2 loop;  // the loop round the centre line
  Loop2 hull;
  double girth = 0;
  Vec2 lo = Vec2::Zero(), hi = Vec2::Zero();  // (x, z) extents
  bool ok = false;
};

Section section_at(const TriMesh& mesh, double y, const Vec2& center) {
  Section s;
  s.y = y;
  auto loops = cross_section(mesh, y);
  const Loop2* l = loop_around(loops, center);
  if (!l || l->size() < 3) return s;
  s.loop = *l;
  s.hull = convex_hull(s.loop);
  s.girth = closed_perimeter(s.hull);
  s.lo = s.hi = s.hull.front();
  for (const auto& q : s.hull) s.lo = s.lo.cwiseMin(q), s.hi = s.hi.cwiseMax(q);
  s.ok = true;
  return s;
}

Landmark ring_from(const Section& s, const Surface& surf) {
  Landmark lm;
  lm.kind = Landmark::Kind::Ring;
  Vec2 c = 0.5 * (s.lo + s.hi);
  lm.ring_center = Vec3(c.x(), s.y, c.y());
  lm.ring_axis = Vec3::UnitY();
  lm.ring_radius_x = 0.5 * (s.hi.x() - s.lo.x());
  lm.ring_radius_z = 0.5 * (s.hi.y() - s.lo.y());
  // Resample the loop to 64 points, counter-clockwise seen from above,
  // starting at the front.
  Loop2 loop = s.loop;
  double area2 = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const auto& p = loop[i];
    const auto& q = loop[(i + 1) % loop.size()];
    area2 += p.x() * q.y() - q.x() * p.y();
  }
  // In (x, z) with y up, counter-clockwise from above is clockwise in (x, z).
  if (area2 > 0) std::reverse(loop.begin(), loop.end());
  size_t start = 0;
  for (size_t i = 1; i < loop.size(); ++i)
    if (loop[i].y() - std::abs(loop[i].x() - c.x()) > loop[start].y() - std::abs(loop[start].x() - c.x()))
      start = i;
  std::rotate(loop.begin(), loop.begin() + static_cast<long>(start), loop.end());
  double total = closed_perimeter(loop);
  const int n = 64;
  size_t seg = 0;
  double acc = 0;
  for (int k = 0; k < n; ++k) {
    double target = total * k / n;
    while (seg < loop.size()) {
      double len = (loop[(seg + 1) % loop.size()] - loop[seg]).norm();
      if (acc + len >= target) {
        double t = len > 0 ? (target - acc) / len : 0;
        Vec2 q = loop[seg] + t * (loop[(seg + 1) % loop.size()] - loop[seg]);
        lm.ring_loop.push_back(Vec3(q.x(), s.y, q.y()));
        break;
      }
      acc += len;
      ++seg;
    }
  }
  Landmark front = surf.cast(lm.ring_center, Vec3::UnitZ());
  lm.point = front.point;
  lm.normal = front.normal;
  return lm;
}

double limb_radius(const TriangleBvh& bvh, const Vec3& joint) {
  return std::sqrt(bvh.closest(joint).dist2);
}

}  // namespace

const std::vector<std::string>& human_landmark_names() {
  static const std::vector<std::string> names = {
      "head",          "neck.front",      "neck.back",       "shoulder.left",
      "shoulder.right", "shoulder.left.top", "shoulder.right.top", "chest.left",     "chest.right",     "back.upper",
      "back.lower",    "waist",           "waist.front",     "waist.back",
      "waist.left",    "waist.right",     "navel",           "hips",
      "chest",         "hip.left",        "hip.right",       "crotch",
      "knee.left",     "knee.right",      "ankle.left",      "ankle.right",
      "elbow.left",    "elbow.right",     "wrist.left",      "wrist.right",
      "hand.left",     "hand.right",      "arm.left.upper",  "arm.left.lower",
      "arm.right.upper", "arm.right.lower", "left_arm",      "right_arm",
      "left_leg",      "right_leg"};
  return names;
}

const std::vector<std::string>& human_measurement_names() {
  static const std::vector<std::string> names = {
      "height",       "shoulder_width", "chest_girth",   "chest_depth",  "waist_girth",
      "waist_width",  "waist_depth",    "waist_height",  "hip_girth",    "hip_height",
      "neck_girth",   "arm_length",     "leg_length",    "crotch_height", "leg_spread",
      "shoulder_height", "knee_height"};
  return names;
}

bool analyze_human(const TriMesh& mesh, const TriangleBvh& bvh, const std::vector<Vec3>& normals,
                   const JointMap& joints_in, BodyAnalysis* out, std::string* error) {
  JointMap J = joints_in;
  for (const char* req : {"head", "neck", "shoulder.left", "shoulder.right", "elbow.left",
                          "elbow.right", "wrist.left", "wrist.right", "hip.left", "hip.right",
                          "knee.left", "knee.right", "ankle.left", "ankle.right"}) {
    if (!J.count(req)) {
      *error = fmt::format("the skeleton has no `{}` joint", req);
      return false;
    }
  }
  // Derived joints.
  if (!J.count("pelvis")) J["pelvis"] = 0.5 * (J["hip.left"] + J["hip.right"]);
  for (const char* side : {".left", ".right"}) {
    std::string s = side;
    if (!J.count("hand" + s)) J["hand" + s] = J["wrist" + s] + 0.35 * (J["wrist" + s] - J["elbow" + s]);
  }
  const double hip_y = 0.5 * (J["hip.left"].y() + J["hip.right"].y());
  const double sh_y = 0.5 * (J["shoulder.left"].y() + J["shoulder.right"].y());
  if (!(sh_y > hip_y + 0.1)) {
    *error = "the shoulders are not above the hips: is the body upside down or lying down?";
    return false;
  }
  const double chest_y = sh_y - 0.3 * (sh_y - hip_y);
  if (!J.count("chest")) {
    Vec3 c = 0.5 * (J["shoulder.left"] + J["shoulder.right"]);
    J["chest"] = Vec3(c.x(), chest_y, 0.5 * (c.z() + J["pelvis"].z()));
  }
  if (!J.count("spine")) {
    J["spine"] = J["pelvis"] + 0.5 * (J["chest"] - J["pelvis"]);
  }
  const Surface surf{mesh, bvh, normals};
  SpineLine spine;
  spine.pts = {J["pelvis"], J["spine"], J["chest"], J["neck"]};
  std::sort(spine.pts.begin(), spine.pts.end(),
            [](const Vec3& a, const Vec3& b) { return a.y() < b.y(); });
  auto& L = out->landmarks;
  auto& M = out->measurements;

  double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
  for (const auto& v : mesh.vertices) ymin = std::min(ymin, v.y()), ymax = std::max(ymax, v.y());
  M["height"] = ymax - ymin;

  // Crotch: straight down from the pelvis.
  Vec3 pelvis_mid(0.5 * (J["hip.left"].x() + J["hip.right"].x()), hip_y,
                  0.5 * (J["hip.left"].z() + J["hip.right"].z()));
  L["crotch"] = surf.cast(pelvis_mid, -Vec3::UnitY());
  const double crotch_y = L["crotch"].point.y();
  M["crotch_height"] = crotch_y - ymin;

  // Torso sections.
  Section chest = section_at(mesh, chest_y, spine.at(chest_y));
  if (!chest.ok) {
    *error = "no torso cross-section at chest height: is this a person, upright, facing +Z?";
    return false;
  }
  const double torso = chest_y - hip_y;
  Section waist;
  for (double y = hip_y + 0.25 * torso; y <= chest_y - 0.15 * torso; y += 0.004) {
    Section s = section_at(mesh, y, spine.at(y));
    if (s.ok && (!waist.ok || s.girth < waist.girth)) waist = s;
  }
  Section hips;
  for (double y = crotch_y + 0.01; y <= hip_y + 0.25 * torso; y += 0.004) {
    Section s = section_at(mesh, y, spine.at(y));
    if (s.ok && (!hips.ok || s.girth > hips.girth)) hips = s;
  }
  if (!waist.ok || !hips.ok) {
    *error = "could not find the waist and hips between the chest and the crotch";
    return false;
  }
  M["chest_girth"] = chest.girth;
  M["chest_depth"] = chest.hi.y() - chest.lo.y();
  M["waist_girth"] = waist.girth;
  M["waist_width"] = waist.hi.x() - waist.lo.x();
  M["waist_depth"] = waist.hi.y() - waist.lo.y();
  M["waist_height"] = waist.y - ymin;
  M["hip_girth"] = hips.girth;
  M["hip_height"] = hips.y - ymin;
  L["chest"] = ring_from(chest, surf);
  L["waist"] = ring_from(waist, surf);
  L["hips"] = ring_from(hips, surf);

  // Neck: the narrowest section between the shoulders and the head.
  const Vec3 neck_j = J["neck"], head_j = J["head"];
  Section neck;
  for (double y = neck_j.y() - 0.3 * (neck_j.y() - sh_y); y <= neck_j.y() + 0.4 * (head_j.y() - neck_j.y());
       y += 0.003) {
    Vec2 c(neck_j.x(), neck_j.z());
    Section s = section_at(mesh, y, c);
    if (s.ok && (!neck.ok || s.girth < neck.girth)) neck = s;
  }
  if (!neck.ok) {
    *error = "could not find the neck between the shoulders and the head";
    return false;
  }
  M["neck_girth"] = neck.girth;
  const Vec3 neck_c(0.5 * (neck.lo.x() + neck.hi.x()), neck.y, 0.5 * (neck.lo.y() + neck.hi.y()));

  // Point landmarks.
  {
    // The top of the head: the highest point of the mesh over the skull
    // (stable whether the head joint is the skull's base or its centre).
    Vec3 top = head_j;
    for (const auto& v : mesh.vertices)
      if (std::hypot(v.x() - head_j.x(), v.z() - head_j.z()) < 0.12 && v.y() > top.y()) top = v;
    L["head"] = surf.cast(Vec3(top.x(), top.y() + 0.5, top.z()), -Vec3::UnitY());
  }
  L["neck.front"] = surf.cast(neck_c, Vec3::UnitZ());
  L["neck.back"] = surf.cast(neck_c, -Vec3::UnitZ());
  const Vec3 chest_c(0.5 * (chest.lo.x() + chest.hi.x()), chest_y, 0.5 * (chest.lo.y() + chest.hi.y()));
  const double chest_half = 0.5 * (chest.hi.x() - chest.lo.x());
  L["chest.left"] = surf.cast(chest_c + Vec3(0.5 * chest_half, 0, 0), Vec3::UnitZ());
  L["chest.right"] = surf.cast(chest_c - Vec3(0.5 * chest_half, 0, 0), Vec3::UnitZ());
  {
    double y = 0.5 * (chest_y + sh_y);
    Vec2 c = spine.at(y);
    L["back.upper"] = surf.cast(Vec3(c.x(), y, c.y()), -Vec3::UnitZ());
    y = 0.5 * (waist.y + hips.y);
    c = spine.at(y);
    L["back.lower"] = surf.cast(Vec3(c.x(), y, c.y()), -Vec3::UnitZ());
  }
  {
    const Vec3 wc = L["waist"].ring_center;
    L["waist.front"] = surf.cast(wc, Vec3::UnitZ());
    L["waist.back"] = surf.cast(wc, -Vec3::UnitZ());
    L["waist.left"] = surf.cast(wc, Vec3::UnitX());
    L["waist.right"] = surf.cast(wc, -Vec3::UnitX());
    double y = waist.y - 0.25 * (waist.y - hips.y);
    Vec2 c = spine.at(y);
    L["navel"] = surf.cast(Vec3(c.x(), y, c.y()), Vec3::UnitZ());
  }
  double arm_len = 0, leg_len = 0;
  for (int side = 0; side < 2; ++side) {
    const std::string s = side == 0 ? ".left" : ".right";
    const std::string chain_arm = side == 0 ? "left_arm" : "right_arm";
    const std::string chain_leg = side == 0 ? "left_leg" : "right_leg";
    const double out_x = side == 0 ? 1.0 : -1.0;
    const Vec3 sh = J["shoulder" + s], el = J["elbow" + s], wr = J["wrist" + s], ha = J["hand" + s];
    const Vec3 hp = J["hip" + s], kn = J["knee" + s], an = J["ankle" + s];
    L["shoulder" + s] = surf.cast(sh, Vec3::UnitY());
    {
      // The top of the shoulder half-way from the side of the neck to the
      // shoulder joint: where a scarf, a yoke or a pallu rests.
      const double neck_side = neck_c.x() + out_x * 0.5 * (neck.hi.x() - neck.lo.x());
      L["shoulder" + s + ".top"] = surf.cast(Vec3(0.5 * (neck_side + sh.x()), sh.y(), 0.5 * (neck_c.z() + sh.z())),
                                           Vec3::UnitY());
    }
    L["hip" + s] = surf.cast(hp, Vec3(out_x, 0, 0));
    L["knee" + s] = surf.cast(kn, Vec3::UnitZ());
    L["ankle" + s] = surf.cast(an, Vec3(out_x, 0, 0));
    L["elbow" + s] = surf.cast(el, -Vec3::UnitZ());
    // Outward across the limb in the frontal plane (up-and-out for an A-pose arm).
    auto across = [&](const Vec3& a, const Vec3& b) {
      Vec3 d = (b - a).normalized();
      Vec3 c = Vec3::UnitZ().cross(d) * out_x;
      if (c.norm() < 1e-6) c = Vec3(out_x, 0, 0);
      return Vec3(c.normalized());
    };
    L["wrist" + s] = surf.cast(wr, across(el, wr));
    L["hand" + s] = surf.cast(ha, across(wr, ha));
    const std::string arm = side == 0 ? "arm.left" : "arm.right";
    L[arm + ".upper"] = surf.cast(0.5 * (sh + el), across(sh, el));
    L[arm + ".lower"] = surf.cast(0.5 * (el + wr), across(el, wr));
    Landmark ca;
    ca.kind = Landmark::Kind::Chain;
    ca.chain = {sh, el, wr, ha};
    for (const auto& p : ca.chain) ca.chain_radius.push_back(limb_radius(bvh, p));
    ca.point = L["shoulder" + s].point;
    ca.normal = L["shoulder" + s].normal;
    L[chain_arm] = ca;
    Landmark cl;
    cl.kind = Landmark::Kind::Chain;
    cl.chain = {hp, kn, an};
    for (const auto& p : cl.chain) cl.chain_radius.push_back(limb_radius(bvh, p));
    cl.point = L["hip" + s].point;
    cl.normal = L["hip" + s].normal;
    L[chain_leg] = cl;
    arm_len += 0.5 * ((el - sh).norm() + (wr - el).norm());
    leg_len += 0.5 * ((kn - hp).norm() + (an - kn).norm() + (an.y() - ymin));
  }
  M["arm_length"] = arm_len;
  M["leg_length"] = leg_len;
  M["shoulder_width"] = (L["shoulder.left"].point - L["shoulder.right"].point).norm();
  M["shoulder_height"] = 0.5 * (L["shoulder.left"].point.y() + L["shoulder.right"].point.y()) - ymin;
  M["knee_height"] = 0.5 * (J["knee.left"].y() + J["knee.right"].y()) - ymin;
  {
    // The clear gap between the legs at ankle height.
    const Vec3 al = J["ankle.left"], ar = J["ankle.right"];
    double y = 0.5 * (al.y() + ar.y());
    auto loops = cross_section(mesh, y);
    const Loop2* l = loop_around(loops, Vec2(al.x(), al.z()));
    const Loop2* r = loop_around(loops, Vec2(ar.x(), ar.z()));
    double gap = 0;
    if (l && r && l != r) {
      double lmin = std::numeric_limits<double>::infinity(), rmax = -lmin;
      for (const auto& q : *l) lmin = std::min(lmin, q.x());
      for (const auto& q : *r) rmax = std::max(rmax, q.x());
      gap = std::max(0.0, lmin - rmax);
    }
    M["leg_spread"] = gap;
  }
  out->joints = J;
  return true;
}

}  // namespace drape::runtime
