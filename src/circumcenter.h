// Circumcentres of tetrahedra with a bound on their error, and the in-sphere test that the
// bound decides (internal to the engine; the refiner's conflict search uses them).
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include "rdmesh/geometry.h"

namespace rdmesh {

struct Circumcenter {
  Vec3 center;
  /// |center − exact circumcentre| ≤ error (infinite when nothing is known).
  double error = 0.0;
};

/// The circumcentre of tetrahedron (p0, p1, p2, p3). Well-shaped cells (|det| ≥ 1e-6 of the
/// product of the edge lengths from p0) by the double formula, with an a-posteriori error
/// bound: the exact centre x* solves 2(p_k − p0)·x = |p_k|² − |p0|² (k = 1..3), whose
/// residual at the computed centre c is |c − p0|² − |c − p_k|²; the system's inverse has
/// the columns (b×d, d×a, a×b) / det, so |c − x*| ≤ (|b×d| + |d×a| + |a×b|) / |det| times the
/// largest residual (each residual computed to within 4u of the squared radii, bounded by
/// 1e-15 of them). Flatter cells: exactly (exact_circumcenter), within an ulp per coordinate.
/// The result depends on the order of the points (callers sort them).
Circumcenter tetrahedron_circumcenter(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                      const Vec3& p3);

/// The circumcentre of the tetrahedron, exactly, rounded to double (each coordinate of
/// c − p0 rounded toward zero); infinite coordinates when the points are coplanar.
Vec3 exact_circumcenter(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3);

/// Whether p lies strictly inside the sphere through v whose centre is within `error` of
/// `center`, when that bound decides it; nothing when p may be on the sphere. The function
/// f(x) = |p − x|² − |v − x|² is affine in x, so at the exact centre it is f(center) within
/// 2·error·|p − v| ≤ 2·error·(|p − center| + |v − center|), and the two squared distances are
/// rounded within 1e-15 of their sum.
inline std::optional<bool> inside_sphere(const Vec3& center, double error, const Vec3& v,
                                         const Vec3& p) {
  const double d2 = squared_distance(p, center);
  const double r2 = squared_distance(v, center);
  const double slack = 4.0 * error * std::sqrt(std::max(d2, r2)) + 1e-15 * (d2 + r2);
  if (d2 < r2 - slack) return true;
  if (d2 > r2 + slack) return false;
  return std::nullopt;
}

}  // namespace rdmesh
