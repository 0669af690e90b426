#pragma once
// The coverage repair, and the surface samples it shares with the other repairs: points on
// S every ε/2; those farther than ε from every vertex are inserted (farthest first), so that
// every point of S is within ε (plus the sample spacing) of the sample, whatever the
// restricted facets say: a region of S that no Voronoi edge crosses yet is found here.
//
// Owns: the samples (made on another thread while the sample grows up to a split), the
// samples not yet within ε of a vertex. May not touch: the queue or the criteria; it
// inserts through the driver (Refiner::insert).

#include <cstdint>
#include <future>
#include <vector>

#include "rdmesh/geometry.h"

namespace rdmesh::refine {

class Refiner;

class CoverageRepair {
 public:
  // Of the samples, times ε.
  static constexpr double kSampleSpacing = 0.5;

  explicit CoverageRepair(Refiner& host) : host_(host) {}

  // Starts making the samples on another thread.
  void make_samples_ahead();
  // The samples, made now unless made ahead.
  const std::vector<Vec3>& samples();
  // Inserts the samples farther than ε from every vertex; true when something was inserted
  // (or the budget stopped the run).
  bool step();

 private:
  void mark_samples_near_vertices(std::vector<char>& near);

  Refiner& host_;
  std::vector<Vec3> samples_;
  std::future<std::vector<Vec3>> samples_ahead_;  // the samples, being made on another thread
  std::vector<std::uint32_t> uncovered_;  // samples not yet within ε of a vertex (ascending)
  bool all_uncovered_ = false;            // every sample, before the first coverage pass
};

}  // namespace rdmesh::refine
