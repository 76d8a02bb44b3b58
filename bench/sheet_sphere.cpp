// Benchmark: a 1.5 m square sheet of N×N cells ((N+1)² vertices), the two corners of one
// edge pinned, starting flat 0.5 m above the top of a 0.4 m sphere at the
// origin, self-collision on, 1 s of simulated time at 60 steps per second.
//
//   bench_sheet_sphere [N ...] [--threads T] [--seconds S] [--no-self]
//                      [--no-edge-edge] [--no-creases]
//                      [--max-disp METRES] [--min-substeps K]
//
// Self-collision is the solver's default: vertex–triangle pairs, and edge–edge
// pairs at the free boundary and at sharp creases. --no-creases keeps the
// edge–edge pairs at the boundary only; --no-edge-edge leaves them all out.
//
// Prints wall time, process CPU time (all threads), substeps, vertex-substeps per second and where the
// cloth ended (self-intersections, strain), one line per N; `pairs` and `ee` are the
// vertex–triangle and edge–edge candidate pairs of the last step.
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "runtime/solver/cloth_solver.h"
#include "runtime/solver/metrics.h"

namespace {

using drape::runtime::ClothMaterial;
using drape::runtime::ClothMesh;
using drape::runtime::ClothSolver;
using drape::runtime::Collider;
using drape::runtime::SolverOptions;
using Eigen::Vector3d;

class Sphere : public Collider {
 public:
  explicit Sphere(double r) : r_(r) {}
  double distance(const Vector3d& p, Vector3d* n) const override {
    const double len = p.norm();
    *n = len > 1e-12 ? Vector3d(p / len) : Vector3d::UnitY();
    return len - r_;
  }

 private:
  double r_;
};

// n cells across: (n + 1)² vertices (128 gives 16 641).
ClothMesh sheet(int cells, double size, double y) {
  const int n = cells + 1;
  ClothMesh m;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = size * i / (n - 1), v = size * j / (n - 1);
      m.rest_uv.emplace_back(u, v);
      m.positions.emplace_back(u - size / 2, y, v - size / 2);
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      if ((i + j) % 2 == 0) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  int threads = 0;
  double seconds = 1.0;
  bool self = true, edge_edge = true, creases = true;
  double max_disp = 0.0;
  int min_substeps = 4;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--max-disp") && i + 1 < argc) {
      max_disp = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--min-substeps") && i + 1 < argc) {
      min_substeps = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--no-edge-edge")) {
      edge_edge = false;
    } else if (!std::strcmp(argv[i], "--no-creases")) {
      creases = false;
    } else if (!std::strcmp(argv[i], "--no-self")) {
      self = false;
    } else {
      sizes.push_back(std::atoi(argv[i]));
    }
  }
  if (sizes.empty()) sizes = {32, 64, 128};

  // Plain-weave cotton (stdlib/materials.drape: cotton_plain).
  ClothMaterial mat;
  mat.density = 0.12;
  mat.stretch_warp = 3.0e4;
  mat.stretch_weft = 2.0e4;
  mat.shear = 1.5e3;
  mat.bending = 1.2e-5;
  mat.strain_limit = 0.04;
  mat.friction = 0.5;
  mat.thickness = 0.001;

  const double radius = 0.4, size = 1.5, fps = 60.0;
  std::printf("%6s %8s %8s %8s %10s %14s %9s %8s %6s %8s %9s\n", "N", "verts", "wall_s", "cpu_s", "substeps",
              "vtx-substep/s", "builds", "pairs", "ee", "isect", "strain");
  for (int n : sizes) {
    Sphere sphere(radius);
    ClothMesh mesh = sheet(n, size, radius + 0.5);
    SolverOptions opt;
    opt.threads = threads;
    opt.self_collision = self;
    opt.edge_edge_at_boundary = edge_edge;
    opt.edge_edge_at_creases = edge_edge && creases;
    opt.max_substep_displacement = max_disp;
    opt.min_substeps = min_substeps;
    opt.ground_height = -radius;  // a floor under the sphere
    ClothSolver solver(mesh, mat, opt);
    solver.add_collider(&sphere);
    const int c0 = 0, c1 = n;
    solver.attach(c0, mesh.positions[c0], mesh.positions[c0], 1.0);
    solver.attach(c1, mesh.positions[c1], mesh.positions[c1], 1.0);
    const int frames = static_cast<int>(std::lround(seconds * fps));
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0_cpu = std::clock();
    // BENCH_TRACE=1: the crossings, searches and pairs after every frame
    // (counting the crossings is slow: the times are then not the bench's).
    const bool trace = std::getenv("BENCH_TRACE") != nullptr;
    for (int f = 0; f < frames; ++f) {
      solver.step(1.0 / fps);
      if (trace)
        std::fprintf(stderr, "frame %d isect %d builds %lld pairs %d substeps %d strain %.3f\n", f,
                     drape::runtime::count_self_intersections(solver.positions(), mesh.triangles),
                     solver.stats().collision_builds, solver.stats().self_contact_pairs,
                     solver.stats().last_substeps, solver.stats().max_strain_before_limit);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0_cpu) / CLOCKS_PER_SEC;
    const auto& st = solver.stats();
    const int isect = drape::runtime::count_self_intersections(solver.positions(), mesh.triangles);
    const auto strain = drape::runtime::edge_strain_stats(mesh.rest_uv, solver.positions(), mesh.triangles);
    std::printf("%6d %8zu %8.3f %8.3f %10lld %14.3e %9lld %8d %6d %8d %9.4f\n", n, mesh.positions.size(), wall, cpu,
                st.substeps, static_cast<double>(st.substeps) * static_cast<double>(mesh.positions.size()) / wall,
                st.collision_builds, st.self_contact_pairs, st.edge_edge_pairs, isect, strain.max);
    const auto& t = st.seconds;
    std::printf("       where the time goes (s): predict %.2f, stretch %.2f, bending %.2f, tethers %.2f, strain limit %.2f, "
                "contact %.2f, self-contact %.2f, self-contact search %.2f\n",
                t.predict, t.stretch, t.bending, t.tethers, t.strain_limit, t.contact, t.self_contact, t.self_search);
    std::fflush(stdout);
  }
  return 0;
}
