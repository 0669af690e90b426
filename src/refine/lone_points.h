#pragma once
// Lone points: vertices in no restricted facet, so not in the output. The part of S
// nearest to one is followed by the facets around it, or not: femur's thin spike at 1% of
// the diagonal (with the facet distance 0.1%) kept its tip 1.26ε from the facets around
// a lone vertex, the rest of S being within 0.74ε of them. The samples nearest to a lone
// vertex that lie farther than ε/2 from the facets around its neighbours are inserted.
//
// Owns: the rounds done. May not touch: the queue or the criteria; it inserts through the
// driver (Follower).

#include <cstddef>

namespace rdmesh::refine {

class Refiner;

class LonePointRepair {
 public:
  static constexpr int kLoneRounds = 4;
  static constexpr std::size_t kFewLone = 64;

  explicit LonePointRepair(Refiner& host) : host_(host) {}
  // True when something was inserted; at most kLoneRounds times.
  bool step();

 private:
  Refiner& host_;
  int rounds_ = 0;
};

}  // namespace rdmesh::refine
