// The production mesh oracle: Embree's single-precision BVH finds candidate triangles,
// every candidate is re-examined in double precision with exact-predicate classification
// (mesh_queries::segment_triangle_crossing), so reported points lie on the input triangles
// to double accuracy and hit/no-hit decisions are those of exact arithmetic on the
// candidates Embree proposes.
//
// Why a float BVH can be trusted as a candidate generator:
//  - the input is recentred on its bounding box centre before the float conversion, which
//    halves the magnitude of the coordinates and so the conversion error;
//  - RTC_SCENE_FLAG_ROBUST makes Embree's float test watertight-ish across shared edges
//    (NOTES.md: default flags once reported a hit through an edge 0.066 × diagonal too far);
//  - the float ray is extended past both ends of the segment by more than the float error,
//    so a crossing near an end is still proposed; the double test then decides;
//  - when a proposed triangle fails in double (float said "inside", double says "just
//    outside", near an edge or a vertex), the triangles around its vertices are tried;
//  - the filter callback rejects every candidate, so Embree proposes them all and the
//    answer never depends on the order or the float t of the candidates.

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mesh_queries.h"
#include "rdmesh/errors.h"
#include "rdmesh/mesh_oracles.h"

namespace rdmesh {
namespace {

// Absolute slack, in units of the half diagonal of the box, covering the float error of the
// recentred vertices and query (≤ 2^-24 relative each) plus Embree's own arithmetic error
// in robust mode (a few ulps): 16 ulps of the largest coordinate, with a wide margin.
constexpr double kFloatSlackUlps = 16.0;
// Relative extension of the float ray past each end of the segment (the brief's 1e-6),
// added to the absolute slack so long segments lose nothing to the rounding of t either.
constexpr double kRelativeRayExtension = 1e-6;

// First closest-point search sphere, as a fraction of the box diagonal, and its growth
// factor per pass: on elephant, 1% of the diagonal holds the answer for the points near S
// the mesher and the certificate ask about; ×8 reaches the whole box in three passes.
constexpr double kFirstSearchRadius = 0.01;
constexpr float kRadiusGrowth = 8.0f;
// Beyond this a finite radius cannot be grown further without overflow; all space instead.
constexpr float kMaxFiniteRadius = 1e30f;

// Errors reported by Embree through the device callback. The callback may run on any
// thread, hence the mutex; only the first error is kept (later ones are consequences).
struct DeviceErrors {
  std::mutex mutex;
  RTCError code = RTC_ERROR_NONE;
  std::string message;

  static void record(void* user, RTCError code, const char* text) {
    auto* self = static_cast<DeviceErrors*>(user);
    const std::lock_guard<std::mutex> lock(self->mutex);
    if (self->code != RTC_ERROR_NONE) return;
    self->code = code;
    self->message = text ? text : "unknown error";
  }
  std::string text() {
    const std::lock_guard<std::mutex> lock(mutex);
    return message + " (RTCError " + std::to_string(static_cast<int>(code)) + ")";
  }
  bool failed() {
    const std::lock_guard<std::mutex> lock(mutex);
    return code != RTC_ERROR_NONE;
  }
};

struct DeviceDeleter {
  void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct SceneDeleter {
  void operator()(RTCScene s) const { rtcReleaseScene(s); }
};
using DevicePtr = std::unique_ptr<RTCDeviceTy, DeviceDeleter>;
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneDeleter>;

// A push-only buffer that lives on the stack up to N elements, then on the heap: a segment
// query meets a handful of triangles (measured on elephant: ~1 on short segments, ~3 on
// chords), and a heap allocation per query cost ~15% of the query time.
template <class T, std::size_t N>
class SmallBuffer {
 public:
  void push_back(const T& v) {
    if (size_ < N) {
      inline_[size_++] = v;
    } else {
      if (heap_.empty()) heap_.assign(inline_.begin(), inline_.end());
      heap_.push_back(v);
      ++size_;
    }
  }
  const T* begin() const { return size_ <= N ? inline_.data() : heap_.data(); }
  const T* end() const { return begin() + size_; }
  std::size_t size() const { return size_; }

 private:
  std::array<T, N> inline_;
  std::size_t size_ = 0;
  std::vector<T> heap_;
};

// A triangle examined in double during one query, and whether it crosses the segment.
// Trivial (no default member initialisers) so a SmallBuffer of them costs nothing to create.
struct Examined {
  std::uint32_t triangle;
  bool crosses;
};

class EmbreeOracle;

// One segment query. Standard layout with the Embree context first: Embree passes the
// filter a pointer to `context`, which is then a pointer to the whole query.
struct SegmentQuery {
  RTCIntersectContext context;
  const EmbreeOracle* oracle;
  Vec3 source;
  Vec3 target;
  // Where crossings go: every one into `hits` (all_hits), or only the first into `best`
  // (first_hit: smallest t, then smallest triangle id, whatever the order of discovery).
  std::vector<SurfaceHit>* hits;
  std::vector<char>* on_edge;  // with `hits`, when the caller asked (all_crossings)
  std::optional<SurfaceHit>* best;
  // Triangles already examined in double, with the outcome: each is examined once per
  // query, whether proposed by Embree or tried as the neighbour of a candidate.
  SmallBuffer<Examined, 32>* examined;
  // Candidates Embree proposed, each handled once.
  SmallBuffer<std::uint32_t, 16>* expanded;
};
static_assert(std::is_standard_layout_v<SegmentQuery>);

// One closest-point query, carried through Embree's user pointer.
struct PointQuery {
  const EmbreeOracle* oracle;
  Vec3 p;
  double best2 = std::numeric_limits<double>::infinity();
  Vec3 best_point;
  std::uint32_t best_triangle = std::numeric_limits<std::uint32_t>::max();
};

class EmbreeOracle final : public mesh_queries::MeshOracleBase {
 public:
  EmbreeOracle(TriangleMesh input, const EmbreeOracleOptions& options)
      : MeshOracleBase(std::move(input), "make_embree_oracle"),
        errors_(std::make_unique<DeviceErrors>()) {
    const TriangleMesh& m = mesh();
    center_ = bounding_box().center();
    const Box3 box = bounding_box();
    const double half_extent = 0.5 * box.diagonal();
    float_slack_ = kFloatSlackUlps * std::ldexp(half_extent, -24);
    // Scaled to unit size by a power of two (exact in double) as well as recentred: Embree
    // multiplies coordinates in float, whose products underflow near 1e-30 and overflow near
    // 1e30. Segment parameters do not change under the scaling.
    to_float_ = half_extent > 0 && std::isfinite(half_extent)
                    ? std::ldexp(1.0, -std::ilogb(half_extent))
                    : 1.0;
    first_radius_ = static_cast<float>(
        (kFirstSearchRadius * box.diagonal() + 2.0 * float_slack_) * to_float_);
    adjacency_ = mesh_queries::vertex_triangles(m);

    const std::string config =
        options.threads > 0 ? "threads=" + std::to_string(options.threads) : std::string();
    device_.reset(rtcNewDevice(config.empty() ? nullptr : config.c_str()));
    if (!device_) {
      throw OracleError("make_embree_oracle: cannot create the Embree device (RTCError " +
                        std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
    }
    rtcSetDeviceErrorFunction(device_.get(), &DeviceErrors::record, errors_.get());

    scene_.reset(rtcNewScene(device_.get()));
    if (!scene_) throw OracleError("make_embree_oracle: cannot create the scene: " + errors_->text());
    rtcSetSceneFlags(scene_.get(),
                     RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_HIGH);

    RTCGeometry geometry = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geometry)
      throw OracleError("make_embree_oracle: cannot create the geometry: " + errors_->text());
    // Embree allocates new buffers with the padding its SSE loads need.
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
        m.vertices.size()));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
        m.triangles.size()));
    if (!vertices || !indices) {
      rtcReleaseGeometry(geometry);
      throw OracleError("make_embree_oracle: cannot allocate the buffers: " + errors_->text());
    }
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Vec3 p = (m.vertices[v] - center_) * to_float_;
      vertices[3 * v + 0] = static_cast<float>(p.x);
      vertices[3 * v + 1] = static_cast<float>(p.y);
      vertices[3 * v + 2] = static_cast<float>(p.z);
    }
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) indices[3 * t + k] = m.triangles[t][k];
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_.get(), geometry);
    rtcReleaseGeometry(geometry);  // the scene holds it now
    rtcCommitScene(scene_.get());
    if (errors_->failed())
      throw OracleError("make_embree_oracle: building the scene failed: " + errors_->text());
  }

  std::optional<SurfaceHit> first_hit(const Segment3& segment) const override {
    std::optional<SurfaceHit> best;
    collect(segment, nullptr, &best);
    return best;
  }

  void all_hits(const Segment3& segment, std::vector<SurfaceHit>& hits) const override {
    hits.clear();
    collect(segment, &hits, nullptr);
    mesh_queries::sort_and_merge_hits(hits, merge_distance());
  }

  void all_crossings(const Segment3& segment, std::vector<SurfaceHit>& hits,
                     std::vector<char>& on_edge) const override {
    thread_local std::vector<SurfaceHit> found;
    thread_local std::vector<char> found_on_edge;
    thread_local std::vector<std::uint32_t> order;
    found.clear();
    found_on_edge.clear();
    collect(segment, &found, nullptr, &found_on_edge);
    order.resize(found.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
      if (found[x].t != found[y].t) return found[x].t < found[y].t;
      return found[x].primitive < found[y].primitive;
    });
    hits.clear();
    on_edge.clear();
    for (std::uint32_t k : order) {
      hits.push_back(found[k]);
      on_edge.push_back(found_on_edge[k]);
    }
  }

  ClosestPoint closest_point(const Vec3& p) const override {
    PointQuery data;
    data.oracle = this;
    data.p = p;
    RTCPointQuery query;
    const Vec3 local = (p - center_) * to_float_;
    query.x = static_cast<float>(local.x);
    query.y = static_cast<float>(local.y);
    query.z = static_cast<float>(local.z);
    query.time = 0.0f;
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    /* Growing search spheres. Started at infinity, Embree visits ~50 triangles per query on
       elephant before the radius has shrunk; most queries (refinement, certification) are
       near S, so a small sphere first, then ×8, then all of space. A pass is conclusive
       when it found a triangle at distance d with d + 2·slack within its radius: every
       triangle closer than d has its float box within d + slack, so it was visited. When a
       pass found a triangle but is not conclusive, one more pass at d + 2·slack is. */
    float radius = first_radius_;
    for (;;) {
      query.radius = radius;
      rtcPointQuery(scene_.get(), &query, &context, &EmbreeOracle::point_callback, &data);
      if (data.best_triangle != std::numeric_limits<std::uint32_t>::max()) {
        const double needed = (std::sqrt(data.best2) + 2.0 * float_slack_) * to_float_;
        if (needed <= radius) break;
        radius = std::nextafter(static_cast<float>(needed), std::numeric_limits<float>::infinity());
      } else if (std::isinf(radius)) {
        break;
      } else {
        radius = radius < kMaxFiniteRadius ? radius * kRadiusGrowth
                                           : std::numeric_limits<float>::infinity();
      }
    }
    ClosestPoint result;
    if (data.best_triangle == std::numeric_limits<std::uint32_t>::max()) {
      // Cannot happen with at least one triangle (validated); kept as a safe answer.
      result.point = p;
      result.distance = std::numeric_limits<double>::infinity();
      return result;
    }
    result.point = data.best_point;
    result.distance = std::sqrt(data.best2);
    result.primitive = data.best_triangle;
    result.normal = normal_of(data.best_triangle);
    return result;
  }

  std::string description() const override { return "embree: mesh of " + size_text(); }

 private:
  // Crossings of the segment, one per triangle, unsorted, into `hits`; or the first one
  // into `best`.
  void collect(const Segment3& segment, std::vector<SurfaceHit>* hits,
               std::optional<SurfaceHit>* best, std::vector<char>* on_edge = nullptr) const {
    const Vec3 d = segment.target - segment.source;
    const double length = norm(d);
    if (!(length > 0.0)) return;  // a point: "meets" only tangentially, grazing

    SmallBuffer<Examined, 32> examined;
    SmallBuffer<std::uint32_t, 16> expanded;
    SegmentQuery query;
    rtcInitIntersectContext(&query.context);
    query.context.filter = &EmbreeOracle::filter_callback;
    query.oracle = this;
    query.source = segment.source;
    query.target = segment.target;
    query.hits = hits;
    query.on_edge = on_edge;
    query.best = best;
    query.examined = &examined;
    query.expanded = &expanded;

    // Ray = the segment extended by `e` (in units of t) at both ends.
    const double e = kRelativeRayExtension + float_slack_ / length;
    const Vec3 origin = ((segment.source - center_) - e * d) * to_float_;
    const Vec3 direction = d * to_float_;
    RTCRayHit ray_hit;
    ray_hit.ray.org_x = static_cast<float>(origin.x);
    ray_hit.ray.org_y = static_cast<float>(origin.y);
    ray_hit.ray.org_z = static_cast<float>(origin.z);
    ray_hit.ray.dir_x = static_cast<float>(direction.x);
    ray_hit.ray.dir_y = static_cast<float>(direction.y);
    ray_hit.ray.dir_z = static_cast<float>(direction.z);
    ray_hit.ray.tnear = 0.0f;
    ray_hit.ray.tfar = static_cast<float>(1.0 + 2.0 * e);
    ray_hit.ray.time = 0.0f;
    ray_hit.ray.mask = std::numeric_limits<unsigned>::max();
    ray_hit.ray.id = 0;
    ray_hit.ray.flags = 0;
    ray_hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    ray_hit.hit.primID = RTC_INVALID_GEOMETRY_ID;
    ray_hit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_.get(), &query.context, &ray_hit);
  }

  // Examines triangle `t` in double (once per query); true when it crosses the segment.
  bool examine(SegmentQuery& q, std::uint32_t t) const {
    for (const Examined& e : *q.examined)
      if (e.triangle == t) return e.crosses;
    const TriangleMesh& m = mesh();
    const auto& tri = m.triangles[t];
    const std::optional<mesh_queries::Crossing> crossing = mesh_queries::segment_triangle_crossing(
        q.source, q.target, m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]]);
    q.examined->push_back({t, crossing.has_value()});
    if (!crossing) return false;
    // Through an edge or a vertex: every triangle around crosses at the same point (to
    // rounding), and which of them Embree proposes depends on the BVH (built in parallel).
    // Examining them all makes the hit kept (lowest t, then lowest id) independent of it.
    if (crossing->on_boundary)
      for (std::uint32_t v : tri)
        for (std::uint32_t i = adjacency_.offsets[v]; i < adjacency_.offsets[v + 1]; ++i)
          examine(q, adjacency_.triangles[i]);
    SurfaceHit hit;
    hit.point = crossing->point;
    hit.t = crossing->t;
    hit.normal = normal_of(t);
    hit.primitive = t;
    if (q.hits) {
      q.hits->push_back(hit);
      if (q.on_edge) q.on_edge->push_back(crossing->on_boundary ? 1 : 0);
    } else if (!*q.best || hit.t < (*q.best)->t ||
               (hit.t == (*q.best)->t && hit.primitive < (*q.best)->primitive)) {
      *q.best = hit;
    }
    return true;
  }

  // A candidate from Embree: examine it; if it fails in double, its neighbourhood (every
  // triangle sharing a vertex with it) may hold the crossing the float test saw.
  void examine_candidate(SegmentQuery& q, std::uint32_t t) const {
    if (std::find(q.expanded->begin(), q.expanded->end(), t) != q.expanded->end()) return;
    q.expanded->push_back(t);
    if (examine(q, t)) return;
    for (std::uint32_t v : mesh().triangles[t])
      for (std::uint32_t i = adjacency_.offsets[v]; i < adjacency_.offsets[v + 1]; ++i)
        examine(q, adjacency_.triangles[i]);
  }

  static void filter_callback(const RTCFilterFunctionNArguments* args) {
    auto* q = reinterpret_cast<SegmentQuery*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] == 0) continue;
      q->oracle->examine_candidate(*q, RTCHitN_primID(args->hit, args->N, i));
      args->valid[i] = 0;  // reject, so Embree keeps proposing candidates
    }
  }

  static bool point_callback(RTCPointQueryFunctionArguments* args) {
    auto* q = static_cast<PointQuery*>(args->userPtr);
    const EmbreeOracle& self = *q->oracle;
    const TriangleMesh& m = self.mesh();
    const std::uint32_t t = args->primID;
    const auto& tri = m.triangles[t];
    const Vec3 c = mesh_queries::closest_point_on_triangle(
        q->p, m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]]);
    const double d2 = squared_distance(q->p, c);
    if (!(d2 < q->best2 || (d2 == q->best2 && t < q->best_triangle))) return false;
    q->best2 = d2;
    q->best_point = c;
    q->best_triangle = t;
    // Shrink the search sphere to the best double distance plus the float slack: a triangle
    // whose float box lies a little farther than its double distance must still be visited.
    const float radius =
        static_cast<float>((std::sqrt(d2) + 2.0 * self.float_slack_) * self.to_float_);
    if (radius < args->query->radius) {
      args->query->radius = radius;
      return true;
    }
    return false;
  }

  std::unique_ptr<DeviceErrors> errors_;  // outlives the device (declared first)
  DevicePtr device_;
  ScenePtr scene_;
  Vec3 center_;
  double float_slack_ = 0.0;  // world units
  double to_float_ = 1.0;     // world → Embree's float space: (p − center_) · to_float_
  float first_radius_ = 0.0f;  // first closest-point search sphere
  mesh_queries::VertexTriangles adjacency_;
};

}  // namespace

std::unique_ptr<SurfaceOracle> make_embree_oracle(TriangleMesh mesh,
                                                  const EmbreeOracleOptions& options) {
  return std::make_unique<EmbreeOracle>(std::move(mesh), options);
}

}  // namespace rdmesh
