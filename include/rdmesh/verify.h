#pragma once
/// \file verify.h
/// An independent certificate for a surface mesh: checks, from the mesh and a reference
/// surface alone, every guarantee the mesher gives. It trusts nothing the mesher says; the
/// reference is meant to be an exact oracle (the CGAL AABB one for mesh inputs, the
/// analytic one for implicit surfaces), never the one that built the mesh.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"

namespace rdmesh {

struct VerifyOptions {
  /// Bound ε on the radius of every facet's smallest surface Delaunay ball (absolute).
  double size = 0.0;
  /// Bound on the smallest facet angle, degrees, and the tolerance it is checked to.
  double angle_deg = 30.0;
  double angle_tolerance_deg = 1e-6;
  /// How far a vertex may be from the reference surface, as a fraction of its bounding-box
  /// diagonal.
  double surface_tolerance = 1e-9;
  /// Compare components and genera with the reference's (when it knows them).
  bool topology = true;
  /// The reference bounds a solid (`--solid`): `complete` demands the facets whose dual
  /// meets it an odd number of times, between a Voronoi vertex inside and one outside (the
  /// mesher leaves out those across a narrow groove, whose duals meet it twice).
  bool solid = false;
  /// The exact self-intersection test (O(n log n), the slowest check after Hausdorff).
  bool self_intersection = true;
  /// Two-sided Hausdorff distance, an upper bound within `hausdorff_spacing` of the true
  /// distance (0: size / 20), from samples every `hausdorff_sample_spacing` (0: size / 10) on
  /// the side of an analytic surface (see hausdorff_distance in certify.h). It is measured
  /// and reported; it fails only above `max_hausdorff` when one is given.
  bool hausdorff = true;
  double hausdorff_spacing = 0.0;
  double hausdorff_sample_spacing = 0.0;
  std::optional<double> max_hausdorff;
};

/// One check's verdict. `where`, `facet` and `vertex` locate the worst offender (or, for
/// a passed check, the extreme value measured) when there is one.
struct CheckVerdict {
  std::string name;    ///< e.g. "closed_oriented_manifold", "ball_radius"
  bool passed = true;
  bool skipped = false;
  std::size_t failures = 0;   ///< offending facets, edges or vertices
  std::string detail;         ///< one line, for people
  std::optional<Vec3> where;  ///< coordinates of the worst offender
  std::int64_t facet = -1;    ///< index into the mesh's triangles
  std::int64_t vertex = -1;   ///< index into the mesh's vertices
};

struct VerifyReport {
  std::vector<CheckVerdict> checks;
  // Measurements (meaningful when the corresponding check ran).
  double min_angle_deg = 0.0;
  double max_angle_deg = 0.0;
  double max_ball_radius = 0.0;           ///< largest smallest-empty-ball radius
  double max_vertex_distance = 0.0;       ///< vertex to reference surface
  double hausdorff_forward = 0.0;         ///< mesh → surface
  double hausdorff_backward = 0.0;        ///< surface → mesh
  double diagonal = 0.0;                  ///< of the reference's bounding box
  std::vector<int> mesh_genera;           ///< sorted, one per component
  std::vector<int> reference_genera;      ///< sorted; empty when unknown
  std::size_t restricted_facets = 0;      ///< of the Delaunay triangulation of the vertices
  std::size_t missing_restricted_facets = 0;
  double seconds = 0.0;

  bool passed() const;
  /// The named verdict, or nullptr.
  const CheckVerdict* find(const std::string& name) const;
  /// Names of the failed checks, comma-separated ("" when all passed).
  std::string failed_names() const;
};

/// Checks `mesh` against `reference`:
/// - closed_oriented_manifold: every edge in exactly two facets, traversed once each way;
///   every vertex's link one cycle; no repeated, degenerate or duplicate facets, no
///   coincident or unused vertices; every component's facets face the way the reference's
///   normals do (outward as the input is oriented; area-weighted majority);
/// - self_intersection: no two facets meet except in shared vertices and edges (exact);
/// - min_angle: every facet angle ≥ angle_deg − angle_tolerance_deg;
/// - restricted_delaunay: every facet has a surface Delaunay ball, i.e. some point where
///   the line through its circumcentre, normal to it, meets the reference is the centre of
///   a ball through its vertices with no mesh vertex inside (to a relative 1e-9);
/// - ball_radius: the smallest such ball of every facet has radius ≤ size;
/// - complete: every facet of the Delaunay triangulation of the mesh's vertices whose
///   dual Voronoi edge meets the reference (with an empty ball, by a clear margin) is a
///   facet of the mesh;
/// - on_surface: every vertex within surface_tolerance × diagonal of the reference;
/// - topology: components and genera equal to the reference's;
/// - hausdorff: measured; fails only above max_hausdorff.
/// Indices in `mesh` out of range are reported as a failed closed_oriented_manifold check,
/// and the geometric checks that need a valid mesh are then skipped.
VerifyReport verify_mesh(const TriangleMesh& mesh, const SurfaceOracle& reference,
                         const VerifyOptions& options);

/// One line per check ("PASS name: detail" / "FAIL ..." / "SKIP ..."), for terminals.
std::string format_verdicts(const VerifyReport& report);

}  // namespace rdmesh
