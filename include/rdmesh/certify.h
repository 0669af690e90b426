#pragma once
/// \file certify.h
/// Quality measurements on a mesh, independent of how it was made.

#include <array>
#include <cstddef>
#include <vector>

#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"

namespace rdmesh {

/// Smallest and largest interior angle over all triangles, degrees. A degenerate triangle
/// (zero-length edge) has angle 0.
struct AngleRange {
  double min_deg = 0.0;
  double max_deg = 0.0;
};
AngleRange angle_range(const TriangleMesh& mesh);

/// The number of triangles of `mesh` with an interior angle below `angle_deg` degrees
/// (triangle_angles_deg; a degenerate triangle has angle 0, so it counts for any positive
/// bound). With `angle_deg` = Criteria::facet_angle_deg: the facets that miss the angle
/// bound, which a mesh with protected features may have at corners where the input itself
/// makes a smaller angle.
std::size_t facets_below_angle(const TriangleMesh& mesh, double angle_deg);

/// The three interior angles of triangle (a, b, c), degrees, at a, b, c.
std::array<double, 3> triangle_angles_deg(const Vec3& a, const Vec3& b, const Vec3& c);

/// Largest distance from a vertex of `mesh` to the surface. `threads`: 0 = all.
double max_vertex_distance(const TriangleMesh& mesh, const SurfaceOracle& surface,
                           int threads = 0);

/// Bounds on the largest distance from a point of `mesh`'s triangles to `surface`:
/// `lower` is a distance measured at a point of the mesh, `upper` ≥ every distance, and
/// upper − lower ≤ `tolerance` (unless the query budget ran out).
///
/// Branch and bound. On a triangle the distance is at most the smaller of two bounds: the
/// largest distance at its corners plus the farthest any of its points is from its nearest
/// corner (the distance is 1-Lipschitz), and, when the surface offers its triangles, the
/// largest distance from a corner to the surface triangle nearest to one of the corners (the
/// distance to one triangle is convex). Triangles whose bound could exceed the largest
/// distance found by more than `tolerance` are split, the highest bound first: in four at
/// their edges' midpoints, slivers in two at their longest edge's. After `max_queries`
/// (0: 2e7 + 64 per triangle; one batch of up to 6144 more may finish) the bracket is
/// returned as it stands (`upper` still bounds, wider than asked). `threads`: 0 = all
/// (the new corners' distances are measured in parallel; the result does not depend on
/// it). Deterministic.
/// \pre tolerance > 0.
struct DistanceBound {
  double lower = 0.0;
  double upper = 0.0;
  std::size_t queries = 0;  ///< closest-point queries made
  bool within_tolerance = true;  ///< false when the query budget ran out first
};
DistanceBound max_distance_from_mesh(const TriangleMesh& mesh, const SurfaceOracle& surface,
                                     double tolerance, int threads = 0,
                                     std::size_t max_queries = 0);

/// Where `mesh` may be farther than `threshold` from `surface`: the branch and bound of
/// max_distance_from_mesh, decided triangle by triangle. Each of the mesh's triangles is
/// split until the bound on every part is at most `threshold` (it is certified), or a point
/// of it is measured farther than `threshold`, or a part's bound is within `tolerance` of
/// the largest distance measured at its corners while still above `threshold`, or the query
/// budget runs out (0: as max_distance_from_mesh's): it is then listed in `far`, with the
/// farthest point measured on it. `upper` bounds the distance of every point of the mesh
/// (for a listed triangle, its bound before any split), so `far` is empty exactly when
/// upper ≤ threshold; `lower` is the largest distance measured at a point of the mesh.
/// `threads`: 0 = all; the result does not depend on it. Deterministic.
/// \pre threshold > 0, tolerance > 0.
struct FarTriangle {
  std::uint32_t triangle = 0;  ///< index into mesh.triangles
  Vec3 point;                  ///< the farthest point of it measured
  double distance = 0.0;       ///< from `point` to the surface
};
struct FarTriangles {
  std::vector<FarTriangle> far;  ///< by triangle index
  double lower = 0.0;
  double upper = 0.0;
  std::size_t queries = 0;
};
FarTriangles far_triangles(const TriangleMesh& mesh, const SurfaceOracle& surface,
                           double threshold, double tolerance, int threads = 0,
                           std::size_t max_queries = 0);

/// max over `points` of the distance to `surface`. `threads`: 0 = all.
double max_distance_to(const std::vector<Vec3>& points, const SurfaceOracle& surface,
                       int threads = 0);

/// Two-sided Hausdorff distance between a mesh and a surface: `forward` = the largest
/// distance from a point of the mesh to the surface, `backward` = the largest distance from
/// a point of the surface to the mesh (through an oracle built on the mesh). Each is an upper
/// bound within `tolerance` of the true value (max_distance_from_mesh over the mesh, and over
/// the surface's triangles when the surface oracle offers them), except the backward side
/// of a surface without triangles (analytic): the largest distance over its samples every
/// `sample_spacing` (0: `tolerance`), within sample_spacing below the true value.
struct HausdorffDistance {
  double forward = 0.0;
  double backward = 0.0;
  /// The largest distance measured at a point (of either side): the true Hausdorff distance
  /// is at least this.
  double lower = 0.0;
  /// false when a side's query budget ran out before its tolerance was reached.
  bool within_tolerance = true;
  double value() const { return forward > backward ? forward : backward; }
};
HausdorffDistance hausdorff_distance(const TriangleMesh& mesh, const SurfaceOracle& mesh_oracle,
                                     const SurfaceOracle& surface, double tolerance,
                                     int threads = 0, double sample_spacing = 0.0);

}  // namespace rdmesh
