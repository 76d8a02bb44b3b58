// The constraint functions against finite differences and continuum values.
#include "runtime/solver/constraints.h"

#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "tests/runtime/solver/scenes.h"

namespace drape::runtime {
namespace {

TEST(Constraints, DihedralGradientMatchesFiniteDifferences) {
  const std::array<Vec3, 4> p0 = {Vec3(0, 0, 0), Vec3(1, 0.1, 0), Vec3(0.4, 0.9, 0.3), Vec3(0.6, -0.8, 0.5)};
  std::array<Vec3, 4> grad;
  const double theta = dihedral_angle(p0[0], p0[1], p0[2], p0[3], &grad);
  EXPECT_GT(std::abs(theta), 0.1);
  const double eps = 1e-6;
  for (int v = 0; v < 4; ++v)
    for (int k = 0; k < 3; ++k) {
      auto p = p0;
      p[static_cast<size_t>(v)][k] += eps;
      const double tp = dihedral_angle(p[0], p[1], p[2], p[3], nullptr);
      p[static_cast<size_t>(v)][k] -= 2 * eps;
      const double tm = dihedral_angle(p[0], p[1], p[2], p[3], nullptr);
      EXPECT_NEAR(grad[static_cast<size_t>(v)][k], (tp - tm) / (2 * eps), 1e-5) << "vertex " << v << " axis " << k;
    }
}

TEST(Constraints, Atan2ForLanesAgreesWithLibm) {
  double worst = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const double a = -3.2 + 6.4 * i / 20000.0;
    for (const double r : {1e-9, 0.37, 1.0, 4.2e6}) {
      const double y = r * std::sin(a), x = r * std::cos(a);
      worst = std::max(worst, std::abs(atan2_t(y, x) - std::atan2(y, x)));
      const Lane2 both = atan2_t(Lane2::of(y, -x), Lane2::of(x, y));
      EXPECT_EQ(both.lane(0), atan2_t(y, x));
      EXPECT_EQ(both.lane(1), atan2_t(-x, y));
    }
  }
  EXPECT_LT(worst, 3e-9);
  EXPECT_EQ(atan2_t(0.0, 1.0), 0.0);
  EXPECT_EQ(atan2_t(0.0, 0.0), 0.0);
  EXPECT_NEAR(atan2_t(1.0, 0.0), 3.14159265358979323846 / 2, 1e-15);
  EXPECT_NEAR(atan2_t(0.0, -1.0), 3.14159265358979323846, 1e-15);
}

// Two bending stencils side by side in lanes move their corners as each
// alone does, bit for bit, with a pinned corner and a degenerate stencil.
TEST(Constraints, DihedralBendingPassInLanesGivesTheScalarBits) {
  Vec3 a[4] = {Vec3(0, 0, 0), Vec3(1, 0.1, 0), Vec3(0.4, 0.9, 0.3), Vec3(0.6, -0.8, 0.5)};
  Vec3 b[4] = {Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, -0.5, 0)};  // a zero-length edge
  const double wa[4] = {100.0, 0.0, 120.0, 90.0}, wb[4] = {100.0, 100.0, 100.0, 100.0};
  Vec3x2 p[4];
  Lane2 w[4];
  for (int k = 0; k < 4; ++k) {
    p[k] = Vec3x2::of(a[k], b[k]);
    w[k] = Lane2::of(wa[k], wb[k]);
  }
  dihedral_bending_pass<Lane2, Vec3x2>(p, w, Lane2::of(0.1, 0.0), Lane2::of(0.5, 0.5));
  const Vec3 a0[4] = {a[0], a[1], a[2], a[3]};
  dihedral_bending_pass<double, Vec3>(a, wa, 0.1, 0.5);
  dihedral_bending_pass<double, Vec3>(b, wb, 0.0, 0.5);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(p[k].lane(0), a[k]);
    EXPECT_EQ(p[k].lane(1), b[k]);
  }
  EXPECT_EQ(a[1], a0[1]);                 // pinned
  EXPECT_GT((a[2] - a0[2]).norm(), 1e-4);  // bent towards its rest angle
  EXPECT_TRUE(b[0].allFinite() && b[2].allFinite());
}

TEST(Constraints, DihedralIsZeroWhenFlat) {
  EXPECT_NEAR(dihedral_angle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 0, 1), Vec3(0.5, 0, -1), nullptr), 0.0, 1e-12);
}

TEST(Constraints, StrainGradientsMatchFiniteDifferences) {
  const TriangleRest r = triangle_rest(Vec2(0, 0), Vec2(0.1, 0.01), Vec2(0.02, 0.09));
  ASSERT_GT(r.area, 0.0);
  const std::array<Vec3, 3> p0 = {Vec3(0, 0, 0), Vec3(0.11, 0.0, 0.02), Vec3(0.01, 0.1, 0.01)};
  auto strains = [&](const std::array<Vec3, 3>& p, Vec3* gu, Vec3* gv, Vec3* fuh, Vec3* fvh) {
    const Vec3 fu = r.wu[0] * p[0] + r.wu[1] * p[1] + r.wu[2] * p[2];
    const Vec3 fv = r.wv[0] * p[0] + r.wv[1] * p[1] + r.wv[2] * p[2];
    Vec3 a, b;
    const double cu = axis_strain(fu, fuh ? fuh : &a);
    const double cv = axis_strain(fv, fvh ? fvh : &b);
    Vec3 g1, g2;
    const double cs = shear_strain(fu, fv, gu ? gu : &g1, gv ? gv : &g2);
    return std::array<double, 3>{cu, cv, cs};
  };
  Vec3 gu, gv, fuh, fvh;
  strains(p0, &gu, &gv, &fuh, &fvh);
  const double eps = 1e-7;
  for (int v = 0; v < 3; ++v)
    for (int k = 0; k < 3; ++k) {
      auto p = p0;
      p[static_cast<size_t>(v)][k] += eps;
      const auto sp = strains(p, nullptr, nullptr, nullptr, nullptr);
      p[static_cast<size_t>(v)][k] -= 2 * eps;
      const auto sm = strains(p, nullptr, nullptr, nullptr, nullptr);
      const double wu = r.wu[static_cast<size_t>(v)], wv = r.wv[static_cast<size_t>(v)];
      EXPECT_NEAR(wu * fuh[k], (sp[0] - sm[0]) / (2 * eps), 1e-5);
      EXPECT_NEAR(wv * fvh[k], (sp[1] - sm[1]) / (2 * eps), 1e-5);
      EXPECT_NEAR(wu * gu[k] + wv * gv[k], (sp[2] - sm[2]) / (2 * eps), 1e-5);
    }
}

TEST(Constraints, StrainIsZeroAtRestAndMeasuresWarpStretch) {
  const TriangleRest r = triangle_rest(Vec2(0, 0), Vec2(0.1, 0), Vec2(0, 0.1));
  // The same triangle in 3D, rotated, with u stretched by 3%.
  const Vec3 eu(0.6, 0.8, 0), ev(0, 0, 1);
  const Vec3 p0 = Vec3(1, 2, 3), p1 = p0 + 0.103 * eu, p2 = p0 + 0.1 * ev;
  Vec3 fh;
  EXPECT_NEAR(axis_strain(r.wu[0] * p0 + r.wu[1] * p1 + r.wu[2] * p2, &fh), 0.03, 1e-12);
  EXPECT_NEAR(axis_strain(r.wv[0] * p0 + r.wv[1] * p1 + r.wv[2] * p2, &fh), 0.0, 1e-12);
}

// The triangle's strain pass in one correction gives what projecting warp,
// weft and shear one after another on the positions gives (Gauss–Seidel
// within the triangle), with damping, and with one corner pinned.
TEST(Constraints, TriangleStrainPassEqualsTheThreeProjectionsInTurn) {
  const TriangleRest r = triangle_rest(Vec2(0, 0), Vec2(0.1, 0.01), Vec2(0.02, 0.09));
  const std::array<Vec3, 3> start = {Vec3(0, 0, 0), Vec3(0.115, 0.0, 0.02), Vec3(0.01, 0.093, 0.03)};
  const std::array<Vec3, 3> prev = {Vec3(0.001, 0, 0), Vec3(0.11, 0.002, 0.02), Vec3(0.012, 0.09, 0.028)};
  const double alpha_u = 1.0 / (2e4 * r.area), alpha_v = 1.0 / (1e4 * r.area), alpha_s = 1.0 / (500.0 * r.area);
  const double h = 1.0 / 600.0;
  for (const double beta : {0.0, 0.002}) {
    for (const double pinned : {1.0, 0.0}) {
      const double w[3] = {1.0 / 0.002 * pinned, 1.0 / 0.003, 1.0 / 0.0025};
      // In turn, on the positions.
      std::array<Vec3, 3> p = start;
      auto f_of = [&](const std::array<double, 3>& wt, const std::array<Vec3, 3>& x) {
        return Vec3(wt[0] * x[0] + wt[1] * x[1] + wt[2] * x[2]);
      };
      auto axis = [&](const std::array<double, 3>& wt, double alpha) {
        Vec3 fh;
        const double c = axis_strain(f_of(wt, p), &fh);
        double sw = 0.0;
        for (int k = 0; k < 3; ++k) sw += w[k] * wt[static_cast<size_t>(k)] * wt[static_cast<size_t>(k)];
        const double gdx = fh.dot(f_of(wt, p) - f_of(wt, prev));
        const double dl = xpbd_delta_lambda(c, 0.0, sw, alpha / (h * h), alpha * beta / h, gdx);
        for (int k = 0; k < 3; ++k) p[static_cast<size_t>(k)] += (w[k] * wt[static_cast<size_t>(k)] * dl) * fh;
      };
      axis(r.wu, alpha_u);
      axis(r.wv, alpha_v);
      Vec3 gu, gv;
      const double c = shear_strain(f_of(r.wu, p), f_of(r.wv, p), &gu, &gv);
      Vec3 grad[3];
      double sw = 0.0, gdx = 0.0;
      for (int k = 0; k < 3; ++k) {
        grad[k] = r.wu[static_cast<size_t>(k)] * gu + r.wv[static_cast<size_t>(k)] * gv;
        sw += w[k] * grad[k].squaredNorm();
        gdx += grad[k].dot(p[static_cast<size_t>(k)] - prev[static_cast<size_t>(k)]);
      }
      const double dl = xpbd_delta_lambda(c, 0.0, sw, alpha_s / (h * h), alpha_s * beta / h, gdx);
      for (int k = 0; k < 3; ++k) p[static_cast<size_t>(k)] += (w[k] * dl) * grad[k];
      // In one correction.
      const TriangleStrainCorrection d = triangle_strain_pass(r, w, f_of(r.wu, start), f_of(r.wv, start), f_of(r.wu, prev),
                                                              f_of(r.wv, prev), alpha_u, alpha_v, alpha_s, h, beta);
      for (int k = 0; k < 3; ++k) {
        const Vec3 q = start[static_cast<size_t>(k)] +
                       w[k] * (r.wu[static_cast<size_t>(k)] * d.u + r.wv[static_cast<size_t>(k)] * d.v);
        EXPECT_LT((q - p[static_cast<size_t>(k)]).norm(), 1e-12) << "corner " << k << " beta " << beta;
        if (pinned == 0.0 && k == 0) {
          EXPECT_EQ(q, start[0]);
        }
      }
      // It corrects something: the triangle is stretched 15% along the warp.
      EXPECT_GT((p[1] - start[1]).norm(), 1e-4);
    }
  }
}

// Shorter than its pattern along the warp, a triangle is corrected as if
// its compliance were 1/compression times larger, until it is `jam` short;
// shorter still, it is corrected at full stiffness towards being `jam`
// short. Stretched, it is corrected as before, whatever the compression.
TEST(Constraints, ATriangleShorterThanItsPatternGivesSoftlyUntilItsYarnsJam) {
  const TriangleRest r = triangle_rest(Vec2(0, 0), Vec2(0.05, 0), Vec2(0, 0.05));
  const double w[3] = {0.0, 1.0 / 0.0005, 1.0 / 0.0005};  // corner 0 held
  const double alpha_u = 1.0 / (2e3 * r.area), h = 1.0 / 240.0;
  double s_uu = 0.0;
  for (int k = 0; k < 3; ++k) s_uu += w[k] * r.wu[static_cast<size_t>(k)] * r.wu[static_cast<size_t>(k)];
  // The warp's correction of f_u (the weft is at rest, and no shear).
  auto warp_correction = [&](double length, double compression, double jam) {
    const Vec3 f_u(length, 0, 0), f_v(0, 1, 0);
    const auto d = triangle_strain_pass(r, w, f_u, f_v, f_u, f_v, alpha_u, 1.0, 1.0, h, 0.0, compression, jam);
    EXPECT_NEAR(d.v.norm(), 0.0, 1e-12);
    return s_uu * d.u.x();
  };
  auto expected = [&](double c, double alpha) { return s_uu * xpbd_delta_lambda(c, 0.0, s_uu, alpha / (h * h), 0.0, 0.0); };
  // Stiff (compression 1): 20 % short is pushed most of the way back.
  EXPECT_NEAR(warp_correction(0.8, 1.0, 1.0), expected(-0.2, alpha_u), 1e-12);
  EXPECT_GT(warp_correction(0.8, 1.0, 1.0), 0.15);
  // Soft: the same 20 % at a hundredth of the stiffness.
  EXPECT_NEAR(warp_correction(0.8, 0.01, 0.5), expected(-0.2, alpha_u / 0.01), 1e-12);
  EXPECT_LT(warp_correction(0.8, 0.01, 0.5), 0.5 * warp_correction(0.8, 1.0, 1.0));
  EXPECT_GT(warp_correction(0.8, 0.01, 0.5), 0.0);
  // Jammed: 60 % short with yarns that jam at 50 % is brought back towards
  // 50 % at full stiffness.
  EXPECT_NEAR(warp_correction(0.4, 0.01, 0.5), expected(-0.1, alpha_u), 1e-12);
  // Stretched: the compression changes nothing.
  EXPECT_EQ(warp_correction(1.1, 0.01, 0.5), warp_correction(1.1, 1.0, 1.0));
}

// Two triangles side by side in lanes give the same bits as each alone,
// a collapsed one (no correction) beside a stretched one included, with
// the membrane as stiff short as long and soft in compression (f_v of the
// first is 8 % short).
TEST(Constraints, TriangleStrainPassInLanesGivesTheScalarBits) {
  const TriangleRest ra = triangle_rest(Vec2(0, 0), Vec2(0.1, 0.01), Vec2(0.02, 0.09));
  const TriangleRest rb = triangle_rest(Vec2(0, 0), Vec2(0.05, 0), Vec2(0, 0.05));
  const double wa[3] = {1.0 / 0.002, 1.0 / 0.003, 0.0}, wb[3] = {400.0, 450.0, 500.0};
  const Vec3 fua(1.1, 0.02, 0.0), fva(0.01, 0.9, 0.2), fub(0.0, 0.0, 0.0), fvb(0.3, 1.2, -0.1);
  const Vec3 pua(1.09, 0.02, 0.0), pva(0.0, 0.91, 0.19), pub(0.01, 0.0, 0.0), pvb(0.3, 1.19, -0.1);
  for (const std::array<double, 2> membrane : {std::array<double, 2>{1.0, 1.0}, std::array<double, 2>{0.01, 0.5}})
    for (const double beta : {0.0, 0.002}) {
      const double compression = membrane[0], jam = membrane[1];
      const auto a =
          triangle_strain_pass(ra, wa, fua, fva, pua, pva, 1e-3, 2e-3, 5e-2, 1.0 / 480.0, beta, compression, jam);
      const auto b =
          triangle_strain_pass(rb, wb, fub, fvb, pub, pvb, 3e-3, 3e-3, 4e-2, 1.0 / 480.0, beta, compression, jam);
      Lane2 wu[3], wv[3], w[3];
      for (int k = 0; k < 3; ++k) {
        wu[k] = Lane2::of(ra.wu[static_cast<size_t>(k)], rb.wu[static_cast<size_t>(k)]);
        wv[k] = Lane2::of(ra.wv[static_cast<size_t>(k)], rb.wv[static_cast<size_t>(k)]);
        w[k] = Lane2::of(wa[k], wb[k]);
      }
      const auto both = triangle_strain_pass_t<Lane2, Vec3x2>(
          wu, wv, w, Vec3x2::of(fua, fub), Vec3x2::of(fva, fvb), Vec3x2::of(pua, pub), Vec3x2::of(pva, pvb),
          Lane2::of(1e-3, 3e-3), Lane2::of(2e-3, 3e-3), Lane2::of(5e-2, 4e-2), 1.0 / 480.0, beta, compression, jam);
      EXPECT_EQ(both.u.lane(0), a.u);
      EXPECT_EQ(both.v.lane(0), a.v);
      EXPECT_EQ(both.u.lane(1), b.u);
      EXPECT_EQ(both.v.lane(1), b.v);
      EXPECT_GT(a.u.norm(), 1e-6);
      EXPECT_TRUE(b.u.allFinite() && b.v.allFinite());
    }
  // The soft membrane is taken: the shortened weft is corrected less.
  const auto stiff = triangle_strain_pass(ra, wa, fua, fva, pua, pva, 1e-3, 2e-3, 5e-2, 1.0 / 480.0, 0.0, 1.0, 1.0);
  const auto soft = triangle_strain_pass(ra, wa, fua, fva, pua, pva, 1e-3, 2e-3, 5e-2, 1.0 / 480.0, 0.0, 0.01, 0.5);
  EXPECT_LT(soft.v.norm(), 0.5 * stiff.v.norm());
}

// Bending a regular sheet onto a cylinder of radius R, against the plate
// energy ½ B A / R² (curvature 1/R across the whole sheet).
// Checked for bending across the warp, the weft and the bias (45°).
class BendingScale : public ::testing::TestWithParam<double> {};

TEST_P(BendingScale, GivesPlateEnergyOnCylinder) {
  const double size = 0.2, radius = 0.5, bending = 1e-5;
  const int n = 21;
  const double angle = GetParam();
  ClothMesh m = test::make_sheet(n, n, size, size, Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ());
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const double u0 = m.rest_uv[i].x(), v0 = m.rest_uv[i].y();
    const double u = std::cos(angle) * u0 + std::sin(angle) * v0, v = -std::sin(angle) * u0 + std::cos(angle) * v0;
    const double phi = u / radius;
    m.positions[i] = Vec3(radius * std::sin(phi), radius * (1 - std::cos(phi)), v);
  }
  // Sum ½ k_e θ² over interior edges, as the solver builds them.
  std::map<std::pair<int, int>, std::vector<int>> opp;
  std::map<std::pair<int, int>, double> area;
  for (const auto& t : m.triangles) {
    const TriangleRest r = triangle_rest(m.rest_uv[static_cast<size_t>(t[0])], m.rest_uv[static_cast<size_t>(t[1])],
                                         m.rest_uv[static_cast<size_t>(t[2])]);
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      opp[key].push_back(t[static_cast<size_t>((k + 2) % 3)]);
      area[key] += r.area;
    }
  }
  double energy = 0.0, energy_dihedral = 0.0, covered = 0.0;
  for (const auto& [key, o] : opp) {
    if (o.size() != 2) continue;
    auto rest = [&](int i) { return Vec3(m.rest_uv[static_cast<size_t>(i)].x(), m.rest_uv[static_cast<size_t>(i)].y(), 0); };
    const IsometricStencil st = isometric_stencil(rest(key.first), rest(key.second), rest(o[0]), rest(o[1]));
    EXPECT_NEAR(st.area, area[key], 1e-12);
    EXPECT_LT(isometric_bending_value(st, rest(key.first), rest(key.second), rest(o[0]), rest(o[1])).norm(), 1e-9);
    const double k_e = bending * 3.0 / st.area * kIsometricScale;
    const Vec3 c = isometric_bending_value(st, m.positions[static_cast<size_t>(key.first)], m.positions[static_cast<size_t>(key.second)],
                                           m.positions[static_cast<size_t>(o[0])], m.positions[static_cast<size_t>(o[1])]);
    energy += 0.5 * k_e * c.squaredNorm();
    const double len = (m.rest_uv[static_cast<size_t>(key.first)] - m.rest_uv[static_cast<size_t>(key.second)]).norm();
    const double th = dihedral_angle(m.positions[static_cast<size_t>(key.first)], m.positions[static_cast<size_t>(key.second)],
                                     m.positions[static_cast<size_t>(o[0])], m.positions[static_cast<size_t>(o[1])], nullptr);
    energy_dihedral += 0.5 * bending * kDihedralScale * len * len / st.area * th * th;
    covered += area[key] / 3.0;  // each triangle is shared by three edges' diamonds
  }
  const double expected = 0.5 * bending * covered / (radius * radius);
  // The scales are set from free bending (the static cantilever test in
  // fabrics_test.cpp matches beam theory), where the grid folds the way it
  // finds cheapest; a prescribed cylinder, which forces every diagonal to
  // bend too, then stores kFreeBendingFactor × the plate energy across warp
  // or weft, and more on the bias.
  for (const double ratio : {energy / expected, energy_dihedral / expected}) {
    if (std::abs(std::sin(2 * angle)) < 1e-6) {
      EXPECT_NEAR(ratio, 1.536, 0.05) << "energy " << energy << " expected " << expected;
    } else {
      EXPECT_GT(ratio, 1.536);
      EXPECT_LT(ratio, 1.6 * 1.536);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Directions, BendingScale, ::testing::Values(0.0, 3.14159265358979 / 2, 3.14159265358979 / 4));

}  // namespace
}  // namespace drape::runtime
