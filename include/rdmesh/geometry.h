#pragma once
/// \file geometry.h
/// Small, dependency-free geometric value types shared by the whole API.

#include <algorithm>
#include <cmath>
#include <limits>

namespace rdmesh {

/// A point or vector in R^3, double precision.
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;

  constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  friend constexpr bool operator==(const Vec3& a, const Vec3& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend constexpr bool operator!=(const Vec3& a, const Vec3& b) { return !(a == b); }
};

constexpr Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
constexpr Vec3 operator*(const Vec3& a, double s) { return s * a; }
constexpr Vec3 operator/(const Vec3& a, double s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr double squared_norm(const Vec3& a) { return dot(a, a); }
inline double norm(const Vec3& a) { return std::sqrt(squared_norm(a)); }
constexpr double squared_distance(const Vec3& a, const Vec3& b) { return squared_norm(a - b); }
inline double distance(const Vec3& a, const Vec3& b) { return std::sqrt(squared_distance(a, b)); }
inline bool is_finite(const Vec3& a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}
/// `a / |a|`, or the zero vector when `a` is zero.
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0.0 ? a / n : Vec3{};
}

/// Axis-aligned box; a default-constructed box is empty.
struct Box3 {
  Vec3 min{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           std::numeric_limits<double>::infinity()};
  Vec3 max{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity()};

  bool empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }
  void extend(const Vec3& p) {
    min = {std::min(min.x, p.x), std::min(min.y, p.y), std::min(min.z, p.z)};
    max = {std::max(max.x, p.x), std::max(max.y, p.y), std::max(max.z, p.z)};
  }
  void extend(const Box3& b) {
    if (!b.empty()) {
      extend(b.min);
      extend(b.max);
    }
  }
  Vec3 center() const { return 0.5 * (min + max); }
  /// Length of the diagonal; 0 for an empty box.
  double diagonal() const { return empty() ? 0.0 : distance(min, max); }
  bool contains(const Vec3& p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y && p.z >= min.z &&
           p.z <= max.z;
  }
  /// The box grown by `margin` (a length) on every side.
  Box3 inflated(double margin) const {
    Box3 b = *this;
    if (!empty()) {
      b.min = min - Vec3{margin, margin, margin};
      b.max = max + Vec3{margin, margin, margin};
    }
    return b;
  }
};

/// The closed segment from `source` (t = 0) to `target` (t = 1).
struct Segment3 {
  Vec3 source;
  Vec3 target;
  Vec3 point(double t) const { return source + t * (target - source); }
};

/// The ray from `source` along `direction` (not necessarily unit); `point(t)` for t >= 0.
struct Ray3 {
  Vec3 source;
  Vec3 direction;
  Vec3 point(double t) const { return source + t * direction; }
};

/// The point of the closed segment [a, b] nearest to `p` (a when the segment is a point).
Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b);

/// The point of the closed triangle (a, b, c) nearest to `p` (Ericson, Real-Time Collision
/// Detection §5.1.5, by Voronoi regions), in double. Degenerate triangles fall back to the
/// nearest of their three edges.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

/// Angle, in degrees in [0, 180], between the two half-planes bounded by the line (s, t)
/// that contain `a` and `b`: the dihedral angle at edge (s, t) of the tetrahedron (s, t, a, b),
/// 0 when the triangles (s, t, a) and (s, t, b) lie on each other and 180 when they are flat.
/// Computed as atan2(|u × w|, u · w) of the parts u, w of a − s and b − s orthogonal to the
/// edge, accurate near 0 and 180 where an arccosine is not.
inline double dihedral_angle_deg(const Vec3& s, const Vec3& t, const Vec3& a, const Vec3& b) {
  const Vec3 e = normalized(t - s);
  const Vec3 u = (a - s) - dot(a - s, e) * e;
  const Vec3 w = (b - s) - dot(b - s, e) * e;
  constexpr double kDegreesPerRadian = 57.295779513082320877;  // 180 / pi
  return std::atan2(norm(cross(u, w)), dot(u, w)) * kDegreesPerRadian;
}

/// Clips the segment to the box (Liang–Barsky). Returns false when they do not meet;
/// otherwise sets [t0, t1] ⊂ [0, 1], the parameter range of the segment inside the box.
inline bool clip_segment(const Segment3& s, const Box3& box, double& t0, double& t1) {
  if (box.empty()) return false;
  t0 = 0.0;
  t1 = 1.0;
  const Vec3 d = s.target - s.source;
  for (int axis = 0; axis < 3; ++axis) {
    const double o = s.source[axis];
    const double lo = box.min[axis];
    const double hi = box.max[axis];
    if (d[axis] == 0.0) {
      if (o < lo || o > hi) return false;
      continue;
    }
    double ta = (lo - o) / d[axis];
    double tb = (hi - o) / d[axis];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace rdmesh
