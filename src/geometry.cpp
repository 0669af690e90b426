// Geometric helpers of geometry.h that are too long to inline.

#include <algorithm>
#include <cmath>

#include "rdmesh/geometry.h"

namespace rdmesh {

Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = squared_norm(ab);
  if (!(len2 > 0.0)) return a;
  const double t = std::clamp(dot(p - a, ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

namespace {

Vec3 nearest_of_edges(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 candidates[3] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                              closest_point_on_segment(p, c, a)};
  Vec3 best = candidates[0];
  double best_d2 = squared_distance(p, best);
  for (int i = 1; i < 3; ++i) {
    const double d2 = squared_distance(p, candidates[i]);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = candidates[i];
    }
  }
  return best;
}

}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Ericson, Real-Time Collision Detection, §5.1.5: find the Voronoi region of p among the
  // vertices, edges and face, using only dot products.
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 ap = p - a;
  const double d1 = dot(ab, ap);
  const double d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;

  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp);
  const double d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double den = d1 - d3;
    return den > 0.0 ? a + (d1 / den) * ab : a;
  }

  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp);
  const double d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double den = d2 - d6;
    return den > 0.0 ? a + (d2 / den) * ac : a;
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0.0 ? b + ((d4 - d3) / den) * (c - b) : b;
  }

  const double sum = va + vb + vc;
  // A (nearly) degenerate triangle has no interior to project on: use its edges.
  if (!(sum > 0.0) || !std::isfinite(sum)) return nearest_of_edges(p, a, b, c);
  const double v = vb / sum;
  const double w = vc / sum;
  return a + v * ab + w * ac;
}

}  // namespace rdmesh
