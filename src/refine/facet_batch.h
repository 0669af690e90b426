#pragma once
// The batch of new facets: the facets of the cells that the insertions since the last
// examination created, examined against S a batch at a time (on the helper thread for an
// insertion's few dozen facets, through TBB for a large batch), then stored and queued in a
// fixed order, so the output is the same for any number of threads.
//
// Owns: the pending cells (by generation), the batch's work lists, the helper thread and
// its choice. May not touch: the queue or the criteria directly; results go back through
// the driver (Refiner::record).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "pass_helper.h"
#include "refine/restricted_facets.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

class Refiner;

class FacetBatch {
 public:
  // From this many new facets (about two per new cell) up, a batch's facets are examined
  // through TBB: a TBB pass over fewer costs more than it saves.
  static constexpr std::size_t kParallelFacets = 256;
  // From this many up (and below kParallelFacets) the helper thread may take part, when
  // helper_choice_ has measured it faster, kHelperChunk items per claim (a claim moves a
  // cache line between the cores; a facet costs a few tenths of a microsecond). An
  // insertion makes about 40 new facets; a pass over fewer than this is left to the calling
  // thread (a chosen value, not tuned: 8 and 32 facets, or n/4 per claim, were within the
  // noise).
  static constexpr std::size_t kHelperFacets = 16;
  static constexpr std::size_t kHelperChunk = 2;

  explicit FacetBatch(Refiner& host) : host_(host) {}

  // Starts the helper thread (when the refiner has more than one).
  void start_helper() { helper_.emplace(); }
  // A cell created by the insertion just made, whose facets are to be examined.
  void add(Cell_handle c) { pending_.push_back({c, c->generation}); }
  void end_insertion() { ++insertions_; }
  // Insertions since the last examine().
  std::size_t insertions() const { return insertions_; }

  // Examines the unexamined facets of the pending cells that are still alive, each facet
  // once, then records the results in a fixed order. What is examined, and the order in
  // which results are recorded, depend only on the insertions. A facet created and
  // destroyed within the batch is never asked about.
  void examine();

 private:
  struct PendingCell {
    Cell_handle cell;
    std::uint64_t generation;
  };

  Refiner& host_;
  std::vector<PendingCell> pending_;
  std::size_t insertions_ = 0;
  std::vector<Cell_handle> live_;
  std::vector<std::pair<Cell_handle, int>> work_;
  std::vector<Examined> results_;
  std::optional<PassHelper> helper_;  // set when the refiner has more than one thread
  HelperChoice choice_;               // whether an insertion's facets go to it
};

}  // namespace rdmesh::refine
