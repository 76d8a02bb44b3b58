// Cloth self-collision: vertex–triangle proximity with a thickness and a
// remembered side. Candidate pairs are found when the solver asks (when a
// vertex has left the box the last search gave it) from the triangles' swept
// boxes, patch by patch, leaving out pairs of patches that lie in one smooth
// piece of cloth, and coloured so that pairs of one colour share no
// vertex; each substep then projects the pairs Gauss–Seidel style, colour
// by colour (parallel within a colour), so the result does not depend on
// the thread count and stacks of layers converge quickly.
//
// Layer safety: a pair remembers on which side of the triangle's plane the
// vertex was when the pair was found, and the projection always pushes the
// vertex back to that side, so a vertex that moves more than the thickness
// in one substep still cannot end up behind a layer it was in front of.
#pragma once
#include <array>
#include <vector>

#include <Eigen/Core>

#include "runtime/solver/coloring.h"
#include "runtime/solver/thread_pool.h"

namespace drape::runtime {

struct VertexTriangleContact {
  int vertex = 0;
  int triangle = 0;
  double side = 1.0;  // +1: in front of the triangle's normal (b−a)×(c−a), −1 behind
};

class SelfCollision {
 public:
  // Finds the pairs (vertex p, triangle t not incident to p; a triangle
  // round one of p's neighbours only once p is over its face or clear of
  // its plane) whose boxes can
  // come within `thickness` while every vertex moves from x to x_end inside
  // its box grown by `pad`. Positions may be given in a moving frame (x_end
  // less the cloth's common motion): distances are the same in it, and the
  // boxes of a cloth that moves as a whole stay small.
  void build(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& x_end,
             const std::vector<std::array<int, 3>>& triangles, double pad, double thickness,
             ThreadPool& pool);

  // True while every vertex, less `frame_offset` (how far the frame of
  // build() has moved since), is still inside the box build() gave it.
  bool valid(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& frame_offset, ThreadPool& pool) const;

  // One Gauss–Seidel pass over the pairs: pushes vertex and triangle apart to
  // `thickness` along the remembered side, with Coulomb friction `mu` against
  // the relative tangential motion since x_prev. Returns the number of
  // active (touching) pairs. No pair pushes by more than `max_push`.
  int project(std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& x_prev,
              const std::vector<double>& inv_mass, const std::vector<std::array<int, 3>>& triangles,
              double thickness, double mu, double max_push, ThreadPool& pool);

  const std::vector<VertexTriangleContact>& contacts() const { return contacts_; }
  int builds() const { return builds_; }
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
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // of its normal cone
    double half_angle = 0.0;                         // radians; π where no cone bounds it
  };
  void build_patches(const std::vector<std::array<int, 3>>& triangles, int num_vertices);
  std::vector<int> patch_offsets_, patch_triangles_;  // each patch's triangles (CSR)
  std::vector<int> vertex_patch_;                     // the patch that owns each vertex (−1: none)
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
};

}  // namespace drape::runtime
