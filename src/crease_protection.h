#pragma once
// Protection of sharp creases by balls centred on crease vertices.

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

  /// Splits the crease next to vertex k: the midpoints of the intervals of its chain on
  /// either side of it, those longer than `min_length`; registered, returned.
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
