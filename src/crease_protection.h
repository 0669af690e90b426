#pragma once
// Protection of sharp creases (SurfaceOracle::protected_creases) by balls centred on crease
// vertices: the creases as polylines, the vertices placed on them, each vertex's ball of
// radius `ratio` × the distance to its nearest other crease vertex (at most ratio ×
// spacing), and the splits that shrink the balls where the refiner meets one. No CGAL:
// the refiner inserts the points into its triangulation itself.

#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

#include "rdmesh/geometry.h"

namespace rdmesh {

class CreaseProtection {
 public:
  CreaseProtection(std::vector<std::vector<Vec3>> polylines, double spacing, double ratio);

  bool empty() const { return vertices_.empty(); }
  std::size_t size() const { return vertices_.size(); }

  /// The first sample of the creases: along each polyline at most `spacing` apart, its ends
  /// included, each point farther than a quarter of the spacing from those of other chains.
  /// Registers them as crease vertices.
  std::vector<Vec3> initial_points();

  /// The crease vertex whose protecting ball holds p strictly (the nearest such), or -1.
  std::int64_t protecting(const Vec3& p) const;

  /// Splits the crease next to vertex k, whose ball holds p: at p's projection onto k's
  /// chain when it lies in an interval next to k, more than a quarter of that interval from
  /// both ends; else at the midpoints of the intervals on either side of k (around a closed
  /// chain's start too), those longer than `min_length`. Registered, returned (empty when
  /// the crease is split as finely as it goes there).
  std::vector<Vec3> split_around(const Vec3& p, std::int64_t k, double min_length);

 private:
  struct Chain {
    std::vector<Vec3> points;
    std::vector<double> along;  // arclength at each point
    std::map<double, std::uint32_t> vertices;  // crease vertices by arclength
  };
  struct Vertex {
    Vec3 p;
    std::uint32_t chain;
    double s;
    double radius;
  };
  Vec3 point_at(const Chain& c, double s) const;
  std::uint32_t add(const Vec3& p, std::uint32_t chain, double s);
  std::uint64_t key(const Vec3& p, int dx, int dy, int dz) const;
  template <class F>
  void near(const Vec3& p, F&& f) const;

  std::vector<Chain> chains_;
  std::vector<Vertex> vertices_;
  double spacing_;
  double ratio_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
};

}  // namespace rdmesh
