#pragma once
// The input's creases and corners against the facet distance δ (SurfaceOracle::
// feature_samples, every ε/8): the distance criterion looks at each facet's ball centre,
// and a facet across a crease can pass it while cutting the crease off by several times the
// bound (cube-meshed at 0.5%: its corner 2.8δ from the facets). The samples farther than
// kFeatureTolerance × δ from the facets around their nearest vertex are inserted; after the
// first look only those near the vertices inserted since (the facets elsewhere are the same).
//
// Owns: the samples (Hilbert order), when they were last looked at, the rounds. May not
// touch: the queue; it inserts through the driver (Follower).

#include <cstdint>
#include <optional>
#include <vector>

#include "rdmesh/geometry.h"

namespace rdmesh::refine {

class Refiner;

class FeatureDistanceRepair {
 public:
  static constexpr double kFeatureSpacing = 1.0 / 8;  // × ε
  // × δ. About as near as the facets come to S elsewhere: the Hausdorff distance of the
  // shared meshes' smooth parts is 1–2.8δ. With 2δ, hand at 1% took 9% more vertices.
  static constexpr double kFeatureTolerance = 2.5;
  static constexpr int kFeatureRounds = 8;

  explicit FeatureDistanceRepair(Refiner& host) : host_(host) {}
  // Needs a facet distance δ. True when something was inserted; at most kFeatureRounds times.
  bool step();

 private:
  Refiner& host_;
  std::optional<std::vector<Vec3>> samples_;
  std::size_t checked_at_ = 0;  // vertices at the last look
  int rounds_ = 0;
};

}  // namespace rdmesh::refine
