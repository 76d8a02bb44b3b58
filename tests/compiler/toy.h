// A toy body and a toy pattern for compiler tests: simple shapes with known
// answers, so the compiler is tested without the runtime.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "compiler/body_info.h"
#include "compiler/pattern_info.h"

namespace drape::testing {

// Distance from p to the segment a-b.
inline double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b, Vec3* closest) {
  Vec3 ab = b - a;
  double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  *closest = a + t * ab;
  return (p - *closest).norm();
}

// A stick figure of capsules: torso, arms (A-pose), legs apart.
class ToyBody final : public BodyInfo {
 public:
  struct Capsule {
    Vec3 a, b;
    double r;
  };
  ToyBody() {
    caps_ = {
        {{0, 0.95, 0}, {0, 1.40, 0}, 0.15},          // torso
        {{0.18, 1.42, 0}, {0.40, 1.05, 0}, 0.045},   // left arm (wearer's left = +x)
        {{-0.18, 1.42, 0}, {-0.40, 1.05, 0}, 0.045}, // right arm
        {{0.09, 0.95, 0}, {0.12, 0.05, 0}, 0.06},    // left leg
        {{-0.09, 0.95, 0}, {-0.12, 0.05, 0}, 0.06},  // right leg
        {{0, 1.40, 0}, {0, 1.62, 0}, 0.09},          // neck and head
        {{-0.18, 1.42, 0}, {0.18, 1.42, 0}, 0.06},   // shoulders
    };
    auto point = [&](const std::string& n, Vec3 p, Vec3 nrm) {
      Landmark l;
      l.point = p;
      l.normal = nrm.normalized();
      lm_[n] = l;
    };
    point("shoulder.left", {0.18, 1.48, 0}, {0, 1, 0});
    point("shoulder.right", {-0.18, 1.48, 0}, {0, 1, 0});
    point("chest.left", {0.07, 1.30, 0.15}, {0, 0, 1});
    point("chest.right", {-0.07, 1.30, 0.15}, {0, 0, 1});
    point("waist.front", {0, 1.0, 0.15}, {0, 0, 1});
    point("waist.back", {0, 1.0, -0.15}, {0, 0, -1});
    point("waist.left", {0.15, 1.0, 0}, {1, 0, 0});
    point("waist.right", {-0.15, 1.0, 0}, {-1, 0, 0});
    point("hip.right", {-0.15, 0.92, 0}, {-1, 0, 0});
    point("hip.left", {0.15, 0.92, 0}, {1, 0, 0});
    point("back.upper", {0, 1.30, -0.15}, {0, 0, -1});
    point("knee.left", {0.11, 0.5, 0.06}, {0, 0, 1});
    point("crotch", {0, 0.86, 0}, {0, -1, 0});
    Landmark waist;
    waist.kind = Landmark::Kind::Ring;
    waist.point = {0, 1.0, 0.15};
    waist.ring_center = {0, 1.0, 0};
    waist.ring_radius_x = 0.15;
    waist.ring_radius_z = 0.15;
    lm_["waist"] = waist;
    Landmark arm;
    arm.kind = Landmark::Kind::Chain;
    arm.chain = {{0.18, 1.42, 0}, {0.29, 1.235, 0}, {0.40, 1.05, 0}};
    arm.chain_radius = {0.045, 0.045, 0.045};
    lm_["left_arm"] = arm;
  }
  // Stands with its feet `back` behind its hips (legs slanting back from
  // the hip joints, as a body scanned mid-stride or leaning forward does).
  void set_feet_back(double back) {
    for (int leg : {3, 4}) caps_[static_cast<size_t>(leg)].b.z() = -back;
  }
  std::optional<Landmark> landmark(std::string_view name) const override {
    auto it = lm_.find(std::string(name));
    if (it == lm_.end()) return std::nullopt;
    return it->second;
  }
  std::vector<std::string> landmark_names() const override {
    std::vector<std::string> n;
    for (const auto& [k, v] : lm_) n.push_back(k);
    return n;
  }
  std::optional<double> measurement(std::string_view name) const override {
    static const std::map<std::string, double, std::less<>> m = {
        {"height", 1.71}, {"shoulder_width", 0.36}, {"chest_depth", 0.30}, {"waist_girth", 0.94}};
    auto it = m.find(name);
    if (it == m.end()) return std::nullopt;
    return it->second;
  }
  std::vector<std::string> measurement_names() const override { return {"chest_depth", "height", "shoulder_width", "waist_girth"}; }
  double signed_distance(const Vec3& p, Vec3* normal) const override {
    double best = 1e300;
    Vec3 bn = Vec3::UnitY();
    for (const auto& c : caps_) {
      Vec3 q;
      double d = segment_distance(p, c.a, c.b, &q) - c.r;
      if (d < best) {
        best = d;
        Vec3 dir = p - q;
        bn = dir.norm() > 1e-12 ? Vec3(dir.normalized()) : Vec3::UnitY();
      }
    }
    if (normal) *normal = bn;
    return best;
  }

 private:
  std::vector<Capsule> caps_;
  std::map<std::string, Landmark> lm_;
};

// A grid pattern W x H with nodes every `step`, named like the runtime's rectangle.
class ToyPattern final : public PatternInfo {
 public:
  ToyPattern(double w, double h, double step) {
    nu_ = static_cast<int>(std::lround(w / step)) + 1;
    nv_ = static_cast<int>(std::lround(h / step)) + 1;
    for (int j = 0; j < nv_; ++j)
      for (int i = 0; i < nu_; ++i) uv_.emplace_back(w * i / (nu_ - 1), h * j / (nv_ - 1));
    for (int j = 0; j + 1 < nv_; ++j)
      for (int i = 0; i + 1 < nu_; ++i) {
        int a = j * nu_ + i, b = a + 1, c = a + nu_, d = c + 1;
        tris_.push_back({a, b, d});
        tris_.push_back({a, d, c});
      }
    auto add = [&](const std::string& n, auto pred) {
      std::vector<int> nodes;
      for (int k = 0; k < static_cast<int>(uv_.size()); ++k)
        if (pred(k % nu_, k / nu_)) nodes.push_back(k);
      parts_[n] = nodes;
    };
    add("all", [](int, int) { return true; });
    add("edge.top", [](int, int j) { return j == 0; });
    add("edge.bottom", [&](int, int j) { return j == nv_ - 1; });
    add("edge.left", [](int i, int) { return i == 0; });
    add("edge.right", [&](int i, int) { return i == nu_ - 1; });
    add("end.left", [](int i, int) { return i == 0; });
    add("end.right", [&](int i, int) { return i == nu_ - 1; });
    add("corner.top_left", [](int i, int j) { return i == 0 && j == 0; });
    add("corner.top_right", [&](int i, int j) { return i == nu_ - 1 && j == 0; });
    add("corner.bottom_left", [&](int i, int j) { return i == 0 && j == nv_ - 1; });
    add("corner.bottom_right", [&](int i, int j) { return i == nu_ - 1 && j == nv_ - 1; });
    add("middle", [&](int i, int j) { return i == nu_ / 2 && j == nv_ / 2; });
    add("line_c", [&](int i, int) { return i == nu_ / 4; });
  }
  size_t node_count() const override { return uv_.size(); }
  Vec2 node_uv(size_t n) const override { return uv_[n]; }
  const std::vector<std::array<int, 3>>& triangles() const override { return tris_; }
  std::optional<std::vector<int>> part(std::string_view name) const override {
    auto it = parts_.find(std::string(name));
    if (it == parts_.end()) return std::nullopt;
    return it->second;
  }
  std::vector<std::string> part_names() const override {
    std::vector<std::string> n;
    for (const auto& [k, v] : parts_) n.push_back(k);
    return n;
  }
  int nu() const { return nu_; }

 private:
  int nu_, nv_;
  std::vector<Vec2> uv_;
  std::vector<std::array<int, 3>> tris_;
  std::map<std::string, std::vector<int>> parts_;
};

class ToyBodies final : public BodySource {
 public:
  const BodyInfo* get(const BodySpec& spec, std::string* error) override {
    if (spec.kind == "file") {
      *error = "cannot read `" + spec.name + "`";
      return nullptr;
    }
    return &body_;
  }
  ToyBody body_;
};

// Rectangles only; `resolution` sets the grid step (default 10 cm to keep tests small).
class ToyPatterns final : public PatternSource {
 public:
  std::unique_ptr<PatternInfo> make(const PatternSpec& spec, std::string* error) override {
    double step = spec.args.count("resolution") ? spec.args.at("resolution") : 0.1;
    if (spec.constructor == "rectangle")
      return std::make_unique<ToyPattern>(spec.args.at("width"), spec.args.at("height"), step);
    if (spec.constructor == "toga_pattern") return std::make_unique<ToyPattern>(3.0, 1.5, step);
    *error = "unknown pattern";
    return nullptr;
  }
};

}  // namespace drape::testing
