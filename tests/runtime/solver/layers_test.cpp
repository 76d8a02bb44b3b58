// Layer safety: stacked and wrapped cloth must never pass through itself.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "runtime/solver/cloth_solver.h"
#include "runtime/solver/constraints.h"
#include "runtime/solver/metrics.h"
#include "runtime/solver/self_collision.h"
#include "runtime/solver/thread_pool.h"
#include "tests/runtime/solver/scenes.h"

namespace drape::runtime {
namespace {

using Eigen::Vector3d;

// Appends `piece` to `all` (indices shifted).
void append(ClothMesh* all, const ClothMesh& piece) {
  const int base = static_cast<int>(all->positions.size());
  all->positions.insert(all->positions.end(), piece.positions.begin(), piece.positions.end());
  all->rest_uv.insert(all->rest_uv.end(), piece.rest_uv.begin(), piece.rest_uv.end());
  for (auto t : piece.triangles) all->triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

// A flat plate whose height the test moves between steps.
class Plate : public Collider {
 public:
  double distance(const Vector3d& p, Vector3d* n) const override {
    *n = -Vector3d::UnitY();
    return y - p.y();
  }
  double y = 1.0;
};

TEST(Layers, FiveLayerStackPressedTogetherStaysInOrder) {
  const int n = 12, layers = 5;
  const double size = 0.3, gap = 0.008;
  ClothMesh mesh;
  for (int k = 0; k < layers; ++k) {
    // Each layer a little shifted and turned, so that vertices do not line up.
    const double a = 0.1 * k;
    const Vector3d eu(std::cos(a), 0, std::sin(a)), ev(-std::sin(a), 0, std::cos(a));
    const Vector3d origin = Vector3d(0, 0.01 + gap * k, 0) - 0.5 * size * (eu + ev) + Vector3d(0.004 * k, 0, 0.003 * k);
    append(&mesh, test::make_sheet(n, n, size, size, origin, eu, ev));
  }
  ASSERT_EQ(count_self_intersections(mesh.positions, mesh.triangles), 0);
  Plate plate;
  plate.y = 0.01 + gap * layers + 0.01;
  ClothSolver s(mesh, test::cotton(), SolverOptions{});
  s.add_collider(&plate);
  // Press the plate down to 2.2 cm above the ground over one second (five
  // layers, each kept a self-contact thickness (4.7 mm here) from the next,
  // and the plate's and the ground's own thickness leave no more room),
  // hold it, then lift it.
  const double low = 0.028;
  const double start = plate.y;
  for (int f = 0; f < 90; ++f) {
    plate.y = std::max(low, start - (start - low) * (f + 1) / 60.0);
    s.step(1.0 / 60);
    ASSERT_TRUE(test::all_finite(s.positions()));
  }
  plate.y = 1.0;
  for (int f = 0; f < 30; ++f) s.step(1.0 / 60);
  EXPECT_EQ(count_self_intersections(s.positions(), mesh.triangles), 0);
  // The layers are still stacked in order at their centres.
  const int per = n * n, centre = (n / 2) * n + n / 2;
  for (int k = 0; k + 1 < layers; ++k)
    EXPECT_LT(s.positions()[static_cast<size_t>(k * per + centre)].y(),
              s.positions()[static_cast<size_t>((k + 1) * per + centre)].y())
        << "layer " << k;
  EXPECT_GT(s.stats().active_self_contacts + s.stats().self_contact_pairs, 0);
}

TEST(Layers, ThreeTurnWrapPulledTightHasNoCrossings) {
  // A strip wound three turns round a horizontal cylinder (axis z), 6 mm
  // between turns; its inner end is held, its outer end pulled along the
  // tangent so the wrap tightens onto the cylinder.
  const double r0 = 0.055, pitch = 0.006, width = 0.06, turns = 3.0;
  const Vector3d centre(0, 0.5, 0);
  test::CylinderCollider cylinder(centre, Vector3d::UnitZ(), 0.05);
  const int nv = 4;
  // Sample the spiral by arc length.
  std::vector<double> phis{0.0}, arcs{0.0};
  const double dphi = 0.002;
  for (double phi = dphi; phi <= turns * 2 * M_PI + 1e-9; phi += dphi) {
    const double r_a = r0 + pitch * (phi - dphi) / (2 * M_PI), r_b = r0 + pitch * phi / (2 * M_PI);
    const Vector3d a(r_a * std::cos(phi - dphi), r_a * std::sin(phi - dphi), 0), b(r_b * std::cos(phi), r_b * std::sin(phi), 0);
    phis.push_back(phi);
    arcs.push_back(arcs.back() + (b - a).norm());
  }
  const double length = arcs.back();
  const int nu = static_cast<int>(length / 0.012) + 1;
  ClothMesh mesh = test::make_sheet(nu, nv, length, width, Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitZ());
  size_t cursor = 0;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const double s_arc = mesh.rest_uv[i].x(), z = mesh.rest_uv[i].y() - width / 2;
    cursor = 0;
    while (cursor + 1 < arcs.size() && arcs[cursor + 1] < s_arc) ++cursor;
    const double phi = phis[cursor];
    const double r = r0 + pitch * phi / (2 * M_PI);
    mesh.positions[i] = centre + Vector3d(r * std::cos(phi), r * std::sin(phi), z);
  }
  ASSERT_EQ(count_self_intersections(mesh.positions, mesh.triangles), 0);
  SolverOptions opt;
  opt.ground = false;
  ClothSolver s(mesh, test::cotton(), opt);
  s.add_collider(&cylinder);
  for (int j = 0; j < nv; ++j) {
    const int inner = j * nu;
    s.attach(inner, mesh.positions[static_cast<size_t>(inner)], mesh.positions[static_cast<size_t>(inner)], 1.0);
  }
  // Pull the outer end 6 cm along its tangent over one second, then hold.
  const double phi_end = phis.back();
  const Vector3d tangent = Vector3d(-std::sin(phi_end), std::cos(phi_end), 0).normalized();
  for (int f = 0; f < 90; ++f) {
    const double t0 = std::min(1.0, f / 60.0), t1 = std::min(1.0, (f + 1) / 60.0);
    for (int j = 0; j < nv; ++j) {
      const int outer = j * nu + nu - 1;
      const Vector3d p = mesh.positions[static_cast<size_t>(outer)];
      s.attach(outer, p + 0.06 * t0 * tangent, p + 0.06 * t1 * tangent, 1.0);
    }
    s.step(1.0 / 60);
    ASSERT_TRUE(test::all_finite(s.positions()));
  }
  EXPECT_EQ(count_self_intersections(s.positions(), mesh.triangles), 0);
  // It did tighten: the mean radius of the strip went down.
  double r_start = 0.0, r_end = 0.0;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    r_start += std::hypot(mesh.positions[i].x() - centre.x(), mesh.positions[i].y() - centre.y());
    r_end += std::hypot(s.positions()[i].x() - centre.x(), s.positions()[i].y() - centre.y());
  }
  EXPECT_LT(r_end, r_start - 0.0005 * static_cast<double>(mesh.positions.size()));
  const PenetrationStats pen = penetration_stats(s.positions(), cylinder, 1e-4);
  EXPECT_EQ(pen.count, 0);
}

// The crossing count counts crossings, not rounding: a flat sheet in a
// tilted plane (as a sheet is first put down beside a body) has none,
// whatever the tilt, and a fold pushed through the sheet still counts.
TEST(CrossingCount, AFlatSheetInATiltedPlaneHasNoneAndAFoldThroughItDoes) {
  for (double tilt : {0.0, 0.05, 0.3, 1.0}) {
    const Vector3d along(std::cos(tilt), 0.0, -std::sin(tilt));
    ClothMesh sheet = test::make_sheet(41, 31, 2.0, 1.5, Vector3d(0.61, 2.5, 0.02), along, -Vector3d::UnitY());
    EXPECT_EQ(count_self_intersections(sheet.positions, sheet.triangles), 0) << "tilt " << tilt;
    // Fold the lower half up over the upper half, rising from the fold and
    // then dipping back through it (d is the distance from the fold line).
    ClothMesh folded = sheet;
    const Vector3d normal = along.cross(-Vector3d::UnitY());
    for (size_t k = 0; k < folded.positions.size(); ++k) {
      const double u = sheet.rest_uv[k].x(), v = sheet.rest_uv[k].y(), d = v - 0.75;
      if (d <= 0) continue;
      const double rise = 0.1 * d * (0.4 - d) / 0.04;  // up to 10 cm, back through it past d = 0.4 m
      folded.positions[k] = Vector3d(0.61, 2.5, 0.02) + u * along + (0.75 - d) * -Vector3d::UnitY() + rise * normal;
    }
    EXPECT_GT(count_self_intersections(folded.positions, folded.triangles), 0) << "tilt " << tilt;
  }
}

// A sheet sagging by a hair (a flat sheet a moment after it is let go, its
// heights differing by far less than a micrometre) has no crossings: all
// its points lie in one plane within rounding, which once read as pairs of
// triangles a centimetre apart passing through each other (76 pairs in the
// 128 x 128 bench's first frame). A triangle piercing another still counts,
// and one lying in the other's plane beside it does not.
TEST(CrossingCount, ASheetSaggingByAHairHasNone) {
  std::mt19937 rng(5);
  for (double sag : {1e-13, 1e-11, 1e-9, 1e-7}) {
    std::uniform_real_distribution<double> hair(-sag, sag);
    ClothMesh sheet = test::make_sheet(65, 65, 1.5, 1.5, Vector3d(-0.75, 0.9, -0.75), Vector3d::UnitX(), Vector3d::UnitZ());
    for (auto& p : sheet.positions) p.y() += hair(rng) - 0.5 * sag * (p.x() * p.x() + p.z() * p.z());
    EXPECT_EQ(count_self_intersections(sheet.positions, sheet.triangles), 0) << "sag " << sag;
  }
  const Vector3d a(0, 0, 0), b(0.01, 0, 0), c(0, 0, 0.01);
  EXPECT_TRUE(triangles_intersect(a, b, c, Vector3d(0.002, -0.005, 0.002), Vector3d(0.003, 0.005, 0.002),
                                  Vector3d(0.02, 0.005, 0.02)));
  EXPECT_FALSE(triangles_intersect(a, b, c, Vector3d(0.002, 0.0001, 0.002), Vector3d(0.003, 0.005, 0.002),
                                   Vector3d(0.02, 0.005, 0.02)));
  EXPECT_FALSE(triangles_intersect(a, b, c, Vector3d(0.011, 1e-15, 0.011), Vector3d(0.02, -1e-15, 0.011),
                                   Vector3d(0.011, 1e-15, 0.02)));
}

}  // namespace
}  // namespace drape::runtime

// The triangles of an nu x nv grid of vertices numbered row by row from
// `first`, appended to `tris`.
static void append_grid_triangles(int nu, int nv, int first, std::vector<std::array<int, 3>>* tris) {
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const int a = first + j * nu + i;
      tris->push_back({a, a + 1, a + nu + 1});
      tris->push_back({a, a + nu + 1, a + nu});
    }
}

// How far vertex p is from the nearest point of triangle tri.
static double vertex_triangle_gap(const std::vector<Eigen::Vector3d>& x, int p, const std::array<int, 3>& tri) {
  const Eigen::Vector3d b = drape::runtime::closest_point_barycentric(x[static_cast<size_t>(p)], x[tri[0]], x[tri[1]], x[tri[2]]);
  return (x[static_cast<size_t>(p)] - (b[0] * x[tri[0]] + b[1] * x[tri[1]] + b[2] * x[tri[2]])).norm();
}

// By brute force, every vertex of one sheet within `thickness` of a
// triangle of the other (the first sheet's vertices are those below
// `first_sheet`), as (vertex, triangle, gap).
static std::vector<std::tuple<int, int, double>> close_pairs_across(const std::vector<Eigen::Vector3d>& x,
                                                                    const std::vector<std::array<int, 3>>& tris,
                                                                    int first_sheet, double thickness) {
  std::vector<std::tuple<int, int, double>> close;
  for (int p = 0; p < static_cast<int>(x.size()); ++p)
    for (int t = 0; t < static_cast<int>(tris.size()); ++t) {
      const auto& tri = tris[static_cast<size_t>(t)];
      if ((p < first_sheet) == (tri[0] < first_sheet)) continue;  // the same sheet
      const double apart = vertex_triangle_gap(x, p, tri);
      if (apart < thickness) close.emplace_back(p, t, apart);
    }
  return close;
}

// The candidate search lists each (vertex, triangle) pair once, however
// the hash's buckets fall (a triangle whose own cells share a bucket is in
// that bucket twice): a crumpled 20 x 20 sheet, one vertex in five about to
// move up to 20 cm (so that its triangles' boxes cover hundreds of cells of
// a small table), tried with twenty different crumplings.
TEST(SelfContactSearch, EachCandidatePairIsListedOnce) {
  const int n = 21;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.03, 0.03), far(-0.2, 0.2);
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector3d> x, x_end;
    std::vector<std::array<int, 3>> tris;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        x.emplace_back(0.02 * i, jitter(rng), 0.02 * j);
        const bool fast = (i * 7 + j * 3 + trial) % 5 == 0;
        x_end.push_back(x.back() + (fast ? Eigen::Vector3d(far(rng), far(rng), far(rng))
                                         : Eigen::Vector3d(0.1 * jitter(rng), 0.1 * jitter(rng), 0.1 * jitter(rng))));
      }
    append_grid_triangles(n, n, 0, &tris);
    drape::runtime::ThreadPool pool(1);
    drape::runtime::SelfCollision search;
    search.build(x, x_end, tris, 0.002, 0.003, pool);
    std::vector<std::pair<int, int>> pairs;
    for (const auto& c : search.contacts()) pairs.emplace_back(c.vertex, c.triangle);
    checked += static_cast<int>(pairs.size());
    std::sort(pairs.begin(), pairs.end());
    EXPECT_EQ(std::adjacent_find(pairs.begin(), pairs.end()), pairs.end()) << "a pair listed twice, trial " << trial;
  }
  EXPECT_GT(checked, 1000);
}

// The search misses no pair of layers closer than the thickness, wherever
// the cells fall and however large a vertex's box is: two crumpled 21 x 21
// sheets 2.5 mm apart (thickness 3 mm), the upper one shifted by a third
// of an edge, one vertex in four about to move up to 30 cm (its query box
// spans many cells and is read shrunk), the rest nearly still (their boxes
// fit the one cell they read). Every vertex of one sheet within the
// thickness of a triangle of the other is paired with it, by brute force.
TEST(SelfContactSearch, FindsEveryPairOfLayersWithinTheThickness) {
  const int n = 21;
  const double edge = 0.02, gap = 0.0025, thickness = 0.003;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> crumple(-0.004, 0.004), far(-0.3, 0.3), still(-1e-4, 1e-4);
  int close_pairs = 0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Eigen::Vector3d> x, x_end;
    std::vector<std::array<int, 3>> tris;
    for (int layer = 0; layer < 2; ++layer)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const double bump = 0.01 * std::sin(0.7 * i + 0.3 * trial) * std::cos(0.5 * j);
          x.emplace_back(edge * i + layer * edge / 3, bump + layer * gap + 0.2 * crumple(rng), edge * j);
          const bool fast = (i * 3 + j * 5 + layer + trial) % 4 == 0;
          x_end.push_back(x.back() + (fast ? Eigen::Vector3d(far(rng), far(rng), far(rng))
                                           : Eigen::Vector3d(still(rng), still(rng), still(rng))));
        }
    for (int layer = 0; layer < 2; ++layer) append_grid_triangles(n, n, layer * n * n, &tris);
    drape::runtime::ThreadPool pool(2);
    drape::runtime::SelfCollision search;
    search.build(x, x_end, tris, 0.002, thickness, pool);
    std::vector<std::pair<int, int>> listed;
    for (const auto& c : search.contacts()) listed.emplace_back(c.vertex, c.triangle);
    std::sort(listed.begin(), listed.end());
    for (const auto& [p, t, apart] : close_pairs_across(x, tris, n * n, thickness)) {
      ++close_pairs;
      EXPECT_TRUE(std::binary_search(listed.begin(), listed.end(), std::make_pair(p, t)))
          << "vertex " << p << " and triangle " << t << " are " << apart * 1000 << " mm apart and not paired, trial "
          << trial;
    }
  }
  EXPECT_GT(close_pairs, 2000);
}

// Smooth cloth is not searched against itself, and a sheet folded back on
// itself still has every pair of its two layers found: a 41 x 21 strip,
// flat for its first half and bent round a hairpin (radius 4 mm) so that
// its second half lies 2.5 mm over the first (thickness 3 mm), nearly still.
// Every vertex within the thickness of a triangle more than two columns
// from it along the strip is paired with it, by brute force.
TEST(SelfContactSearch, SkipsSmoothClothAndFindsBothLayersOfAFold) {
  const int nu = 41, nv = 21;
  const double edge = 0.01, radius = 0.00125, thickness = 0.003;
  std::vector<Eigen::Vector3d> x, x_end;
  std::vector<std::array<int, 3>> tris;
  const double pi = 3.14159265358979323846;
  const double flat = 0.5 * (nu - 1) * edge - 0.5 * pi * radius;  // each leg, so the strip's length is kept
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double s = i * edge;  // along the strip
      Eigen::Vector3d p;
      if (s <= flat) {
        p = {s, 0.0, j * edge};
      } else if (s <= flat + pi * radius) {
        const double a = (s - flat) / radius;
        p = {flat + radius * std::sin(a), radius - radius * std::cos(a), j * edge};
      } else {
        p = {flat - (s - flat - pi * radius), 2.0 * radius, j * edge};
      }
      x.push_back(p);
      x_end.push_back(p + Eigen::Vector3d(1e-5 * std::sin(i + 3.0 * j), 0.0, 0.0));
    }
  append_grid_triangles(nu, nv, 0, &tris);
  drape::runtime::ThreadPool pool(2);
  drape::runtime::SelfCollision search;
  search.build(x, x_end, tris, 0.001, thickness, pool);
  EXPECT_GT(search.smooth_skips(), 0);
  std::vector<std::pair<int, int>> listed;
  for (const auto& c : search.contacts()) listed.emplace_back(c.vertex, c.triangle);
  std::sort(listed.begin(), listed.end());
  auto column = [&](int v) { return v % nu; };
  int close_pairs = 0;
  for (int p = 0; p < static_cast<int>(x.size()); ++p)
    for (int t = 0; t < static_cast<int>(tris.size()); ++t) {
      const auto& tri = tris[static_cast<size_t>(t)];
      // Pairs across the fold: the vertex and the triangle on different legs,
      // more than two columns apart along the strip (not neighbours).
      const int ct = std::min({column(tri[0]), column(tri[1]), column(tri[2])});
      if (std::abs(column(p) - ct) <= 2) continue;
      const double gap = vertex_triangle_gap(x, p, tri);
      if (gap >= thickness) continue;
      ++close_pairs;
      EXPECT_TRUE(std::binary_search(listed.begin(), listed.end(), std::make_pair(p, t)))
          << "vertex " << p << " and triangle " << t << " are " << gap * 1000 << " mm apart and not paired";
    }
  EXPECT_GT(close_pairs, 500);
  // The same strip laid out flat: every patch is smooth with itself and
  // its neighbours, and no pair is searched at all.
  std::vector<Eigen::Vector3d> flat_x;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) flat_x.emplace_back(i * edge, 0.0, j * edge);
  drape::runtime::SelfCollision flat_search;
  flat_search.build(flat_x, flat_x, tris, 0.001, thickness, pool);
  EXPECT_TRUE(flat_search.contacts().empty());
  EXPECT_GE(flat_search.smooth_skips(), flat_search.patches());
}

// A repair pairs the vertices that left their boxes as a new search would:
// two 21 x 21 sheets 3 cm apart (thickness 3 mm, pad 2 mm), searched while
// still, so no pair is listed; then a 4 x 4 block of the upper sheet is
// pressed down to 2 mm over the lower one. Exactly the block has left its
// boxes; after the repair, every vertex of one sheet within the thickness
// of a triangle of the other is paired with it, by brute force (the block
// over the lower sheet's faces, and the lower sheet's vertices under the
// block's flat middle), each pair once.
TEST(SelfContactSearch, ARepairPairsTheVerticesThatLeftTheirBoxes) {
  const int n = 21;
  const double edge = 0.02, thickness = 0.003;
  std::vector<Eigen::Vector3d> x;
  std::vector<std::array<int, 3>> tris;
  for (int layer = 0; layer < 2; ++layer)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) x.emplace_back(edge * i + layer * edge / 3, layer * 0.03, edge * j + layer * edge / 4);
  for (int layer = 0; layer < 2; ++layer) append_grid_triangles(n, n, layer * n * n, &tris);
  drape::runtime::ThreadPool pool(2);
  drape::runtime::SelfCollision search;
  search.build(x, x, tris, 0.002, thickness, pool);
  EXPECT_TRUE(search.contacts().empty());
  std::vector<int> block;
  for (int j = 8; j < 12; ++j)
    for (int i = 8; i < 12; ++i) block.push_back(n * n + j * n + i);
  for (int p : block) x[static_cast<size_t>(p)].y() = 0.002;
  std::vector<int> moved;
  ASSERT_EQ(search.escaped(x, Eigen::Vector3d::Zero(), pool, 64, &moved), 16);
  EXPECT_EQ(moved, block);
  EXPECT_EQ(search.escaped(x, Eigen::Vector3d::Zero(), pool, 10, &moved), 11) << "more than `most`: most + 1";
  search.escaped(x, Eigen::Vector3d::Zero(), pool, 64, &moved);
  ASSERT_TRUE(search.repair(x, Eigen::Vector3d::Zero(), x, moved, tris));
  EXPECT_EQ(search.repairs(), 1);
  std::vector<int> still;
  EXPECT_EQ(search.escaped(x, Eigen::Vector3d::Zero(), pool, 64, &still), 0);
  std::vector<std::pair<int, int>> listed;
  for (const auto& c : search.contacts()) listed.emplace_back(c.vertex, c.triangle);
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(std::adjacent_find(listed.begin(), listed.end()), listed.end()) << "a pair listed twice";
  for (const auto& c : search.contacts()) EXPECT_NE(c.side, 0.0) << "nothing to let go";
  int close_pairs = 0, lower_vertices = 0;
  for (const auto& [p, t, apart] : close_pairs_across(x, tris, n * n, thickness)) {
    ++close_pairs;
    lower_vertices += p < n * n;
    EXPECT_TRUE(std::binary_search(listed.begin(), listed.end(), std::make_pair(p, t)))
        << "vertex " << p << " and triangle " << t << " are " << apart * 1000 << " mm apart and not paired";
  }
  EXPECT_GE(close_pairs, 16);
  EXPECT_GT(lower_vertices, 0);
  // Each pair across the sheets remembers the block on top: an upper
  // vertex above the lower sheet's faces, a lower vertex under the block's.
  for (const auto& c : search.contacts()) {
    const auto& tri = tris[static_cast<size_t>(c.triangle)];
    if ((c.vertex < n * n) == (tri[0] < n * n)) continue;
    const Eigen::Vector3d normal = (x[static_cast<size_t>(tri[1])] - x[static_cast<size_t>(tri[0])])
                                       .cross(x[static_cast<size_t>(tri[2])] - x[static_cast<size_t>(tri[0])]);
    if (std::abs(normal.normalized().y()) < 0.99) continue;  // the block's sloping sides
    EXPECT_GT(c.side * normal.y() * (c.vertex >= n * n ? 1.0 : -1.0), 0.0) << "vertex " << c.vertex << ", triangle " << c.triangle;
  }
}

namespace drape::runtime {
namespace {

using Eigen::Vector3d;

// Two strips crossing like a plus sign, each two vertices wide, with no
// vertex of either over (or under) the other's faces: where they cross,
// only their edges meet. Strip A lies along z, strip B along x at `height`
// above it; the vertices along each strip are 5 cm apart, none within
// 1 cm of the crossing.
struct CrossingStrips {
  ClothMesh mesh;
  int a_vertices = 0;  // A's come first
};
CrossingStrips crossing_strips(double height) {
  CrossingStrips s;
  s.mesh = test::make_sheet(6, 2, 0.25, 0.02, Vector3d(-0.01, 0.0, -0.125), Vector3d::UnitZ(), Vector3d::UnitX());
  s.a_vertices = static_cast<int>(s.mesh.positions.size());
  append(&s.mesh, test::make_sheet(6, 2, 0.25, 0.02, Vector3d(-0.125, height, -0.01), Vector3d::UnitX(),
                                   Vector3d::UnitZ()));
  return s;
}

// The search pairs the edges of the cloth's free boundary with every edge
// they cross within the thickness, where no vertex is near a face: two
// crossing strips 2 mm apart (thickness 3 mm). Every pair of edges, one
// from each strip and one of them on a boundary, whose closest points lie
// inside both and within the thickness is listed, by brute force; with
// edge–edge pairs turned off, none is.
TEST(SelfContactSearch, PairsBoundaryEdgesWithTheEdgesTheyCross) {
  const double thickness = 0.003;
  const CrossingStrips strips = crossing_strips(0.002);
  const auto& x = strips.mesh.positions;
  const auto& tris = strips.mesh.triangles;
  drape::runtime::ThreadPool pool(2);
  drape::runtime::SelfCollision search;
  search.build(x, x, tris, 0.001, thickness, pool);
  // Only the edges meet: no vertex is within the thickness of a face.
  for (int p = 0; p < static_cast<int>(x.size()); ++p)
    for (const auto& tri : tris)
      if ((p < strips.a_vertices) != (tri[0] < strips.a_vertices)) {
        ASSERT_GE(vertex_triangle_gap(x, p, tri), thickness);
      }
  // Boundary edges: those with one triangle.
  std::map<std::pair<int, int>, int> triangles_at;
  for (const auto& tri : tris)
    for (int k = 0; k < 3; ++k) ++triangles_at[std::minmax(tri[static_cast<size_t>(k)], tri[static_cast<size_t>((k + 1) % 3)])];
  const auto& edges = search.edges();
  std::set<std::pair<int, int>> listed;
  for (const auto& c : search.edge_contacts()) listed.insert(std::minmax(c.edge_a, c.edge_b));
  int expected = 0;
  for (int e = 0; e < static_cast<int>(edges.size()); ++e)
    for (int f = 0; f < static_cast<int>(edges.size()); ++f) {
      const auto& ee = edges[static_cast<size_t>(e)];
      const auto& ff = edges[static_cast<size_t>(f)];
      if (!(ee[0] < strips.a_vertices && ff[0] >= strips.a_vertices)) continue;  // one from each strip
      const bool boundary = triangles_at[{ee[0], ee[1]}] == 1 || triangles_at[{ff[0], ff[1]}] == 1;
      double s = 0, t = 0;
      closest_points_of_segments(x[static_cast<size_t>(ee[0])], x[static_cast<size_t>(ee[1])],
                                 x[static_cast<size_t>(ff[0])], x[static_cast<size_t>(ff[1])], &s, &t);
      const Vector3d p = x[static_cast<size_t>(ee[0])] + s * (x[static_cast<size_t>(ee[1])] - x[static_cast<size_t>(ee[0])]);
      const Vector3d q = x[static_cast<size_t>(ff[0])] + t * (x[static_cast<size_t>(ff[1])] - x[static_cast<size_t>(ff[0])]);
      if (s <= 0.0 || s >= 1.0 || t <= 0.0 || t >= 1.0 || (p - q).norm() >= thickness) continue;
      if (!boundary) {
        EXPECT_FALSE(listed.count(std::minmax(e, f))) << "two inner edges paired";
        continue;
      }
      ++expected;
      EXPECT_TRUE(listed.count(std::minmax(e, f))) << "edges " << e << " and " << f << " cross "
                                                   << (p - q).norm() * 1000 << " mm apart and are not paired";
    }
  // Each strip's two sides cross the other's two sides and its diagonal.
  EXPECT_GE(expected, 8);
  // The normal points from edge b's strip to edge a's: up when a is B's.
  for (const auto& c : search.edge_contacts()) {
    const double up = edges[static_cast<size_t>(c.edge_a)][0] >= strips.a_vertices ? 1.0 : -1.0;
    EXPECT_GT(up * c.normal.y(), 0.99);
  }
  drape::runtime::SelfCollision without;
  without.set_edge_edge(false, false);
  without.build(x, x, tris, 0.001, thickness, pool);
  EXPECT_TRUE(without.edge_contacts().empty());
}

// With paths in time (build()'s path_seconds), a vertex has escaped once
// it is more than the pad from where its path puts it, though still inside
// its box: a sheet searched moving 10 cm along x over a second, looked at
// half a second on. On its way (5 cm along) none has escaped; left where
// it started, inside its boxes, all have; without paths in time, none.
TEST(SelfContactSearch, AVertexOffItsPathInTimeHasEscapedThoughInsideItsBox) {
  const ClothMesh sheet = test::make_sheet(5, 5, 0.2, 0.2, Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitZ());
  const auto& x = sheet.positions;
  std::vector<Vector3d> x_end, halfway;
  for (const auto& p : x) {
    x_end.push_back(p + Vector3d(0.1, 0, 0));
    halfway.push_back(p + Vector3d(0.05, 0, 0.001));
  }
  drape::runtime::ThreadPool pool(2);
  std::vector<int> out;
  drape::runtime::SelfCollision timed;
  timed.build(x, x_end, sheet.triangles, 0.002, 0.003, pool, 1.0);
  EXPECT_EQ(timed.escaped(halfway, Vector3d::Zero(), pool, 64, &out, 0.5), 0);
  EXPECT_EQ(timed.escaped(x, Vector3d::Zero(), pool, 64, &out, 0.5), 25);
  EXPECT_EQ(timed.escaped(x, Vector3d::Zero(), pool, 64, &out, 0.0), 0) << "at the start it is on its path";
  drape::runtime::SelfCollision boxes;
  boxes.build(x, x_end, sheet.triangles, 0.002, 0.003, pool);
  EXPECT_EQ(boxes.escaped(x, Vector3d::Zero(), pool, 64, &out, 0.5), 0);
  EXPECT_EQ(boxes.escaped(halfway, Vector3d::Zero(), pool, 64, &out, 0.5), 0);
}

// A repair pairs the edges of the vertices that left their boxes: the two
// crossing strips searched 2 cm apart (no pair), then strip B let down to
// 2 mm over A. Every pair of edges that a search at the new place lists is
// listed by the repair, with its normal pointing up from A to B.
TEST(SelfContactSearch, ARepairPairsTheEdgesOfTheVerticesThatLeftTheirBoxes) {
  const double thickness = 0.003;
  const CrossingStrips apart = crossing_strips(0.02);
  const CrossingStrips close = crossing_strips(0.002);
  const auto& tris = apart.mesh.triangles;
  drape::runtime::ThreadPool pool(2);
  drape::runtime::SelfCollision search;
  search.build(apart.mesh.positions, apart.mesh.positions, tris, 0.001, thickness, pool);
  ASSERT_TRUE(search.edge_contacts().empty());
  const auto& x = close.mesh.positions;
  std::vector<int> moved;
  ASSERT_EQ(search.escaped(x, Eigen::Vector3d::Zero(), pool, 64, &moved), static_cast<int>(x.size()) - apart.a_vertices);
  ASSERT_TRUE(search.repair(x, Eigen::Vector3d::Zero(), x, moved, tris));
  drape::runtime::SelfCollision fresh;
  fresh.build(x, x, tris, 0.001, thickness, pool);
  ASSERT_FALSE(fresh.edge_contacts().empty());
  std::set<std::pair<int, int>> listed;
  for (const auto& c : search.edge_contacts()) {
    EXPECT_TRUE(listed.insert(std::minmax(c.edge_a, c.edge_b)).second) << "a pair listed twice";
    const double up = search.edges()[static_cast<size_t>(c.edge_a)][0] >= apart.a_vertices ? 1.0 : -1.0;
    EXPECT_GT(up * c.normal.y(), 0.99);
  }
  for (const auto& c : fresh.edge_contacts())
    EXPECT_TRUE(listed.count(std::minmax(c.edge_a, c.edge_b)))
        << "edges " << c.edge_a << " and " << c.edge_b << " listed by a search, not by the repair";
}

// Over a sharp crease a sheet's edges can pass through another sheet with
// no vertex near a face: sheet A folded into a roof (a right angle at its
// ridge, one long edge), sheet B flat 2 mm over the ridge (thickness
// 3 mm), no vertex of either within the thickness of the other's faces.
// With creases on, every edge of B that crosses the ridge within the
// thickness is paired with it, the inner ones too; with them off, only
// B's two boundary rows are.
TEST(SelfContactSearch, PairsTheEdgesThatCrossASharpCrease) {
  const double thickness = 0.003, ridge = 0.1, gap = 0.002;
  std::vector<Vector3d> x = {{0, ridge, -0.2},          {0, ridge, 0.2},          {-0.1, ridge - 0.1, -0.2},
                             {-0.1, ridge - 0.1, 0.2}, {0.1, ridge - 0.1, -0.2}, {0.1, ridge - 0.1, 0.2}};
  std::vector<std::array<int, 3>> tris = {{0, 2, 3}, {0, 3, 1}, {0, 1, 5}, {0, 5, 4}};
  const int a_vertices = static_cast<int>(x.size());
  // B: 4 × 3 vertices, x at ±2.5 and ±7.5 cm (none over the ridge), z at
  // −5, 0 and 5 cm.
  const ClothMesh b =
      test::make_sheet(4, 3, 0.15, 0.1, Vector3d(-0.075, ridge + gap, -0.05), Vector3d::UnitX(), Vector3d::UnitZ());
  for (const auto& p : b.positions) x.push_back(p);
  for (const auto& t : b.triangles) tris.push_back({t[0] + a_vertices, t[1] + a_vertices, t[2] + a_vertices});
  for (int p = 0; p < static_cast<int>(x.size()); ++p)
    for (const auto& tri : tris)
      if ((p < a_vertices) != (tri[0] < a_vertices)) {
        ASSERT_GE(vertex_triangle_gap(x, p, tri), thickness);
      }
  drape::runtime::ThreadPool pool(1);
  auto ridge_partners = [&](bool creases) {
    drape::runtime::SelfCollision search;
    search.set_edge_edge(true, creases);
    search.build(x, x, tris, 0.0005, thickness, pool);
    std::set<std::array<int, 2>> crossing;  // B's edges paired with the ridge (0, 1)
    for (const auto& c : search.edge_contacts()) {
      const auto& ea = search.edges()[static_cast<size_t>(c.edge_a)];
      const auto& eb = search.edges()[static_cast<size_t>(c.edge_b)];
      if (ea == std::array<int, 2>{0, 1}) crossing.insert(eb);
      if (eb == std::array<int, 2>{0, 1}) crossing.insert(ea);
    }
    return crossing;
  };
  // B's edges across the ridge: in each of its three rows (z = −5, 0,
  // 5 cm) the edge from x = −2.5 to 2.5 cm, and the diagonals of the two
  // middle cells.
  const std::set<std::array<int, 2>> with = ridge_partners(true), without = ridge_partners(false);
  EXPECT_EQ(with.size(), 5u);
  for (int row : {0, 1, 2}) EXPECT_TRUE(with.count({a_vertices + 4 * row + 1, a_vertices + 4 * row + 2})) << "row " << row;
  EXPECT_EQ(without.size(), 2u);
  for (int row : {0, 2}) EXPECT_TRUE(without.count({a_vertices + 4 * row + 1, a_vertices + 4 * row + 2})) << "row " << row;
}

// A strip dropped across another, where only their edges meet (no vertex
// of either comes over the other's faces), stays on top: strip A is held
// at its four end vertices 20 cm up, strip B falls onto it from 2 cm above
// and hangs over it. With the boundary's edge–edge pairs turned off, the
// same strip falls straight through, which is what the pairs are for.
// With repairs on (SolverOptions::self_contact_repair_most), the same:
// the strip's vertices leave their paths as it drapes, and the repairs
// that list their pairs again keep it on top (a repair that kept a pair
// found where a vertex was beside A's faces pushed it back through A once
// it had gone round A's edge and under them).
TEST(Layers, AStripDroppedAcrossAnotherStaysOnTopWhereOnlyTheirEdgesMeet) {
  for (const auto& [edge_edge, repair_most] : {std::pair{true, 0}, std::pair{false, 0}, std::pair{true, 64}}) {
    CrossingStrips strips = crossing_strips(0.02);
    for (auto& p : strips.mesh.positions) p.y() += 0.2;
    SolverOptions opt;
    opt.edge_edge_at_boundary = opt.edge_edge_at_creases = edge_edge;
    opt.self_contact_repair_most = repair_most;
    ClothSolver s(strips.mesh, test::cotton(), opt);
    // A's ends: the first and last vertex of each of its two rows.
    for (int node : {0, 5, 6, 11})
      s.attach(node, strips.mesh.positions[static_cast<size_t>(node)], strips.mesh.positions[static_cast<size_t>(node)], 1.0);
    for (int f = 0; f < 60; ++f) {
      s.step(1.0 / 60);
      ASSERT_TRUE(test::all_finite(s.positions()));
    }
    // The heights at the crossing: the middle of A's middle quad (vertices
    // 2, 3, 8, 9) and of B's (12 + the same).
    double a_mid = 0.0, b_mid = 0.0;
    for (int k : {2, 3, 8, 9}) {
      a_mid += 0.25 * s.positions()[static_cast<size_t>(k)].y();
      b_mid += 0.25 * s.positions()[static_cast<size_t>(strips.a_vertices + k)].y();
    }
    if (edge_edge) {
      EXPECT_GT(b_mid, a_mid) << "B fell through A";
      EXPECT_EQ(count_self_intersections(s.positions(), strips.mesh.triangles), 0);
      EXPECT_GT(s.stats().edge_edge_pairs, 0);
      // It hangs over A: its ends have fallen well below the crossing.
      EXPECT_LT(s.positions()[static_cast<size_t>(strips.a_vertices)].y(), a_mid - 0.03);
      if (repair_most > 0) EXPECT_GT(s.stats().collision_repairs, 0);
      else EXPECT_EQ(s.stats().collision_repairs, 0);
    } else {
      EXPECT_LT(b_mid, a_mid - 0.05) << "without edge–edge pairs B should have fallen through A";
    }
  }
}

}  // namespace
}  // namespace drape::runtime

namespace drape::runtime {
namespace {

// A push between a held vertex and a triangle held at two corners moves the
// free corner no further than twice the overlap: the closest point lies
// near the held edge (the free corner's barycentric weight 0.01), so
// undoing the 2 mm overlap at once would move that corner 0.2 m. Such a fling (the
// toga's fold flung a vertex 68 m in one substep) set the substeps of the
// steps after it and tangled the cloth where it landed.
TEST(SelfContactProjection, AHeldVertexMovesAFreeCornerNoFurtherThanTwiceTheOverlap) {
  const double thickness = 0.003, height = 0.001;
  // Triangle 0: (0, 1, 2) in the plane y = 0; vertex 3 (of a small
  // triangle of its own, far from the first's edges) over the point of
  // barycentric weights (0.495, 0.495, 0.01), 1 mm above the plane.
  std::vector<Eigen::Vector3d> x{{0, 0, 0}, {0.1, 0, 0}, {0, 0, 0.1}};
  const Eigen::Vector3d over = 0.495 * x[0] + 0.495 * x[1] + 0.01 * x[2];
  x.push_back(over + Eigen::Vector3d(0, height, 0));
  x.push_back(x[3] + Eigen::Vector3d(0.05, 0.03, 0.0));
  x.push_back(x[3] + Eigen::Vector3d(0.0, 0.03, -0.05));
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {3, 4, 5}};
  ThreadPool pool(1);
  SelfCollision pairs;
  pairs.build(x, x, tris, 0.001, thickness, pool);
  bool listed = false;
  for (const auto& c : pairs.contacts()) listed = listed || (c.vertex == 3 && c.triangle == 0);
  ASSERT_TRUE(listed);
  // The vertex and corners 0 and 1 held (a hand's), corner 2 and the rest free.
  const std::vector<double> inv_mass{0.0, 0.0, 1.0, 0.0, 1.0, 1.0};
  std::vector<Eigen::Vector3d> moved = x;
  EXPECT_GT(pairs.project(moved, x, inv_mass, tris, thickness, 0.0, 1.0, pool), 0);
  const Eigen::Vector3d step = moved[2] - x[2];
  const double overlap = thickness - height;
  EXPECT_LT(step.y(), 0.0) << "the free corner is pushed away from the vertex";
  EXPECT_LE(step.norm(), 2.0 * overlap * (1.0 + 1e-9));
  EXPECT_GE(step.norm(), overlap);
  for (int held : {0, 1, 3}) EXPECT_EQ(moved[static_cast<size_t>(held)], x[static_cast<size_t>(held)]);
}

}  // namespace
}  // namespace drape::runtime
