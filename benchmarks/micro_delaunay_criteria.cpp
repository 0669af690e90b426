// Micro-benchmarks on a real rdmesh output (elephant.off at ε = 0.5% of the diagonal,
// angle 30°, distance 0.1%, computed once, single thread):
//  - Delaunay insertions per second (CGAL Delaunay_triangulation_3, Epick) of its vertices
//    in refinement order (vertex-id order is rdmesh's insertion order) without and with
//    the previous vertex as hint, spatially sorted with hint, and as one range insert;
//  - oracle queries per second on the dual-like segments of its facets (the segment through
//    each facet's circumcentre along its normal, half-length its circumradius), Embree and
//    AABB, all_hits (what the refiner asks) and first_hit;
//  - criteria evaluation: the public functions of the criteria (validate_criteria,
//    estimate_vertex_count) and the angle measure of a facet (triangle_angles_deg). The
//    refiner's per-facet badness test is internal to src/refine.cpp and has no public hook.
// The SurfaceOracle interface has no packet or stream query: every rate here is of single
// queries, one thread (micro_embree_packets.cpp measures Embree's packets and streams).

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "delaunay_build.h"
#include "dual_like_segments.h"
#include "micro_inputs.h"
#include "rdmesh/certify.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"

namespace {

using namespace rdmesh;
using namespace rdmesh::bench;

struct OutputFixture {
  TriangleMesh input;
  std::unique_ptr<SurfaceOracle> embree;
  std::unique_ptr<SurfaceOracle> aabb;
  Result result;
  std::vector<Segment3> duals;

  OutputFixture() {
    input = micro_input();
    embree = make_embree_oracle(input);
    aabb = make_aabb_oracle(input);
    result = micro_run(*embree);
    duals = dual_like_segments(result.mesh);
  }
};

const OutputFixture& output() {
  static const OutputFixture f;
  return f;
}

// range(0): InsertionOrder.
void BM_DelaunayInsert(benchmark::State& state) {
  const auto order = static_cast<InsertionOrder>(state.range(0));
  const std::vector<Vec3>& points = output().result.mesh.vertices;
  for (auto _ : state) benchmark::DoNotOptimize(build_delaunay(points, order));
  state.counters["points/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * points.size()), benchmark::Counter::kIsRate);
  state.counters["points"] = static_cast<double>(points.size());
  static const char* const kNames[] = {"bulk range insert", "refinement order, no hint",
                                       "refinement order, hint", "spatially sorted, hint"};
  state.SetLabel(kNames[state.range(0)]);
}
BENCHMARK(BM_DelaunayInsert)
    ->ArgName("order")
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond);

// range(0): 0 = Embree, 1 = AABB; range(1): 0 = all_hits, 1 = first_hit.
void BM_DualLikeQuery(benchmark::State& state) {
  const OutputFixture& f = output();
  const SurfaceOracle& oracle = state.range(0) == 0 ? *f.embree : *f.aabb;
  const bool all = state.range(1) == 0;
  std::vector<SurfaceHit> hits;
  std::size_t i = 0, total = 0;
  for (auto _ : state) {
    const Segment3& s = f.duals[i++ % f.duals.size()];
    if (all) {
      oracle.all_hits(s, hits);
      total += hits.size();
    } else {
      total += oracle.first_hit(s).has_value();
    }
    benchmark::DoNotOptimize(total);
  }
  state.counters["queries/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["hits/query"] = static_cast<double>(total) / state.iterations();
}
BENCHMARK(BM_DualLikeQuery)->ArgNames({"aabb", "first"})->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1});

void BM_FacetAngles(benchmark::State& state) {
  const TriangleMesh& m = output().result.mesh;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& t = m.triangles[i++ % m.triangles.size()];
    benchmark::DoNotOptimize(triangle_angles_deg(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]));
  }
  state.counters["facets/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FacetAngles);

void BM_AngleRangeWholeMesh(benchmark::State& state) {
  const TriangleMesh& m = output().result.mesh;
  for (auto _ : state) benchmark::DoNotOptimize(angle_range(m));
  state.counters["facets/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * m.triangles.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AngleRangeWholeMesh)->Unit(benchmark::kMicrosecond);

void BM_ValidateCriteria(benchmark::State& state) {
  Criteria c;
  c.facet_size = 0.01;
  c.facet_distance = 0.001;
  for (auto _ : state) {
    validate_criteria(c, false);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_ValidateCriteria);

void BM_EstimateVertexCount(benchmark::State& state) {
  double area = 1.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimate_vertex_count(area, 0.01));
    area += 1e-9;
  }
}
BENCHMARK(BM_EstimateVertexCount);

}  // namespace
