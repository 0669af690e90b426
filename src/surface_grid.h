// The voxels of a regular grid that the triangles of S touch, for a cheap proof that a
// segment misses S (internal to the engine).
//
// Why: most of the refiner's dual segments miss S (70 % of 1.22M on knot1 at 0.5 %: Voronoi
// edges of the new facets, away from the surface), and each miss was a traversal of the
// oracle's BVH. With voxels of ε, 92 % of those misses lie in voxels S does not touch,
// which one bit test shows (queries 1.22M → 0.44M; pinion 1.48M → 0.64M, where long thin
// input triangles made misses dear: −10 % wall; knot1 −4 %; smooth inputs whose misses
// Embree answers fast, within ±1 %). Built in 0.6–5.5 ms on the shared meshes at 0.5–1 %.
// The test is conservative: a segment the grid lets through is asked of the oracle as
// before, so the refinement's results are the same with or without it.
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
  /// could touch is marked: the triangle is cut at the middle of its longest edge until
  /// the pieces are no wider than kPiece voxels, and the voxels of each piece's bounding
  /// box, padded by a millionth of a voxel for the roundings of the cuts and of the oracle's
  /// hit points, are marked.
  SurfaceGrid(const TriangleMesh& mesh, double cell);

  /// True when the bounding box of the segment touches no marked voxel of the finest level
  /// on which it spans at most 2×2×2 voxels, so that the segment meets no triangle of the
  /// mesh. One bit test: each voxel's bit is kept for the 2×2×2 voxels from it up.
  bool misses(const Segment3& segment) const;

  bool empty() const { return levels_.empty(); }
  double cell() const { return h_; }

  static constexpr std::uint64_t kMaxVoxels = std::uint64_t{1} << 24;  // 2 MiB of bits
  static constexpr double kPiece = 2.0;  // widest piece of a triangle marked whole, in voxels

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
  // whose indices shifted right by l are (x, y, z). Its bit is set when one of the voxels
  // (x..x+1, y..y+1, z..z+1) of its level covers a marked voxel of level 0. Each row of
  // voxels along z starts a 64-bit word, so that whole rows are combined a word at a time.
  struct Level {
    std::int64_t n[3];
    std::int64_t row_words;
    std::vector<std::uint64_t> bits;  // row (x, y) from word (x·n_y + y)·row_words
    Level(std::int64_t nx, std::int64_t ny, std::int64_t nz);
    std::uint64_t* row(std::int64_t x, std::int64_t y) {
      return bits.data() + (x * n[1] + y) * row_words;
    }
    bool marked(std::int64_t x, std::int64_t y, std::int64_t z) const {
      return bits[static_cast<std::size_t>((x * n[1] + y) * row_words + (z >> 6))] >> (z & 63) & 1;
    }
    void mark(std::int64_t x, std::int64_t y, std::int64_t z) {
      row(x, y)[z >> 6] |= std::uint64_t{1} << (z & 63);
    }
  };
  std::vector<Level> levels_;
};

}  // namespace rdmesh
