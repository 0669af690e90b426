// The refinement driver: construction, the loop, insertion and the batch of new facets.
// See refiner.h for the layers.

#include "refine/refiner.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "grid_key.h"
#include "threads.h"

namespace rdmesh::refine {

Refiner::Refiner(const SurfaceOracle& oracle, const Criteria& criteria, const Options& options,
                 std::size_t budget, std::vector<std::vector<Vec3>> creases)
    : Refiner(oracle, criteria, options, budget, nullptr, !creases.empty()) {
  if (!creases.empty()) protection_.protect(std::move(creases));
  if (const TriangleMesh* mesh = oracle.triangle_mesh()) {
    own_grid_.emplace(*mesh, kGridCell * criteria.facet_size);
    facets_.set_grid(&*own_grid_);
  }
}

Refiner::Refiner(const SurfaceOracle& oracle, const Criteria& criteria, const Options& options,
                 std::size_t budget, PatchState& patch)
    : Refiner(oracle, criteria, options, budget, nullptr, false) {
  patch_ = &patch;
  rules_.set_angle_exemption(patch_);
  if (const TriangleMesh* mesh = oracle.triangle_mesh()) {
    own_grid_.emplace(*mesh, kGridCell * criteria.facet_size);
    facets_.set_grid(&*own_grid_);
  }
}

Refiner::Refiner(Refiner& parent, int region)
    : Refiner(parent.oracle_, parent.criteria_, parent.options_, parent.budget_,
              &parent.tri_.dt(), parent.facets_.parity()) {
  part_.region = region;
  patch_ = parent.patch_;
  if (patch_) rules_.set_angle_exemption(patch_);
  start_ = parent.start_;
  protection_.share(parent.protection_);
  facets_.set_grid(parent.facets_.grid());
  facets_.set_kept_check(parent.facets_.kept_check());
}

Refiner::Refiner(const SurfaceOracle& oracle, const Criteria& criteria, const Options& options,
                 std::size_t budget, Delaunay* shared, bool parity)
    : oracle_(oracle), criteria_(criteria), options_(options), budget_(budget),
      rules_(criteria), tri_(shared), facets_(tri_, oracle, rules_, parity),
      estimate_(estimate_vertex_count(oracle.area(), criteria.facet_size)),
      protection_(*this, criteria.facet_size), manifold_(*this, tri_, estimate_),
      coverage_(*this), follower_(*this), features_(*this),
      topology_(*this,
                [&]() -> std::optional<SurfaceTopology> {
                  if (std::optional<SurfaceTopology> t = oracle.topology();
                      t && !t->component_genus.empty())
                    return t;
                  return std::nullopt;
                }()),
      lone_(*this), batch_(*this) {
  stats_.vertex_budget = budget;
}

void Refiner::start() {
  start_ = std::chrono::steady_clock::now();
  const int threads = capped_threads(options_.threads);
  if (threads > 1) {
    arena_.emplace(threads);
    batch_.start_helper();
  }
  // With a split ahead, the other thread makes the coverage samples while this one
  // refines the sample up to the split.
  if (arena_ && split_vertices() != std::numeric_limits<std::size_t>::max())
    coverage_.make_samples_ahead();
  // The creases' first vertices are registered (their balls keep the initial sample away)
  // before that sample is inserted, and inserted after it.
  const std::vector<Vec3> crease_points = protection_.initial_points();
  insert_initial_sample();
  protection_.insert_samples(crease_points);
  timings_.initial_sample_s = elapsed();
  started_ = true;
}

void Refiner::refine_more() {
  const double t0 = elapsed();
  refine();
  examine_pending();  // the facets of the last batch, whatever ended the refinement
  timings_.refinement_s += elapsed() - t0;
}

void Refiner::insert_initial_sample() {
  if (patch_) {
    PatchSampling::first_sample(*this);
    return;
  }
  std::vector<Vec3> points =
      oracle_.initial_points(options_.initial_points_per_component, options_.seed);
  Delaunay& dt = tri_.dt();
  // Protected creases keep the sample out of their balls point by point: the dense sample
  // is for smooth surfaces only.
  bool dense = options_.dense_first_sample && !protection_.active();
  if (dense) {
    // Not where it would take more than half the budget (a small --max-vertices).
    std::vector<Vec3> sample = dense_sample(points);
    dense = sample.size() <= budget_ / 2;
    if (dense) points = std::move(sample);
  }
  if (dense) {
    // CGAL's range insertion (spatially sorted, one thread: no lock structure is set, so
    // only its Hilbert sort may use TBB, which splits at medians and gives the same order
    // on any number of threads). Each vertex carries its point's place in `points` as its
    // name, so the names do not follow CGAL's order.
    std::vector<std::pair<Point, VertexInfo>> named(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      named[k] = {to_point(points[k]), VertexInfo{static_cast<std::uint32_t>(k)}};
    const auto insert_all = [&] { dt.insert(named.begin(), named.end()); };
    if (arena_) {
      arena_->execute(insert_all);
    } else {
      tbb::task_arena one(1);
      one.execute(insert_all);
    }
    tri_.name_inserted(points.size());
  } else {
    Cell_handle hint;
    for (const Vec3& p : points) {
      if (protection_.protecting(p) >= 0) continue;
      const std::size_t before = dt.number_of_vertices();
      const Vertex_handle v = dt.insert(to_point(p), hint);
      if (dt.number_of_vertices() == before) continue;
      tri_.name_next(v);
      hint = v->cell();
    }
  }
  stats_.initial_points = tri_.named();
  if (dt.dimension() < 3) {
    std::ostringstream msg;
    msg << "the initial sample (" << tri_.named()
        << " points) spans no volume: the surface is flat or degenerate";
    throw InvalidInputError(msg.str());
  }
  if (dense) {
    examine_all_facets();
  } else {
    for (auto it = dt.finite_facets_begin(); it != dt.finite_facets_end(); ++it)
      examine_and_queue(it->first, it->second);
  }
  if (criteria_.manifold)
    for (Vertex_handle v : tri_.by_id()) manifold_.mark_dirty(v);
}

std::vector<Vec3> Refiner::dense_sample(const std::vector<Vec3>& seeds) {
  const std::vector<Vec3>& samples = coverage_.samples();
  const double spacing = kDenseSpacing * criteria_.facet_size;
  const double sq_spacing = spacing * spacing;
  // Cells of side `spacing` at least: a point within `spacing` of p lies in p's cell or
  // one of the 26 around it.
  const GridKey grid(facets_.clip_box(), spacing);
  std::vector<Vec3> kept;
  kept.reserve(seeds.size() + estimate_ + estimate_ / 4);
  constexpr std::uint32_t kNone = ~std::uint32_t{0};
  std::vector<std::uint32_t> next;  // the point kept before kept[k] in its cell, or kNone
  next.reserve(kept.capacity());
  // Open addressing, linear probing, from a cell's key (kEmpty never is one: keys have 63
  // bits) to the last point kept in it; at most half full.
  constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::vector<std::uint64_t> keys;
  std::vector<std::uint32_t> heads;
  std::size_t mask = 0, used = 0;
  const auto slot = [&](std::uint64_t key) {
    std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 17) & mask;
    while (keys[h] != kEmpty && keys[h] != key) h = (h + 1) & mask;
    return h;
  };
  const auto grow = [&](std::size_t size) {
    std::vector<std::uint64_t> old_keys(size, kEmpty);
    std::vector<std::uint32_t> old_heads(size, kNone);
    keys.swap(old_keys);
    heads.swap(old_heads);
    mask = size - 1;
    for (std::size_t k = 0; k < old_keys.size(); ++k)
      if (old_keys[k] != kEmpty) {
        const std::size_t h = slot(old_keys[k]);
        keys[h] = old_keys[k];
        heads[h] = old_heads[k];
      }
  };
  std::size_t size = 1024;
  while (size < 2 * kept.capacity()) size *= 2;
  grow(size);
  const auto keep = [&](const Vec3& p) {
    if (2 * (used + 1) > keys.size()) grow(2 * keys.size());
    const std::size_t h = slot(grid(p));
    if (keys[h] == kEmpty) {
      keys[h] = grid(p);
      ++used;
    }
    next.push_back(heads[h]);
    heads[h] = static_cast<std::uint32_t>(kept.size());
    kept.push_back(p);
  };
  // A kept point nearer p than sq (squared), or kNone.
  const auto near = [&](const Vec3& p, double sq) {
    const auto c = grid.at(p);
    // p's own cell first: most points are near one kept in it.
    for (int m = 0; m < 27; ++m) {
      const std::int64_t dx = (m % 3 + 1) % 3 - 1, dy = (m / 3 % 3 + 1) % 3 - 1,
                         dz = (m / 9 + 1) % 3 - 1;
      if (c[0] + dx < 0 || c[1] + dy < 0 || c[2] + dz < 0) continue;
      const std::size_t h = slot(GridKey::pack(c[0] + dx, c[1] + dy, c[2] + dz));
      if (keys[h] == kEmpty) continue;
      for (std::uint32_t j = heads[h]; j != kNone; j = next[j])
        if (squared_distance(kept[j], p) < sq) return j;
    }
    return kNone;
  };
  // The seeds all, but for repeats (a vertex shared by two components is a seed of each).
  for (const Vec3& p : seeds)
    if (near(p, std::numeric_limits<double>::min()) == kNone) keep(p);
  // Consecutive samples are close (a mesh oracle lists them triangle by triangle): the
  // point that was near the last one is tried first.
  std::uint32_t last = kNone;
  for (const Vec3& p : samples) {
    if (last != kNone && squared_distance(kept[last], p) < sq_spacing) continue;
    last = near(p, sq_spacing);
    if (last == kNone) keep(p);
  }
  return kept;
}

void Refiner::examine_all_facets() {
  Delaunay& dt = tri_.dt();
  std::vector<Cell_handle> cells;
  cells.reserve(dt.number_of_finite_cells());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) cells.push_back(c);
  // Each cell's circumcentre is written by one task.
  in_parallel(cells.size(), 256, [&](std::size_t k) { tri_.circumcenter(cells[k]); });
  // Each facet from its owner (Triangulation::owns_facet; the finite cell of a facet on the
  // hull), in blocks of cells, so that the results of a few hundred thousand facets are
  // never held at once; recorded in the cells' order. Every facet's neighbour across it
  // holds -1 until recorded, so examine_new decides each one alone (kept_ball has no
  // crossing to go by), in any order and on any thread.
  constexpr std::size_t kBlock = 1 << 13;
  std::vector<std::array<Examined, 4>> results;
  std::vector<std::uint8_t> owned;
  for (std::size_t first = 0; first < cells.size(); first += kBlock) {
    const std::size_t n = std::min(kBlock, cells.size() - first);
    results.resize(n);
    owned.assign(n, 0);
    in_parallel(n, 16, [&](std::size_t k) {
      thread_local std::vector<SurfaceHit> hits;
      const Cell_handle c = cells[first + k];
      for (int i = 0; i < 4; ++i)
        if (tri_.owns_facet(c, i)) {
          results[k][i] = facets_.examine_new(c, i, hits);
          owned[k] |= static_cast<std::uint8_t>(1u << i);
        }
    });
    for (std::size_t k = 0; k < n; ++k)
      for (int i = 0; i < 4; ++i)
        if (owned[k] & (1u << i)) {
          count(results[k][i]);
          record(cells[first + k], i, results[k][i]);
        }
  }
}

// --- the refinement loop -----------------------------------------------------------------

bool Refiner::budget_left() {
  if (part_.active()) return part_.new_vertices.size() < part_.budget;
  if (vertices_used() < budget_) return true;
  status_ = Status::VertexLimitReached;
  std::ostringstream msg;
  msg << "stopped at the vertex budget of " << budget_ << " with " << queue_.size()
      << " facets still queued; ";
  const std::size_t repairs = stats_.by_manifold + stats_.by_topology + stats_.by_mirror;
  if (2 * repairs >= stats_.insertions)
    // A thin wall or a narrow gap: the restricted facets become a manifold only once the
    // sample is finer than the gap, whatever the size (a plate 0.2ε thick needs balls of
    // 0.4ε), so the size is not what to change.
    msg << repairs << " of the " << stats_.insertions
        << " insertions repaired the manifold or the topology, where parts of the surface "
           "are nearer each other than the size (a thin wall or a narrow gap) and need a "
           "finer sample there than the size asks for: raise --max-vertices (a larger size "
           "does not help there)";
  else
    msg << "raise --max-vertices or the size";
  reason_ = msg.str();
  return false;
}

void Refiner::refine() {
  std::size_t steps = 0;
  for (;;) {
    if ((++steps & 255) == 0 && !poll()) return;
    if (queue_.empty() || batch_.insertions() >= kBatch) examine_pending();
    if (!split_done_ && tri_.named() >= split_vertices()) {
      split_done_ = true;
      Split(*this).run();
      if (status_ != Status::Converged) return;
    }
    if (!queue_.empty()) {
      const QueueEntry e = queue_.pop();
      // An entry whose cell is gone is dropped without looking its facet up (the lookup
      // searches the cells around a vertex, and most such facets are gone too): a facet
      // that outlived one of its cells was on the boundary of that insertion's conflict
      // zone, was examined again there, and queued again if still bad. The entry's cell
      // is the facet's owner (enqueue), so whether it is gone depends on the geometry
      // alone. (Naming the facet by either cell made sphere966 — cospherical, centrally
      // symmetric, with antipodal facets whose priorities are a rounding apart — refine
      // antipodal pairs in either order from one run of a process to the next.)
      if (!current(e)) continue;
      const Cell_handle cell = e.cell;
      const int index = e.index;
      const FacetFrame f = facets_.frame(cell, index);
      const DualResult d = examine(cell, index, f);
      const Badness b = e.topology ? Badness{d.restricted, e.priority, Reason::Topology}
                                   : rules_.badness(d, f);
      if (!b.bad) continue;
      if (!budget_left()) return;
      if (insert(d.center, cell, b.reason, index)) protection_.insert_mirror(d.center, d.sq_radius);
      else if (split_instead_ && current(e)) queue_.push(e);
      continue;
    }
    // The queue is empty: the repairs, in order, each inserting where its kind of defect is
    // (true when it did, or when the budget stopped it), until none finds anything.
    if (criteria_.manifold && manifold_.step()) {
      if (status_ != Status::Converged) return;
      continue;
    }
    if (status_ != Status::Converged) return;
    if (coverage_.step()) {
      if (status_ != Status::Converged) return;
      continue;
    }
    if (features_.step()) continue;
    if (topology_.step()) continue;
    if (lone_.step()) continue;
    break;
  }
  if (status_ == Status::Converged) reason_ = "every criterion holds";
}

bool Refiner::poll() {
  const double now = elapsed();
  if (now - last_poll_ < 0.1) return true;
  last_poll_ = now;
  const std::size_t vertices =
      !part_.active() ? tri_.named()
                      : part_.progress_base + part_.inserted->load(std::memory_order_relaxed);
  if (options_.progress) options_.progress({vertices, queue_.size(), now});
  if (options_.cancel && options_.cancel()) {
    status_ = Status::Cancelled;
    reason_ = "cancelled";
    return false;
  }
  return true;
}

// --- the batch of new facets -------------------------------------------------------------

DualResult Refiner::examine(Cell_handle c, int i, const FacetFrame& f) {
  facets_.prepare_dual(c, i);
  const DualResult r = facets_.examine_prepared(c, i, f, hits_);
  stats_.oracle_queries += r.queried;
  stats_.oracle_queries_skipped += r.skipped;
  return r;
}

void Refiner::examine_and_queue(Cell_handle c, int i) {
  if (tri_.dt().is_infinite(c, i)) {
    facets_.store(c, i, -1.0);
    return;
  }
  facets_.prepare_dual(c, i);
  const Examined e = facets_.examine_new(c, i, hits_);
  count(e);
  record(c, i, e);
}

// Adds an examination's queries, skipped and spared ones to the stats.
void Refiner::count(const Examined& e) {
  stats_.oracle_queries += e.queried;
  stats_.oracle_queries_skipped += e.skipped;
  stats_.oracle_queries_spared += e.spared;
}

// Stores what the dual of facet (c, i) meets and queues the facet when it is bad.
void Refiner::record(Cell_handle c, int i, const Examined& e) {
  facets_.store(c, i, e.sq_radius, e.crossing);
  // A new restricted facet changes the links of its three vertices.
  if (e.sq_radius >= 0.0 && criteria_.manifold)
    for (const Vertex_handle u : e.v) manifold_.mark_dirty(u);
  if (e.badness.bad) enqueue(c, i, e.badness.priority, e.ids, e.sq_radius, false);
}

void Refiner::enqueue(Cell_handle c, int i, double priority, const std::array<std::uint32_t, 3>& ids,
                      double sq_radius, bool topology) {
  if (!tri_.owns_facet(c, i)) {
    const Cell_handle n = c->neighbor(i);
    i = n->index(c);
    c = n;
  }
  queue_.push({priority, c, c->generation, sq_radius, ids, static_cast<std::uint8_t>(i), topology});
}

// Registers a vertex just inserted into the hole whose outer side the triangulation's hole()
// lists: names it and marks the facets of its new cells that changed as unexamined
// (FacetBatch asks the oracle about them, a batch at a time). Those through v are new.
// Those opposite v were facets of the hole's boundary, whose dual lost the end that was a
// dead cell's circumcentre: a Voronoi edge only shrinks when a site is added, so one that
// did not meet S before (stored radius -1) does not now, and is not asked again. (One that
// met S an even number of times, under parity, may meet it once now.) One that met S once is
// decided from that crossing (RestrictedFacets::kept_ball).
void Refiner::on_new_vertex(Vertex_handle v) {
  if (!part_.active()) {
    tri_.name_next(v);
  } else {
    // A part of a split names its vertices from its own range; the parent renumbers
    // them after the split, in the same order (see Split::once).
    v->info().id = part_.id_base + static_cast<std::uint32_t>(part_.new_vertices.size());
    v->info().region = static_cast<std::uint8_t>(part_.region);
    part_.new_vertices.push_back(v);
  }
  for (const auto& [outside, j] : tri_.hole()) {
    const Cell_handle c = outside->neighbor(j);  // the new cell on this boundary facet
    const int iv = c->index(v);
    if (part_.active() && tri_.is_infinite(c)) part_.last_infinite_cell = c;
    c->region = static_cast<std::uint8_t>(part_.region);  // a part's new cells are its own
    c->ball_sq_radius.fill(RestrictedFacets::kUnexamined);
    const double before = outside->ball_sq_radius[j];
    if (before == -1.0 && !facets_.tiny_facet(c, iv))
      c->ball_sq_radius[iv] = -1.0;
    batch_.add(c);
  }
  batch_.end_insertion();
}

// --- insertion ---------------------------------------------------------------------------

bool Refiner::insert(const Vec3& p, Cell_handle hint, Reason why, int facet) {
  split_instead_ = false;
  if (patch_ && !part_.active()) {
    // A point in a curve edge's protecting ball splits the edge instead (in every patch
    // along the curve); where the edge is at the floor, the point goes in after all.
    if (const std::optional<FeatureCurves::Edge> e = patch_->curves->protecting(patch_->patch, p)) {
      split_instead_ = patch_->split(*e);
      if (split_instead_) return why == Reason::Coverage || why == Reason::Topology;
      ++stats_.protected_points_inserted;
    }
  } else if (const std::int64_t k = !part_.active() ? protection_.protecting(p) : -1; k >= 0) {
    split_instead_ = protection_.split_near(p, k, hint);
    if (split_instead_) return why == Reason::Coverage || why == Reason::Topology;
    ++stats_.protected_points_inserted;  // the crease is split as finely as it goes
  }
  const Point point = to_point(p);
  Cell_handle start = facet >= 0 ? tri_.conflict_start(point, hint, facet) : Cell_handle();
  if (start == Cell_handle()) {
    Delaunay::Locate_type lt;
    int li, lj;
    start = tri_.dt().locate(point, lt, li, lj, hint);
    if (lt == Delaunay::VERTEX) {
      ++failed_insertions_;
      return false;
    }
  }
  tri_.find_conflicts<false>(point, start);
  fill_hole(point, why);
  return true;
}

bool Refiner::insert_owned(const Vec3& p, Cell_handle hint, Reason why, int facet) {
  if (hint->region != part_.region || hint->neighbor(facet)->region != part_.region) return false;
  if (protection_.protecting(p) >= 0) return false;
  if (patch_ && patch_->curves->protecting(patch_->patch, p)) return false;
  const Point point = to_point(p);
  const Cell_handle start = tri_.conflict_start(point, hint, facet);
  if (start == Cell_handle() || !tri_.find_conflicts<true>(point, start, part_.region)) return false;
  fill_hole(point, why);
  return true;
}

void Refiner::insert_crease_point(const Vec3& p, Cell_handle hint) {
  const Point point = to_point(p);
  Delaunay::Locate_type lt;
  int li, lj;
  const Cell_handle start = tri_.dt().locate(point, lt, li, lj, hint);
  if (lt == Delaunay::VERTEX) return;
  tri_.find_conflicts<false>(point, start);
  fill_hole(point, Reason::Crease);
}

// Inserts `point` into the hole made of the last conflict zone, registers the new vertex
// and marks the vertices of the restricted facets that die for a manifold check.
void Refiner::fill_hole(const Point& point, Reason why) {
  if (criteria_.manifold)
    for (const Cell_handle z : tri_.conflict_zone())
      for (int i = 0; i < 4; ++i) {
        if (z->ball_sq_radius[i] < 0.0) continue;
        for (int k = 1; k < 4; ++k) manifold_.mark_dirty(z->vertex((i + k) & 3));
      }
  const Vertex_handle v = tri_.fill_zone(point);
  ++stats_.insertions;
  switch (why) {
    case Reason::Size: ++stats_.by_size; break;
    case Reason::Angle: ++stats_.by_angle; break;
    case Reason::Distance: ++stats_.by_distance; break;
    case Reason::Manifold: ++stats_.by_manifold; break;
    case Reason::Coverage: ++stats_.by_coverage; break;
    case Reason::Topology: ++stats_.by_topology; break;
    case Reason::Lone: ++stats_.by_lone; break;
    case Reason::Feature: ++stats_.by_feature; break;
    case Reason::Mirror: ++stats_.by_mirror; break;
    case Reason::Crease: ++stats_.crease_vertices; break;
    case Reason::Curve: ++stats_.by_curve; break;
    case Reason::Hausdorff: ++stats_.by_hausdorff; break;
  }
  on_new_vertex(v);
}

// --- the result --------------------------------------------------------------------------

Result Refiner::extract() {
  const auto t0 = std::chrono::steady_clock::now();
  Result result;
  result.status = status_;
  result.reason = reason_;
  result.criteria = criteria_;
  Snapshot snap = final_snapshot();
  result.mesh = std::move(snap.mesh);
  stats_.lone_points = snap.lone;
  const double max_sq_radius = snap.max_sq_radius;
  const double max_center_distance = snap.max_center_distance;

  result.quality.max_ball_radius = std::sqrt(max_sq_radius);
  result.quality.max_center_distance = max_center_distance;
  result.quality.max_ball_radius_over_size = snap.max_size_ratio;
  result.quality.ball_size_ratio_histogram = snap.size_ratio_histogram;
  result.stats = stats_;
  result.timings = timings_;
  result.timings.extraction_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (result.status == Status::Converged && (failed_insertions_ > 0 || snap.lone > 0)) {
    std::ostringstream msg;
    msg << "every criterion holds";
    if (failed_insertions_ > 0)
      msg << "; " << failed_insertions_ << " insertions found their point already in the sample";
    // Where S has detail far finer than the sample that no criterion saw (a spike, a
    // crumpled patch of a scan), a sample point can end with its region of S bounded by
    // Voronoi facets alone: in no restricted facet, so not an output vertex. The output is
    // then the restricted Delaunay triangulation of a sample that includes those points,
    // and may differ from that of its own vertices next to them (verify's `complete`).
    if (snap.lone > 0)
      msg << "; " << snap.lone
          << " sample points are in no restricted facet (detail of the surface finer than "
             "the sample) and are not output vertices";
    result.reason = msg.str();
  }
  return result;
}

}  // namespace rdmesh::refine

