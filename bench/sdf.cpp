// Collision-field benchmark: build time (coarse grid, and every fine brick
// eagerly) and distance-query throughput on the default mannequin and on
// the MakeHuman body (../shared/bodies, skipped when absent).
//   bench_sdf [threads]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "runtime/body/body_library.h"

using drape::BodySpec;
using namespace drape::runtime;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void bench(const char* label, const BodySpec& spec, int threads) {
  auto t0 = std::chrono::steady_clock::now();
  std::string err;
  auto body = make_body(spec, &err);
  if (!body) {
    std::printf("%s: %s\n", label, err.c_str());
    return;
  }
  double build_body = seconds_since(t0);
  SdfOptions lazy;
  lazy.threads = threads;
  t0 = std::chrono::steady_clock::now();
  SparseSdf field(body->mesh(), body->bvh(), lazy);
  double build_lazy = seconds_since(t0);
  SdfOptions eager = lazy;
  eager.lazy = false;
  t0 = std::chrono::steady_clock::now();
  SparseSdf full(body->mesh(), body->bvh(), eager);
  double build_eager = seconds_since(t0);

  // Queries where cloth is: within 2 cm of the surface. Cloth vertices come
  // in spatially coherent order (neighbours in the mesh are neighbours in
  // memory), so time both that and a random order over the whole body.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> off(-0.02, 0.02);
  const auto& v = body->vertices();
  const size_t count = 2000000;
  std::vector<Eigen::Vector3d> coherent(count), random(count);
  for (size_t i = 0; i < count; ++i) {
    Eigen::Vector3d o(off(rng), off(rng), off(rng));
    coherent[i] = v[(i / 4) % v.size()] + o;
    random[i] = v[rng() % v.size()] + o;
  }
  double sum = 0;
  Eigen::Vector3d n;
  // Best of three passes after a warm-up: this machine's neighbours make
  // single passes vary by half.
  auto time_queries = [&](const std::vector<Eigen::Vector3d>& pts) {
    for (const auto& p : pts) sum += full.distance(p, &n);  // warm caches
    double best = std::numeric_limits<double>::infinity();
    for (int pass = 0; pass < 3; ++pass) {
      auto t = std::chrono::steady_clock::now();
      for (const auto& p : pts) sum += full.distance(p, &n);
      best = std::min(best, seconds_since(t) / pts.size() * 1e9);
    }
    return best;
  };
  // What the solver asks: a 129 x 129 cloth wrapped round the torso from
  // the hips to the chest, 0-6 mm off the skin, swept in its own vertex
  // order once per substep.
  std::vector<Eigen::Vector3d> sweep;
  {
    const double y0 = body->landmark("hip.left")->point.y(), y1 = body->landmark("chest.left")->point.y();
    std::vector<Eigen::Vector3d> cloth;
    for (int r = 0; r <= 128; ++r)
      for (int c = 0; c <= 128; ++c) {
        const double a = 2 * M_PI * c / 129.0, y = y0 + (y1 - y0) * r / 128.0;
        const Eigen::Vector3d dir(-std::sin(a), 0, -std::cos(a));
        double t;
        Eigen::Vector3d hit_n;
        const Eigen::Vector3d from = Eigen::Vector3d(0, y, 0) - 1.0 * dir;
        if (!body->ray_cast(from, dir, 2.0, &t, &hit_n)) continue;
        cloth.push_back(from + t * dir - dir * (0.006 * ((r * 7 + c * 3) % 13) / 12.0));
      }
    while (sweep.size() < count) sweep.insert(sweep.end(), cloth.begin(), cloth.end());
  }
  double q_sweep = time_queries(sweep);
  // The same point over and over: the arithmetic alone, every read cached.
  std::vector<Eigen::Vector3d> same(count, coherent[count / 2]);
  double q_same = time_queries(same);
  double q_coherent = time_queries(coherent);
  double q_random = time_queries(random);
  std::printf("%-10s %6zu tris | body %.2f s | field: coarse+lazy %.2f s, all %d bricks %.2f s, %.1f MB | "
              "query %.1f ns cloth sweep, %.1f ns mesh order, %.1f ns random, %.1f ns one point [%g]\n",
              label, body->triangles().size(), build_body, build_lazy, full.stats().bricks, build_eager,
              full.stats().bytes / 1e6, q_sweep, q_coherent, q_random, q_same, sum * 1e-12);
}

}  // namespace

int main(int argc, char** argv) {
  int threads = argc > 1 ? std::atoi(argv[1]) : 0;
  bench("default", BodySpec{"preset", "default", {}}, threads);
  std::string mh = std::string(DRAPE_SOURCE_DIR) + "/../shared/bodies/makehuman_base.obj";
  if (std::filesystem::exists(mh)) bench("makehuman", BodySpec{"file", mh, {}}, threads);
  else std::printf("makehuman: %s not found, skipped\n", mh.c_str());
  return 0;
}
