// Two doubles computed side by side, with SSE2 where the machine has it (every
// x86-64 does), and as two plain doubles elsewhere. The solver projects two
// constraints of one colour at once with them: a triangle's strain pass is a
// long chain of roots and divisions, and two chains side by side take
// hardly longer than one. Every operation is the IEEE one on each lane, in
// the same order as the scalar code, so a lane gives the same bits as the
// scalar path (constraints.h writes the mathematics once for both).
#pragma once
#include <cmath>

#include <Eigen/Core>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace drape::runtime {

#if defined(__SSE2__)
struct Lane2 {
  __m128d v;
  static Lane2 of(double a, double b) { return {_mm_set_pd(b, a)}; }
  static Lane2 all(double a) { return {_mm_set1_pd(a)}; }
  double lane(int i) const {
    alignas(16) double out[2];
    _mm_store_pd(out, v);
    return out[i];
  }
};
struct Lane2Mask {
  __m128d m;
};
inline Lane2 operator+(Lane2 a, Lane2 b) { return {_mm_add_pd(a.v, b.v)}; }
inline Lane2 operator-(Lane2 a, Lane2 b) { return {_mm_sub_pd(a.v, b.v)}; }
inline Lane2 operator*(Lane2 a, Lane2 b) { return {_mm_mul_pd(a.v, b.v)}; }
inline Lane2 operator/(Lane2 a, Lane2 b) { return {_mm_div_pd(a.v, b.v)}; }
inline Lane2 operator-(Lane2 a) { return {_mm_xor_pd(a.v, _mm_set1_pd(-0.0))}; }
inline Lane2 sqrt(Lane2 a) { return {_mm_sqrt_pd(a.v)}; }
inline Lane2Mask operator>(Lane2 a, Lane2 b) { return {_mm_cmpgt_pd(a.v, b.v)}; }
inline Lane2Mask operator>=(Lane2 a, Lane2 b) { return {_mm_cmpge_pd(a.v, b.v)}; }
inline Lane2Mask operator<(Lane2 a, Lane2 b) { return {_mm_cmplt_pd(a.v, b.v)}; }
inline Lane2Mask operator&(Lane2Mask a, Lane2Mask b) { return {_mm_and_pd(a.m, b.m)}; }
inline Lane2 lane_abs(Lane2 a) { return {_mm_andnot_pd(_mm_set1_pd(-0.0), a.v)}; }
inline Lane2 lane_min(Lane2 a, Lane2 b) { return {_mm_min_pd(a.v, b.v)}; }
inline Lane2 lane_max(Lane2 a, Lane2 b) { return {_mm_max_pd(a.v, b.v)}; }
// Where the mask is set, a; elsewhere b.
inline Lane2 select(Lane2Mask m, Lane2 a, Lane2 b) { return {_mm_or_pd(_mm_and_pd(m.m, a.v), _mm_andnot_pd(m.m, b.v))}; }
#else
struct Lane2 {
  double v[2];
  static Lane2 of(double a, double b) { return {{a, b}}; }
  static Lane2 all(double a) { return {{a, a}}; }
  double lane(int i) const { return v[i]; }
};
struct Lane2Mask {
  bool m[2];
};
inline Lane2 operator+(Lane2 a, Lane2 b) { return {{a.v[0] + b.v[0], a.v[1] + b.v[1]}}; }
inline Lane2 operator-(Lane2 a, Lane2 b) { return {{a.v[0] - b.v[0], a.v[1] - b.v[1]}}; }
inline Lane2 operator*(Lane2 a, Lane2 b) { return {{a.v[0] * b.v[0], a.v[1] * b.v[1]}}; }
inline Lane2 operator/(Lane2 a, Lane2 b) { return {{a.v[0] / b.v[0], a.v[1] / b.v[1]}}; }
inline Lane2 operator-(Lane2 a) { return {{-a.v[0], -a.v[1]}}; }
inline Lane2 sqrt(Lane2 a) { return {{std::sqrt(a.v[0]), std::sqrt(a.v[1])}}; }
inline Lane2Mask operator>(Lane2 a, Lane2 b) { return {{a.v[0] > b.v[0], a.v[1] > b.v[1]}}; }
inline Lane2Mask operator>=(Lane2 a, Lane2 b) { return {{a.v[0] >= b.v[0], a.v[1] >= b.v[1]}}; }
inline Lane2Mask operator<(Lane2 a, Lane2 b) { return {{a.v[0] < b.v[0], a.v[1] < b.v[1]}}; }
inline Lane2Mask operator&(Lane2Mask a, Lane2Mask b) { return {{a.m[0] && b.m[0], a.m[1] && b.m[1]}}; }
inline Lane2 lane_abs(Lane2 a) { return {{std::abs(a.v[0]), std::abs(a.v[1])}}; }
inline Lane2 lane_min(Lane2 a, Lane2 b) { return {{a.v[0] < b.v[0] ? a.v[0] : b.v[0], a.v[1] < b.v[1] ? a.v[1] : b.v[1]}}; }
inline Lane2 lane_max(Lane2 a, Lane2 b) { return {{a.v[0] > b.v[0] ? a.v[0] : b.v[0], a.v[1] > b.v[1] ? a.v[1] : b.v[1]}}; }
inline Lane2 select(Lane2Mask m, Lane2 a, Lane2 b) { return {{m.m[0] ? a.v[0] : b.v[0], m.m[1] ? a.v[1] : b.v[1]}}; }
#endif

// The scalar counterparts, so that constraint code can be written once for
// double and for Lane2.
inline double select(bool m, double a, double b) { return m ? a : b; }
inline double lane_abs(double a) { return std::abs(a); }
// As _mm_min_pd / _mm_max_pd: the second argument where they compare equal.
inline double lane_min(double a, double b) { return a < b ? a : b; }
inline double lane_max(double a, double b) { return a > b ? a : b; }

// A 3-vector of two lanes: lane 0 one constraint's vector, lane 1 the other's.
struct Vec3x2 {
  Lane2 x, y, z;
  static Vec3x2 of(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return {Lane2::of(a.x(), b.x()), Lane2::of(a.y(), b.y()), Lane2::of(a.z(), b.z())};
  }
  Eigen::Vector3d lane(int i) const { return {x.lane(i), y.lane(i), z.lane(i)}; }
};
inline Vec3x2 operator+(const Vec3x2& a, const Vec3x2& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3x2 operator-(const Vec3x2& a, const Vec3x2& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3x2 operator*(Lane2 s, const Vec3x2& a) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3x2& operator+=(Vec3x2& a, const Vec3x2& b) { return a = a + b; }
inline Lane2 dot(const Vec3x2& a, const Vec3x2& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3x2 cross(const Vec3x2& a, const Vec3x2& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline Vec3x2 select(Lane2Mask m, const Vec3x2& a, const Vec3x2& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

}  // namespace drape::runtime
