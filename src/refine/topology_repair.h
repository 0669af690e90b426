#pragma once
// The topology repair. Size, angle and manifold criteria do not see a handle or a thin part
// smaller than ε: the restricted facets may form a closed manifold of another topology.
// When the oracle knows S's topology and the restricted facets disagree with it, the input's
// narrow places are followed first, then rounds refine where the restricted triangulation
// visibly breaks the topological ball property (Edelsbrunner–Shah).
//
// Owns: S's topology, the narrow places, the rounds done, and the snapshot of the last check
// that matched (the output, unless something is inserted after). May not touch: the
// criteria; it queues facets (Refiner::enqueue) and inserts through the driver.

#include <cstdint>
#include <optional>
#include <vector>

#include "local_topology.h"
#include "rdmesh/oracle.h"
#include "refine/extraction.h"

namespace rdmesh::refine {

class Refiner;

class TopologyRepair {
 public:
  static constexpr int kMaxTopologyRounds = 8;
  // The distance from the facets (ε/kNarrowTolerance) beyond which the input's vertices at a
  // narrow place are inserted, and the passes that may insert some.
  static constexpr double kNarrowTolerance = 16.0;
  static constexpr int kNarrowPasses = 8;

  TopologyRepair(Refiner& host, std::optional<SurfaceTopology> input)
      : host_(host), input_(std::move(input)) {}

  // True when facets were queued or points inserted.
  bool step();

  // The snapshot of the last check, when nothing was inserted since it (`insertions` is
  // RefinementStats::insertions now), else null.
  const Snapshot* current(std::size_t insertions) const {
    return final_ && final_insertions_ == insertions ? &*final_ : nullptr;
  }
  // (Once: a moved-from snapshot is not one.)
  std::optional<Snapshot> take_current(std::size_t insertions) {
    if (!current(insertions)) return std::nullopt;
    std::optional<Snapshot> taken = std::move(final_);
    final_.reset();
    return taken;
  }

 private:
  bool follow_narrow_places(const Snapshot& snap);

  Refiner& host_;
  std::optional<SurfaceTopology> input_;  // S's, when the oracle knows it
  int round_ = 0;
  std::optional<std::vector<NarrowPlace>> narrow_;  // found at the first repair
  int narrow_passes_ = 0;
  // The restricted facets as the last check saw them, and when.
  std::optional<Snapshot> final_;
  std::size_t final_insertions_ = 0;
};

}  // namespace rdmesh::refine
