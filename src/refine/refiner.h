#pragma once
// The refinement driver (Boissonnat–Oudot 2005, as in CGAL's Surface_mesher): a 3D Delaunay
// triangulation of points on S is refined by inserting centres of bad surface Delaunay
// balls until every restricted facet is good, then the repairs run in order (manifold,
// coverage, creases and corners, topology, lone points), each inserting where its kind of
// defect is, until none finds anything; then the restricted facets are extracted.
//
// Vocabulary: a *facet* is a triangle of the 3D triangulation; its *dual* is the Voronoi
// edge between the circumcentres of its two cells (a ray when one cell is infinite). The
// facet is *restricted* when its dual meets S; each meeting point c is the centre of an
// empty ball through the facet's vertices, its *surface Delaunay ball*, radius r = |c − v|.
//
// The layers, bottom up (each header says what it owns and may not touch):
//   triangulation.h     the Delaunay kernel: cells, names, conflict search, the star
//   criteria_rules.h    one rule per criterion (size, angle, distance)
//   restricted_facets.h what each facet's dual meets: oracle, voxel grid, kept balls, store
//   facet_batch.h       the new facets of the last insertions, examined a batch at a time
//   facet_queue.h       the bad facets, worst first
//   refiner.h           this driver: insertion, the loop, the budget
//   protection.h        protected creases and mirrors (sharp features)
//   split.h             the parallel phase and its ownership rule
//   manifold_repair.h, coverage_repair.h, feature_distance.h, topology_repair.h,
//   lone_points.h       the repairs, each its own (follow.h: what three of them share)
//   extraction.h        the restricted facets as an oriented mesh
//
// Owns: the criteria and options of the run, the layers above, the statistics, the status.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rdmesh/mesh_surface.h"
#include "refine/coverage_repair.h"
#include "refine/criteria_rules.h"
#include "refine/extraction.h"
#include "refine/facet_batch.h"
#include "refine/facet_queue.h"
#include "refine/feature_distance.h"
#include "refine/follow.h"
#include "refine/lone_points.h"
#include "refine/manifold_repair.h"
#include "refine/patch.h"
#include "refine/protection.h"
#include "refine/restricted_facets.h"
#include "refine/split.h"
#include "refine/topology_repair.h"
#include "refine/triangulation.h"
#include "surface_grid.h"

namespace rdmesh::refine {

class Refiner {
 public:
  // `creases`: the oracle's protected_creases(), which the caller has asked for already.
  Refiner(const SurfaceOracle& oracle, const Criteria& criteria, const Options& options,
          std::size_t budget, std::vector<std::vector<Vec3>> creases);
  // The refiner of one patch of a piecewise-smooth surface (patch.h): `oracle` answers for
  // the patch alone; `patch` maps its vertices to the curve samples and splits curves.
  Refiner(const SurfaceOracle& oracle, const Criteria& criteria, const Options& options,
          std::size_t budget, PatchState& patch);
  // A part of a split (region 0 or 1) works on its parent's triangulation.
  Refiner(Refiner& parent, int region);
  Refiner(const Refiner&) = delete;
  Refiner& operator=(const Refiner&) = delete;

  // The whole refinement: the initial sample, the protected creases, the loop.
  void run() {
    start();
    refine_more();
  }
  // The initial sample (with the patch's curve samples), its facets examined.
  void start();
  // The loop until nothing is bad (again after samples were inserted from outside), then
  // the last batch's facets.
  void refine_more();
  // Inserts curve sample `s` of the patch (patch mode), unless it is a vertex already.
  void insert_sample(std::uint32_t s) { PatchSampling::insert_sample(*this, s); }
  // The result: the extraction's mesh, the status and statistics (quality is measured by
  // the caller, mesh_surface).
  Result extract();
  // The restricted facets at the end: the topology check's, when nothing was inserted
  // since, else taken now (once; extract() takes them too).
  Snapshot final_snapshot() {
    std::optional<Snapshot> last = topology_.take_current(stats_.insertions);
    return last ? std::move(*last) : snapshot();
  }
  std::size_t failed_insertions() const { return failed_insertions_; }

  // --- what the layers use ----------------------------------------------------------------

  const SurfaceOracle& oracle() const { return oracle_; }
  const Criteria& criteria() const { return criteria_; }
  const Options& options() const { return options_; }
  const FacetRules& rules() const { return rules_; }
  Triangulation& tri() { return tri_; }
  RestrictedFacets& facets() { return facets_; }
  FacetQueue& queue() { return queue_; }
  RefinementStats& stats() { return stats_; }
  Status status() const { return status_; }
  std::size_t estimate() const { return estimate_; }
  std::size_t budget() const { return budget_; }
  PartState& part() { return part_; }
  // The patch this refiner meshes (patch.h), or null for a whole surface.
  PatchState* patch() { return patch_; }
  const PatchState* patch() const { return patch_; }
  const Timings& timings() const { return timings_; }
  Status status_now() const { return status_; }
  const std::string& reason() const { return reason_; }
  Protection& protection() { return protection_; }
  ManifoldRepair& manifold() { return manifold_; }
  CoverageRepair& coverage() { return coverage_; }
  Follower& follower() { return follower_; }
  TopologyRepair& topology() { return topology_; }
  // Whether the refiner runs on more than one thread (the walks must then mark nothing).
  bool concurrent() const { return arena_.has_value(); }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // Inserts p; false when p is already a vertex (nothing changes), or when it falls in a
  // protecting ball and the crease is split instead (then true for a coverage or topology
  // repair: their loops go on while something changes; a split crease's balls shrink).
  // With `facet`, p is the centre of a surface Delaunay ball of facet (hint, facet) and no
  // point location is needed. The conflict zone is found here rather than inside CGAL's
  // insert, for two things insert does not give: the restricted facets it destroys (their
  // vertices' links change: only those vertices and the vertices of new restricted facets
  // need a manifold check) and the new cells (one on each boundary facet of the zone,
  // without a search around the new vertex).
  bool insert(const Vec3& p, Cell_handle hint, Reason why, int facet = -1);
  // insert() in a part of a split: p, the centre of a surface Delaunay ball of facet
  // (hint, facet), is inserted only when the facet's two cells, the conflict zone and the
  // cells just outside it all belong to this part (owned); false otherwise, and nothing
  // changes.
  bool insert_owned(const Vec3& p, Cell_handle hint, Reason why, int facet);
  // Inserts a crease vertex (no protection applies to it; none where a vertex is already).
  void insert_crease_point(const Vec3& p, Cell_handle hint);
  // Whether there is budget for another vertex; when not, the status says so (and why).
  bool budget_left();
  // Facet (c, i) examined against S (its circumcentres prepared), counted in the stats.
  DualResult examine(Cell_handle c, int i, const FacetFrame& f);
  // Queues facet (c, i) through the cell that owns it (Triangulation::owns_facet), never
  // through the other: an entry whose cell dies is dropped (see refine), and which of the
  // two cells dies first is a matter of geometry, whereas which one a facet iterator or the
  // topology repair happens to name depends on where CGAL put them in memory.
  void enqueue(Cell_handle c, int i, double priority, const std::array<std::uint32_t, 3>& ids,
               double sq_radius, bool topology);
  // Examines the new facets of the insertions since the last call (FacetBatch).
  void examine_pending() { batch_.examine(); }
  // Progress and cancellation, about every 0.1 s. False when cancelled.
  bool poll();
  // Whether a queue entry still names its facet as it was queued: the cell alive and the
  // facet not examined again since.
  bool current(const QueueEntry& e) const {
    return tri_.alive(e.cell, e.generation) && e.cell->ball_sq_radius[e.index] == e.sq_radius;
  }
  // The restricted facets now (extraction.h).
  Snapshot snapshot() { return take_snapshot(*this); }

  // f(0), ..., f(n - 1), on the refiner's threads when there are several; f must not
  // depend on the order.
  template <class F>
  void in_parallel(std::size_t n, std::size_t grain, F&& f) {
    if (!arena_ || n <= grain) {
      for (std::size_t k = 0; k < n; ++k) f(k);
      return;
    }
    arena_->execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t k = r.begin(); k != r.end(); ++k) f(k);
                        });
    });
  }

 private:
  friend class Split;
  friend class FacetBatch;
  friend class PatchSampling;
  friend struct Probes;

  Refiner(const SurfaceOracle& oracle, const Criteria& criteria, const Options& options,
          std::size_t budget, Delaunay* shared, bool parity);

  void insert_initial_sample();
  // The dense first sample (Options::dense_first_sample): `seeds` (the oracle's initial
  // points), then the coverage samples farther than kDenseSpacing·ε from every point kept
  // before them, in the samples' order.
  std::vector<Vec3> dense_sample(const std::vector<Vec3>& seeds);
  // Every finite facet of the triangulation examined and recorded (the first sample's),
  // the circumcentres and the oracle's questions on the refiner's threads, the results
  // recorded in CGAL's facet order on this one.
  void examine_all_facets();
  // The number of vertices the budget counts: this triangulation's, or every patch's.
  std::size_t vertices_used() const { return patch_ ? patch_->vertices() : tri_.named(); }
  void refine();
  void examine_and_queue(Cell_handle c, int i);
  void count(const Examined& e);
  void record(Cell_handle c, int i, const Examined& e);
  void fill_hole(const Point& point, Reason why);
  void on_new_vertex(Vertex_handle v);
  std::size_t split_vertices() const {
    return part_.active() ? std::numeric_limits<std::size_t>::max()
                          : Split::split_vertices(estimate_, options_.split_from_estimate);
  }

  const SurfaceOracle& oracle_;
  const Criteria criteria_;
  const Options& options_;
  const std::size_t budget_;
  FacetRules rules_;
  Triangulation tri_;
  RestrictedFacets facets_;
  // The dense first sample's spacing, times ε (see dense_sample). Measured on five shared
  // meshes at 0.5 %, one thread: 1.1, 1.3 and 1.5 took about the same time (1.5 a little
  // more); 1.1 gives vertex counts within 3 % of the sparse first sample's, 1.3 and 1.5
  // 2-10 % fewer.
  static constexpr double kDenseSpacing = 1.1;
  // Voxel side, times ε: at 2ε the single bit test of SurfaceGrid::misses proves a quarter
  // fewer misses on pinion (0.80M queries left at 0.5 % against 0.64M).
  static constexpr double kGridCell = 1.0;
  std::optional<SurfaceGrid> own_grid_;  // a part of a split reads its parent's
  FacetQueue queue_;
  std::size_t estimate_ = 0;
  PartState part_;
  Protection protection_;
  ManifoldRepair manifold_;
  CoverageRepair coverage_;
  Follower follower_;
  FeatureDistanceRepair features_;
  TopologyRepair topology_;
  LonePointRepair lone_;
  PatchState* patch_ = nullptr;  // patch mode (a part of a split reads its parent's)
  bool started_ = false;
  bool split_instead_ = false;  // the last insert() split a crease instead
  bool split_done_ = false;

  // Insertions per batch in the refinement loop. One: the new facets of an insertion are
  // queued before the next one, as in a one-at-a-time refinement; the phases that insert
  // many points at once (coverage, the topology repair's samples) make larger batches.
  // Larger batches in the loop itself (16, 64: more work per parallel pass) change the
  // order of insertions: the outputs differ, and on the shared meshes some hard cases
  // (femur's spike, a solid whose parts touch at an edge) came out worse; not used.
  static constexpr std::size_t kBatch = 1;
  FacetBatch batch_;
  std::optional<tbb::task_arena> arena_;  // set when more than one thread is allowed
  std::vector<SurfaceHit> hits_;          // scratch of examine()

  Status status_ = Status::Converged;
  std::string reason_;
  RefinementStats stats_;
  Timings timings_;
  std::size_t failed_insertions_ = 0;
  std::chrono::steady_clock::time_point start_;
  double last_poll_ = 0.0;
};

}  // namespace rdmesh::refine
