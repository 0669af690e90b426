// The batch of new facets (see facet_batch.h).

#include "refine/facet_batch.h"

#include "refine/refiner.h"

namespace rdmesh::refine {

void FacetBatch::examine() {
  Triangulation& tri = host_.tri();
  RestrictedFacets& facets = host_.facets();
  insertions_ = 0;
  if (pending_.empty()) return;
  live_.clear();
  for (const PendingCell& p : pending_)
    if (tri.alive(p.cell, p.generation)) live_.push_back(p.cell);
  pending_.clear();
  // A large batch (the repairs' many insertions) does not keep its buffers for the rest
  // of the run.
  struct Release {
    FacetBatch& r;
    ~Release() {
      constexpr std::size_t kKeep = 8192;
      if (r.pending_.capacity() > kKeep) std::vector<PendingCell>().swap(r.pending_);
      if (r.live_.capacity() > kKeep) std::vector<Cell_handle>().swap(r.live_);
      if (r.work_.capacity() > kKeep) std::vector<std::pair<Cell_handle, int>>().swap(r.work_);
      if (r.results_.capacity() > kKeep) std::vector<Examined>().swap(r.results_);
    }
  } release{*this};
  // Calls f(c, i) for each unexamined facet of the live cells, in a fixed order; a facet
  // between two new cells once, from its owner, unless its result was stored already.
  const auto each_unexamined = [&](auto&& f) {
    for (const Cell_handle c : live_)
      for (int i = 0; i < 4; ++i) {
        if (c->ball_sq_radius[i] != RestrictedFacets::kUnexamined) continue;
        const Cell_handle n = c->neighbor(i);
        if (n->ball_sq_radius[n->index(c)] == RestrictedFacets::kUnexamined && !tri.owns_facet(c, i))
          continue;
        f(c, i);
      }
  };
  // One thread, or too few facets even for the helper: each is examined and recorded in
  // turn, in the order used below, with the same results (a facet seen again from its
  // other cell was stored already, and skipped as the owner rule skips it below).
  // An insertion's few dozen facets go to the helper thread (when measured faster), a
  // larger batch's to TBB.
  const bool short_batch = 2 * live_.size() < kParallelFacets;
  if (!host_.concurrent() || 2 * live_.size() < kHelperFacets ||
      (short_batch && !choice_.next(live_.size(), host_.elapsed()))) {
    each_unexamined([&](Cell_handle c, int i) { host_.examine_and_queue(c, i); });
    return;
  }
  const auto pass = [&](std::size_t n, std::size_t grain, auto&& f) {
    if (short_batch)
      helper_->run(n, kHelperChunk, f);
    else
      host_.in_parallel(n, grain, f);
  };
  // Each live cell's circumcentre is written by one task; the old cells next to them are
  // done afterwards, on this thread.
  pass(live_.size(), 64, [&](std::size_t k) {
    if (!tri.is_infinite(live_[k])) tri.circumcenter(live_[k]);
  });
  work_.clear();
  each_unexamined([&](Cell_handle c, int i) {
    if (tri.dt().is_infinite(c, i)) {
      facets.store(c, i, -1.0);
      return;
    }
    facets.prepare_dual(c, i);
    work_.push_back({c, i});
  });
  results_.resize(work_.size());
  pass(work_.size(), 32, [&](std::size_t k) {
    thread_local std::vector<SurfaceHit> hits;
    const auto [c, i] = work_[k];
    results_[k] = facets.examine_new(c, i, hits);
  });
  for (std::size_t k = 0; k < work_.size(); ++k) {
    host_.count(results_[k]);
    host_.record(work_[k].first, work_[k].second, results_[k]);
  }
}

}  // namespace rdmesh::refine
