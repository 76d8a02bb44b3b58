// Cloth self-collision: vertex–triangle and edge–edge proximity with a
// thickness and a remembered side. Candidate pairs are found when the solver
// asks (when a vertex has left the box the last search gave it) from swept
// boxes, patch by patch, leaving out pairs of patches that lie in one smooth
// piece of cloth, and coloured so that pairs of one colour share no vertex;
// each substep then projects the pairs Gauss–Seidel style, colour by colour
// (parallel within a colour), so the result does not depend on the thread
// count and stacks of layers converge quickly.
//
// Layer safety: a pair remembers on which side of the triangle's plane the
// vertex was when the pair was found (for two edges, which way their common
// normal pointed), and the projection always pushes back to that side, so a
// vertex that moves more than the thickness in one substep still cannot end
// up behind a layer it was in front of.
//
// Edge–edge pairs are made for the feature edges only: those of the cloth's
// free boundary, where a layer can otherwise slip round the edge of another
// with no vertex ever near a face, and its sharp creases, whose ridge can
// rise through another sheet between that sheet's vertices. Inside smooth
// cloth an edge whose two ends are held off the other sheet is held off it
// all along (self_collision.cpp says why).
#pragma once
#include <array>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "runtime/solver/coloring.h"
#include "runtime/solver/thread_pool.h"
#include "runtime/solver/untangle.h"

namespace drape::runtime {

struct VertexTriangleContact {
  int vertex = 0;
  int triangle = 0;
  double side = 1.0;  // +1: in front of the triangle's normal (b−a)×(c−a), −1 behind; 0: let go by a repair
};

// Two edges of the cloth that cross near each other: the closest points of
// (a, b) and (c, d) must stay `thickness` apart along the edges' common
// normal ±(b − a) × (d − c), on the side they were on when found.
struct EdgeEdgeContact {
  int edge_a = 0, edge_b = 0;  // into SelfCollision::edges()
  // The edges' unit common normal when found, turned to point from edge b
  // to edge a: the current normal is taken the way that agrees with it, so
  // that it does not flip when the edges turn past parallel. Zero: let go
  // by a repair.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
};

class SelfCollision {
 public:
  // Finds the pairs (vertex p, triangle t not incident to p; a triangle
  // round one of p's neighbours only once p is over its face or clear of
  // its plane), and the pairs (feature edge, edge not within two edges of
  // it), that can come within `thickness` while every vertex moves from x
  // to x_end inside its box grown by `pad`. Positions may be given in a
  // moving frame (x_end less the cloth's common motion): distances are the
  // same in it, and the boxes of a cloth that moves as a whole stay small.
  //
  // With `path_seconds` > 0 each vertex is also held to its path in time:
  // escaped() counts it out once it is more than the pad from where it would
  // be that long after the search on the straight line from x to x_end
  // (reached after path_seconds, and held there after). The narrow phase
  // weighs each pair's relative motion along those paths, so a vertex that
  // strays inside its box but off its path would break it; boxes alone
  // (path_seconds 0) do for one step, not for the many steps a repaired
  // search may last.
  void build(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& x_end,
             const std::vector<std::array<int, 3>>& triangles, double pad, double thickness,
             ThreadPool& pool, double path_seconds = 0.0);

  // The vertices (in order) that, less `frame_offset` (how far the frame of
  // build() has moved since), have left the boxes build() or repair() gave
  // them (or strayed from their paths in time), into *out: their count, or most + 1
  // (and that many listed) when more than `most` have.
  // `since_search`: seconds since the search, for the paths in time.
  int escaped(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& frame_offset, ThreadPool& pool, int most,
              std::vector<int>* out, double since_search = 0.0) const;

  // Instead of a new search, when only a few vertices have left their
  // boxes: gives each vertex in `moved` (sorted) a new box, from where it is
  // now (x less `frame_offset`) to x_end (in the frame of the last search),
  // grown by that search's pad, and lists the pairs it and its triangles and
  // edges can now make, after the others (x_end is given for every vertex:
  // the narrow phase weighs each pair's relative motion). False (and nothing done that a
  // build() would not redo) when a search is the better way: a new box
  // spanning too many cells, or more pairs added by repairs since the last
  // search than that search's list can take in one serial group.
  // With paths in time, each moved vertex's runs from now (`since_search`)
  // to x_end at `path_end` (both in seconds since the search).
  bool repair(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& frame_offset,
              const std::vector<Eigen::Vector3d>& x_end, const std::vector<int>& moved,
              const std::vector<std::array<int, 3>>& triangles, double since_search = 0.0, double path_end = 0.0);

  // One Gauss–Seidel pass over the pairs: pushes vertex and triangle apart to
  // `thickness` along the remembered side, with Coulomb friction `mu` against
  // the relative tangential motion since x_prev. Returns the number of
  // active (touching) pairs. No pair pushes by more than `max_push`.
  int project(std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& x_prev,
              const std::vector<double>& inv_mass, const std::vector<std::array<int, 3>>& triangles,
              double thickness, double mu, double max_push, ThreadPool& pool);

  // Where the cloth has passed through itself (untangle.h): from the next
  // build() on, the pairs that would hold a stray part on the wrong side of
  // its layer are left out, and from the next project() on, each piercing
  // edge's stray end is pushed back through the triangle it crosses.
  void set_tangles(Tangles tangles) { tangles_ = std::move(tangles); }
  const Tangles& tangles() const { return tangles_; }

  // Which edges get edge–edge pairs, from the next build() on: those of the
  // cloth's free boundary, and its sharp creases (both on by default).
  void set_edge_edge(bool at_boundary, bool at_creases) {
    edge_edge_boundary_ = at_boundary;
    edge_edge_creases_ = at_creases;
  }

  const std::vector<VertexTriangleContact>& contacts() const { return contacts_; }
  // Edge–edge pairs: a feature edge and another edge whose interiors can
  // come within the thickness, neither within two edges of the other along
  // the cloth (those lie beside each other in its surface).
  const std::vector<EdgeEdgeContact>& edge_contacts() const { return edge_contacts_; }
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }
  int builds() const { return builds_; }
  int repairs() const { return repairs_; }
  int patches() const { return static_cast<int>(patches_.size()); }
  int smooth_skips() const { return smooth_skips_; }

 private:
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  std::vector<Box> vertex_box_;
  std::vector<Box> triangle_box_;
  struct Sphere {
    Eigen::Vector3d centre, motion;  // of the triangle, now; its vertices' mean motion to x_end
    double radius = 0, motion_spread = 0;
  };
  std::vector<Sphere> triangle_sphere_;
  std::vector<std::array<double, 2>> triangle_sizes_;  // swept box extent, triangle extent
  std::vector<VertexTriangleContact> contacts_;
  ColouredOrder colours_;
  Tangles tangles_;
  // The cloth is cut once into patches of neighbouring triangles
  // (build_patches()); a search tests a vertex only against the triangles
  // of the patches its box reaches, and not at all against a patch that
  // lies with the vertex's own in one smooth piece of cloth (below).
  struct TriangleEntry {  // a triangle's box stored beside its index, in patch order
    double lo[3], hi[3];
    int triangle;
  };
  struct Patch {
    Box triangles;  // the union of its triangles' swept boxes
    Box vertices;   // of the swept boxes of the vertices it owns, grown by the thickness
    Box feature_edges;  // of the swept boxes of its feature edges (below)
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // of its normal cone
    double half_angle = 0.0;                         // radians; π where no cone bounds it
  };
  int project_way_back(std::vector<Eigen::Vector3d>& x, const std::vector<double>& inv_mass,
                       const std::vector<std::array<int, 3>>& triangles, double thickness, double max_push) const;
  void build_patches(const std::vector<std::array<int, 3>>& triangles, int num_vertices);
  std::vector<int> patch_offsets_, patch_triangles_;  // each patch's triangles (CSR)
  std::vector<int> vertex_patch_;                     // the patch that owns each vertex (−1: none)
  std::vector<std::array<int, 2>> edges_;             // the mesh's edges (lower vertex, higher)
  std::vector<int> patch_edge_offsets_;               // the edges each patch owns: a range, as they are numbered
  std::vector<std::array<int, 2>> edge_triangles_;    // each edge's triangles (−1: none, on the boundary)
  std::vector<char> edge_feature_;                    // on the boundary or a crease at this search
  std::vector<Box> edge_box_;                         // each edge's swept box at this search (empty: a runaway)
  std::vector<Sphere> edge_sphere_;                   // each edge's bounding sphere and motion at this search
  std::vector<Box> run_box_;                          // of each run of edges in edge order
  std::vector<std::array<int, 2>> feature_list_;      // the feature edges at this search, with their patches
  std::vector<EdgeEdgeContact> edge_contacts_;
  std::vector<std::vector<EdgeEdgeContact>> per_thread_edges_;
  std::vector<std::vector<int>> edge_partners_of_;    // the patches each patch's feature edges are tested against
  bool edge_edge_boundary_ = true, edge_edge_creases_ = true;
  std::vector<int> adjacent_offsets_, adjacent_;      // patches sharing a vertex with each (CSR, sorted)
  std::vector<Patch> patches_;
  std::vector<TriangleEntry> entries_;                // in patch order
  std::vector<double> triangle_turn_;                 // how far the pad may turn each triangle: tan, pad over least height
  std::vector<Eigen::Vector3d> triangle_normals_;     // three a triangle: now, mid-path, at x_end
  std::vector<int> patch_bucket_offsets_, patch_bucket_entries_;  // the patches' hash
  std::vector<std::vector<int>> partners_of_;
  std::vector<int> partner_offsets_, partners_;       // the patches each patch's vertices are tested against
  int smooth_skips_ = 0;                              // patch pairs left out as one smooth piece, last search
  std::vector<std::vector<VertexTriangleContact>> per_thread_;
  std::vector<int> neighbour_offsets_, neighbours_;  // each vertex's neighbours along an edge (CSR, sorted)
  int builds_ = 0;
  // For repair(): the last search's pad, thickness and box scale, the pairs
  // repairs have added since, and what it looks up (build_patches()).
  double pad_ = 0.0, thickness_ = 0.0, inv_box_size_ = 0.0;
  // Each vertex's path in time (build()): from, to, and the seconds since
  // the search at which it is at each; none unless timed_.
  bool timed_ = false;
  std::vector<Eigen::Vector3d> path_from_, path_to_;
  std::vector<std::array<double, 2>> path_times_;
  Eigen::Vector3d on_path(int v, double since_search) const;
  size_t repaired_pairs_ = 0;
  int repairs_ = 0;
  std::vector<int> triangle_patch_, triangle_entry_, edge_patch_;
  std::vector<std::array<int, 3>> triangle_edges_;
  std::vector<int> vertex_triangle_offsets_, vertex_triangles_;  // CSR
  std::vector<int> patch_vertex_offsets_, patch_vertices_;       // the vertices each patch owns (CSR)
};

}  // namespace drape::runtime
