#include "runtime/body/body_report.h"

#include <cmath>

namespace drape::runtime {
namespace {

// Millimetre precision keeps the output stable and readable.
double round_mm(double v) { return std::round(v * 1e4) / 1e4; }

nlohmann::json vec(const Eigen::Vector3d& v) { return {round_mm(v.x()), round_mm(v.y()), round_mm(v.z())}; }

}  // namespace

nlohmann::json describe_body_json(const Body& body) {
  nlohmann::json j;
  j["description"] = body.describe();
  j["human"] = body.is_human();
  j["warnings"] = body.warnings();
  nlohmann::json m = nlohmann::json::object();
  // As a script writes them: `body.shoulder_width`.
  for (const auto& n : body.measurement_names()) m["body." + n] = round_mm(*body.measurement(n));
  j["measurements"] = m;
  nlohmann::json l = nlohmann::json::object();
  for (const auto& n : body.landmark_names()) {
    Landmark lm = *body.landmark(n);
    nlohmann::json e;
    e["point"] = vec(lm.point);
    e["normal"] = vec(lm.normal);
    switch (lm.kind) {
      case Landmark::Kind::Point: e["kind"] = "point"; break;
      case Landmark::Kind::Ring:
        e["kind"] = "ring";
        e["center"] = vec(lm.ring_center);
        e["radius_x"] = round_mm(lm.ring_radius_x);
        e["radius_z"] = round_mm(lm.ring_radius_z);
        break;
      case Landmark::Kind::Chain: {
        e["kind"] = "chain";
        nlohmann::json c = nlohmann::json::array(), r = nlohmann::json::array();
        for (const auto& p : lm.chain) c.push_back(vec(p));
        for (double v : lm.chain_radius) r.push_back(round_mm(v));
        e["chain"] = c;
        e["radius"] = r;
        break;
      }
    }
    l[n] = e;
  }
  j["landmarks"] = l;
  nlohmann::json js = nlohmann::json::array();
  for (const auto& jt : body.joints()) js.push_back({{"name", jt.name}, {"position", vec(jt.position)}, {"parent", jt.parent}});
  j["joints"] = js;
  j["mesh"] = {{"vertices", body.vertices().size()}, {"triangles", body.triangles().size()}};
  return j;
}

}  // namespace drape::runtime
