// Creases and corners against the facet distance (see feature_distance.h).

#include "refine/feature_distance.h"

#include <CGAL/hilbert_sort.h>

#include <cmath>
#include <unordered_set>

#include "grid_key.h"
#include "refine/refiner.h"

namespace rdmesh::refine {

namespace {

// CGAL::hilbert_sort's traits for Vec3 points.
struct HilbertTraits {
  using Point_3 = Vec3;
  template <int axis>
  struct Less {
    bool operator()(const Vec3& a, const Vec3& b) const { return a[axis] < b[axis]; }
  };
  using Less_x_3 = Less<0>;
  using Less_y_3 = Less<1>;
  using Less_z_3 = Less<2>;
  Less_x_3 less_x_3_object() const { return {}; }
  Less_y_3 less_y_3_object() const { return {}; }
  Less_z_3 less_z_3_object() const { return {}; }
};

}  // namespace

bool FeatureDistanceRepair::step() {
  const double sq_distance = host_.rules().distance().sq_bound();
  if (sq_distance <= 0.0 || rounds_ >= kFeatureRounds) return false;
  const Triangulation& tri = host_.tri();
  const double size = host_.criteria().facet_size;
  if (tri.named() == checked_at_) return false;
  if (!samples_) {
    samples_ = host_.oracle().feature_samples(kFeatureSpacing * size);
    // Consecutive samples close together: each nearest-vertex walk starts near its end.
    CGAL::hilbert_sort(samples_->begin(), samples_->end(), HilbertTraits{});
  }
  if (samples_->empty()) return false;
  const std::size_t since = checked_at_;
  checked_at_ = tri.named();
  std::vector<Vec3> points;
  if (since == 0 || 8 * (tri.named() - since) > tri.named()) {
    points = *samples_;
  } else {
    // The cells of side 4ε around each vertex inserted since the last look. Every ball is
    // at most ε now (the queue is empty), and a restricted facet that an insertion at p
    // removes, or leaves with another ball, had p in its ball: its vertices lie within 2ε
    // of p. New facets have p for a vertex. A sample's nearest vertex is within 1.3ε of
    // it (the coverage pass), or is new. So a sample whose distance to the facets around
    // its nearest vertex changed lies within 3.3ε of a new vertex. (A grid coarser than
    // 4ε, over a box too large for its keys, only looks at more samples.)
    const GridKey key(host_.facets().clip_box(), 4.0 * size);
    std::unordered_set<std::uint64_t> changed;
    for (std::size_t id = since; id < tri.named(); ++id)
      changed.insert(key(to_vec(tri.vertex(static_cast<std::uint32_t>(id))->point())));
    for (const Vec3& p : *samples_) {
      const auto c = key.at(p);
      bool near = false;
      for (int dx = -1; dx <= 1 && !near; ++dx)
        for (int dy = -1; dy <= 1 && !near; ++dy)
          for (int dz = -1; dz <= 1 && !near; ++dz)
            near = changed.count(GridKey::pack(c[0] + dx, c[1] + dy, c[2] + dz)) > 0;
      if (near) points.push_back(p);
    }
  }
  ++rounds_;
  return !points.empty() &&
         host_.follower().follow(points, kFeatureTolerance * std::sqrt(sq_distance), Reason::Feature);
}

}  // namespace rdmesh::refine
