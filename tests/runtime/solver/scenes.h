// Small scenes shared by the solver tests: regular sheets and analytic
// colliders (sphere, box, disc on a stand, cylinder, plane).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "runtime/solver/cloth_solver.h"
#include "runtime/solver/collider.h"

namespace drape::runtime::test {

// A rectangular sheet of nu × nv vertices, size_u × size_v metres in the
// pattern (u along warp, v along weft), placed in the world by
// world = origin + u·axis_u + v·axis_v. Grid cells are split along
// alternating diagonals so the mesh has no preferred shear direction.
inline ClothMesh make_sheet(int nu, int nv, double size_u, double size_v, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v) {
  ClothMesh m;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double u = size_u * i / (nu - 1), v = size_v * j / (nv - 1);
      m.rest_uv.emplace_back(u, v);
      m.positions.push_back(origin + u * axis_u + v * axis_v);
    }
  auto id = [nu](int i, int j) { return j * nu + i; };
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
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

// A horizontal sheet centred over (cx, cz) at height y, u along +x, v along +z.
inline ClothMesh horizontal_sheet(int n, double size, double y, double cx = 0.0, double cz = 0.0) {
  return make_sheet(n, n, size, size, Eigen::Vector3d(cx - size / 2, y, cz - size / 2), Eigen::Vector3d::UnitX(),
                    Eigen::Vector3d::UnitZ());
}

class SphereCollider : public Collider {
 public:
  SphereCollider(Eigen::Vector3d c, double r) : c_(c), r_(r) {}
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* n) const override {
    const Eigen::Vector3d d = p - c_;
    const double len = d.norm();
    *n = len > 1e-12 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitY();
    return len - r_;
  }
  Eigen::Vector3d c_;
  double r_;
};

// An axis-aligned box (lo, hi).
class BoxCollider : public Collider {
 public:
  BoxCollider(Eigen::Vector3d lo, Eigen::Vector3d hi) : lo_(lo), hi_(hi) {}
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* n) const override {
    const Eigen::Vector3d c = 0.5 * (lo_ + hi_), h = 0.5 * (hi_ - lo_);
    const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
    if (q.maxCoeff() > 0.0) {
      const Eigen::Vector3d outside = q.cwiseMax(0.0);
      const double d = outside.norm();
      Eigen::Vector3d dir = outside;
      for (int k = 0; k < 3; ++k)
        if (p[k] < c[k]) dir[k] = -dir[k];
      *n = d > 1e-12 ? Eigen::Vector3d(dir / d) : Eigen::Vector3d::UnitY();
      return d;
    }
    int axis = 0;
    q.maxCoeff(&axis);
    n->setZero();
    (*n)[axis] = p[axis] < c[axis] ? -1.0 : 1.0;
    return q[axis];
  }
  Eigen::Vector3d lo_, hi_;
};

// A cylinder of radius r around an axis through `c` along unit `axis`,
// infinitely long (the tests keep the cloth away from its ends).
class CylinderCollider : public Collider {
 public:
  CylinderCollider(Eigen::Vector3d c, Eigen::Vector3d axis, double r) : c_(c), a_(axis.normalized()), r_(r) {}
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* n) const override {
    Eigen::Vector3d d = p - c_;
    d -= d.dot(a_) * a_;
    const double len = d.norm();
    *n = len > 1e-12 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitY();
    return len - r_;
  }
  Eigen::Vector3d c_, a_;
  double r_;
};

// A plane through `p` with unit normal `n`, solid behind it (an incline).
class PlaneCollider : public Collider {
 public:
  PlaneCollider(Eigen::Vector3d p, Eigen::Vector3d n) : p_(p), n_(n.normalized()) {}
  double distance(const Eigen::Vector3d& q, Eigen::Vector3d* n) const override {
    *n = n_;
    return n_.dot(q - p_);
  }
  Eigen::Vector3d p_, n_;
};

// A flat disc (radius r, top at height `top`, thickness t) on a thin stand:
// the Cusick drape tester's support.
class DiscCollider : public Collider {
 public:
  DiscCollider(double r, double top, double t) : r_(r), top_(top), t_(t) {}
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* n) const override {
    // A rounded-edge cylinder slab: distance to the flat disc shrunk by a
    // small edge radius, minus that radius.
    const double e = 0.5 * t_;
    const double rho = std::hypot(p.x(), p.z());
    const double cy = top_ - e;
    const double dr = std::max(rho - (r_ - e), 0.0);
    const double dy = p.y() - cy;
    Eigen::Vector3d radial = rho > 1e-12 ? Eigen::Vector3d(p.x() / rho, 0, p.z() / rho) : Eigen::Vector3d::UnitX();
    if (dr <= 0.0) {
      *n = Eigen::Vector3d(0, dy >= 0 ? 1.0 : -1.0, 0);
      return std::abs(dy) - e;
    }
    const Eigen::Vector3d d = dr * radial + dy * Eigen::Vector3d::UnitY();
    const double len = d.norm();
    *n = len > 1e-12 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitY();
    return len - e;
  }
  double r_, top_, t_;
};

// A light cotton, the solver tests' usual cloth.
inline ClothMaterial cotton() {
  ClothMaterial m;
  m.density = 0.12;
  m.stretch_warp = 3.0e4;
  m.stretch_weft = 2.0e4;
  m.shear = 1.5e3;
  m.bending = 1.2e-5;
  m.strain_limit = 0.04;
  m.friction = 0.5;
  m.thickness = 0.002;
  return m;
}

inline bool all_finite(const std::vector<Eigen::Vector3d>& v) {
  return std::all_of(v.begin(), v.end(), [](const Eigen::Vector3d& p) { return p.allFinite(); });
}

}  // namespace drape::runtime::test
