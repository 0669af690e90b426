#pragma once
// A patch of a piecewise-smooth surface, as its refiner sees it (piecewise.h drives one
// refiner per patch). The patch's oracle answers for its own triangles only, so its
// Voronoi cells never reach across a feature curve to another patch; its triangulation
// holds the samples of the curves along it (FeatureCurves), which the refiner inserts first
// and keeps: a point that would fall in a curve edge's protecting ball splits that edge
// instead (in every patch along the curve), and the manifold criterion expects each curve
// edge in as many facets as the patch has sides along it (one on a border), every other
// edge in two.
//
// Owns: the map between the refiner's vertices and the curve samples, the vertices added
// far off a flat patch (so that its triangulation spans a volume). May not touch: other
// patches' refiners (a split reaches them through the driver's callback).

#include <cstdint>
#include <functional>
#include <vector>

#include "feature_curves.h"
#include "refine/criteria_rules.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

struct PatchState final : AngleExemption {
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  static constexpr std::uint32_t kFar = 0xFFFFFFFEu;  // a vertex far off a flat patch

  std::uint32_t patch = 0;
  FeatureCurves* curves = nullptr;
  // Splits curve edge e in every patch along its curve (this one included); true when a
  // sample was added.
  std::function<bool(const FeatureCurves::Edge&)> split;
  // Vertices in all the patches' triangulations (for the budget).
  std::function<std::size_t()> vertices;
  double angle_deg = 30.0;  // the angle bound, for the small corners' facets

  std::vector<std::uint32_t> sample_of;     // by vertex id: its sample, kFar or kNone
  std::vector<Vertex_handle> vertex_of;     // by sample: its vertex here, or none
  std::size_t far_vertices = 0;

  std::uint32_t sample(std::uint32_t vertex) const {
    return vertex < sample_of.size() ? sample_of[vertex] : kNone;
  }
  bool is_sample(std::uint32_t vertex) const {
    const std::uint32_t s = sample(vertex);
    return s != kNone && s != kFar;
  }
  bool is_far(std::uint32_t vertex) const { return sample(vertex) == kFar; }
  void record(std::uint32_t vertex, std::uint32_t s, Vertex_handle v) {
    if (sample_of.size() <= vertex) sample_of.resize(vertex + 1, kNone);
    sample_of[vertex] = s;
    if (s == kFar) {
      ++far_vertices;
      return;
    }
    if (vertex_of.size() <= s) vertex_of.resize(s + 1, Vertex_handle());
    vertex_of[s] = v;
  }
  bool has_sample(std::uint32_t s) const { return s < vertex_of.size() && vertex_of[s] != Vertex_handle(); }
  // Whether the facet lies at a corner where the input's own angle is below the bound.
  bool exempt(const FacetFrame& f) const override { return curves->at_small_corner(f.p, angle_deg, patch); }
};

class Refiner;

// A patch refiner's samples (Refiner's patch mode): the first one, and a curve sample
// inserted later (a split made by this patch or another along the curve).
class PatchSampling {
 public:
  // The oracle's initial points outside the curves' protecting balls, then the samples of
  // the curves along the patch, then two far points off a flat patch; every facet examined.
  static void first_sample(Refiner& r);
  // Inserts curve sample s, unless it is a vertex already.
  static void insert_sample(Refiner& r, std::uint32_t s);
};

}  // namespace rdmesh::refine
