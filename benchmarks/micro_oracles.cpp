// Oracle micro-benchmarks: queries per second of the Embree and CGAL AABB mesh oracles on
// elephant.off (5,558 triangles), for the two kinds of segments the mesher asks about:
//  - short:  dual-Voronoi-edge-like segments, 0.5–2% of the diagonal, centred within 1% of
//            the diagonal of the surface (most refinement queries look like this);
//  - long:   chords across the bounding box (rays of infinite Voronoi cells, and checks).
// Plus closest-point queries (near S, and anywhere in the box), the implicit torus, and the
// Embree BVH build.
// Counter "queries/s" is a rate (kIsRate): one query per item, one thread.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rdmesh/implicit_oracle.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh_oracles.h"

namespace {

using namespace rdmesh;

// Enough distinct queries to defeat the caches of a 5k-triangle BVH, cycled through.
constexpr std::size_t kQueries = 1 << 16;

struct Random {
  std::mt19937_64 rng;
  explicit Random(std::uint64_t seed) : rng(seed) {}
  double uniform() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  Vec3 direction() {
    const double z = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2.0 * std::numbers::pi);
    const double r = std::sqrt(1.0 - z * z);
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
  Vec3 in_box(const Box3& b) {
    return {uniform(b.min.x, b.max.x), uniform(b.min.y, b.max.y), uniform(b.min.z, b.max.z)};
  }
};

struct Fixture {
  TriangleMesh mesh;
  std::unique_ptr<SurfaceOracle> embree;
  std::unique_ptr<SurfaceOracle> aabb;
  std::unique_ptr<SurfaceOracle> torus;
  std::vector<Segment3> short_segments;
  std::vector<Segment3> long_segments;
  std::vector<Segment3> torus_segments;
  std::vector<Vec3> near_points;  // within 1% of the diagonal of S
  std::vector<Vec3> far_points;   // anywhere in the box grown by 20% of the diagonal

  Fixture() {
    mesh = prepare_input(read_polygon_soup(std::string(RDMESH_MESHES_DIR) + "/elephant.off")).mesh;
    embree = make_embree_oracle(mesh);
    aabb = make_aabb_oracle(mesh);
    torus = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
    const Box3 box = embree->bounding_box();
    const double diag = box.diagonal();
    Random rnd(2024);
    for (std::size_t i = 0; i < kQueries; ++i) {
      const auto& t = mesh.triangles[rnd.rng() % mesh.triangles.size()];
      double u = rnd.uniform(), v = rnd.uniform();
      if (u + v > 1.0) {
        u = 1.0 - u;
        v = 1.0 - v;
      }
      const Vec3& a = mesh.vertices[t[0]];
      const Vec3 on = a + u * (mesh.vertices[t[1]] - a) + v * (mesh.vertices[t[2]] - a);
      const Vec3 mid = on + (0.01 * diag * std::cbrt(rnd.uniform())) * rnd.direction();
      const Vec3 half = (0.5 * rnd.uniform(0.005, 0.02) * diag) * rnd.direction();
      short_segments.push_back({mid - half, mid + half});
      const Vec3 c = rnd.in_box(box);
      const Vec3 d = 0.5 * diag * rnd.direction();
      long_segments.push_back({c - d, c + d});
      near_points.push_back(mid);
      far_points.push_back(rnd.in_box(box.inflated(0.2 * diag)));
      const Box3 tbox = torus->bounding_box().inflated(0.2);
      torus_segments.push_back({rnd.in_box(tbox), rnd.in_box(tbox)});
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

const SurfaceOracle& pick(int which) {
  const Fixture& f = fixture();
  return which == 0 ? *f.embree : *f.aabb;
}

void set_rate(benchmark::State& state) {
  state.counters["queries/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// range(0): 0 = Embree, 1 = AABB; range(1): 0 = short segments, 1 = long chords.
void BM_FirstHit(benchmark::State& state) {
  const SurfaceOracle& oracle = pick(static_cast<int>(state.range(0)));
  const auto& segs = state.range(1) == 0 ? fixture().short_segments : fixture().long_segments;
  std::size_t i = 0;
  std::size_t hits = 0;
  for (auto _ : state) {
    const auto h = oracle.first_hit(segs[i++ % segs.size()]);
    hits += h.has_value();
    benchmark::DoNotOptimize(h);
  }
  set_rate(state);
  state.counters["hit fraction"] = static_cast<double>(hits) / state.iterations();
}

void BM_AllHits(benchmark::State& state) {
  const SurfaceOracle& oracle = pick(static_cast<int>(state.range(0)));
  const auto& segs = state.range(1) == 0 ? fixture().short_segments : fixture().long_segments;
  std::vector<SurfaceHit> hits;
  std::size_t i = 0;
  std::size_t total = 0;
  for (auto _ : state) {
    oracle.all_hits(segs[i++ % segs.size()], hits);
    total += hits.size();
    benchmark::DoNotOptimize(hits.data());
  }
  set_rate(state);
  state.counters["hits/query"] = static_cast<double>(total) / state.iterations();
}

void BM_ClosestPoint(benchmark::State& state) {
  const SurfaceOracle& oracle = pick(static_cast<int>(state.range(0)));
  const auto& pts = state.range(1) == 0 ? fixture().near_points : fixture().far_points;
  std::size_t i = 0;
  for (auto _ : state) {
    const ClosestPoint c = oracle.closest_point(pts[i++ % pts.size()]);
    benchmark::DoNotOptimize(c);
  }
  set_rate(state);
}

void BM_ImplicitTorusAllHits(benchmark::State& state) {
  const SurfaceOracle& oracle = *fixture().torus;
  const auto& segs = fixture().torus_segments;
  std::vector<SurfaceHit> hits;
  std::size_t i = 0;
  for (auto _ : state) {
    oracle.all_hits(segs[i++ % segs.size()], hits);
    benchmark::DoNotOptimize(hits.data());
  }
  set_rate(state);
}

void BM_EmbreeBuild(benchmark::State& state) {
  const TriangleMesh& mesh = fixture().mesh;
  for (auto _ : state) {
    auto oracle = make_embree_oracle(mesh, {.threads = 1});
    benchmark::DoNotOptimize(oracle.get());
  }
  state.counters["triangles/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * mesh.triangles.size()), benchmark::Counter::kIsRate);
}

void oracle_and_segments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"aabb", "long"});
  for (int oracle : {0, 1})
    for (int kind : {0, 1}) b->Args({oracle, kind});
}

void oracle_and_points(benchmark::internal::Benchmark* b) {
  b->ArgNames({"aabb", "far"});
  for (int oracle : {0, 1})
    for (int kind : {0, 1}) b->Args({oracle, kind});
}

BENCHMARK(BM_FirstHit)->Apply(oracle_and_segments);
BENCHMARK(BM_AllHits)->Apply(oracle_and_segments);
BENCHMARK(BM_ClosestPoint)->Apply(oracle_and_points);
BENCHMARK(BM_ImplicitTorusAllHits);
BENCHMARK(BM_EmbreeBuild)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
