#pragma once
/// \file mesh_surface.h
/// The entry point: restricted Delaunay refinement of a surface given by an oracle.
/// \cite Boissonnat, Oudot. Provably good sampling and meshing of surfaces. Graphical
///       Models 67 (2005) 405–451.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rdmesh/features.h"
#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"
#include "rdmesh/size_field.h"

namespace rdmesh {

/// Geometric targets of the refinement (CGAL's names). Lengths are absolute, in the units
/// of the input.
struct Criteria {
  /// ε: the largest allowed radius of a surface Delaunay ball. Must be > 0.
  double facet_size = 0.0;
  /// ε(x), a graded size bound (size_field.h): a facet's surface Delaunay ball of centre c
  /// must have radius ≤ ε(c). `facet_size` must then be the field's largest value (what the
  /// coverage check, the budget's floor and the repairs' scales use). Unset: ε everywhere.
  std::shared_ptr<const SizeField> facet_size_field;
  /// α: the smallest allowed facet angle, degrees. 0 turns the criterion off. Termination is
  /// guaranteed up to 30° (the inserted centre is then never closer to the sample than the
  /// facet's shortest edge); above 30° `Options::force` is required, below 60°.
  double facet_angle_deg = 30.0;
  /// δ: the largest allowed distance between a facet's circumcentre and its surface
  /// Delaunay ball centre (an upper bound on how far the facet strays from S). Must be > 0.
  /// With it, the oracle's creases and corners (SurfaceOracle::feature_samples, every ε/8)
  /// are also kept within 2.5δ of the facets around their nearest vertex: the ball centre
  /// alone does not see a facet cutting a crease off.
  std::optional<double> facet_distance;
  /// H: a target on the two-sided Hausdorff distance between the output and S (a length,
  /// > 0). Each restricted facet's sagitta (circumcentre to ball centre) is first held below
  /// 0.95 H; then, once every other criterion holds, the distance both ways is measured by
  /// branch and bound (far_triangles, certify.h) and the surface Delaunay ball centre of each
  /// facet farther than 0.95 H from S somewhere, and each point of S farther than 0.95 H from
  /// the output, is inserted, and the refinement goes on, until none is left or
  /// kMaxHausdorffRounds rounds have passed (Result::hausdorff says which; the 5% margin lets
  /// an independent measurement to within H/20, as `verify --hausdorff` makes it, pass). The
  /// size and angle bounds and the topology repairs keep holding. Unset: off.
  std::optional<double> facet_hausdorff;
  /// Refine until every vertex's restricted facets form one disk and every restricted edge
  /// has exactly two restricted facets.
  bool manifold = true;
};

/// How a run ended.
enum class Status {
  Converged,           ///< no facet, edge or vertex is bad: every criterion holds
  VertexLimitReached,  ///< stopped at `Options::max_vertices`; the mesh is returned as is
  Cancelled,           ///< `Options::cancel` returned true
  /// Every size, angle and distance criterion holds, but manifold repairs were abandoned
  /// (their balls fell below size/2^20, or below size/64 after half the estimated vertex
  /// count of such repairs, typically at a sharp blade where the violation repeats at
  /// every scale) and the output is not a closed manifold there.
  NotManifold,
  /// Every other criterion holds, but the Hausdorff target (Criteria::facet_hausdorff) was
  /// not certified within kMaxHausdorffRounds measurements: Result::hausdorff gives the
  /// bracket measured on the output.
  HausdorffNotMet,
};
const char* to_string(Status status);

/// What the progress callback sees.
struct Progress {
  std::size_t vertices = 0;     ///< sample points inserted so far
  std::size_t bad_facets = 0;   ///< entries in the refinement queue (an upper bound)
  double elapsed_s = 0.0;
};

/// Engineering knobs; none changes what a converged result guarantees.
struct Options {
  /// Picks the initial sample; the same seed gives the same output, byte for byte.
  std::uint64_t seed = 0;
  /// Threads for the parallel phases (oracle build; in refinement the splits (see
  /// split_from_estimate), the manifold check, the coverage check and the oracle queries of
  /// the new facets; measurements); 0 = all. The output does not depend on it. With more
  /// than one, a split's two parts are refined at once, and outside the splits the new
  /// facets of each insertion may be shared with one helper thread, which spins between
  /// insertions.
  int threads = 0;
  /// Vertex budget; unset = `default_vertex_budget(estimate)`.
  std::optional<std::size_t> max_vertices;
  /// Allow facet_angle_deg in (30, 60), where termination is not guaranteed.
  bool force = false;
  /// Outputs estimated at this many vertices or more (estimate_vertex_count) are refined in
  /// part by splits: the vertices are divided by a plane into two parts refined at once,
  /// one per thread, in rounds across the three axes; what a part cannot do alone is done
  /// after, one point at a time. The output does not depend on the number of threads, but
  /// it does on this value (a split changes the order of insertions).
  std::size_t split_from_estimate = 2000;
  /// Points per connected component of S in the initial sample.
  std::size_t initial_points_per_component = 12;
  /// A dense first sample on a smooth surface (no protected creases): besides the points
  /// above, the surface samples of the coverage check (every size/2) thinned greedily to
  /// points at least 1.1 × size apart, inserted at once (CGAL's spatially sorted insertion)
  /// and all their facets examined at once, before the refinement. The output differs
  /// from that of the sparse first sample, and does not depend on the number of threads.
  /// Off by default: measured a fifth faster on one thread, no faster on two (the range
  /// insertion runs on one; benchmarks/README.md, "A bulk first sample").
  bool dense_first_sample = false;
  /// Called about every 0.1 s during refinement, from the calling thread.
  std::function<void(const Progress&)> progress;
  /// Polled during refinement; returning true stops the run with Status::Cancelled.
  std::function<bool()> cancel;
};

/// Counters of the refinement.
struct RefinementStats {
  std::size_t initial_points = 0;
  std::size_t insertions = 0;  ///< points inserted after the initial sample
  std::size_t by_size = 0;
  std::size_t by_angle = 0;
  std::size_t by_distance = 0;
  std::size_t by_manifold = 0;
  std::size_t by_coverage = 0;  ///< surface points farther than ε from the sample
  /// facets refined because the restricted facets had another topology than the input's
  std::size_t by_topology = 0;
  /// surface points next to a vertex in no restricted facet (a lone point, not in the
  /// output), farther than ε/2 from the facets around it
  std::size_t by_lone = 0;
  /// points of the input's creases and corners farther than 2.5 × facet_distance from the
  /// facets around them (SurfaceOracle::feature_samples; only with a facet distance)
  std::size_t by_feature = 0;
  /// manifold violations left alone because their balls were too small (see
  /// Status::NotManifold)
  std::size_t manifold_repairs_abandoned = 0;
  /// manifold repairs at a sharp crease that inserted the other side's point nearest to
  /// the vertex's second fan instead of the largest ball's centre
  std::size_t shadow_repairs = 0;
  /// Mirror images inserted across sharp creases (when the oracle offers mirrors): each
  /// insertion near a crease is paired with its mirror on the other side.
  std::size_t by_mirror = 0;
  /// Parts refined at once by the splits (see Options::split_from_estimate), and the
  /// insertions they made (the rest are made one at a time).
  std::size_t split_parts = 0;
  std::size_t split_insertions = 0;
  /// Sample points in no restricted facet at the end, so not output vertices (where S has
  /// detail far finer than the sample: a spike, a crumpled patch of a scan). Next to them
  /// the output is the restricted Delaunay triangulation of a sample that includes them,
  /// and may differ from that of its own vertices (`verify`'s `complete` can fail there).
  std::size_t lone_points = 0;
  /// Vertices on the protected creases (SurfaceOracle::protected_creases): those of the
  /// first sample of the creases, and those that split a crease where a point the refiner
  /// meant to insert fell in a protecting ball.
  std::size_t crease_vertices = 0;
  std::size_t crease_splits = 0;
  /// Points inserted inside a protecting ball, where the crease was split as finely as it
  /// goes (intervals of size/10^3) and points still fell in its balls: protection gives up
  /// there, at that scale.
  std::size_t protected_points_inserted = 0;
  /// Samples of the feature curves inserted (a piecewise-smooth surface, features.h): the
  /// first ones and those of the curves' splits, counted once per patch along them.
  std::size_t by_curve = 0;
  /// Points inserted for the Hausdorff target: facets whose sagitta was above 0.95 H, and
  /// the certification loop's points (Criteria::facet_hausdorff).
  std::size_t by_hausdorff = 0;
  std::size_t oracle_queries = 0;
  /// Dual segments not asked of the oracle because a voxel grid of S's triangles showed
  /// that they miss S (mesh oracles only, SurfaceOracle::triangle_mesh).
  std::size_t oracle_queries_skipped = 0;
  /// Duals of facets on the boundary of an insertion's hole not asked of the oracle: the
  /// dual met S once before the insertion shrank it, so whether it still does is whether
  /// that crossing is still on it.
  std::size_t oracle_queries_spared = 0;
  std::size_t estimated_vertices = 0;
  std::size_t vertex_budget = 0;
};

/// Quality measured on the output mesh (never copied from the criteria).
struct Quality {
  double min_angle_deg = 0.0;
  double max_angle_deg = 0.0;
  /// Largest surface Delaunay ball radius over the output facets, recomputed from their dual
  /// Voronoi edges in the final triangulation; and the largest distance between a facet's
  /// circumcentre and its ball centre.
  double max_ball_radius = 0.0;
  double max_center_distance = 0.0;
  /// Each facet's ball radius over ε at its ball centre (ε(c) with a size field, else ε):
  /// the largest, and how many facets in each tenth of [0, 1), the last of the 11 bins for
  /// 1 and above.
  double max_ball_radius_over_size = 0.0;
  std::vector<std::size_t> ball_size_ratio_histogram;
  bool closed = false;
  bool manifold = false;
  bool oriented = false;
  std::size_t components = 0;
  std::vector<int> component_genus;  ///< sorted ascending
  /// Components whose normals point into the volume they enclose (negative signed volume).
  std::size_t components_facing_in = 0;
  /// Known topology of the input, sorted (empty when unknown), its components facing in
  /// when the oracle knows (SurfaceTopology::component_orientation), and whether the output
  /// matches it (SurfaceTopology::matched_by, on a closed manifold output).
  std::vector<int> input_component_genus;
  std::optional<std::size_t> input_components_facing_in;
  std::optional<bool> topology_matches_input;
  /// Largest distance from an output vertex to S (through `SurfaceOracle::closest_point`).
  double max_vertex_distance = 0.0;
};

/// The Hausdorff target's certificate (Criteria::facet_hausdorff), measured on the output by
/// branch and bound (far_triangles, certify.h): from the output to S over its facets, and
/// from S to the output over S's triangles (an analytic S: over its samples every H/8, the
/// upper bound then their largest distance plus that spacing).
struct HausdorffCertificate {
  double target = 0.0;  ///< H
  /// The true two-sided Hausdorff distance lies in [lower, upper]: `lower` was measured at a
  /// point, `upper` bounds every point of both sides.
  double lower = 0.0;
  double upper = 0.0;
  double forward_upper = 0.0;   ///< output → S
  double backward_upper = 0.0;  ///< S → output
  bool backward_sampled = false;  ///< S has no triangles: the backward side from samples
  /// upper ≤ H (the loop stops at upper ≤ 0.95 H, and only then says met).
  bool met = false;
  std::size_t rounds = 0;      ///< measurements made
  std::size_t insertions = 0;  ///< points the loop inserted (before the refinement after them)
  double seconds = 0.0;        ///< the loop's measurements and insertions
};

/// Measurements of the certification loop at most (each a branch and bound both ways).
inline constexpr std::size_t kMaxHausdorffRounds = 40;

struct Timings {
  double initial_sample_s = 0.0;
  double refinement_s = 0.0;
  double extraction_s = 0.0;
  double measurement_s = 0.0;
};

struct Result {
  TriangleMesh mesh;
  /// The patch of each facet and the feature curves as chains of output vertices, for a
  /// piecewise-smooth surface (mesh_piecewise_smooth); empty otherwise.
  SurfaceLabels labels;
  /// What the features were and what was measured of them; unset for a smooth surface.
  std::optional<FeatureQuality> features;
  Status status = Status::Converged;
  std::string reason;  ///< why the run stopped, in words
  Criteria criteria;   ///< the criteria used
  RefinementStats stats;
  Quality quality;
  /// Set with a Hausdorff target (Criteria::facet_hausdorff).
  std::optional<HausdorffCertificate> hausdorff;
  Timings timings;
};

/// Restricted Delaunay refinement of the surface behind `oracle` until every criterion
/// holds, then extraction of the restricted facets as an oriented triangle mesh and
/// measurement of its quality.
/// \throws CriteriaError when the criteria are out of range, or when the estimated vertex
///         count exceeds the budget (checked before any work).
/// \throws InvalidInputError when the initial sample spans no volume.
/// Reaching the budget or a cancel request is a Status, not an exception.
Result mesh_surface(const SurfaceOracle& oracle, const Criteria& criteria,
                    const Options& options = {});

/// A piecewise-smooth surface to mesh: its features (detect_features), one oracle per patch
/// answering for that patch's triangles alone and knowing its topology (components, genus,
/// border loops), and one for the whole surface (for the measurements).
struct PiecewiseSurface {
  const FeatureSet* features = nullptr;
  std::vector<const SurfaceOracle*> patches;  ///< one per patch of `features`
  const SurfaceOracle* whole = nullptr;
};

/// Restricted Delaunay refinement of each patch of a piecewise-smooth surface on its own,
/// the feature curves sampled first and protected (feature_curves.h): every corner is an
/// output vertex, every curve a chain of output edges, every facet on one patch
/// (Result::labels). The criteria hold on every patch; the angle bound but at corners where
/// the input's own angle is below it (counted in FeatureQuality). The same output for any
/// number of threads.
/// 	hrows CriteriaError as mesh_surface; InvalidInputError when a patch is degenerate.
Result mesh_piecewise_smooth(const PiecewiseSurface& surface, const Criteria& criteria,
                             const Options& options = {});

/// Vertices of an ideal mesh of a surface of `area` whose facets are equilateral with
/// circumradius `facet_size` (every ball of radius exactly ε): area / ((3√3/2)·ε²).
/// A lower estimate: real meshes need 1.5–3 times as many.
std::size_t estimate_vertex_count(double area, double facet_size);

/// The budget used when `Options::max_vertices` is unset: 20 × the estimate, at least
/// 50,000 (a coarse size on an input whose small features must be resolved for its
/// topology, femur at 2% of the diagonal: 4.8k vertices for an estimate of 473), at most
/// `kMaxDefaultVertices`.
std::size_t default_vertex_budget(std::size_t estimate);

/// Ceiling of the default budget: about 20 GB of triangulation at ~1.3 kB per vertex.
inline constexpr std::size_t kMaxDefaultVertices = 15'000'000;

/// The default budget's floor for a surface with protected creases (the boundary of a solid
/// with narrow grooves, SurfaceOracle::protected_creases): the sheets that cross there are
/// resolved far below the size where they barely overlap (bones at 1% of the diagonal:
/// 363k vertices for an estimate of 2.5k).
inline constexpr std::size_t kMinProtectedBudget = 500'000;

/// Throws CriteriaError when `criteria` is out of range (see Criteria). Called by
/// mesh_surface; exposed so a front end can validate before loading anything.
void validate_criteria(const Criteria& criteria, bool force);

}  // namespace rdmesh
