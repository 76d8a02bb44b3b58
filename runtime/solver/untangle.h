// Where the cloth has passed through itself, and which way each part goes
// back: a global intersection analysis after Baraff, Witkin and Kass,
// "Untangling cloth" (SIGGRAPH 2003), section 3.
//
// Self-contact keeps every pair of layers on the side it was on when the
// pair was found. Where the cloth has already crossed itself (a flap pushed
// through a fold in one fast substep, say), that side is the wrong one, and
// the pairs hold the crossing for the rest of the run. The crossing itself
// says which side is right. The curve along which two sheets of the cloth
// pass through each other cuts the cloth along the edges that pierce a
// triangle; cut there, a piece of cloth falls into parts. The largest part
// of each piece is where the cloth lies as it should; every other part (a
// patch ringed by a crossing, or a flap between a crossing and the free edge)
// has gone through the layer it crosses and has to come back. So:
//
// - each edge that pierces a triangle, with one end in a stray part and the
//   other in a larger part, gives a *way back* pair: the stray end is pushed
//   to the side of the triangle's plane that the other end is on;
// - the ordinary self-contact pairs between a stray part and the layer it
//   went through (the triangles it crosses and those round them) are left
//   out, since they would hold it where it is.
//
// A part with a held vertex in it (pinned, or driven by a hand) is not
// stray: where it goes is the hands' business. The cloth is cut anew at
// every look, so a part shrinks as its rim comes back, until no edge
// pierces a triangle.
//
// What it cannot undo: a crossing that rings nothing, as where two free
// edges have gone through each other like the blades of scissors (the
// curve runs from one sheet's edge to the other's, and cuts neither sheet
// into parts). In the draped styles most crossings are of that kind.
#pragma once
#include <array>
#include <vector>

#include <Eigen/Core>

namespace drape::runtime {

struct Tangles {
  // Vertex `vertex` should be on side `side` (+1: in front of the normal
  // (b−a)×(c−a)) of triangle `triangle`'s plane, and is not.
  struct WayBack {
    int vertex = 0;
    int triangle = 0;
    double side = 1.0;
  };
  int crossing_pairs = 0;   // triangle pairs passing through each other
  int stray_parts = 0;      // parts of the cloth on the wrong side of a layer
  int stray_vertices = 0;   // vertices in them
  std::vector<WayBack> way_back;
  // Per vertex and per triangle, the stray part (−1: none) each belongs to
  // (a triangle: one of its corners is in it), and the stray part whose
  // layer it is in (the triangles that part crosses, those sharing a corner
  // with them, and their vertices).
  std::vector<int> vertex_part, vertex_layer, triangle_part, triangle_layer;

  bool empty() const { return way_back.empty(); }
  // Whether a self-contact pair of vertex v and triangle t, found now, would
  // hold a stray part on the wrong side of its layer.
  bool holds(int v, int t) const {
    if (empty()) return false;
    const int part = vertex_part[static_cast<size_t>(v)], layer = vertex_layer[static_cast<size_t>(v)];
    return (part >= 0 && triangle_layer[static_cast<size_t>(t)] == part) ||
           (layer >= 0 && triangle_part[static_cast<size_t>(t)] == layer);
  }
  // The same for an edge–edge pair of edges (a, b) and (c, d).
  bool holds_edges(int a, int b, int c, int d) const {
    if (empty()) return false;
    auto meet = [&](int u, int w) {
      const int part = vertex_part[static_cast<size_t>(u)];
      return part >= 0 && vertex_layer[static_cast<size_t>(w)] == part;
    };
    for (int u : {a, b})
      for (int w : {c, d})
        if (meet(u, w) || meet(w, u)) return true;
    return false;
  }
};

// The mesh's edges and pieces, kept from one look to the next.
class TangleFinder {
 public:
  TangleFinder(const std::vector<std::array<int, 3>>& triangles, int num_vertices);
  // `inv_mass`: a part with a held vertex (0) is not stray (its hands take it).
  Tangles find(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& inv_mass = {}) const;

 private:
  std::vector<std::array<int, 3>> triangles_;
  std::vector<std::array<int, 2>> edges_;             // lower vertex, higher
  std::vector<std::array<int, 3>> triangle_edges_;    // edge k of triangle t joins corners k and k+1
  std::vector<int> piece_;                            // connected piece of each vertex
  int num_vertices_ = 0;
};

}  // namespace drape::runtime
