#include "surface_grid.h"

#include <algorithm>
#include <cmath>

namespace rdmesh {

SurfaceGrid::SurfaceGrid(const TriangleMesh& mesh, double cell) {
  if (!(cell > 0.0) || !std::isfinite(cell) || mesh.triangles.empty()) return;
  Box3 box;
  double magnitude = 0.0;
  for (const auto& t : mesh.triangles)
    for (const std::uint32_t v : t) {
      const Vec3& p = mesh.vertices[v];
      box.extend(p);
      magnitude = std::max({magnitude, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    }
  if (box.empty() || !std::isfinite(magnitude)) return;
  h_ = cell;
  for (;;) {
    // A millionth of a voxel, and far above the rounding of coordinates of this magnitude.
    pad_ = 1e-6 * h_ + 1e-12 * magnitude;
    origin_ = box.min - Vec3{h_, h_, h_};
    inverse_h_ = 1.0 / h_;
    const Vec3 extent = box.max - origin_;
    double voxels = 1.0;
    for (int k = 0; k < 3; ++k) {
      const double n = std::floor((&extent.x)[k] * inverse_h_) + 2.0;
      n_[k] = static_cast<std::int64_t>(std::min(n, 1e9));
      voxels *= k < 2 ? n : 64.0 * std::ceil(n / 64.0);  // rows padded to whole words
    }
    if (voxels <= static_cast<double>(kMaxVoxels)) break;
    h_ *= 1.01 * std::cbrt(voxels / static_cast<double>(kMaxVoxels));
  }
  levels_.emplace_back(n_[0], n_[1], n_[2]);
  for (const auto& t : mesh.triangles)
    mark_triangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], 0);
  // Coarser levels up to one that is a single voxel, from the marked voxels of the last.
  while (levels_.back().n[0] > 1 || levels_.back().n[1] > 1 || levels_.back().n[2] > 1) {
    const Level& fine = levels_.back();
    Level coarse((fine.n[0] + 1) / 2, (fine.n[1] + 1) / 2, (fine.n[2] + 1) / 2);
    for (std::int64_t x = 0; x < fine.n[0]; ++x)
      for (std::int64_t y = 0; y < fine.n[1]; ++y) {
        const std::uint64_t* row = fine.bits.data() + (x * fine.n[1] + y) * fine.row_words;
        for (std::int64_t w = 0; w < fine.row_words; ++w)
          for (std::uint64_t bits = row[w]; bits != 0; bits &= bits - 1) {
            const std::int64_t z = 64 * w + __builtin_ctzll(bits);
            coarse.mark(x >> 1, y >> 1, z >> 1);
          }
      }
    levels_.push_back(std::move(coarse));
  }
  // Then each level's voxel (x, y, z) stands for the 2×2×2 voxels from it up, one axis at a
  // time, in place: along z a row shifted by one bit, along y and x the next row (read
  // before it is itself widened).
  for (Level& l : levels_) {
    for (std::int64_t x = 0; x < l.n[0]; ++x)
      for (std::int64_t y = 0; y < l.n[1]; ++y) {
        std::uint64_t* row = l.row(x, y);
        for (std::int64_t w = 0; w < l.row_words; ++w)
          row[w] |= row[w] >> 1 | (w + 1 < l.row_words ? row[w + 1] << 63 : 0);
      }
    for (std::int64_t x = 0; x < l.n[0]; ++x)
      for (std::int64_t y = 0; y + 1 < l.n[1]; ++y) {
        std::uint64_t* row = l.row(x, y);
        const std::uint64_t* next = l.row(x, y + 1);
        for (std::int64_t w = 0; w < l.row_words; ++w) row[w] |= next[w];
      }
    for (std::int64_t x = 0; x + 1 < l.n[0]; ++x)
      for (std::int64_t y = 0; y < l.n[1]; ++y) {
        std::uint64_t* row = l.row(x, y);
        const std::uint64_t* next = l.row(x + 1, y);
        for (std::int64_t w = 0; w < l.row_words; ++w) row[w] |= next[w];
      }
  }
}

SurfaceGrid::Level::Level(std::int64_t nx, std::int64_t ny, std::int64_t nz)
    : n{nx, ny, nz}, row_words((nz + 63) / 64),
      bits(static_cast<std::size_t>(nx * ny * ((nz + 63) / 64)), 0) {}

std::int64_t SurfaceGrid::index(double x, int k) const {
  const double d = (x - (&origin_.x)[k]) * inverse_h_;
  if (!(d >= 0.0)) return -1;  // below the grid (or NaN)
  if (d >= static_cast<double>(n_[k])) return n_[k];
  return static_cast<std::int64_t>(d);
}

void SurfaceGrid::mark_box(const Vec3& lo, const Vec3& hi) {
  std::int64_t a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = std::clamp<std::int64_t>(index((&lo.x)[k] - pad_, k), 0, n_[k] - 1);
    b[k] = std::clamp<std::int64_t>(index((&hi.x)[k] + pad_, k), 0, n_[k] - 1);
  }
  Level& l = levels_.front();
  for (std::int64_t x = a[0]; x <= b[0]; ++x)
    for (std::int64_t y = a[1]; y <= b[1]; ++y) {
      std::uint64_t* row = l.row(x, y);
      if (a[2] >> 6 == b[2] >> 6) {  // the run within one word: one mask
        const int lo = static_cast<int>(a[2] & 63), hi = static_cast<int>(b[2] & 63);
        row[a[2] >> 6] |= (~std::uint64_t{0} >> (63 - hi)) & (~std::uint64_t{0} << lo);
      } else {
        for (std::int64_t z = a[2]; z <= b[2]; ++z) row[z >> 6] |= std::uint64_t{1} << (z & 63);
      }
    }
}

void SurfaceGrid::mark_triangle(const Vec3& a, const Vec3& b, const Vec3& c, int depth) {
  Box3 box;
  box.extend(a);
  box.extend(b);
  box.extend(c);
  const Vec3 extent = box.max - box.min;
  // Pieces two voxels wide mark at most 3×3×3 voxels (one voxel wide: four times as many
  // pieces for 1–3 % fewer proven misses). Each cut halves the longest edge, so a long thin
  // triangle is cut along its length only; 64 cuts reach that from any triangle the grid
  // can hold.
  const double piece = kPiece * h_;
  if (depth >= 64 || (extent.x <= piece && extent.y <= piece && extent.z <= piece)) {
    mark_box(box.min, box.max);
    return;
  }
  const double ab = squared_distance(a, b), bc = squared_distance(b, c),
               ca = squared_distance(c, a);
  if (ab >= bc && ab >= ca) {
    const Vec3 m = 0.5 * (a + b);
    mark_triangle(a, m, c, depth + 1);
    mark_triangle(m, b, c, depth + 1);
  } else if (bc >= ca) {
    const Vec3 m = 0.5 * (b + c);
    mark_triangle(a, b, m, depth + 1);
    mark_triangle(a, m, c, depth + 1);
  } else {
    const Vec3 m = 0.5 * (c + a);
    mark_triangle(a, b, m, depth + 1);
    mark_triangle(m, b, c, depth + 1);
  }
}

bool SurfaceGrid::misses(const Segment3& segment) const {
  if (levels_.empty()) return false;
  const Vec3& p = segment.source;
  const Vec3& q = segment.target;
  std::int64_t a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    const double u = (&p.x)[k], w = (&q.x)[k];
    if (!std::isfinite(u) || !std::isfinite(w)) return false;
    // Padded like the marks: a hit point rounded off the segment is still inside.
    a[k] = index(std::min(u, w) - pad_, k);
    b[k] = index(std::max(u, w) + pad_, k);
    // Every mark lies inside the grid: a box beside it meets nothing.
    if (b[k] < 0 || a[k] >= n_[k]) return true;
    a[k] = std::max<std::int64_t>(a[k], 0);
    b[k] = std::min<std::int64_t>(b[k], n_[k] - 1);
  }
  // The finest level on which the box spans at most two voxels per axis: there it lies in
  // the 2×2×2 voxels from its lowest one, which that voxel's bit stands for.
  std::size_t level = 0;
  while (level + 1 < levels_.size() &&
         std::max({(b[0] >> level) - (a[0] >> level), (b[1] >> level) - (a[1] >> level),
                   (b[2] >> level) - (a[2] >> level)}) > 1)
    ++level;
  return !levels_[level].marked(a[0] >> level, a[1] >> level, a[2] >> level);
}

}  // namespace rdmesh
