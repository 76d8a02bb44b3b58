// The body's collision field: a signed distance field sampled on a coarse
// dense grid with fine bricks near the surface (trilinear in both), so the
// solver's query is a few array reads. Negative inside.
//
// Sign: near the surface it comes from the angle-weighted pseudo-normal at
// the closest point (Bærentzen & Aanæs 2005), exact for closed meshes; away
// from it, from a flood fill of the coarse grid from its border, which
// seals holes narrower than about one coarse cell, so open or slightly
// broken meshes still get a correct inside.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "runtime/body/bvh.h"
#include "runtime/body/mesh_ops.h"

namespace drape::runtime {

struct SdfOptions {
  double coarse_spacing = 0.012;  // m
  int refine = 4;                 // fine cells per coarse cell edge (3 mm)
  double margin = 0.10;           // grid padding round the mesh box (m)
  double refine_band = 0.75;      // refine cells with a corner within this many coarse cells
  int threads = 0;                // 0: hardware threads
  // Fine bricks are computed on first touch (the cloth meets a small part of
  // the body); false computes them all at build time.
  bool lazy = true;
};

struct SdfStats {
  int coarse_nodes = 0;
  int refinable_cells = 0;  // cells near the surface that get a fine brick when touched
  int bricks = 0;           // bricks computed at build time
  std::size_t bytes = 0;
  double build_seconds = 0;
};

struct SdfPseudoNormals;

class SparseSdf {
 public:
  SparseSdf() = default;
  ~SparseSdf();
  SparseSdf(SparseSdf&&) = default;
  SparseSdf& operator=(SparseSdf&&) = default;
  // `bvh` must be built over `mesh`, and both must outlive the field (fine
  // bricks are computed from them on first touch).
  SparseSdf(const TriMesh& mesh, const TriangleBvh& bvh, const SdfOptions& options = {});

  // Signed distance and (when asked) the unit outward direction of steepest
  // ascent. Outside the grid: the distance to the grid box plus the field at
  // the nearest box point (a positive over-estimate is fine there).
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* normal) const;

  bool empty() const { return coarse_.empty(); }
  const SdfStats& stats() const { return stats_; }
  int bricks_computed() const;
  double fine_spacing() const { return h_ / refine_; }

 private:
  // The fine brick of a coarse cell, computed on first touch; null where
  // the cell is far from the surface.
  const std::int16_t* brick(size_t cell) const;
  void compute_brick(size_t cell, std::int16_t* out) const;
  // Fine values are stored in units of 2 µm (±65 mm): a brick lies within
  // about 3 cm of the surface, and 2 µm is far below the trilinear error.
  static constexpr double kBrickQuantum = 2e-6;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double h_ = 0.01, inv_h_ = 100;
  Eigen::Vector3d grid_max_ = Eigen::Vector3d::Zero();  // last node, in cells
  int refine_ = 4;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<float> coarse_;       // nx*ny*nz node values
  // Fine bricks live in one pool, brick_stride_ values apiece (the
  // (refine+1)^3 values padded to whole cache lines), so neighbouring
  // cells' bricks are neighbours in memory. A cell near the surface has a
  // slot in the pool; the others have -1.
  std::vector<std::int32_t> slot_;  // per coarse cell
  std::vector<std::int16_t> pool_;
  size_t brick_stride_ = 0;
  // Per slot: 0 not computed, 1 being computed, 2 ready.
  std::unique_ptr<std::atomic<unsigned char>[]> state_;
  size_t slots_ = 0;
  const TriMesh* mesh_ = nullptr;
  const TriangleBvh* bvh_ = nullptr;
  std::shared_ptr<const SdfPseudoNormals> normals_;
  SdfStats stats_;
};

}  // namespace drape::runtime
