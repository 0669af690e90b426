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

/// The three interior angles of triangle (a, b, c), degrees, at a, b, c.
std::array<double, 3> triangle_angles_deg(const Vec3& a, const Vec3& b, const Vec3& c);

/// Largest distance from a vertex of `mesh` to the surface. `threads`: 0 = all.
double max_vertex_distance(const TriangleMesh& mesh, const SurfaceOracle& surface,
                           int threads = 0);

/// Points on every triangle of `mesh` (vertices, and a barycentric grid fine enough that
/// every point of the mesh is within `spacing` of a sample). Deterministic.
/// \pre spacing > 0.
std::vector<Vec3> sample_mesh(const TriangleMesh& mesh, double spacing);

/// max over `points` of the distance to `surface`. `threads`: 0 = all.
double max_distance_to(const std::vector<Vec3>& points, const SurfaceOracle& surface,
                       int threads = 0);

/// Two-sided Hausdorff distance between a mesh and a surface, by dense sampling of both:
/// `forward` = max over samples of the mesh of the distance to the surface; `backward` =
/// max over samples of the surface of the distance to the mesh (through an oracle built on
/// the mesh). Each side is exact up to `spacing`.
struct HausdorffDistance {
  double forward = 0.0;
  double backward = 0.0;
  double value() const { return forward > backward ? forward : backward; }
};
HausdorffDistance hausdorff_distance(const TriangleMesh& mesh, const SurfaceOracle& mesh_oracle,
                                     const SurfaceOracle& surface, double spacing,
                                     int threads = 0);

}  // namespace rdmesh
