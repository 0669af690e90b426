#pragma once
/// \file pipeline.h
/// One whole run, as `rdmesh mesh` makes it: read and prepare the input (a file, a mesh in
/// memory, or a named analytic surface), refuse or warn about what cannot be meshed as
/// given, build the oracle (Embree over the input, or with `solid` the boundary of the solid
/// it encloses, with that boundary's independent reference), set the criteria from the
/// input's bounding box, mesh, and measure. The command-line tool is a shell around
/// `run_mesh_job`: it parses arguments, shows progress, writes files and the JSON report,
/// and turns exceptions into exit codes. Target rdmesh::pipeline; no CGAL or Embree type here.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rdmesh/features.h"
#include "rdmesh/io.h"
#include "rdmesh/lfs.h"
#include "rdmesh/mesh.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/oracle.h"
#include "rdmesh/random_surface.h"
#include "rdmesh/solid.h"
#include "rdmesh/verify.h"

namespace rdmesh {

/// The input and the settings of one run. The input is at most one of `input_path`,
/// `input_mesh` and `implicit`; none of them means the analytic torus.
struct MeshJob {
  /// A triangle or polygon mesh file (.off .obj .ply .stl), read with read_polygon_soup.
  std::string input_path;
  /// A mesh given in memory, prepared as a file's soup is (points merged, duplicates
  /// removed, validated).
  std::optional<TriangleMesh> input_mesh;
  /// An analytic surface by name, one of `implicit_surface_names()`.
  std::string implicit;

  /// ε, the largest surface Delaunay ball radius: a length, or with `relative` a fraction
  /// of the input's bounding-box diagonal. Unset: 0.01 of the diagonal.
  std::optional<double> size;
  /// Read `size` and `distance` as fractions of the bounding-box diagonal.
  bool relative = false;
  /// α, the smallest facet angle, degrees, in [0, 30] (0 = off; above 30 with options.force).
  double angle_deg = 30.0;
  /// δ, Criteria::facet_distance: a length, or a fraction of the diagonal with `relative`.
  std::optional<double> distance;
  /// H, Criteria::facet_hausdorff: a target on the two-sided Hausdorff distance between the
  /// output and the input, a length, or a fraction of the diagonal with `relative`. With it
  /// and no `size`, ε is kHausdorffDefaultSize of the diagonal. Not with `solid`.
  std::optional<double> hausdorff;
  /// A size field (Criteria::facet_size_field): a file of sizes at the input file's vertices
  /// (read_size_field: Medit .sol, or one number a line), lengths in the input's units,
  /// interpolated on the input's triangles. `size` is then its upper bound (unset: none)
  /// and `min_size` its lower bound. Needs a mesh input; empty: none.
  std::string size_field;
  /// The size field's lower bound: a length, or a fraction of the diagonal with `relative`.
  std::optional<double> min_size;
  /// The size field's gradation G (SizeFieldLimits::gradation); unset: the sizes as given.
  std::optional<double> gradation;
  /// F of a size field graded by the local feature size, ε(x) = F × lfs(x), lfs estimated
  /// from the input as read (estimate_lfs, its sectors split at `features_angle_deg`, 60
  /// without features) at its vertices; suggested 0.2–0.5. Bounded above by `size` (unset:
  /// the default size, 0.01 of the diagonal) and below by `min_size` (unset: kLfsMinSize of
  /// the upper bound); `gradation` applies. Needs a mesh input; not with `size_field`.
  /// Unset: none.
  std::optional<double> lfs;

  /// Piecewise-smooth inputs (features.h): the input's sharp edges (their two triangles'
  /// normals more than this many degrees apart, in (0, 180)), its border edges, its
  /// non-manifold edges and the polylines of `feature_file` are feature curves, protected:
  /// the output has a vertex at every corner, every curve is a chain of output edges, and
  /// each smooth patch between them is meshed on its own. An input without any feature is
  /// meshed as without this (the same bytes). Unset (`--no-features`): every input is taken
  /// as one smooth closed surface, and an open or non-manifold input is refused.
  std::optional<double> features_angle_deg = 60.0;
  /// A file of feature polylines in CGAL's format (read_polylines), each point on the input
  /// within rounding; empty: none.
  std::string feature_file;

  /// Mesh the boundary of the solid the input encloses (winding number ≥ 1/2) instead of
  /// the input itself (solid.h); needs a mesh input (a file or `input_mesh`).
  bool solid = false;
  /// The knobs of mesh_surface (seed, threads, max_vertices, force, progress, cancel).
  /// `threads` also bounds the oracle's build and the measurements; `force` also allows α
  /// above 30°.
  Options options;
  /// Keep in the result the surface the mesh is checked against (MeshJobResult::reference)
  /// in the plain mode too; with `solid` it is always kept when it could be computed.
  bool keep_reference = false;
};

/// What the run found out about its input (the report's "input" section).
struct InputSummary {
  std::string source;       ///< the file path, "memory" for `input_mesh`, or "implicit:<name>"
  std::string description;  ///< SurfaceOracle::description of the oracle meshed
  /// Of the prepared mesh (mesh inputs only; 0 for an analytic surface).
  std::size_t vertices = 0;
  std::size_t facets = 0;
  std::optional<MeshTopology> mesh_topology;  ///< of the prepared mesh (mesh inputs only)
  std::optional<InputRepairs> repairs;        ///< what prepare_input did (mesh inputs only)
  /// The genus of each component of the surface meshed, sorted, when the oracle knows it
  /// (with `solid`: of the solid's boundary, from its reference).
  std::vector<int> component_genus;
  double bbox_diagonal = 0.0;  ///< of the oracle's bounding box
  double area = 0.0;           ///< SurfaceOracle::area
};

/// Wall time of the run's stages, seconds.
struct MeshJobTimings {
  /// Reading, preparing and the self-intersection check: the sum of the three below.
  double load_s = 0.0;
  double read_s = 0.0;         ///< parsing the file (0 for a mesh in memory)
  double prepare_s = 0.0;      ///< prepare_input: merging, cleaning, validating, topology
  double input_check_s = 0.0;  ///< the crossing and contact refusal (not in solid mode)
  double oracle_build_s = 0.0;  ///< orienting, the solid's reference, the oracle
  double mesh_s = 0.0;          ///< mesh_surface
};

/// The solid's boundary computed by solid_boundary_reference, as the run found it.
struct SolidReferenceSummary {
  std::size_t triangles = 0;
  bool closed_manifold = false;
  std::size_t components = 0;
  std::vector<int> component_genus;  ///< sorted
  double seconds = 0.0;              ///< to compute it and its topology
  /// Edges of three or more of its triangles, and vertices whose triangles form more than
  /// one fan: where the solid's boundary itself is not a manifold (parts that touch along
  /// an edge or at a point), no closed manifold mesh has its shape.
  std::size_t non_manifold_edges = 0;
  std::size_t non_manifold_vertices = 0;
};

/// What solid mode did with the input (the report's "solid" section).
struct SolidSummary {
  SolidInputInfo oracle;  ///< what the solid oracle found: buried triangles, boundary area, …
  std::size_t flipped_components = 0;    ///< SolidOrientation::flipped_components
  std::size_t reoriented_triangles = 0;  ///< turned to agree with their neighbours
  std::size_t holes_closed = 0;          ///< by cones from their centroids
  std::size_t hole_border_edges = 0;
  double hole_cone_area = 0.0;
  std::vector<int> nesting_depth;  ///< per input component (component_ids order)
  /// Pairs of input components whose triangles meet, sorted.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> intersecting_components;
  /// The independent boundary; unset when CGAL could not compute it (then
  /// `reference_error` says why, and the solid's topology is unknown to the refiner).
  std::optional<SolidReferenceSummary> reference;
  std::string reference_error;
};

/// How the size field of MeshJob::lfs was made (the report's criteria.size_field.lfs).
struct LfsFieldSummary {
  LfsEstimate estimate;  ///< lfs at the input file's vertices, before F and the bounds
  double factor = 0.0;   ///< F
  double crease_angle_deg = 0.0;
  double max_size = 0.0;  ///< the bounds applied to F × lfs, lengths
  double min_size = 0.0;
  double seconds = 0.0;  ///< to estimate it
};

/// Without `--min-size`, an lfs field is bounded below by this fraction of its upper bound:
/// sizes span at most a factor of 20 (vertex densities 400), so that noise or a sliver the
/// estimate reads as a tiny feature cannot ask for an unbounded number of vertices.
inline constexpr double kLfsMinSize = 0.05;

/// The outcome of run_mesh_job.
struct MeshJobResult {
  /// The mesh, its status and its measured quality (`result.criteria`: the criteria used,
  /// absolute). In solid mode `result.quality.max_vertex_distance` is measured against the
  /// solid's reference when there is one (except in a cancelled run).
  Result result;
  InputSummary input;
  /// What was repaired or tolerated on the way, in words, in the order found.
  std::vector<std::string> warnings;
  MeshJobTimings timings;
  /// The surface the mesh is checked against, when kept: the prepared input (plain mode
  /// with MeshJob::keep_reference), or the solid's boundary (solid mode). Never for an
  /// analytic surface (make_reference_oracle builds a fresh one).
  std::optional<TriangleMesh> reference;
  /// Set in solid mode.
  std::optional<SolidSummary> solid;
  /// Set with MeshJob::lfs.
  std::optional<LfsFieldSummary> lfs;
};

/// Runs `job`: loads and prepares the input, builds the oracle, sets the criteria from the
/// input's bounding-box diagonal, meshes with mesh_surface, measures. Never prints.
/// Reaching the vertex budget or a cancel request is a Status of `result.result`.
/// \throws InvalidInputError when the job names more than one input, an unknown analytic
///         surface, or `solid` without a mesh input; when the input cannot be meshed (see
///         prepare_input, orient_for_solid); in the plain mode when it intersects itself
///         (two components meet, or one crosses itself by more than 1e-3 × ε: the message
///         suggests solid mode).
/// \throws IoError when `input_path` cannot be read.
/// \throws CriteriaError when the criteria are out of range (see mesh_surface).
/// \throws OracleError when the oracle cannot be built.
MeshJobResult run_mesh_job(const MeshJob& job);

/// The surface a mesh of `job` is checked against (never the oracle that meshed it), built
/// afresh from the job's input: the exact AABB oracle over the prepared input, or with
/// `solid` over the solid's boundary by solid_boundary_reference; for an analytic surface a
/// new analytic oracle. This is what `rdmesh verify` checks against.
/// \throws as run_mesh_job for the input; InvalidInputError when the solid's boundary
///         cannot be computed.
std::unique_ptr<SurfaceOracle> make_reference_oracle(const MeshJob& job);

/// The same surface for a finished run of `job`: the exact AABB oracle over
/// `run.reference` when it was kept, else built afresh as above. This is what
/// `rdmesh mesh --verify` checks against.
/// \throws InvalidInputError when in solid mode the run could not compute the solid's
///         boundary (`run.solid->reference_error`); else as make_reference_oracle(job).
std::unique_ptr<SurfaceOracle> make_reference_oracle(const MeshJob& job,
                                                     const MeshJobResult& run);

/// The FeatureOptions with which a run of `job` finds its input's features at the size
/// `size` (ε, absolute): the job's angle and polylines (read from `job.feature_file`),
/// islands thinner than ε/2 and patches thinner than 1e-3 ε joined to their neighbours,
/// creases inside a patch kept. `rdmesh verify --features` finds the input's features with the
/// same options, so that it checks the curves and patches the mesher meant to keep.
/// \throws InvalidInputError when the job has no features (`features_angle_deg` unset), or
///         as read_polylines when the feature file cannot be parsed (naming its line);
///         IoError when it cannot be read.
FeatureOptions mesher_feature_options(const MeshJob& job, double size);

/// The size field of `job` (MeshJob::size_field or MeshJob::lfs) on a surface of this
/// bounding-box diagonal: the sizes read from the file, or F × the lfs estimated from the
/// input, limited by the job's size, min_size and gradation (limit_sizes), on the triangles
/// of the input as read (its vertices in the file's order, polygons split into fans). Null
/// without a field. The same inputs give the same field, to the bit.
/// \param lfs when not null and the job has `lfs`, set to how the field was made.
/// \throws InvalidInputError when the job has a field but no mesh input.
/// \throws CriteriaError as read_size_field and limit_sizes (the file and line named).
/// \throws IoError when the input or the field cannot be read.
std::shared_ptr<const SizeField> job_size_field(const MeshJob& job, double diagonal,
                                                LfsFieldSummary* lfs = nullptr);

/// The ε that `size` and `relative` ask for on a surface of this bounding-box diagonal
/// (MeshJob::size): without a size, 0.01 of the diagonal, a size at which most shapes keep
/// their topology.
double requested_facet_size(const std::optional<double>& size, bool relative, double diagonal);

/// The ε of `job` on a surface of this diagonal: requested_facet_size, but without a size
/// and with a Hausdorff target, kHausdorffDefaultSize of the diagonal.
double job_facet_size(const MeshJob& job, double diagonal);

/// ε, as a fraction of the diagonal, when only a Hausdorff target is given. Large, since the
/// point is few vertices: the target, not the size, decides the spacing wherever S curves
/// (a facet of circumradius R on a sphere of radius ρ strays R²/2ρ, so H = 0.25% of the
/// diagonal allows R ≈ 3% where ρ is 0.2 of the diagonal), and where S is flat the size
/// alone bounds the facets. Not larger: the topology and manifold repairs and the coverage
/// check, which keep the input's topology whatever ε, work at ε's scale (femur, whose thin
/// ridges need repairs at any size, keeps its topology at 2% and 3%), and the first sample of
/// the feature curves is spaced by ε.
inline constexpr double kHausdorffDefaultSize = 0.03;

/// The names MeshJob::implicit accepts: torus (radii 1 and 0.4, the default input), sphere
/// (radius 1), ellipsoid (semi-axes 1, 0.6, 0.4), two-spheres (radii 1 and 0.7, centres 3
/// apart).
const std::vector<std::string>& implicit_surface_names();

/// A new oracle of the analytic surface `name` (one of implicit_surface_names()).
/// \throws InvalidInputError for any other name.
std::unique_ptr<SurfaceOracle> make_named_implicit_oracle(const std::string& name);

/// A random certified mesh with known properties, as `rdmesh sample` writes it.
struct SampleMesh {
  RandomSurface surface;  ///< the surface drawn and what is known of it
  Result result;          ///< its mesh at ε = surface.size, default angle (30°)
  /// verify_mesh's verdict against a fresh analytic oracle of the surface (every check);
  /// unset when the run did not converge.
  std::optional<VerifyReport> verdict;
};

/// Draws a random surface from `seed` (random_surface_from_seed), meshes it at its size and
/// verifies the mesh. Whether the sample is usable (converged, every check passed) is the
/// caller's to judge.
/// \throws InvalidInputError when the request is out of range.
SampleMesh mesh_random_sample(const SurfaceRequest& request, std::uint64_t seed);

}  // namespace rdmesh
