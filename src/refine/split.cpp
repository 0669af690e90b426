// The splits (see split.h).

#include "refine/split.h"

#include <algorithm>
#include <array>
#include <exception>
#include <memory>
#include <thread>
#include <utility>

#include "refine/refiner.h"

namespace rdmesh::refine {

namespace {

void add_stats(RefinementStats& to, const RefinementStats& s) {
  to.insertions += s.insertions;
  to.by_size += s.by_size;
  to.by_angle += s.by_angle;
  to.by_distance += s.by_distance;
  to.by_manifold += s.by_manifold;
  to.by_coverage += s.by_coverage;
  to.by_lone += s.by_lone;
  to.by_feature += s.by_feature;
  to.by_topology += s.by_topology;
  to.by_mirror += s.by_mirror;
  to.manifold_repairs_abandoned += s.manifold_repairs_abandoned;
  to.shadow_repairs += s.shadow_repairs;
  to.oracle_queries += s.oracle_queries;
  to.oracle_queries_skipped += s.oracle_queries_skipped;
  to.oracle_queries_spared += s.oracle_queries_spared;
  to.by_curve += s.by_curve;
}

}  // namespace

void Split::run() {
  Refiner& r = host_;
  Box3 box;
  for (const Vertex_handle v : r.tri_.by_id()) box.extend(to_vec(v->point()));
  const Vec3 extent = box.max - box.min;
  std::array<int, 3> axes{0, 1, 2};
  std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) { return extent[a] > extent[b]; });
  for (int round = 0; round < kSplitRounds && r.status_ == Status::Converged; ++round) {
    r.examine_pending();
    if (r.queue_.size() < kSplitMinQueue) return;
    once(axes[static_cast<std::size_t>(round) % 3]);
  }
}

std::uint8_t Split::region_of(Cell_handle c) const {
  int region = -1;
  for (int j = 0; j < 4; ++j) {
    const Vertex_handle v = c->vertex(j);
    if (host_.tri_.is_infinite(v)) continue;
    if (region >= 0 && v->info().region != region) return kMixed;
    region = v->info().region;
  }
  return static_cast<std::uint8_t>(region);
}

void Split::once(int axis) {
  Refiner& r = host_;
  Triangulation& tri = r.tri_;
  Delaunay& dt = tri.dt();
  HugeVector<QueueEntry> entries;
  entries.reserve(r.queue_.size());
  while (!r.queue_.empty()) {
    const QueueEntry e = r.queue_.pop();
    if (tri.alive(e.cell, e.generation)) entries.push_back(e);
  }
  std::vector<std::pair<double, double>> weighted;  // (coordinate, weight)
  weighted.reserve(entries.size());
  double total = 0.0;
  const double sq_size = r.rules_.size().sq_size();
  for (const QueueEntry& e : entries) {
    weighted.emplace_back(tri.vertex(e.ids[0])->point()[axis], std::max(e.sq_radius, sq_size));
    total += weighted.back().second;
  }
  std::sort(weighted.begin(), weighted.end());
  double at = 0.0, below = 0.0;
  for (const auto& [x, w] : weighted) {
    at = x;
    below += w;
    if (below >= 0.5 * total) break;
  }
  std::array<std::unique_ptr<Refiner>, kParts> part;
  const std::uint32_t n0 = static_cast<std::uint32_t>(tri.named());
  std::atomic<std::size_t> inserted{0};
  for (std::size_t k = 0; k < kParts; ++k) {
    part[k].reset(new Refiner(r, static_cast<int>(k)));
    PartState& p = part[k]->part_;
    p.axis = axis;
    p.at = at;
    p.id_base = n0 + static_cast<std::uint32_t>(k) * kPartIds;
    p.budget = (r.budget_ - std::min(r.budget_, r.vertices_used())) / kParts;
    p.progress_base = tri.named();
    p.inserted = &inserted;
  }
  for (const Vertex_handle v : tri.by_id())
    v->info().region = static_cast<std::uint8_t>(part[0]->part_.side_of(to_vec(v->point())));
  // Mixed cells never change during the split: their circumcentres are cached now, and
  // only read by the parts.
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) tri.circumcenter(c);
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) c->region = region_of(c);
  // The queued facets with their three vertices on one side go to that part.
  for (const QueueEntry& e : entries) {
    int side = -1;
    for (int j = 1; j < 4 && side != kMixed; ++j) {
      const Vertex_handle v = e.cell->vertex((e.index + j) & 3);
      const int s = tri.is_infinite(v) ? kMixed : v->info().region;
      side = side < 0 || side == s ? s : kMixed;
    }
    if (side != kMixed)
      part[static_cast<std::size_t>(side)]->queue_.push(e);
    else
      r.queue_.push(e);
  }

  // Each thread takes the next part not taken; progress and cancellation are reported
  // from the calling thread.
  const Vertex_handle infinite = dt.infinite_vertex();
  infinite->info().frozen = true;
  std::atomic<bool> stop{false};
  std::atomic<std::size_t> next{0};
  std::array<std::exception_ptr, 2> failure;
  const auto work = [&](std::size_t thread) {
    try {
      for (std::size_t k = next++; k < kParts && !stop.load(); k = next++) {
        part[k]->part_.stop = &stop;
        part[k]->part_.polls = thread == 0;
        refine_part(*part[k]);
      }
    } catch (...) {
      failure[thread] = std::current_exception();
      stop.store(true);
    }
  };
  if (r.arena_) {
    std::thread other(work, 1);
    work(0);
    other.join();
  } else {
    work(0);
  }
  infinite->info().frozen = false;
  for (const std::exception_ptr& f : failure)
    if (f) std::rethrow_exception(f);
  // A part that reached the hull left a live cell of it (see Refiner::on_new_vertex).
  for (std::size_t k = kParts; k-- > 0;)
    if (part[k]->part_.last_infinite_cell != Cell_handle())
      infinite->set_cell(part[k]->part_.last_infinite_cell);

  // The parts' vertices join, part 0's first: the order of their provisional names, so no
  // order among vertices changes.
  std::array<std::uint32_t, kParts> first{};
  for (std::size_t k = 0; k < kParts; ++k) {
    first[k] = static_cast<std::uint32_t>(tri.named());
    for (const Vertex_handle v : part[k]->part_.new_vertices) tri.name_next(v);
  }
  const auto renamed = [&](std::uint32_t id) {
    if (id < n0) return id;
    const std::uint32_t k = (id - n0) / kPartIds;
    return first[k] + (id - n0 - k * kPartIds);
  };
  for (std::size_t k = 0; k < kParts; ++k) {
    Refiner& h = *part[k];
    r.manifold_.take_dirty(h.manifold_, renamed);
    for (QueueEntry e : h.part_.deferred) {
      for (std::uint32_t& id : e.ids) id = renamed(id);
      r.queue_.push(e);
    }
    add_stats(r.stats_, h.stats_);
    r.failed_insertions_ += h.failed_insertions_;
    ++r.stats_.split_parts;
    r.stats_.split_insertions += h.part_.new_vertices.size();
    if (h.status_ == Status::Cancelled) {
      r.status_ = h.status_;
      r.reason_ = h.reason_;
    }
  }
  if (r.status_ != Status::Converged) return;
  for (std::size_t k = 0; k < kParts; ++k) r.protection_.insert_deferred_mirrors(part[k]->protection_);
}

void Split::refine_part(Refiner& r) {
  PartState& p = r.part_;
  std::size_t steps = 0, reported = 0;
  while (!r.queue_.empty()) {
    if ((++steps & 255) == 0) {
      p.inserted->fetch_add(p.new_vertices.size() - reported, std::memory_order_relaxed);
      reported = p.new_vertices.size();
      if (p.stop->load(std::memory_order_relaxed)) break;
      if (p.polls && !r.poll()) {
        p.stop->store(true);
        break;
      }
    }
    const QueueEntry e = r.queue_.pop();
    if (!r.current(e)) continue;
    const Cell_handle cell = e.cell;
    const int index = e.index;
    const FacetFrame f = r.facets_.frame(cell, index);
    const DualResult d = r.examine(cell, index, f);
    const Badness b = r.rules_.badness(d, f);
    if (!b.bad) continue;
    if (e.topology || !r.budget_left() || p.side_of(d.center) != p.region ||
        !r.insert_owned(d.center, cell, b.reason, index)) {
      p.deferred.push_back(e);
      continue;
    }
    r.protection_.insert_mirror(d.center, d.sq_radius);
    r.examine_pending();
  }
  r.examine_pending();
  while (!r.queue_.empty()) p.deferred.push_back(r.queue_.pop());
}

}  // namespace rdmesh::refine
