#include "runtime/io/scene.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <fmt/format.h>

namespace drape::runtime {

std::vector<Eigen::Vector3d> compute_vertex_normals(const std::vector<Eigen::Vector3d>& positions,
                                                    const std::vector<std::array<int, 3>>& triangles) {
  std::vector<Eigen::Vector3d> n(positions.size(), Eigen::Vector3d::Zero());
  for (const auto& t : triangles) {
    const auto& a = positions[static_cast<size_t>(t[0])];
    const auto& b = positions[static_cast<size_t>(t[1])];
    const auto& c = positions[static_cast<size_t>(t[2])];
    const Eigen::Vector3d face = (b - a).cross(c - a);  // length = twice the area
    for (int k : t) n[static_cast<size_t>(k)] += face;
  }
  for (auto& v : n) {
    const double len = v.norm();
    v = (len > 1e-20 && std::isfinite(len)) ? Eigen::Vector3d(v / len) : Eigen::Vector3d::UnitY();
  }
  return n;
}

std::vector<Eigen::Vector3d> normals_of(const SceneMesh& mesh) {
  if (mesh.normals.size() == mesh.positions.size() && !mesh.normals.empty()) return mesh.normals;
  return compute_vertex_normals(mesh.positions, mesh.triangles);
}

bool validate_scene(const Scene& scene, std::string* error) {
  auto fail = [&](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (!scene.extras.is_null() && !scene.extras.is_object())
    return fail("scene extras must be a JSON object");
  if (scene.fps < 0 || !std::isfinite(scene.fps)) return fail(fmt::format("bad frame rate {}", scene.fps));
  for (const auto& m : scene.meshes) {
    const size_t nv = m.positions.size();
    if (nv == 0 || m.triangles.empty()) return fail(fmt::format("mesh `{}` is empty", m.name));
    if (!m.normals.empty() && m.normals.size() != nv)
      return fail(fmt::format("mesh `{}`: {} normals for {} vertices", m.name, m.normals.size(), nv));
    if (!m.uvs.empty() && m.uvs.size() != nv)
      return fail(fmt::format("mesh `{}`: {} uvs for {} vertices", m.name, m.uvs.size(), nv));
    if (!m.vertex_colors.empty() && m.vertex_colors.size() != nv)
      return fail(fmt::format("mesh `{}`: {} colours for {} vertices", m.name, m.vertex_colors.size(), nv));
    for (const auto& p : m.positions)
      if (!p.allFinite()) return fail(fmt::format("mesh `{}` has a non-finite position", m.name));
    for (const auto& p : m.uvs)
      if (!p.allFinite()) return fail(fmt::format("mesh `{}` has a non-finite uv", m.name));
    for (const auto& p : m.normals)
      if (!p.allFinite()) return fail(fmt::format("mesh `{}` has a non-finite normal", m.name));
    for (const auto& t : m.triangles)
      for (int k : t)
        if (k < 0 || static_cast<size_t>(k) >= nv)
          return fail(fmt::format("mesh `{}`: triangle index {} out of range ({} vertices)", m.name, k, nv));
    for (const auto& f : m.frames) {
      if (f.size() != nv)
        return fail(fmt::format("mesh `{}`: a frame has {} positions for {} vertices", m.name, f.size(), nv));
      for (const auto& p : f)
        if (!p.allFinite()) return fail(fmt::format("mesh `{}`: a frame has a non-finite position", m.name));
    }
    if (!m.frames.empty() && scene.fps <= 0)
      return fail(fmt::format("mesh `{}` has frames but the scene has no frame rate", m.name));
  }
  return true;
}

std::vector<std::array<double, 3>> band_colors(const std::vector<Eigen::Vector2d>& uvs,
                                               const std::array<double, 3>& base,
                                               const std::vector<ColorBand>& bands) {
  std::vector<std::array<double, 3>> out(uvs.size(), base);
  for (size_t i = 0; i < uvs.size(); ++i)
    for (const auto& b : bands)
      if (uvs[i].x() >= b.u_min && uvs[i].x() <= b.u_max && uvs[i].y() >= b.v_min && uvs[i].y() <= b.v_max)
        out[i] = b.color;
  return out;
}

double srgb_to_linear(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double linear_to_srgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

SceneMesh body_scene_mesh(const Body& body) {
  SceneMesh m;
  m.name = "body";
  m.positions = body.vertices();
  m.normals = body.vertex_normals();
  m.triangles = body.triangles();
  m.color = {0.72, 0.70, 0.68};
  m.roughness = 0.6;
  return m;
}

}  // namespace drape::runtime
