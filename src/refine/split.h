#pragma once
// The splits: the parallel phase of the refinement. The driver inserts one point at a
// time, and an insertion's own parallel work (its few dozen new facets) is a few
// microseconds: too little for a second core. Once the sample is dense enough, a split
// divides the vertices by a plane into two parts and refines both at once on the same
// triangulation, each part inserting only where all that the insertion reads or writes is
// its own: a cell belongs to a part when all its finite vertices do. A cell with vertices
// on both sides (mixed) is written by neither part, so it does not change during the split;
// a cell of one part never shares a facet with a cell of the other, so neither part ever
// reaches the other's cells. What a part does therefore depends only on its own cells and
// its queue: the same with one thread (one part, then the other) as with two, and the
// output is the same for any number of threads. What a part cannot do (a facet whose ball
// centre lies on the other side, or whose insertion reaches a mixed cell) is left to the
// refinement that goes on after the split, with everything that comes after (manifold and
// topology repairs, coverage). The next round splits across another axis: what a round
// leaves lies near its plane, and the next plane cuts that band in two.
//
// (Four slabs, or four quadrants, per split with the two threads taking the next free
// part did not pay: at the first split the cells are a few ε long, the interior ones
// much longer, and the conflict zones of a thin or cornered part reach mixed cells so
// often that most of its facets were left over; knot1 at 0.5%: 10k of 30k insertions
// were left to the one-at-a-time refinement with quadrants, 700 with halves.)
//
// Owns: the ownership rule (each cell's region byte, the vertices' sides), a part's own
// state (PartState), the parts' queues while they run, and the joining of their vertices,
// dirty vertices, deferred facets and statistics afterwards. May not touch: the criteria
// or the repairs; a part refines through the driver's own insertion (Refiner::insert_owned).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "refine/facet_queue.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

class Refiner;

// What a Refiner that is a part of a split has of its own (region >= 0).
struct PartState {
  int region = -1;  // its side (0, 1); -1: not a part
  int axis = 0;     // the split's plane: coordinate `axis` at `at`
  double at = 0.0;
  std::uint32_t id_base = 0;  // provisional names from here (see Split::once)
  std::size_t budget = 0;
  std::vector<Vertex_handle> new_vertices;  // the part's insertions, in order
  std::vector<QueueEntry> deferred;         // what the part leaves to its parent
  Cell_handle last_infinite_cell;
  std::atomic<bool>* stop = nullptr;
  bool polls = false;
  std::size_t progress_base = 0;
  std::atomic<std::size_t>* inserted = nullptr;  // by all parts, as last reported

  bool active() const { return region >= 0; }
  // The part of p: 1 when its coordinate on the split's axis is at or above the plane's.
  int side_of(const Vec3& p) const { return p[axis] >= at ? 1 : 0; }
};

class Split {
 public:
  static constexpr std::size_t kParts = 2;
  static constexpr std::size_t kSplitMinVertices = 2000;
  static constexpr std::size_t kSplitFraction = 8;  // the first split at estimate / kSplitFraction vertices
  static constexpr std::uint8_t kMixed = 255;       // a cell with vertices on both sides
  static constexpr std::uint32_t kPartIds = 1u << 30;  // provisional names: part r's from n0 + r·2^30
  static constexpr int kSplitRounds = 4;
  static constexpr std::size_t kSplitMinQueue = 256;  // fewer queued facets: no further round

  // From how many vertices on a split happens (never for small outputs).
  static std::size_t split_vertices(std::size_t estimate, std::size_t from_estimate) {
    if (estimate < from_estimate) return std::numeric_limits<std::size_t>::max();
    return std::max(kSplitMinVertices, estimate / kSplitFraction);
  }

  explicit Split(Refiner& host) : host_(host) {}
  // Rounds of splits, across the axes in turn, longest side of the vertices' box first.
  void run();
  // The refinement of a part: its queue until empty (or its share of the budget, or a
  // stop), leaving what it may not do to the parent (PartState::deferred).
  static void refine_part(Refiner& part);

 private:
  // One split across `axis`, where the queued facets' balls' areas (at least ε² each: a
  // ball of radius r becomes about (r/ε)² facets) are half on either side.
  void once(int axis);
  // The part all finite vertices of c belong to, or kMixed.
  std::uint8_t region_of(Cell_handle c) const;

  Refiner& host_;
};

}  // namespace rdmesh::refine
