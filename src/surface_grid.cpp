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
      voxels *= n;
    }
    if (voxels <= static_cast<double>(kMaxVoxels)) break;
    h_ *= 1.01 * std::cbrt(voxels / static_cast<double>(kMaxVoxels));
  }
  const auto level_of = [](const std::int64_t n[3]) {
    Level l{{n[0], n[1], n[2]}, {}};
    l.bits.assign((static_cast<std::uint64_t>(n[0] * n[1] * n[2]) + 63) / 64, 0);
    return l;
  };
  levels_.push_back(level_of(n_));
  for (const auto& t : mesh.triangles)
    mark_triangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], 0);
  // Coarser levels up to one that is a single voxel.
  while (levels_.back().n[0] > 1 || levels_.back().n[1] > 1 || levels_.back().n[2] > 1) {
    const Level& fine = levels_.back();
    const std::int64_t n[3] = {(fine.n[0] + 1) / 2, (fine.n[1] + 1) / 2, (fine.n[2] + 1) / 2};
    Level coarse = level_of(n);
    for (std::int64_t x = 0; x < fine.n[0]; ++x)
      for (std::int64_t y = 0; y < fine.n[1]; ++y)
        for (std::int64_t z = 0; z < fine.n[2]; ++z)
          if (fine.marked(x, y, z)) coarse.mark(x >> 1, y >> 1, z >> 1);
    levels_.push_back(std::move(coarse));
  }
}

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
    for (std::int64_t y = a[1]; y <= b[1]; ++y)
      for (std::int64_t z = a[2]; z <= b[2]; ++z) l.mark(x, y, z);
}

void SurfaceGrid::mark_triangle(const Vec3& a, const Vec3& b, const Vec3& c, int depth) {
  Box3 box;
  box.extend(a);
  box.extend(b);
  box.extend(c);
  const Vec3 extent = box.max - box.min;
  // Pieces one voxel wide mark at most 2×2×2 voxels; 24 halvings reach that from any
  // triangle the grid can hold.
  if (depth >= 24 || (extent.x <= h_ && extent.y <= h_ && extent.z <= h_)) {
    mark_box(box.min, box.max);
    return;
  }
  const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
  mark_triangle(a, ab, ca, depth + 1);
  mark_triangle(ab, b, bc, depth + 1);
  mark_triangle(ca, bc, c, depth + 1);
  mark_triangle(ab, bc, ca, depth + 1);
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
  // The finest level on which the box spans at most two voxels per axis.
  std::size_t level = 0;
  const auto span = [&](std::size_t l) {
    return std::max({(b[0] >> l) - (a[0] >> l), (b[1] >> l) - (a[1] >> l),
                     (b[2] >> l) - (a[2] >> l)});
  };
  while (span(level) > 1 && level + 1 < levels_.size()) ++level;
  const Level& l = levels_[level];
  for (int k = 0; k < 3; ++k) {
    a[k] >>= level;
    b[k] >>= level;
  }
  for (std::int64_t x = a[0]; x <= b[0]; ++x)
    for (std::int64_t y = a[1]; y <= b[1]; ++y)
      for (std::int64_t z = a[2]; z <= b[2]; ++z)
        if (l.marked(x, y, z)) return false;
  return true;
}

}  // namespace rdmesh
