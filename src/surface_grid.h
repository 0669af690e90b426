// The voxels of a regular grid that the triangles of S touch, for a cheap proof that a
// segment misses S (internal to the engine).
//
// Why: most of the refiner's dual segments miss S (70 % of 1.22M on knot1 at 0.5 %: Voronoi
// edges of the new facets, away from the surface), and each miss was a traversal of the
// oracle's BVH. With voxels of 2ε, 93 % of those misses lie in voxels S does not touch,
// which a handful of bit tests show (queries 1.22M → 0.42M; pinion 1.48M → 0.63M, where
// long thin input triangles made misses dear: −12 % wall; knot1 −3 %; smooth inputs whose
// misses Embree answers fast, within ±2 %). The test is conservative: a segment the grid
// lets through is asked of the oracle as before, so the refinement's results are the same
// with or without it.
#pragma once

#include <cstdint>
#include <vector>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"

namespace rdmesh {

class SurfaceGrid {
 public:
  /// An empty grid: proves nothing (misses() is always false).
  SurfaceGrid() = default;
  /// Voxels of side `cell` (larger where the bounding box of the mesh would need more
  /// than kMaxVoxels of them) over the mesh's bounding box; each voxel that a triangle
  /// could touch is marked: the triangle is cut into pieces no wider than a voxel, and
  /// the voxels of each piece's bounding box, padded by a millionth of a voxel for the
  /// roundings of the cuts and of the oracle's hit points, are marked.
  SurfaceGrid(const TriangleMesh& mesh, double cell);

  /// True when the bounding box of the segment touches no marked voxel of the coarsest
  /// level whose voxels are at least as wide as the box (so that it spans at most 2×2×2
  /// of them), so that the segment meets no triangle of the mesh.
  bool misses(const Segment3& segment) const;

  bool empty() const { return levels_.empty(); }
  double cell() const { return h_; }

  static constexpr std::uint64_t kMaxVoxels = std::uint64_t{1} << 24;  // 2 MiB of bits

 private:
  // The voxel of coordinate x along axis k (monotone in x, unclamped).
  std::int64_t index(double x, int k) const;
  void mark_box(const Vec3& lo, const Vec3& hi);
  void mark_triangle(const Vec3& a, const Vec3& b, const Vec3& c, int depth);

  Vec3 origin_;
  double h_ = 0.0;
  double inverse_h_ = 0.0;
  double pad_ = 0.0;
  std::int64_t n_[3] = {0, 0, 0};
  // Level l has voxels 2^l times as wide: voxel (x, y, z) of level l covers those of level 0
  // whose indices shifted right by l are (x, y, z), and is marked when one of them is.
  struct Level {
    std::int64_t n[3];
    std::vector<std::uint64_t> bits;  // voxel (x, y, z) at (x·n_y + y)·n_z + z
    bool marked(std::int64_t x, std::int64_t y, std::int64_t z) const {
      const auto v = static_cast<std::uint64_t>((x * n[1] + y) * n[2] + z);
      return bits[v >> 6] >> (v & 63) & 1;
    }
    void mark(std::int64_t x, std::int64_t y, std::int64_t z) {
      const auto v = static_cast<std::uint64_t>((x * n[1] + y) * n[2] + z);
      bits[v >> 6] |= std::uint64_t{1} << (v & 63);
    }
  };
  std::vector<Level> levels_;
};

}  // namespace rdmesh
