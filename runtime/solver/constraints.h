// Constraint mathematics for the cloth solver, as free functions: each gives
// a constraint's value C(x) and its gradient, and xpbd_delta_lambda() the
// XPBD correction. The solver (cloth_solver.cpp) only gathers particles and
// applies the corrections these return.
//
// XPBD (Macklin, Müller, Chentanez 2016, "XPBD: Position-Based Simulation of
// Compliant Constrained Dynamics", eq. 18 with the damping of eq. 26), used
// with one iteration per substep as in Macklin et al. 2019 ("Small Steps in
// Physics Simulation"): for a constraint C with compliance α (inverse
// stiffness, energy U = C² / (2α)), substep h, inverse masses w_i,
//
//   α̃ = α / h²,  γ = α̃ β̃ / h with β̃ = β h²  (β: damping, seconds)
//   Δλ = (−C − α̃ λ − γ Σ ∇C_i·(x_i − x_i^prev)) / ((1 + γ) Σ w_i |∇C_i|² + α̃)
//   Δx_i = w_i ∇C_i Δλ
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "runtime/solver/lanes.h"

namespace drape::runtime {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

// The XPBD multiplier update above. `sum_w_grad2` is Σ w_i |∇C_i|²,
// `grad_dot_dx` is Σ ∇C_i·(x_i − x_i^prev) (only used when gamma > 0).
inline double xpbd_delta_lambda(double c, double lambda, double sum_w_grad2, double alpha_tilde,
                                double gamma, double grad_dot_dx) {
  const double denom = (1.0 + gamma) * sum_w_grad2 + alpha_tilde;
  if (denom <= 0.0) return 0.0;
  return (-c - alpha_tilde * lambda - gamma * grad_dot_dx) / denom;
}

// ---------------------------------------------------------------------------
// In-plane strain of a triangle, measured in its flat pattern frame (u, v).
//
// With D_m = [uv1 − uv0, uv2 − uv0] (2×2) and D_s = [x1 − x0, x2 − x0] (3×2),
// the deformation gradient is F = D_s D_m⁻¹ = [f_u f_v]: f_u is where the
// pattern's unit u direction (the warp) went, f_v the weft. Both are linear
// in the positions: f_u = Σ_i wu_i x_i, f_v = Σ_i wv_i x_i, with weights
// from D_m⁻¹ that sum to zero. (Müller et al. 2014, "Strain Based Dynamics";
// the anisotropic split follows Wang, O'Brien, Ramamoorthi 2011.)
//
//   warp:  C_u = |f_u| − 1,                ∇_i C_u = wu_i f̂_u
//   weft:  C_v = |f_v| − 1,                ∇_i C_v = wv_i f̂_v
//   shear: C_s = f̂_u · f̂_v  (≈ the shear angle γ for small shear)
//          ∇_i C_s = wu_i (f̂_v − C_s f̂_u)/|f_u| + wv_i (f̂_u − C_s f̂_v)/|f_v|
//
// With areal stiffness k (N/m) the membrane energy is ½ k A C², so the
// compliance is α = 1 / (k A), A the rest area.
struct TriangleRest {
  std::array<double, 3> wu{};
  std::array<double, 3> wv{};
  double area = 0.0;  // m², in the pattern
};

// Precomputes the weights; a degenerate pattern triangle gets area 0 (skip it).
inline TriangleRest triangle_rest(const Vec2& uv0, const Vec2& uv1, const Vec2& uv2) {
  TriangleRest r;
  const Vec2 d1 = uv1 - uv0, d2 = uv2 - uv0;
  const double det = d1.x() * d2.y() - d2.x() * d1.y();
  r.area = 0.5 * std::abs(det);
  if (r.area < 1e-14) {
    r.area = 0.0;
    return r;
  }
  // D_m⁻¹ = [[d2.y, −d2.x], [−d1.y, d1.x]] / det, rows give (x1, x2) weights.
  const double a = d2.y() / det, b = -d2.x() / det;
  const double c = -d1.y() / det, d = d1.x() / det;
  r.wu = {-(a + c), a, c};
  r.wv = {-(b + d), b, d};
  return r;
}

// Value of an axis strain constraint C = |f| − 1 and the unit direction f̂
// (the gradient for vertex i is weight_i f̂).
inline double axis_strain(const Vec3& f, Vec3* f_hat) {
  const double len = f.norm();
  *f_hat = len > 1e-12 ? Vec3(f / len) : Vec3::Zero();
  return len - 1.0;
}

// Value of the shear constraint C_s = f̂_u·f̂_v and the two partial gradients
// ∂C/∂f_u, ∂C/∂f_v (vertex i's gradient is wu_i g_u + wv_i g_v).
inline double shear_strain(const Vec3& fu, const Vec3& fv, Vec3* g_u, Vec3* g_v) {
  const double lu = fu.norm(), lv = fv.norm();
  if (lu < 1e-12 || lv < 1e-12) {
    g_u->setZero();
    g_v->setZero();
    return 0.0;
  }
  const Vec3 hu = fu / lu, hv = fv / lv;
  const double c = hu.dot(hv);
  *g_u = (hv - c * hu) / lu;
  *g_v = (hu - c * hv) / lv;
  return c;
}

// One XPBD pass of a triangle's three strain constraints, warp, weft and
// shear in that order (Gauss–Seidel within the triangle), as one
// correction. All three read the positions only through f_u and f_v, and a
// correction Δx_i = w_i (wu_i U + wv_i V) moves them by
//   Δf_u = S_uu U + S_uv V,  Δf_v = S_uv U + S_vv V,
//   S_ab = Σ_i w_i a_i b_i  (a, b ∈ {wu, wv}),
// so each constraint sees the ones before it without the positions being
// written in between, and the shear's Σ w_i |∇_i C_s|² is
// S_uu |g_u|² + 2 S_uv g_u·g_v + S_vv |g_v|². `f_u_prev`, `f_v_prev` are
// f_u and f_v at the start of the substep (for the damping, β in seconds;
// the compliances α are 1/(k A), h the substep). Returns (U, V): the
// caller adds w_i (wu_i U + wv_i V) to each corner.
//
// Written once for double (Vec3) and for two triangles side by side (Lane2,
// Vec3x2, runtime/solver/lanes.h), which give the same bits.
template <class V>
struct StrainCorrection {
  V u, v;
};
using TriangleStrainCorrection = StrainCorrection<Vec3>;

inline double dot(const Vec3& a, const Vec3& b) { return a.x() * b.x() + a.y() * b.y() + a.z() * b.z(); }
inline Vec3 select(bool m, const Vec3& a, const Vec3& b) { return m ? a : b; }
inline Vec3 zero_like(const Vec3&) { return Vec3::Zero(); }
inline Vec3x2 zero_like(const Vec3x2&) { return {Lane2::all(0.0), Lane2::all(0.0), Lane2::all(0.0)}; }
inline double splat(double a, double) { return a; }
inline Lane2 splat(double a, Lane2) { return Lane2::all(a); }

template <class S, class V>
inline StrainCorrection<V> triangle_strain_pass_t(const S wu[3], const S wv[3], const S w[3], V f_u, V f_v,
                                                  const V& f_u_prev, const V& f_v_prev, S alpha_u, S alpha_v,
                                                  S alpha_s, double h, double beta, double compression = 1.0,
                                                  double jam = 1.0) {
  using std::sqrt;  // beside sqrt(Lane2)
  const S zero = splat(0.0, S{}), one = splat(1.0, S{}), tiny = splat(1e-12, S{});
  const S s_uu = w[0] * wu[0] * wu[0] + w[1] * wu[1] * wu[1] + w[2] * wu[2] * wu[2];
  const S s_uv = w[0] * wu[0] * wv[0] + w[1] * wu[1] * wv[1] + w[2] * wu[2] * wv[2];
  const S s_vv = w[0] * wv[0] * wv[0] + w[1] * wv[1] * wv[1] + w[2] * wv[2] * wv[2];
  const S inv_h2 = splat(1.0 / (h * h), S{});
  const bool damped = beta > 0.0;
  const S damp = splat(damped ? beta / h : 0.0, S{});  // γ = α β / h
  StrainCorrection<V> out{zero_like(f_u), zero_like(f_u)};
  // The XPBD multiplier (xpbd_delta_lambda with λ = 0).
  auto delta_lambda = [&](S c, S sw, S alpha, S gdx) {
    const S gamma = alpha * damp;
    const S denom = (one + gamma) * sw + alpha * inv_h2;
    return select(denom > zero, (zero - c - gamma * gdx) / denom, zero);
  };
  // Warp, then weft: C = |f| − 1 along f̂ (axis_strain); the correction
  // moves f by s_self times itself.
  const S soft = splat(1.0 / std::clamp(compression, 1e-12, 1.0), S{});
  const S jammed_below = splat(1.0 - std::clamp(jam, 0.0, 1.0), S{});
  auto axis = [&](const V& f, const V& f_prev, S s_self, S alpha) {
    const S len = sqrt(dot(f, f));
    const V fh = select(len > tiny, one / len, zero) * f;
    const S gdx = damped ? dot(fh, f - f_prev) : zero;
    // Shorter than its pattern, the cloth gives at `compression` times its
    // stiffness (it buckles finer than the mesh can show) until it is
    // `jam` short, and from there on at its full stiffness.
    const auto jammed = len < jammed_below;
    const S c = select(jammed, len - jammed_below, len - one);
    return V(delta_lambda(c, s_self, select(len < one, select(jammed, alpha, alpha * soft), alpha), gdx) * fh);
  };
  const V du = axis(f_u, f_u_prev, s_uu, alpha_u);
  f_u += s_uu * du;
  f_v += s_uv * du;
  out.u += du;
  const V dv = axis(f_v, f_v_prev, s_vv, alpha_v);
  f_u += s_uv * dv;
  f_v += s_vv * dv;
  out.v += dv;
  // Shear: C = f̂_u·f̂_v (shear_strain), nothing where an axis has collapsed.
  const S lu = sqrt(dot(f_u, f_u)), lv = sqrt(dot(f_v, f_v));
  const auto ok = (lu >= tiny) & (lv >= tiny);
  const S inv_lu = select(ok, one / lu, zero), inv_lv = select(ok, one / lv, zero);
  const V hu = inv_lu * f_u, hv = inv_lv * f_v;
  const S c = dot(hu, hv);
  const V g_u = inv_lu * (hv - c * hu), g_v = inv_lv * (hu - c * hv);
  const S sw = s_uu * dot(g_u, g_u) + splat(2.0, S{}) * s_uv * dot(g_u, g_v) + s_vv * dot(g_v, g_v);
  const S gdx = damped ? dot(g_u, f_u - f_u_prev) + dot(g_v, f_v - f_v_prev) : zero;
  const S dl = delta_lambda(c, sw, alpha_s, gdx);
  out.u += dl * g_u;
  out.v += dl * g_v;
  return out;
}

inline TriangleStrainCorrection triangle_strain_pass(const TriangleRest& r, const double w[3], const Vec3& f_u,
                                                     const Vec3& f_v, const Vec3& f_u_prev, const Vec3& f_v_prev,
                                                     double alpha_u, double alpha_v, double alpha_s, double h,
                                                     double beta, double compression = 1.0, double jam = 1.0) {
  return triangle_strain_pass_t<double, Vec3>(r.wu.data(), r.wv.data(), w, f_u, f_v, f_u_prev, f_v_prev, alpha_u,
                                              alpha_v, alpha_s, h, beta, compression, jam);
}

// ---------------------------------------------------------------------------
// Distance constraint (Müller et al. 2007, "Position Based Dynamics", 3.3),
// used one-sided for strain limiting:
//   C = |x_a − x_b| − L,   ∇_a C = n̂, ∇_b C = −n̂, n̂ = (x_a − x_b)/|x_a − x_b|
inline double edge_length_value(const Vec3& xa, const Vec3& xb, double rest, Vec3* n) {
  const Vec3 d = xa - xb;
  const double len = d.norm();
  *n = len > 1e-12 ? Vec3(d / len) : Vec3::Zero();
  return len - rest;
}

// Long-range attachment (Kim, Chentanez, Müller 2012, "Long Range
// Attachments – A Method to Simulate Inextensible Clothing in Computer
// Games"): a free vertex may be no farther from a pinned node than its rest
// distance in the pattern, times (1 + strain limit). Unilateral, and the pin
// does not move:  C = |x − x_pin| − L ≤ 0,  Δx = −C n̂.
inline bool tether_project(const Vec3& pin, double max_length, Vec3* x) {
  const Vec3 d = *x - pin;
  const double len2 = d.squaredNorm();
  if (len2 <= max_length * max_length) return false;
  *x = pin + d * (max_length / std::sqrt(len2));
  return true;
}

// ---------------------------------------------------------------------------
// Dihedral bending across the edge (a, b) shared by triangles (a, b, c) and
// (b, a, d). θ is the signed angle between the face normals
//   n1 = (b − a) × (c − a),  n2 = (a − b) × (d − b),
//   θ = atan2((n̂1 × n̂2)·ê, n̂1·n̂2),  ê = (b − a)/|b − a|,
// zero when the two faces are flat. Gradients after Bridson, Marino, Fedkiw
// 2003 ("Simulation of Clothing with Folds and Wrinkles", 4.2):
//   ∇_c θ = −|e| n1/|n1|²,  ∇_d θ = −|e| n2/|n2|²,
//   ∇_a θ = −((c − b)·e/|e|) n1/|n1|² − ((d − b)·e/|e|) n2/|n2|²,
//   ∇_b θ = ((c − a)·e/|e|) n1/|n1|² + ((d − a)·e/|e|) n2/|n2|²
// (Σ ∇ = 0; the signs are checked against finite differences in the tests.)
//
// The constraint is C = θ − θ_rest with compliance α = 1 / k_e, and for a
// plate of flexural rigidity B (N·m)
//   k_e = B · kDihedralScale · |e|² / A_e,   A_e = area of the two faces,
// the discrete-shell weighting (Grinspun et al. 2003, "Discrete Shells").
// kDihedralScale is fixed like kIsometricScale below.
constexpr double kDihedralScale = 1.536 / 0.9827;

inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x()};
}

// atan2(y, x) to within 3e-9 rad, for double and for Lane2 alike (libm's
// has no two-lane form). The octant is reduced to z ∈ [0, tan π/8] with one
// division, z = min/max, or (min − max)/(min + max) and π/4 added, and
// atan z is its Taylor series to z¹⁷ (error below z¹⁹/19).
template <class S>
inline S atan2_t(S y, S x) {
  constexpr double kPi = 3.14159265358979323846;
  const S zero = splat(0.0, S{});
  const S ax = lane_abs(x), ay = lane_abs(y);
  const S lo = lane_min(ax, ay), hi = lane_max(ax, ay);
  const auto past_eighth = lo > splat(0.41421356237309504880, S{}) * hi;
  const S num = select(past_eighth, lo - hi, lo), den = select(past_eighth, lo + hi, hi);
  const S z = select(hi > zero, num / select(hi > zero, den, splat(1.0, S{})), zero);
  const S z2 = z * z;
  auto c = [](double v) { return splat(v, S{}); };
  const S poly =
      ((((((((c(1.0 / 17.0) * z2 - c(1.0 / 15.0)) * z2 + c(1.0 / 13.0)) * z2 - c(1.0 / 11.0)) * z2 + c(1.0 / 9.0)) * z2 -
           c(1.0 / 7.0)) * z2 + c(1.0 / 5.0)) * z2 - c(1.0 / 3.0)) * z2 + c(1.0));
  S r = select(past_eighth, c(0.25 * kPi), zero) + z * poly;
  r = select(ay > ax, c(0.5 * kPi) - r, r);
  r = select(x < zero, c(kPi) - r, r);
  return select(y < zero, zero - r, r);
}

// The dihedral angle and its gradients as above, for double and for Lane2
// alike; a degenerate edge or face gives θ = 0 and no gradient.
template <class S, class V>
inline S dihedral_angle_t(const V& a, const V& b, const V& c, const V& d, V grad[4]) {
  using std::sqrt;  // beside sqrt(Lane2)
  const S zero = splat(0.0, S{}), one = splat(1.0, S{});
  const V e = b - a;
  const S le = sqrt(dot(e, e));
  const V n1 = cross(e, c - a);
  const V n2 = cross(a - b, d - b);
  const S n1sq = dot(n1, n1), n2sq = dot(n2, n2);
  const auto ok = (le >= splat(1e-12, S{})) & (n1sq >= splat(1e-24, S{})) & (n2sq >= splat(1e-24, S{}));
  const V eh = select(ok, one / le, zero) * e;
  // atan2((m1 × m2)·ê, m1·m2) for the unit normals m = n/|n|, with both
  // arguments scaled by |n1| |n2| (atan2 does not mind), saving two roots.
  const S theta = select(ok, atan2_t(dot(cross(n1, n2), eh), dot(n1, n2)), zero);
  const V q1 = select(ok, one / n1sq, zero) * n1, q2 = select(ok, one / n2sq, zero) * n2;
  grad[2] = (zero - le) * q1;
  grad[3] = (zero - le) * q2;
  grad[0] = (zero - dot(c - b, eh)) * q1 - dot(d - b, eh) * q2;
  grad[1] = dot(c - a, eh) * q1 + dot(d - a, eh) * q2;
  return theta;
}

inline double dihedral_angle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                             std::array<Vec3, 4>* grad) {
  std::array<Vec3, 4> g;
  const double theta = dihedral_angle_t<double, Vec3>(a, b, c, d, g.data());
  if (grad) *grad = g;
  return theta;
}

// One XPBD pass of the dihedral bending constraint C = θ − θ_rest with
// α̃ = α / h² and no damping (xpbd_delta_lambda with λ = 0), moving the
// four corners p in place; for double and for Lane2 alike.
template <class S, class V>
inline void dihedral_bending_pass(V p[4], const S w[4], S rest_angle, S alpha_tilde) {
  const S zero = splat(0.0, S{});
  V g[4];
  const S c = dihedral_angle_t<S, V>(p[0], p[1], p[2], p[3], g) - rest_angle;
  const S sw = w[0] * dot(g[0], g[0]) + w[1] * dot(g[1], g[1]) + w[2] * dot(g[2], g[2]) + w[3] * dot(g[3], g[3]);
  const S denom = sw + alpha_tilde;
  const S dl = select(denom > zero, (zero - c) / select(denom > zero, denom, splat(1.0, S{})), zero);
  for (int k = 0; k < 4; ++k) p[k] += (w[k] * dl) * g[k];
}

// ---------------------------------------------------------------------------
// Isometric bending (Bergou, Wardetzky, Harmon, Zorin, Grinspun 2006, "A
// Quadratic Bending Model for Inextensible Surfaces"). For the edge
// (x0, x1) with opposite corners x2 (first face) and x3 (second face), the
// discrete mean-curvature vector of its diamond is linear in the positions:
//   C = Σ_i K_i x_i,   K = (c03 + c04, c01 + c02, −c01 − c03, −c02 − c04),
// where c_jk is the cotangent of the rest angle between edges e_j and e_k
// (e0 = x1 − x0, e1 = x2 − x0, e2 = x3 − x0, e3 = x2 − x1, e4 = x3 − x1;
// c01, c02 are angles at x0, c03, c04 at x1). C vanishes for any flat
// diamond (and ΣK = 0). The bending energy is ½ k_e |C|² with
//   k_e = B · 3 / A_e · kIsometricScale,  A_e = area of the two faces,
// B the flexural rigidity (N·m). As a vector constraint with ∇_{x_i} C =
// K_i·I: Δλ = −(C + α̃λ) / (Σ w_i K_i² + α̃), Δx_i = w_i K_i Δλ, α = 1/k_e.
// kIsometricScale is fixed by free bending: a clamped strip of a regular
// grid (the pattern meshes are grids) sagging under its weight deflects as
// beam theory says, w g l⁴ / (8B) (tests/runtime/solver/fabrics_test.cpp).
// Free to choose how its edges fold, the grid bends more cheaply than when
// it is forced onto a cylinder, which therefore stores 1.536 × ½ B A / R²
// across warp or weft (2.948 and 0.9827 are the unscaled cylinder energies
// of the two models), and like every edge-based bending energy on a
// right-triangle grid it is stiffer still on the bias (about 1.55× at 45°).
constexpr double kIsometricScale = 1.536 / 2.948;

struct IsometricStencil {
  std::array<double, 4> k{};
  double area = 0.0;  // rest area of the two faces
};

inline double cotangent(const Vec3& u, const Vec3& v) {
  const double s = u.cross(v).norm();
  return s > 1e-300 ? u.dot(v) / s : 0.0;
}

// The weights from the rest (pattern) positions of the four corners.
inline IsometricStencil isometric_stencil(const Vec3& x0, const Vec3& x1, const Vec3& x2, const Vec3& x3) {
  IsometricStencil s;
  const Vec3 e0 = x1 - x0, e1 = x2 - x0, e2 = x3 - x0, e3 = x2 - x1, e4 = x3 - x1;
  const double c01 = cotangent(e0, e1), c02 = cotangent(e0, e2);
  const double c03 = cotangent(-e0, e3), c04 = cotangent(-e0, e4);
  s.k = {c03 + c04, c01 + c02, -c01 - c03, -c02 - c04};
  s.area = 0.5 * (e0.cross(e1).norm() + e0.cross(e2).norm());
  return s;
}

inline Vec3 isometric_bending_value(const IsometricStencil& s, const Vec3& x0, const Vec3& x1, const Vec3& x2,
                                    const Vec3& x3) {
  return s.k[0] * x0 + s.k[1] * x1 + s.k[2] * x2 + s.k[3] * x3;
}

// ---------------------------------------------------------------------------
// Contact with a thickness (Macklin et al. 2014, "Unified Particle Physics
// for Real-Time Applications", 6): a point p at signed distance d from a
// surface with normal n must keep d ≥ thickness:
//   C = d − thickness ≥ 0,  correction Δp = −C n when C < 0.
// Coulomb friction as a position correction from the tangential motion Δt
// during the substep (ibid. 6.1): if |Δt| < μ_s·(−C), cancel it (static);
// else remove μ_k·(−C) of it (kinetic). Returns the tangential correction.
inline Vec3 friction_correction(const Vec3& tangential_motion, double penetration, double mu) {
  const double t = tangential_motion.norm();
  if (t < 1e-15 || penetration <= 0.0 || mu <= 0.0) return Vec3::Zero();
  const double limit = mu * penetration;
  if (t <= limit) return -tangential_motion;
  return -tangential_motion * (limit / t);
}

// The closest point on triangle (a, b, c) to p, as barycentric weights
// (Ericson 2005, "Real-Time Collision Detection", 5.1.5).
inline Eigen::Vector3d closest_point_barycentric(const Vec3& p, const Vec3& a, const Vec3& b,
                                                 const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

// The closest points of segments (p1, q1) and (p2, q2), as parameters s, t
// ∈ [0, 1] along each (Ericson 2005, "Real-Time Collision Detection",
// 5.1.9).
inline void closest_points_of_segments(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2, double* s,
                                       double* t) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-24;
  if (a <= kEps && e <= kEps) {
    *s = *t = 0.0;
    return;
  }
  if (a <= kEps) {
    *s = 0.0;
    *t = std::clamp(f / e, 0.0, 1.0);
    return;
  }
  const double c = d1.dot(r);
  if (e <= kEps) {
    *t = 0.0;
    *s = std::clamp(-c / a, 0.0, 1.0);
    return;
  }
  const double b = d1.dot(d2), denom = a * e - b * b;
  *s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  *t = (b * *s + f) / e;
  if (*t < 0.0) {
    *t = 0.0;
    *s = std::clamp(-c / a, 0.0, 1.0);
  } else if (*t > 1.0) {
    *t = 1.0;
    *s = std::clamp((b - c) / a, 0.0, 1.0);
  }
}

// Vertex–triangle proximity with a remembered side (the side of the
// triangle's plane the vertex was on at the start of the step, `side` = ±1):
//   C = side · (p − q)·n̂ − thickness ≥ 0,  q = Σ b_i x_i the closest point
// in the plane when p projects inside the triangle. ∇_p C = side·n̂,
// ∇_{x_i} C = −b_i side·n̂ (n̂ treated as constant, as in Bridson et al.
// 2002, "Robust Treatment of Collisions, Contact and Friction for Cloth
// Animation", 7.1). Returns false if p does not project inside the triangle
// (with tolerance `margin` in barycentric units).
inline bool vertex_triangle_value(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                  double side, double thickness, double margin, double* value,
                                  Vec3* normal, Eigen::Vector3d* bary) {
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 < 1e-24) return false;
  const Vec3 nh = n / std::sqrt(n2);
  const double dist = (p - a).dot(nh);
  const Vec3 proj = p - dist * nh;
  // Barycentric of the projection.
  const Vec3 v0 = b - a, v1 = c - a, v2 = proj - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1);
  const double d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  if (den <= 0) return false;
  const double v = (d11 * d20 - d01 * d21) / den;
  const double w = (d00 * d21 - d01 * d20) / den;
  const double u = 1.0 - v - w;
  if (u < -margin || v < -margin || w < -margin) return false;
  *bary = {std::clamp(u, 0.0, 1.0), std::clamp(v, 0.0, 1.0), std::clamp(w, 0.0, 1.0)};
  *bary /= bary->sum();
  *normal = side * nh;
  *value = side * dist - thickness;
  return true;
}

}  // namespace drape::runtime
