#pragma once
// Protection of sharp features during refinement: the protected creases (the narrow
// grooves of a solid's boundary, SurfaceOracle::protected_creases), sampled first, each
// crease vertex with a protecting ball in which no other point is inserted (the crease is
// split there instead); and the mirrors, each insertion near a narrow sharp crease of the
// input paired with its image across the crease's bisector plane
// (SurfaceOracle::mirror_across_sharp_crease).
//
// Owns: the crease vertices and their balls (CreaseProtection; a part of a split reads its
// parent's), the mirrors a part of a split leaves to its parent. May not touch: the queue or
// the criteria; it inserts through the driver (Refiner::insert_crease_point, insert).

#include <cstdint>
#include <optional>
#include <vector>

#include "crease_protection.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

class Refiner;

class Protection {
 public:
  // The first sample of a crease is at most kCreaseSpacing × ε apart along it; a crease
  // vertex's protecting ball has kProtectionRatio times the distance to the nearest other
  // crease vertex for radius (more than half, so that the balls along a crease overlap and
  // cover it); splits stop at intervals of kCreaseFloor × ε.
  // Measured: on shared meshes with turned copies of themselves, a spacing of 0.5 gave 5–25%
  // fewer vertices than 0.35, the same runs converging; the ratio was picked on bones among
  // 0.6–0.9 (0.7: the fewest non-manifold edges left, before the floor below was raised).
  // The floor: at ε/10^4 bones crowded at sharp corners of its smallest crossing loops
  // (0.02–0.09 long, the polyline turning by 130–160° there) and abandoned 22 manifold
  // repairs; at ε/10^3 it converges (363k vertices then, 283k since the topology repair
  // looks past lone points). The other solid inputs measured converge alike with either.
  static constexpr double kCreaseSpacing = 0.5;
  static constexpr double kProtectionRatio = 0.7;
  static constexpr double kCreaseFloor = 1e-3;
  // A mirror is not inserted when an existing vertex is within this many ball radii of it.
  static constexpr double kMirrorGap = 0.25;

  // No protection until protect() or share().
  Protection(Refiner& host, double size) : host_(host), size_(size) {}
  // Protects `creases`, the oracle's protected creases (none: no protection).
  void protect(std::vector<std::vector<Vec3>> creases);
  // A part of a split: the parent's crease vertices, read only.
  void share(const Protection& parent) { creases_ = parent.creases_; }

  bool active() const { return creases_ != nullptr; }

  // The creases' first vertices, registered so that their balls keep the initial sample
  // away, to be inserted after it.
  std::vector<Vec3> initial_points();
  // The crease vertex whose protecting ball holds p, or -1 (none, or no protection).
  std::int64_t protecting(const Vec3& p) const { return creases_ ? creases_->protecting(p) : -1; }
  // p lies in crease vertex k's protecting ball: the crease next to it is split instead.
  // False when the crease there is split as finely as it goes.
  bool split_near(const Vec3& p, std::int64_t k, Cell_handle hint);
  void insert_samples(const std::vector<Vec3>& points);

  // After inserting p to refine a facet whose ball has squared radius sq_radius: near a
  // narrow sharp crease, p's mirror image across it too, so that the sample stays symmetric
  // there and no Voronoi cell of one side reaches across the wedge to the other. A mirror on
  // top of an existing vertex (p on the crease, or a pair already in place) is skipped. In
  // a part of a split the mirror is left to the parent (insert_deferred_mirrors).
  void insert_mirror(const Vec3& p, double sq_radius);
  // The mirrors a part left, inserted by its parent after the split.
  void insert_deferred_mirrors(const Protection& part);

 private:
  void insert_mirror_point(const Vec3& m, double sq_radius, Cell_handle hint);

  Refiner& host_;
  double size_;
  std::optional<CreaseProtection> own_;
  const CreaseProtection* creases_ = nullptr;
  struct DeferredMirror {
    Vec3 point;
    double sq_radius;
    Vertex_handle next_to;  // the vertex whose insertion asked for the mirror
  };
  std::vector<DeferredMirror> deferred_;
};

}  // namespace rdmesh::refine
