// What the writers take: named triangle meshes with colours, a JSON object
// for the glTF scene's extras, and optionally the draping as frames.
// Positions are world coordinates (metres, +Y up, the body faces +Z).
#pragma once
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "runtime/body/body.h"

namespace drape::runtime {

struct SceneMesh {
  std::string name;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;  // per vertex; computed (area-weighted) when empty
  std::vector<Eigen::Vector2d> uvs;      // per vertex, may be empty (cloth: the flat pattern, m)
  std::vector<std::array<int, 3>> triangles;
  std::array<double, 3> color{0.8, 0.8, 0.8};    // sRGB, 0..1
  std::vector<std::array<double, 3>> vertex_colors;  // sRGB per vertex, optional (bands)
  double roughness = 0.8;
  double metallic = 0.0;
  bool double_sided = false;  // cloth: true (both sides visible and lit)
  // Animation: frames[k] are the positions at time k / Scene::fps, each the
  // size of `positions`. Empty for a mesh that does not move (the body).
  // `positions` stays the pose shown without animation (the final drape).
  std::vector<std::vector<Eigen::Vector3d>> frames;
};

struct Scene {
  std::vector<SceneMesh> meshes;
  // Written as the glTF scene's `extras` (an object, e.g. {"drape": {...}});
  // null writes nothing.
  nlohmann::json extras;
  // Frames per second of SceneMesh::frames; 0 = no animation.
  double fps = 0;
};

// Area-weighted vertex normals (unit; +Y where a vertex has no area).
std::vector<Eigen::Vector3d> compute_vertex_normals(const std::vector<Eigen::Vector3d>& positions,
                                                    const std::vector<std::array<int, 3>>& triangles);

// Checks sizes, indices and finiteness; on failure says which mesh and what.
bool validate_scene(const Scene& scene, std::string* error);

// sRGB (0..1) to linear and back, as glTF base colours and COLOR_0 are linear.
double srgb_to_linear(double c);
double linear_to_srgb(double c);

// A colour region of a garment in pattern coordinates (the toga praetexta's
// purple band, a sari's border and pallu): nodes with u in [u_min, u_max]
// and v in [v_min, v_max] take `color`.
struct ColorBand {
  double u_min = -1e300, u_max = 1e300;
  double v_min = -1e300, v_max = 1e300;
  std::array<double, 3> color{0.5, 0.1, 0.4};  // sRGB
};

// Per-vertex colours for SceneMesh::vertex_colors: `base` everywhere, then
// each band in order (a later band wins where bands overlap).
std::vector<std::array<double, 3>> band_colors(const std::vector<Eigen::Vector2d>& uvs,
                                               const std::array<double, 3>& base,
                                               const std::vector<ColorBand>& bands);

// The body as a scene mesh named `body`, in the body colour every writer and
// picture uses.
SceneMesh body_scene_mesh(const Body& body);

// The mesh's normals, or computed ones when it has none.
std::vector<Eigen::Vector3d> normals_of(const SceneMesh& mesh);

}  // namespace drape::runtime
