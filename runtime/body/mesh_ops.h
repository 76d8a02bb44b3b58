// Triangle-mesh helpers the body needs: normals, a topology check, plane
// cross-sections and the 2D polygon measures used for girths. Pure functions
// over plain arrays, so the mannequin, the loaders and the tests share them.
#pragma once
#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace drape::runtime {

struct TriMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
};

// Merges vertices that lie at the same place (within `tolerance` metres,
// on a grid of that size): a glTF mesh repeats a vertex wherever its UVs or
// normals change (seams), which leaves the surface open there, so that a
// cross-section falls apart into pieces (a body cut in front and back
// halves at the waist). Triangles that collapse are dropped; vertices no
// triangle uses any more are kept, unreferenced. Returns how many vertices
// were merged into another.
int weld_vertices(TriMesh* mesh, double tolerance = 1e-6);

// Area-weighted vertex normals (unit; zero for unreferenced vertices).
std::vector<Eigen::Vector3d> vertex_normals(const TriMesh& mesh);

// What a closed, consistently oriented 2-manifold needs, counted.
struct MeshTopology {
  int boundary_edges = 0;       // edges with one triangle
  int nonmanifold_edges = 0;    // edges with three or more triangles
  int misoriented_edges = 0;    // interior edges whose two triangles run the same way
  int nonmanifold_vertices = 0; // vertices whose triangle fan is not one disc
  int degenerate_triangles = 0; // repeated vertex indices
  int components = 0;           // edge-connected triangle components
  double signed_volume = 0;     // > 0 when the normals point outwards
  bool closed_manifold() const {
    return boundary_edges == 0 && nonmanifold_edges == 0 && misoriented_edges == 0 &&
           nonmanifold_vertices == 0 && degenerate_triangles == 0;
  }
};
MeshTopology check_topology(const TriMesh& mesh);

// A horizontal cross-section at height y: closed polylines in the (x, z)
// plane. Open chains (from holes in the mesh) are returned closed too.
using Loop2 = std::vector<Eigen::Vector2d>;
std::vector<Loop2> cross_section(const TriMesh& mesh, double y);

double polygon_area(const Loop2& loop);  // absolute
Eigen::Vector2d polygon_centroid(const Loop2& loop);
bool point_in_polygon(const Loop2& loop, const Eigen::Vector2d& p);
Loop2 convex_hull(Loop2 points);
double closed_perimeter(const Loop2& loop);

// The "tape-measure" girth of a loop: the perimeter of its convex hull.
inline double tape_girth(const Loop2& loop) { return closed_perimeter(convex_hull(loop)); }

// The loop around `center` (x, z): the one that contains it, else the one
// whose centroid is nearest; nullptr when there are none.
const Loop2* loop_around(const std::vector<Loop2>& loops, const Eigen::Vector2d& center);

// Closest point on triangle (a, b, c) to p; `region` tells which feature it
// lies on: 0 face, 1..3 the edges ab, bc, ca, 4..6 the vertices a, b, c.
inline Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                          int* region) {
  // Ericson, Real-Time Collision Detection, 5.1.5.
  Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) { *region = 4; return a; }
  Eigen::Vector3d bp = p - b;
  double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) { *region = 5; return b; }
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    *region = 1;
    return a + (d1 / (d1 - d3)) * ab;
  }
  Eigen::Vector3d cp = p - c;
  double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) { *region = 6; return c; }
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    *region = 3;
    return a + (d2 / (d2 - d6)) * ac;
  }
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    *region = 2;
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  double denom = 1.0 / (va + vb + vc);
  *region = 0;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Marching squares on a sampled 2D field (values at nx × nz nodes, row-major
// with x fastest, spacing h from origin (x0, z0)); negative is inside.
std::vector<Loop2> contour_grid(const std::vector<double>& values, int nx, int nz, double x0,
                                double z0, double h);

}  // namespace drape::runtime
