// Embree traversal alone, one ray at a time against packets of 4, 8 and 16 rays and a ray
// stream, on the segments the refiner really asks about: every `all_hits` query of rdmesh
// meshing elephant at 0.5% of the diagonal (distance 0.1%, one thread), recorded in order,
// so consecutive queries are the dual edges of one insertion's new facets, the batch a packet
// would hold. The scene is built as the production oracle builds it (recentred, robust
// mode, high build quality) and every candidate is rejected in the filter, as the oracle
// does to see them all; the double-precision re-examination of the candidates (a third of
// the oracle's time) is left out, since no packet would change it.
// Counter "queries/s": segments traced per second of CPU; "candidates/query" must be the
// same for every width (the packets propose what the single rays propose).

#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "micro_inputs.h"
#include "rdmesh/mesh_oracles.h"

namespace {

using namespace rdmesh;

// Forwards to an oracle and records the segments of its all_hits queries.
class RecordingOracle final : public SurfaceOracle {
 public:
  explicit RecordingOracle(const SurfaceOracle& inner) : inner_(inner) {}
  Box3 bounding_box() const override { return inner_.bounding_box(); }
  void all_hits(const Segment3& s, std::vector<SurfaceHit>& hits) const override {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      segments.push_back(s);
    }
    inner_.all_hits(s, hits);
  }
  ClosestPoint closest_point(const Vec3& p) const override { return inner_.closest_point(p); }
  std::vector<Vec3> initial_points(std::size_t n, std::uint64_t seed) const override {
    return inner_.initial_points(n, seed);
  }
  std::vector<Vec3> surface_samples(double spacing) const override {
    return inner_.surface_samples(spacing);
  }
  const TriangleMesh* triangle_mesh() const override { return inner_.triangle_mesh(); }
  double area() const override { return inner_.area(); }
  std::optional<SurfaceTopology> topology() const override { return inner_.topology(); }
  std::string description() const override { return inner_.description(); }

  mutable std::vector<Segment3> segments;

 private:
  const SurfaceOracle& inner_;
  mutable std::mutex mutex_;
};

struct Scene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Vec3 center;
  std::vector<Segment3> segments;  // the refiner's queries, in its order

  Scene() {
    const TriangleMesh mesh = bench::micro_input();
    const auto oracle = make_embree_oracle(mesh, {.threads = 1});
    RecordingOracle recorder(*oracle);
    (void)bench::micro_run(recorder);
    segments = std::move(recorder.segments);

    center = oracle->bounding_box().center();
    device = rtcNewDevice("threads=1");
    scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.vertices.size()));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
    for (std::size_t k = 0; k < mesh.vertices.size(); ++k) {
      const Vec3 p = mesh.vertices[k] - center;
      v[3 * k] = static_cast<float>(p.x);
      v[3 * k + 1] = static_cast<float>(p.y);
      v[3 * k + 2] = static_cast<float>(p.z);
    }
    for (std::size_t k = 0; k < mesh.triangles.size(); ++k)
      for (int j = 0; j < 3; ++j) t[3 * k + j] = mesh.triangles[k][j];
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
  }
  ~Scene() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

thread_local std::uint64_t candidates = 0;

void reject_all(const RTCFilterFunctionNArguments* args) {
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] != 0) {
      ++candidates;
      args->valid[i] = 0;
    }
}

// Lane k of a ray (single, packet or stream element) set to segment s.
template <class Ray>
void set_lane(Ray& ray, int k, const Segment3& s, const Vec3& center) {
  const Vec3 o = s.source - center;
  const Vec3 d = s.target - s.source;
  ray.org_x[k] = static_cast<float>(o.x);
  ray.org_y[k] = static_cast<float>(o.y);
  ray.org_z[k] = static_cast<float>(o.z);
  ray.dir_x[k] = static_cast<float>(d.x);
  ray.dir_y[k] = static_cast<float>(d.y);
  ray.dir_z[k] = static_cast<float>(d.z);
  ray.tnear[k] = 0.0f;
  ray.tfar[k] = 1.0f;
  ray.time[k] = 0.0f;
  ray.mask[k] = std::numeric_limits<unsigned>::max();
  ray.id[k] = static_cast<unsigned>(k);
  ray.flags[k] = 0;
}

// A single ray set to segment s.
void set_ray(RTCRayHit& rh, const Segment3& s, const Vec3& center, unsigned id) {
  const Vec3 o = s.source - center;
  const Vec3 d = s.target - s.source;
  rh.ray.org_x = static_cast<float>(o.x);
  rh.ray.org_y = static_cast<float>(o.y);
  rh.ray.org_z = static_cast<float>(o.z);
  rh.ray.dir_x = static_cast<float>(d.x);
  rh.ray.dir_y = static_cast<float>(d.y);
  rh.ray.dir_z = static_cast<float>(d.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = 1.0f;
  rh.ray.time = 0.0f;
  rh.ray.mask = std::numeric_limits<unsigned>::max();
  rh.ray.id = id;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

void finish(benchmark::State& state, std::uint64_t queries) {
  state.counters["queries/s"] =
      benchmark::Counter(static_cast<double>(queries), benchmark::Counter::kIsRate);
  state.counters["candidates/query"] =
      static_cast<double>(candidates) / static_cast<double>(queries);
}

void BM_EmbreeSingleRays(benchmark::State& state) {
  const Scene& sc = scene();
  candidates = 0;
  std::uint64_t queries = 0;
  for (auto _ : state) {
    for (const Segment3& s : sc.segments) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.filter = &reject_all;
      RTCRayHit rh;
      set_ray(rh, s, sc.center, 0);
      rtcIntersect1(sc.scene, &context, &rh);
    }
    queries += sc.segments.size();
  }
  finish(state, queries);
}

template <int N, class RayHitN>
void trace_packet(const int* valid, RTCScene s, RTCIntersectContext* c, RayHitN* r) {
  if constexpr (N == 4) rtcIntersect4(valid, s, c, r);
  if constexpr (N == 8) rtcIntersect8(valid, s, c, r);
  if constexpr (N == 16) rtcIntersect16(valid, s, c, r);
}

// Packets of N consecutive queries (the last one padded with inactive lanes).
template <int N>
void BM_EmbreePackets(benchmark::State& state) {
  using RayHitN = std::conditional_t<N == 4, RTCRayHit4, std::conditional_t<N == 8, RTCRayHit8, RTCRayHit16>>;
  const Scene& sc = scene();
  candidates = 0;
  std::uint64_t queries = 0;
  for (auto _ : state) {
    const std::size_t n = sc.segments.size();
    for (std::size_t b = 0; b < n; b += N) {
      alignas(64) int valid[N];
      alignas(64) RayHitN rh;
      for (int k = 0; k < N; ++k) {
        const bool live = b + k < n;
        valid[k] = live ? -1 : 0;
        set_lane(rh.ray, k, sc.segments[live ? b + k : b], sc.center);
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.filter = &reject_all;
      trace_packet<N>(valid, sc.scene, &context, &rh);
    }
    queries += n;
  }
  finish(state, queries);
}

// A stream of 64 consecutive queries per call (rtcIntersect1M), coherent or incoherent hint.
void BM_EmbreeStream(benchmark::State& state) {
  const Scene& sc = scene();
  constexpr std::size_t kStream = 64;
  std::vector<RTCRayHit> rays(kStream);
  candidates = 0;
  std::uint64_t queries = 0;
  for (auto _ : state) {
    const std::size_t n = sc.segments.size();
    for (std::size_t b = 0; b < n; b += kStream) {
      const std::size_t m = std::min(kStream, n - b);
      for (std::size_t k = 0; k < m; ++k) {
        set_ray(rays[k], sc.segments[b + k], sc.center, static_cast<unsigned>(k));
      }
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.filter = &reject_all;
      context.flags = state.range(0) ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                     : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
      rtcIntersect1M(sc.scene, &context, rays.data(), static_cast<unsigned>(m), sizeof(RTCRayHit));
    }
    queries += n;
  }
  finish(state, queries);
}

BENCHMARK(BM_EmbreeSingleRays)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmbreePackets<4>)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmbreePackets<8>)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmbreePackets<16>)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmbreeStream)->ArgName("coherent")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
