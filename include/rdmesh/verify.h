#pragma once
/// \file verify.h
/// An independent certificate for a surface mesh: checks, from the mesh and a reference
/// surface alone, every guarantee the mesher gives. It trusts nothing the mesher says; the
/// reference is meant to be an exact oracle (the CGAL AABB one for mesh inputs, the
/// analytic one for implicit surfaces), never the one that built the mesh.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rdmesh/features.h"
#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"
#include "rdmesh/size_field.h"

namespace rdmesh {

struct VerifyOptions {
  /// Bound ε on the radius of every facet's smallest surface Delaunay ball (absolute).
  double size = 0.0;
  /// ε(x) (size_field.h): a facet passes ball_radius when one of its empty balls centred on
  /// the surface has radius ≤ ε at its centre; `size` must then be the field's largest value.
  std::shared_ptr<const SizeField> size_field;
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
  /// distance (0: size / 20, or max_hausdorff / 20 when smaller), from samples every
  /// `hausdorff_sample_spacing` (0: size / 10, or max_hausdorff / 4 when smaller) on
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

/// What verify_piecewise_mesh measured of the input's features on the mesh
/// (VerifyReport::features).
struct FeatureVerifyReport {
  /// Of the input, as verify found them (detect_features).
  std::size_t curves = 0;
  std::size_t corners = 0;
  std::size_t patches = 0;
  /// Output vertices within the surface tolerance of an input curve (corners included).
  std::size_t curve_vertices = 0;
  /// Curves that are not chains of output edges along them, and corners that are no output
  /// vertex (feature_curves_kept).
  std::size_t curves_broken = 0;
  std::size_t corners_missing = 0;
  /// From the input's curves, sampled every ε/50, to the chains' output edges (to every output
  /// edge when a curve or a corner is not kept): mean and largest, absolute.
  double curve_distance_mean = 0.0;
  double curve_distance_max = 0.0;
  /// Facets whose three vertices share no patch (facets_on_one_patch).
  std::size_t straddling_facets = 0;
  /// Corners where two curves along a common patch meet at less than the angle bound, and
  /// the facets below the bound within reach of one (facet_angle).
  std::size_t small_corners = 0;
  std::size_t facets_below_angle_at_small_corners = 0;
  /// The smallest facet angle over the other facets, degrees.
  double min_angle_deg_elsewhere = 180.0;
  /// Per patch: the input's topology, that of the output facets assigned to it, and whether
  /// their Euler characteristics and border loops agree (patch_topology).
  struct Patch {
    PatchTopology input;
    PatchTopology output;
    std::size_t vertices = 0;  ///< output vertices on the patch
    bool matches = false;
  };
  std::vector<Patch> per_patch;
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
  /// Set by verify_piecewise_mesh only.
  std::optional<FeatureVerifyReport> features;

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

/// Checks `mesh` as a piecewise-smooth mesh of the surface `features.mesh` (what `rdmesh mesh`
/// makes with features): its own restricted Delaunay certificate per patch, the feature
/// curves and corners kept, each facet on one patch, each patch's topology. It trusts nothing
/// of the mesher's run: `features` is meant to be found afresh from the input file
/// (detect_features with mesher_feature_options), and every oracle is an exact AABB one
/// built here. A vertex lies on a patch (a curve) when within surface_tolerance × diagonal of
/// one of the patch's triangles (of the curve's polyline). The checks:
/// - closed_oriented_manifold as verify_mesh's, or, for an input with a border or
///   non-manifold edges, oriented_manifold_with_border: the same, but that an edge whose two
///   vertices lie on one input border curve may be in one facet (such a vertex's facets one
///   fan) and one on a non-manifold curve in three or more;
/// - self_intersection as verify_mesh's;
/// - facet_angle: every facet angle ≥ angle_deg (to angle_tolerance_deg) but for facets whose
///   three vertices lie on curves within reach of a small corner (corner_shapes: two curves
///   along a common patch meeting at less than angle_deg; reach min(ε, a third of the
///   corner's shortest curve)) or at it, which are counted;
/// - feature_curves_kept: every corner is a vertex; along every curve the vertices on it, by
///   arclength, run from end to end (around a closed one), each joined to the next by an
///   output edge; the distance from the curve to those edges is measured;
/// - facets_on_one_patch: the three vertices of every facet share a patch;
/// - patch_topology: each facet assigned to the patch its vertices share (when they share
///   several, the one nearest to its centroid), every patch's facets have the Euler
///   characteristic and border loops of the input patch (FeatureSet::patches);
/// - restricted_delaunay, ball_radius, complete as verify_mesh's, patch by patch: the
///   Delaunay triangulation of the patch's vertices (with two points far off a flat patch,
///   as the mesher adds them: far_points_off_plane), against the patch's triangles alone;
///   every facet of the patch restricted with a ball ≤ size, and every restricted facet of
///   the triangulation a facet of the patch;
/// - on_surface, topology (components and genera of the input, border loops counted),
///   hausdorff as verify_mesh's, against the whole of `features.mesh`.
/// \throws CriteriaError when options.size is not positive and finite.
/// \throws InvalidInputError when `features.mesh` has no triangle, an index out of range or
///         a non-finite coordinate.
VerifyReport verify_piecewise_mesh(const TriangleMesh& mesh, const FeatureSet& features,
                                   const VerifyOptions& options);

/// One line per check ("PASS name: detail" / "FAIL ..." / "SKIP ..."), for terminals.
std::string format_verdicts(const VerifyReport& report);

}  // namespace rdmesh
