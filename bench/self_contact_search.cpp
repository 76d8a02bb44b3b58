// Benchmark: the self-contact candidate search (SelfCollision::build) alone,
// on a cloth as crowded as the toga's at draft quality: a sheet of
// 160 x 33 vertices 4.7 cm apart (5 280 vertices, about the toga's 5 286)
// folded like an accordion into 8 layers 1.4 cm apart (the self-contact
// thickness is 7 mm), crumpled by up to a centimetre so that most of its
// edges are creases, every vertex about to move a few millimetres. It finds
// about as many pairs as the toga's searches do (130 000 vertex–triangle,
// 120 000 edge–edge; the toga's 70 000–130 000 and 85 000–127 000).
//
//   bench_self_contact_search [--layers L] [--builds B] [--threads T]
//
// Prints the time of one search (the median of B, each on a slightly
// different motion), the vertex–triangle and edge–edge pairs it found and
// the patch pairs it left out as smooth. The toga at draft quality searches
// about twice a 25 ms step and spends most of its wall time here
// (docs/solver.md), so this is the number to bring down; a whole toga run
// varies by half between runs on this machine, this by a few per cent.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "runtime/solver/self_collision.h"
#include "runtime/solver/thread_pool.h"

namespace {

using Eigen::Vector3d;

struct Scene {
  std::vector<Vector3d> x;
  std::vector<std::array<int, 3>> triangles;
};

// nu columns folded every `pleat` columns into layers `gap` apart.
Scene accordion(int nu, int nv, int pleat, double edge, double gap) {
  Scene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.002, 0.002);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int layer = i / pleat, along = i % pleat;
      const double u = (layer % 2 == 0 ? along : pleat - along) * edge;
      const double bump = 0.010 * std::sin(1.3 * i + 0.7 * j) * std::cos(0.9 * j - 0.4 * i);
      s.x.emplace_back(u, layer * gap + bump + jitter(rng), j * edge);
    }
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const int a = j * nu + i, b = a + 1, c = a + nu, d = c + 1;
      s.triangles.push_back({a, b, d});
      s.triangles.push_back({a, d, c});
    }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int layers = 8, builds = 40, threads = 0;
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--layers") && k + 1 < argc) {
      layers = std::atoi(argv[++k]);
    } else if (!std::strcmp(argv[k], "--builds") && k + 1 < argc) {
      builds = std::atoi(argv[++k]);
    } else if (!std::strcmp(argv[k], "--threads") && k + 1 < argc) {
      threads = std::atoi(argv[++k]);
    } else {
      std::fprintf(stderr, "usage: bench_self_contact_search [--layers L] [--builds B] [--threads T]\n");
      return 2;
    }
  }
  if (layers < 1 || builds < 1 || threads < 0) {
    std::fprintf(stderr, "bench_self_contact_search: layers and builds must be at least 1, threads at least 0\n");
    return 2;
  }
  const double edge = 0.047, thickness = 0.15 * edge, pad = 2.0 * thickness;
  const int pleat = 20;
  const Scene scene = accordion(pleat * layers, 33, pleat, edge, 0.014);
  drape::runtime::ThreadPool pool(threads);
  drape::runtime::SelfCollision search;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> motion(-0.004, 0.004);
  std::vector<double> ms;
  std::vector<Vector3d> x_end(scene.x.size());
  for (int b = 0; b < builds + 1; ++b) {
    for (size_t i = 0; i < x_end.size(); ++i) x_end[i] = scene.x[i] + Vector3d(motion(rng), motion(rng), motion(rng));
    const auto t0 = std::chrono::steady_clock::now();
    search.build(scene.x, x_end, scene.triangles, pad, thickness, pool);
    const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (b > 0) ms.push_back(t);  // the first also cuts the patches, once
  }
  std::sort(ms.begin(), ms.end());
  // What the last search found, as one number: a change that should not
  // change what the search finds (a faster search) must leave it alone.
  std::uint64_t hash = 1469598103934665603ull;
  auto mix = [&](long long v) { hash = (hash ^ static_cast<std::uint64_t>(v)) * 1099511628211ull; };
  for (const auto& c : search.contacts()) mix(c.vertex), mix(c.triangle), mix(c.side > 0 ? 1 : -1);
  for (const auto& c : search.edge_contacts()) mix(c.edge_a), mix(c.edge_b), mix(static_cast<long long>(std::llround(c.normal.x() * 1e9)));
  std::printf("self-contact search: %zu vertices, %zu triangles, %d layers, %d threads: %.2f ms a search (median of %d; "
              "fastest %.2f), %zu vertex-triangle pairs, %zu edge-edge pairs, %d patches, %d patch pairs left out as smooth; pairs hash %016llx\n",
              scene.x.size(), scene.triangles.size(), layers, pool.size(), ms[ms.size() / 2], builds, ms.front(),
              search.contacts().size(), search.edge_contacts().size(), search.patches(), search.smooth_skips(),
              static_cast<unsigned long long>(hash));
  return 0;
}
