// Cloth self-collision: vertex–triangle proximity with a thickness and a
// remembered side. Candidate pairs are found when the solver asks (when a
// vertex has left the box the last search gave it) with a spatial hash of the
// triangles' swept boxes, and coloured so that pairs of one colour share no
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
  // A triangle listed in a bucket: its box stored beside its index, so a
  // query reads one bucket's entries in order instead of fetching each
  // triangle's box.
  struct BucketEntry {
    double lo[3], hi[3];
    int triangle;
  };
  std::vector<int> bucket_offsets_;
  std::vector<BucketEntry> bucket_entries_;
  std::vector<std::vector<int>> chunk_cursors_;  // per thread: its count, then its next slot, in each bucket
  std::vector<std::vector<VertexTriangleContact>> per_thread_;
  std::vector<int> neighbour_offsets_, neighbours_;  // each vertex's neighbours along an edge (CSR, sorted)
  int builds_ = 0;
};

}  // namespace drape::runtime
