// Restricted Delaunay refinement (Boissonnat–Oudot 2005, as in CGAL's Surface_mesher):
// a 3D Delaunay triangulation of points on S is refined by inserting centres of bad surface
// Delaunay balls until every restricted facet is good, then the restricted facets are
// extracted. This is the only translation unit that sees CGAL's triangulation.
//
// Vocabulary: a *facet* is a triangle of the 3D triangulation; its *dual* is the Voronoi
// edge between the circumcentres of its two cells (a ray when one cell is infinite). The
// facet is *restricted* when its dual meets S; each meeting point c is the centre of an
// empty ball through the facet's vertices, its *surface Delaunay ball*, radius r = |c − v|.

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/hilbert_sort.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <tbb/blocked_range.h>
#include <tbb/scalable_allocator.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <mutex>
#include <limits>
#include <memory>
#include <thread>
#include <functional>
#include <future>
#include <numeric>
#include <optional>
#include <new>
#include <queue>
#include <span>
#include <sstream>
#include <tuple>
#include <unordered_set>

#include "rdmesh/certify.h"
#include "rdmesh/errors.h"
#include "rdmesh/mesh_surface.h"
#include "circumcenter.h"
#include "crease_protection.h"
#include "edge_uses.h"
#include "grid_key.h"
#include "local_topology.h"
#include "page_arena.h"
#include "pass_helper.h"
#include "threads.h"
#include "refine_probe.h"
#include "surface_grid.h"

namespace rdmesh {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct VertexInfo {
  std::uint32_t id = 0;  // insertion order: the deterministic name of a vertex
  bool dirty = false;    // waiting for a manifold check
  std::uint8_t region = 0;  // the side of the split its point lies on (see Refiner::split)
  bool frozen = false;      // set_cell is ignored (the infinite vertex during a split)
};

// Cell of the refinement triangulation: per facet, the squared radius of its surface
// Delaunay ball (< 0 when the facet is not restricted), the cell's circumcentre, and a
// generation number, unique to each cell ever constructed. A queue entry remembers its
// cell's generation: the cell is still the same when its slot is in use and carries that
// generation (a dead cell's memory may have been reused by a new cell).
//
// Why not CGAL's erase counter: it relies on a value surviving the destruction and
// reconstruction of the object in place, which GCC's lifetime dead-store elimination (on at
// -O2) is entitled to, and did, throw away.
template <class GT, class Cb = CGAL::Delaunay_triangulation_cell_base_3<GT>>
class RefinementCell : public Cb {
 public:
  using Vertex_handle = typename Cb::Vertex_handle;
  using Cell_handle = typename Cb::Cell_handle;
  template <class Tds2>
  struct Rebind_TDS {
    using Cb2 = typename Cb::template Rebind_TDS<Tds2>::Other;
    using Other = RefinementCell<GT, Cb2>;
  };

  RefinementCell() { reset(); }
  RefinementCell(Vertex_handle v0, Vertex_handle v1, Vertex_handle v2, Vertex_handle v3)
      : Cb(v0, v1, v2, v3) {
    reset();
  }
  RefinementCell(Vertex_handle v0, Vertex_handle v1, Vertex_handle v2, Vertex_handle v3,
                 Cell_handle n0, Cell_handle n1, Cell_handle n2, Cell_handle n3)
      : Cb(v0, v1, v2, v3, n0, n1, n2, n3) {
    reset();
  }

  // The small fields first, in the tail of CGAL's base (after its one-byte conflict flag):
  // with the circumcentre they share the cache line the conflict search reads.
  //
  // During a split, the part whose vertices the cell's finite vertices all are (0 or 1), or
  // Refiner::kMixed (see Refiner::owned); meaningless outside a split.
  std::uint8_t region;
  bool circumcenter_valid;
  // Per facet i, set with its ball (Refiner::store): bit 4 + i, the dual met S once (and the
  // facet is well-conditioned), at a point on the positive side of the facet's axis
  // (FacetFrame::axis) when bit i is set (see Refiner::kept_ball). Changed by atomic
  // read-modify-writes: during a split both parts may write other facets of a mixed cell.
  std::uint8_t crossing_bits;
  // A bound on the distance from circumcenter_cache to the exact circumcentre (a posteriori,
  // see Refiner::circumcenter, rounded up to a float: it fits beside the flag); it lets the
  // conflict test decide most cells without the exact predicate.
  float circumcenter_error;
  std::array<double, 3> circumcenter_cache;
  std::array<double, 4> ball_sq_radius;
  std::uint64_t generation;

 private:
  void reset() {
    ball_sq_radius.fill(-1.0);
    region = 0;
    circumcenter_valid = false;
    crossing_bits = 0;
    // Unique, not ordered: each thread draws numbers from its own block (cells are made on
    // two threads at once during a split, and one shared counter would be a cache line
    // passed between the cores at every cell).
    static std::atomic<std::uint64_t> blocks{1};
    constexpr std::uint64_t kBlock = 1 << 16;
    thread_local std::uint64_t next = 0, end = 0;
    if (next == end) {
      next = blocks.fetch_add(kBlock, std::memory_order_relaxed);
      end = next + kBlock;
    }
    generation = next++;
  }
};

// Vertex of the refinement triangulation: CGAL's, except that set_cell does nothing while
// the vertex is frozen. During a split every insertion that reaches the convex hull points
// the infinite vertex at one of its new cells, from either thread; it is frozen then, and
// given a live cell after.
template <class GT, class Vb0 = CGAL::Triangulation_vertex_base_with_info_3<VertexInfo, GT>>
class RefinementVertex : public Vb0 {
 public:
  using Cell_handle = typename Vb0::Cell_handle;
  using Point = typename Vb0::Point;
  template <class Tds2>
  struct Rebind_TDS {
    using Vb2 = typename Vb0::template Rebind_TDS<Tds2>::Other;
    using Other = RefinementVertex<GT, Vb2>;
  };
  RefinementVertex() = default;
  explicit RefinementVertex(const Point& p) : Vb0(p) {}
  RefinementVertex(const Point& p, Cell_handle c) : Vb0(p, c) {}
  explicit RefinementVertex(Cell_handle c) : Vb0(c) {}
  void set_cell(Cell_handle c) {
    if (!this->info().frozen) Vb0::set_cell(c);
  }
};

}  // namespace
}  // namespace rdmesh

// The triangulation data structure takes its cells and vertices from tbb::scalable_allocator
// (Parallel_tag); for the refiner's own cell and vertex types that allocator is the page
// arena's (page_arena.h: huge pages, a fault per 2 MiB). TBB's other uses are unchanged.
template <class GT, class Cb>
class tbb::detail::d1::scalable_allocator<rdmesh::RefinementCell<GT, Cb>>
    : public rdmesh::PageArenaAllocator<rdmesh::RefinementCell<GT, Cb>> {
 public:
  scalable_allocator() noexcept = default;
  template <class U>
  scalable_allocator(const scalable_allocator<U>&) noexcept {}
};
template <class GT, class Vb0>
class tbb::detail::d1::scalable_allocator<rdmesh::RefinementVertex<GT, Vb0>>
    : public rdmesh::PageArenaAllocator<rdmesh::RefinementVertex<GT, Vb0>> {
 public:
  scalable_allocator() noexcept = default;
  template <class U>
  scalable_allocator(const scalable_allocator<U>&) noexcept {}
};

namespace rdmesh {
namespace {

using Vb = RefinementVertex<K>;
using Cb = RefinementCell<K>;
// Parallel_tag: cells and vertices come from per-thread free lists (CGAL's concurrent
// compact container), so that the two parts of a split can insert at once. Nothing else
// of CGAL's parallel machinery is used (no locks: the split's ownership rule keeps the
// threads apart). The container's blocks come from the page arena (the specialisations
// above).
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Parallel_tag>;
static_assert(std::is_base_of_v<PageArenaAllocator<Tds::Cell>, Tds::Cell_range::allocator_type> &&
                  std::is_base_of_v<PageArenaAllocator<Tds::Vertex>,
                                    Tds::Vertex_range::allocator_type>,
              "cells and vertices come from the page arena");
// The crossing bits fill a byte that was padding: a cell is no larger than before them.
static_assert(sizeof(Tds::Cell) <= 136, "a refinement cell fits in 136 bytes");
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
using Vertex_handle = Delaunay::Vertex_handle;
using Cell_handle = Delaunay::Cell_handle;

Vec3 to_vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

// Sorts 3 or 4 vertices by id, by a sorting network (std::sort costs more than the facet).
template <std::size_t N>
void sort_by_id(std::array<Vertex_handle, N>& v) {
  static_assert(N == 3 || N == 4);
  std::array<std::uint32_t, N> id;
  for (std::size_t k = 0; k < N; ++k) id[k] = v[k]->info().id;
  const auto order = [&](std::size_t a, std::size_t b) {
    if (id[b] < id[a]) {
      std::swap(id[a], id[b]);
      std::swap(v[a], v[b]);
    }
  };
  if constexpr (N == 3) {
    order(0, 1);
    order(1, 2);
    order(0, 1);
  } else {
    order(0, 1);
    order(2, 3);
    order(0, 2);
    order(1, 3);
    order(1, 2);
  }
}
Point to_point(const Vec3& p) { return {p.x, p.y, p.z}; }

std::string format_point(const Vec3& p) {
  std::ostringstream s;
  s << std::setprecision(17) << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

// The geometry of one facet, its vertices taken in increasing id order so that the same
// facet seen from either of its cells gives bit-identical numbers.
struct FacetFrame {
  std::array<Vertex_handle, 3> v;
  std::array<Vec3, 3> p;
  std::array<std::uint32_t, 3> ids;
  Vec3 circumcenter;   // of the triangle, in its plane
  Vec3 axis;           // unit normal of (p0, p1, p2): the dual lies on circumcenter + s·axis
  double sq_circumradius = 0.0;
  double sq_shortest_edge = 0.0;
  bool well_conditioned = true;  // false for a nearly collinear triangle
};

// What the dual of a facet meets.
struct DualResult {
  bool restricted = false;
  Vec3 center;         // surface Delaunay ball centre (the meeting point of largest ball)
  double sq_radius = -1.0;
  Vec3 normal;         // surface normal at `center`
  std::size_t hits = 0;
  bool queried = false;  // the dual met the box and the oracle was asked
  bool skipped = false;  // the dual met the box, and the voxel grid showed it misses S
  bool even = false;     // it met S an even number of times (not restricted by parity)
};

enum class Reason {
  Size, Angle, Distance, Manifold, Coverage, Topology, Lone, Feature, Mirror, Crease
};

struct Badness {
  bool bad = false;
  double priority = 0.0;  // the largest ratio (value / bound) among the failed criteria
  Reason reason = Reason::Size;
};

// 48 bytes (the field order avoids padding).
struct QueueEntry {
  double priority;
  Cell_handle cell;
  std::uint64_t generation;
  double sq_radius;
  std::array<std::uint32_t, 3> ids;
  std::uint8_t index;     // the facet's index in `cell`, 0..3
  bool topology = false;  // queued by the topology repair, not by a criterion
};
static_assert(sizeof(QueueEntry) <= 48);

// Allocator of 64-byte aligned storage (for FacetQueue's keys).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const CacheLineAllocator<U>&) const { return false; }
};

// The facets to refine, highest priority first; ties broken by vertex ids (smallest first),
// so the order never depends on addresses. A 4-ary heap of 16-byte keys (priority, slot)
// over a slab of entries: a level of the sift-down compares four siblings, whose keys share
// one cache line (the heap starts three keys into 64-byte aligned storage), and only equal
// priorities look at an entry's ids. The entries never move.
class FacetQueue {
 public:
  FacetQueue() : heap_(kOffset) {}
  bool empty() const { return heap_.size() == kOffset; }
  std::size_t size() const { return heap_.size() - kOffset; }

  void push(const QueueEntry& e) {
    std::uint32_t slot;
    if (!free_.empty()) {
      slot = free_.back();
      free_.pop_back();
      slots_[slot] = e;
    } else {
      slot = static_cast<std::uint32_t>(slots_.size());
      slots_.push_back(e);
    }
    const Key key{e.priority, slot};
    heap_.push_back(key);
    Key* h = heap_.data() + kOffset;
    std::size_t j = size() - 1;
    while (j > 0) {
      const std::size_t parent = (j - 1) / 4;
      if (!before(key, h[parent])) break;
      h[j] = h[parent];
      j = parent;
    }
    h[j] = key;
  }

  // Removes and returns the first entry. \pre !empty()
  QueueEntry pop() {
    Key* h = heap_.data() + kOffset;
    const QueueEntry top = slots_[h[0].slot];
    free_.push_back(h[0].slot);
    const Key last = heap_.back();
    heap_.pop_back();
    const std::size_t n = size();
    if (n == 0) return top;
    std::size_t j = 0;
    for (;;) {
      const std::size_t first = 4 * j + 1;
      if (first >= n) break;
      std::size_t best = first;
      const std::size_t end = std::min(first + 4, n);
      for (std::size_t k = first + 1; k < end; ++k)
        if (before(h[k], h[best])) best = k;
      if (!before(h[best], last)) break;
      h[j] = h[best];
      j = best;
    }
    h[j] = last;
    return top;
  }

 private:
  struct Key {
    double priority;
    std::uint32_t slot;
  };
  static_assert(sizeof(Key) == 16);
  static constexpr std::size_t kOffset = 3;  // children of key i at 4i+1..4i+4: aligned
  // True when a pops before b.
  bool before(const Key& a, const Key& b) const {
    if (a.priority != b.priority) return a.priority > b.priority;
    return slots_[a.slot].ids < slots_[b.slot].ids;
  }
  std::vector<Key, CacheLineAllocator<Key>> heap_;
  HugeVector<QueueEntry> slots_;
  std::vector<std::uint32_t> free_;
};

// CGAL::hilbert_sort's traits for Vec3 points.
struct HilbertTraits {
  using Point_3 = Vec3;
  template <int axis>
  struct Less {
    bool operator()(const Vec3& a, const Vec3& b) const { return a[axis] < b[axis]; }
  };
  using Less_x_3 = Less<0>;
  using Less_y_3 = Less<1>;
  using Less_z_3 = Less<2>;
  Less_x_3 less_x_3_object() const { return {}; }
  Less_y_3 less_y_3_object() const { return {}; }
  Less_z_3 less_z_3_object() const { return {}; }
};

// Range of s for which origin + s·dir lies in the box (Liang–Barsky on a line).
bool clip_line(const Vec3& origin, const Vec3& dir, const Box3& box, double& lo, double& hi) {
  lo = -kInfinity;
  hi = kInfinity;
  for (int k = 0; k < 3; ++k) {
    if (dir[k] == 0.0) {
      if (origin[k] < box.min[k] || origin[k] > box.max[k]) return false;
      continue;
    }
    double a = (box.min[k] - origin[k]) / dir[k];
    double b = (box.max[k] - origin[k]) / dir[k];
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
    if (lo > hi) return false;
  }
  return true;
}

// A set of cells for walks that must not mark the triangulation (several threads walk at
// once): open addressing on the address, cleared by forgetting the slots used.
class CellSet {
 public:
  void clear() {
    for (const std::size_t k : used_) keys_[k] = nullptr;
    used_.clear();
    if (keys_.empty()) grow(256);
  }
  // True when c was not in the set.
  bool insert(const void* c) {
    if (2 * (used_.size() + 1) > keys_.size()) grow(2 * keys_.size());
    std::size_t k = slot(c);
    for (; keys_[k] != nullptr; k = (k + 1) & mask_)
      if (keys_[k] == c) return false;
    keys_[k] = c;
    used_.push_back(k);
    return true;
  }

 private:
  std::size_t slot(const void* c) const {
    return (reinterpret_cast<std::uintptr_t>(c) * 0x9E3779B97F4A7C15ULL >> 20) & mask_;
  }
  void grow(std::size_t size) {
    std::vector<const void*> old;
    for (const std::size_t k : used_) old.push_back(keys_[k]);
    keys_.assign(size, nullptr);
    mask_ = size - 1;
    used_.clear();
    for (const void* c : old) insert(c);
  }
  std::vector<const void*> keys_;
  std::vector<std::size_t> used_;
  std::size_t mask_ = 0;
};

// --- extraction -------------------------------------------------------------------------

struct ExtractedFacet {
  std::array<std::uint32_t, 3> v;  // output vertex indices
  Vec3 surface_normal;
  Cell_handle cell;  // the facet in the triangulation
  int index = 0;
  std::size_t hits = 0;
};

// Sorts the facets by their triangles (v, compared as arrays; no two facets have the same),
// each starting at its smallest index below `vertices`: by a counting sort on v[0] applied
// in place along the cycles of the permutation, then by (v[1], v[2]) within each smallest
// index's few facets. The same order as std::sort on v: anchor at 0.5% (76k facets, on one
// thread after the refinement), 1.9 ms instead of std::sort's 5.5 ms.
void sort_by_triangle(HugeVector<ExtractedFacet>& facets, std::size_t vertices) {
  std::vector<std::uint32_t> start(vertices + 1, 0);
  for (const ExtractedFacet& f : facets) ++start[f.v[0] + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> place(facets.size());  // where facet k goes
  {
    std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < facets.size(); ++k) place[k] = next[facets[k].v[0]]++;
  }
  for (std::size_t k = 0; k < facets.size(); ++k)
    while (place[k] != k) {
      std::swap(facets[k], facets[place[k]]);
      std::swap(place[k], place[place[k]]);
    }
  for (std::size_t u = 0; u < vertices; ++u)
    if (start[u + 1] - start[u] > 1)
      std::sort(facets.begin() + start[u], facets.begin() + start[u + 1],
                [](const ExtractedFacet& a, const ExtractedFacet& b) { return a.v < b.v; });
}

// The restricted facets as an oriented mesh, with where each triangle comes from.
struct Snapshot {
  TriangleMesh mesh;
  HugeVector<ExtractedFacet> facets;  // parallel to mesh.triangles
  double max_sq_radius = 0.0;
  double max_center_distance = 0.0;
  std::size_t lone = 0;  // sample points in no restricted facet (not output vertices)
};

// Makes the orientation of each edge-connected component consistent by propagation, then
// orients each component to agree, by area-weighted majority, with the surface normals at
// the ball centres. Only for a manifold facet set (every edge in at most two facets).
void orient_components(const std::vector<Vec3>& vertices, HugeVector<ExtractedFacet>& facets) {
  HugeVector<std::array<std::uint32_t, 3>> triangles;
  triangles.reserve(facets.size());
  for (const ExtractedFacet& f : facets) triangles.push_back(f.v);
  const HugeVector<EdgeUse> halves = sorted_edge_uses_on_huge_pages(triangles);
  // Neighbours across each edge (manifold: at most one), by edge slot (the edge's corner).
  HugeVector<std::array<std::uint32_t, 3>> across(facets.size(), {UINT32_MAX, UINT32_MAX, UINT32_MAX});
  for (std::size_t i = 0; i + 1 < halves.size(); ++i) {
    if (halves[i].lo != halves[i + 1].lo || halves[i].hi != halves[i + 1].hi) continue;
    if (i + 2 < halves.size() && halves[i + 2].lo == halves[i].lo && halves[i + 2].hi == halves[i].hi)
      return;  // non-manifold edge: leave the per-facet orientation as it is
    across[halves[i].triangle][halves[i].corner] = halves[i + 1].triangle;
    across[halves[i + 1].triangle][halves[i + 1].corner] = halves[i].triangle;
  }
  // Directed edge a->b in facet f?
  auto has_directed = [&](std::uint32_t f, std::uint32_t a, std::uint32_t b) {
    for (int k = 0; k < 3; ++k)
      if (facets[f].v[k] == a && facets[f].v[(k + 1) % 3] == b) return true;
    return false;
  };
  // Reverses facet g; its edge slots 1 and 2 trade places.
  auto flip = [&](std::uint32_t g) {
    std::swap(facets[g].v[0], facets[g].v[1]);
    std::swap(across[g][1], across[g][2]);
  };
  std::vector<std::int32_t> component(facets.size(), -1);
  std::vector<std::uint32_t> stack;
  std::int32_t ncomp = 0;
  for (std::uint32_t seed = 0; seed < facets.size(); ++seed) {
    if (component[seed] >= 0) continue;
    std::vector<std::uint32_t> members;
    component[seed] = ncomp;
    stack.push_back(seed);
    double vote = 0.0;
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      members.push_back(f);
      const auto& t = facets[f].v;
      const Vec3 n = cross(vertices[t[1]] - vertices[t[0]], vertices[t[2]] - vertices[t[0]]);
      vote += dot(n, facets[f].surface_normal);
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t g = across[f][k];
        if (g == UINT32_MAX || component[g] >= 0) continue;
        // Consistent neighbours traverse the shared edge in opposite directions.
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        if (has_directed(g, a, b)) flip(g);
        component[g] = ncomp;
        stack.push_back(g);
      }
    }
    if (vote < 0.0)
      for (std::uint32_t f : members) flip(f);
    ++ncomp;
  }
}

class Refiner {
 public:
  // `creases`: the oracle's protected_creases(), which the caller has asked for already.
  Refiner(const SurfaceOracle& oracle, const Criteria& criteria, const Options& options,
          std::size_t budget, std::vector<std::vector<Vec3>> creases)
      : Refiner(oracle, criteria, options, budget, nullptr) {
    if (!creases.empty()) {
      own_protection_.emplace(std::move(creases), kCreaseSpacing * criteria.facet_size,
                              kProtectionRatio);
      protection_ = &*own_protection_;
    }
    if (const TriangleMesh* mesh = oracle.triangle_mesh()) {
      own_grid_.emplace(*mesh, kGridCell * criteria.facet_size);
      grid_ = &*own_grid_;
    }
  }

  Result extract();
  Snapshot snapshot();

  // For tests: the duals of all finite facets of the triangulation of `points`.
  std::vector<detail::FacetDual> probe(const std::vector<Vec3>& points);
  // For tests: the triangulation of `points` inserted through insert() (probe_insertions).
  detail::InsertionProbe probe_insertions(const std::vector<Vec3>& points);
  // For tests: nearest_vertex's walk from each query to the next (probe_nearest_vertices).
  std::vector<std::uint32_t> probe_nearest_vertices(const std::vector<Vec3>& points,
                                                    const std::vector<Vec3>& queries);
  // For tests: run() with every decision of kept_ball checked by the oracle
  // (probe_kept_balls).
  detail::KeptBallCheck probe_kept_balls();

  void run() {
    start_ = std::chrono::steady_clock::now();
    const int threads = capped_threads(options_.threads);
    if (threads > 1) {
      arena_.emplace(threads);
      helper_.emplace();
    }
    // With a split ahead, the other thread makes the coverage samples while this one
    // refines the sample up to the split.
    if (arena_ && split_vertices() != std::numeric_limits<std::size_t>::max())
      samples_ahead_ = std::async(std::launch::async, [this] {
        return oracle_.surface_samples(kSampleSpacing * criteria_.facet_size);
      });
    // The creases' first vertices are registered (their balls keep the initial sample away)
    // before that sample is inserted, and inserted after it.
    const std::vector<Vec3> crease_points =
        own_protection_ ? own_protection_->initial_points() : std::vector<Vec3>();
    insert_initial_sample();
    insert_crease_samples(crease_points);
    timings_.initial_sample_s = elapsed();
    refine();
    examine_pending();  // the facets of the last batch, whatever ended the refinement
    timings_.refinement_s = elapsed() - timings_.initial_sample_s;
  }

 private:
  // A part of a split (region 0 or 1) works on its parent's triangulation.
  Refiner(Refiner& parent, int region)
      : Refiner(parent.oracle_, parent.criteria_, parent.options_, parent.budget_, &parent.dt_) {
    region_ = region;
    start_ = parent.start_;
    protection_ = parent.protection_;
    grid_ = parent.grid_;
    kept_check_ = parent.kept_check_;
  }

  Refiner(const SurfaceOracle& oracle, const Criteria& criteria, const Options& options,
          std::size_t budget, Delaunay* shared)
      : oracle_(oracle), criteria_(criteria), options_(options), budget_(budget),
        own_dt_(shared ? nullptr : std::make_unique<Delaunay>()), dt_(shared ? *shared : *own_dt_) {
    const Box3 box = oracle.bounding_box();
    // S lies in its box; the margin keeps crossings on the box faces inside the clip.
    clip_box_ = box.inflated(0.01 * box.diagonal());
    clip_core_ = clip_box_.inflated(-1e-6 * box.diagonal());
    sq_tiny_edge_ = kTinyEdge * kTinyEdge * box.diagonal() * box.diagonal();
    sq_size_ = criteria.facet_size * criteria.facet_size;
    const double alpha = criteria.facet_angle_deg * 3.14159265358979323846 / 180.0;
    sq_sin_angle_ = std::sin(alpha) * std::sin(alpha);
    if (criteria.facet_distance) sq_distance_ = *criteria.facet_distance * *criteria.facet_distance;
    stats_.vertex_budget = budget;
    estimate_ = estimate_vertex_count(oracle.area(), criteria.facet_size);
    deep_repair_allowance_ = std::max<std::size_t>(1000, estimate_ / 2);
    if (std::optional<SurfaceTopology> t = oracle.topology(); t && !t->component_genus.empty())
      input_topology_ = std::move(t);
  }

  // --- geometry of facets and duals --------------------------------------------------

  // The circumcentre stored by circumcenter(c), which must have been called.
  static Vec3 cached_circumcenter(Cell_handle c) {
    return {c->circumcenter_cache[0], c->circumcenter_cache[1], c->circumcenter_cache[2]};
  }

  Vec3 circumcenter(Cell_handle c) {
    if (c->circumcenter_valid) return cached_circumcenter(c);
    // The vertices in id order: the same cell may come out of an insertion with its vertices
    // permuted (the permutation depends on where the conflict-zone walk started), and the
    // rounding of the formula must not depend on it, or the output would not be
    // reproducible.
    std::array<Vertex_handle, 4> v{c->vertex(0), c->vertex(1), c->vertex(2), c->vertex(3)};
    sort_by_id(v);
    const Circumcenter cc = tetrahedron_circumcenter(to_vec(v[0]->point()), to_vec(v[1]->point()),
                                                     to_vec(v[2]->point()), to_vec(v[3]->point()));
    c->circumcenter_cache = {cc.center.x, cc.center.y, cc.center.z};
    // Rounded up to a float; beyond the float range (or infinite) the bound is infinite,
    // which leaves every test of this cell to the exact predicate.
    float bound = cc.error <= std::numeric_limits<float>::max() ? static_cast<float>(cc.error)
                                                                : HUGE_VALF;
    if (static_cast<double>(bound) < cc.error) bound = std::nextafter(bound, HUGE_VALF);
    c->circumcenter_error = bound;
    c->circumcenter_valid = true;
    return cc.center;
  }

  FacetFrame frame(Cell_handle c, int i) const {
    FacetFrame f;
    int k = 0;
    for (int j = 0; j < 4; ++j)
      if (j != i) f.v[k++] = c->vertex(j);
    sort_by_id(f.v);
    for (int j = 0; j < 3; ++j) {
      f.p[j] = to_vec(f.v[j]->point());
      f.ids[j] = f.v[j]->info().id;
    }
    const Vec3 a = f.p[1] - f.p[0];
    const Vec3 b = f.p[2] - f.p[0];
    const Vec3 n = cross(a, b);
    const double sq_n = squared_norm(n);
    f.sq_shortest_edge =
        std::min({squared_norm(a), squared_norm(b), squared_distance(f.p[1], f.p[2])});
    // sin² of the largest angle ≥ |a×b|²/(|a|²|b|²); below 1e-20 the circumcentre formula
    // loses all its digits.
    f.well_conditioned = sq_n > 1e-20 * squared_norm(a) * squared_norm(b);
    if (sq_n > 0.0) {
      f.circumcenter =
          f.p[0] + cross(squared_norm(a) * b - squared_norm(b) * a, n) / (2.0 * sq_n);
      f.axis = n / std::sqrt(sq_n);
    } else {
      f.circumcenter = (f.p[0] + f.p[1] + f.p[2]) / 3.0;
      f.axis = {};
    }
    f.sq_circumradius = squared_distance(f.circumcenter, f.p[0]);
    return f;
  }

  // The dual of facet (c, i) clipped to the box, as a segment on the facet's axis (so that
  // every point of it is equidistant from the three vertices to rounding). False when the
  // dual misses the box.
  // The circumcentres of the finite cells among c and c->neighbor(i) must be cached
  // (prepare_dual): this runs on several threads at once and writes nothing.
  bool dual_segment(Cell_handle c, int i, const FacetFrame& f, Segment3& seg) const {
    const Cell_handle n = c->neighbor(i);
    const bool c_inf = dt_.is_infinite(c);
    const bool n_inf = dt_.is_infinite(n);
    if (!f.well_conditioned) {
      // No reliable axis: fall back on the raw segment between the circumcentres.
      if (c_inf || n_inf) return false;
      Vec3 a = cached_circumcenter(c), b = cached_circumcenter(n);
      if (std::lexicographical_compare(&b.x, &b.x + 3, &a.x, &a.x + 3)) std::swap(a, b);
      double t0, t1;
      const Segment3 raw{a, b};
      if (!clip_segment(raw, clip_box_, t0, t1)) return false;
      seg = {raw.point(t0), raw.point(t1)};
      return true;
    }
    double lo, hi;
    dual_range(c, i, f, lo, hi);
    // Most duals lie well inside the box, where clipping changes neither end: both ends
    // inside the box shrunk by a margin far above the rounding of clip_line's quotients
    // (a millionth of the diagonal against ~1e-16 of it) skip its six divisions with the
    // same result.
    const Vec3 a = f.circumcenter + lo * f.axis, b = f.circumcenter + hi * f.axis;
    if (inside_clip_core(a) && inside_clip_core(b)) {
      seg = {a, b};
      return true;
    }
    double box_lo, box_hi;
    if (!clip_line(f.circumcenter, f.axis, clip_box_, box_lo, box_hi)) return false;
    lo = std::max(lo, box_lo);
    hi = std::min(hi, box_hi);
    if (!(lo <= hi)) return false;
    seg = {f.circumcenter + lo * f.axis, f.circumcenter + hi * f.axis};
    return true;
  }

  // The dual of a well-conditioned facet (c, i) as the range [lo, hi] of s on the line
  // circumcenter + s·axis, before clipping (infinite for a Voronoi ray); circumcentres
  // cached as for dual_segment.
  void dual_range(Cell_handle c, int i, const FacetFrame& f, double& lo, double& hi) const {
    const Cell_handle n = c->neighbor(i);
    const bool c_inf = dt_.is_infinite(c);
    const bool n_inf = dt_.is_infinite(n);
    if (!c_inf && !n_inf) {
      const double s1 = dot(cached_circumcenter(c) - f.circumcenter, f.axis);
      const double s2 = dot(cached_circumcenter(n) - f.circumcenter, f.axis);
      lo = std::min(s1, s2);
      hi = std::max(s1, s2);
      return;
    }
    const Cell_handle fin = c_inf ? n : c;
    const int j = c_inf ? n->index(c) : i;
    const double s0 = dot(cached_circumcenter(fin) - f.circumcenter, f.axis);
    // The Voronoi ray leaves the finite cell's circumcentre away from its fourth vertex;
    // which side that is, is decided exactly.
    const CGAL::Orientation side = CGAL::orientation(f.v[0]->point(), f.v[1]->point(),
                                                     f.v[2]->point(), fin->vertex(j)->point());
    if (side == CGAL::POSITIVE) {
      lo = -kInfinity;
      hi = s0;
    } else {
      lo = s0;
      hi = kInfinity;
    }
  }

  // Whether p lies in clip_core_ (the clip box shrunk on every side); false for a point with
  // an infinite or NaN coordinate (the end of a Voronoi ray).
  bool inside_clip_core(const Vec3& p) const {
    return p.x >= clip_core_.min.x && p.x <= clip_core_.max.x && p.y >= clip_core_.min.y &&
           p.y <= clip_core_.max.y && p.z >= clip_core_.min.z && p.z <= clip_core_.max.z;
  }

  bool has_circumcenters(Cell_handle c, int i) const {
    const Cell_handle n = c->neighbor(i);
    return (dt_.is_infinite(c) || c->circumcenter_valid) && (dt_.is_infinite(n) || n->circumcenter_valid);
  }

  void prepare_dual(Cell_handle c, int i) {
    if (!dt_.is_infinite(c)) circumcenter(c);
    const Cell_handle n = c->neighbor(i);
    if (!dt_.is_infinite(n)) circumcenter(n);
  }

  DualResult examine(Cell_handle c, int i, const FacetFrame& f) {
    prepare_dual(c, i);
    const DualResult r = examine_prepared(c, i, f, hits_);
    stats_.oracle_queries += r.queried;
    stats_.oracle_queries_skipped += r.skipped;
    return r;
  }

  // examine() once prepare_dual(c, i) has run; `hits` is scratch. Safe on several threads.
  DualResult examine_prepared(Cell_handle c, int i, const FacetFrame& f,
                              std::vector<SurfaceHit>& hits) const {
    DualResult r;
    Segment3 seg;
    if (!dual_segment(c, i, f, seg)) return r;
    if (grid_ && grid_->misses(seg)) {  // no triangle near: the oracle would say so
      r.skipped = true;
      return r;
    }
    oracle_.all_hits(seg, hits);
    r.queried = true;
    if (hits.empty()) return r;
    if (parity() && hits.size() % 2 == 0) {
      r.even = true;
      return r;
    }
    r.restricted = true;
    r.hits = hits.size();
    for (const SurfaceHit& h : hits) {
      // Equal for the three vertices up to rounding; the largest is the safe side.
      const double sq = std::max({squared_distance(h.point, f.p[0]),
                                  squared_distance(h.point, f.p[1]),
                                  squared_distance(h.point, f.p[2])});
      if (sq > r.sq_radius) {
        r.sq_radius = sq;
        r.center = h.point;
        r.normal = h.normal;
      }
    }
    return r;
  }

  Badness badness(const DualResult& d, const FacetFrame& f) const {
    Badness b;
    auto fail = [&](double ratio, Reason why) {
      if (!b.bad || ratio > b.priority) {
        b.priority = ratio;
        b.reason = why;
      }
      b.bad = true;
    };
    if (!d.restricted) return b;
    if (d.sq_radius > sq_size_) fail(std::sqrt(d.sq_radius / sq_size_), Reason::Size);
    if (sq_sin_angle_ > 0.0) {
      // Law of sines: shortest edge = 2R·sin(smallest angle).
      const double sq_sin = f.sq_shortest_edge / (4.0 * f.sq_circumradius);
      if (!(sq_sin >= sq_sin_angle_))
        fail(sq_sin > 0.0 ? std::sqrt(sq_sin_angle_ / sq_sin) : kInfinity, Reason::Angle);
    }
    if (sq_distance_ > 0.0) {
      const double sq_d = squared_distance(d.center, f.circumcenter);
      if (sq_d > sq_distance_) fail(std::sqrt(sq_d / sq_distance_), Reason::Distance);
    }
    return b;
  }

  // --- the triangulation ---------------------------------------------------------------

  // What record needs of an examined facet (small: a large batch holds one per facet).
  struct Examined {
    std::array<Vertex_handle, 3> v;  // in id order
    std::array<std::uint32_t, 3> ids;
    double sq_radius = -1.0;  // the surface Delaunay ball's; < 0 when not restricted
    Badness badness;
    bool queried = false;
    bool skipped = false;
    std::uint8_t crossing = 0;  // kCrossedOnce, kPositiveSide (see store)
    bool spared = false;        // decided by kept_ball, on a dual that meets the clip box
  };
  static constexpr std::uint8_t kCrossedOnce = 1;   // the dual met S once (well-conditioned)
  static constexpr std::uint8_t kPositiveSide = 2;  // at a point on the axis's positive side
  static Examined examined(const FacetFrame& f, const DualResult& d, const Badness& b) {
    std::uint8_t crossing = 0;
    if (d.restricted && d.hits == 1 && f.well_conditioned)
      crossing = static_cast<std::uint8_t>(
          kCrossedOnce | (dot(d.center - f.circumcenter, f.axis) > 0.0 ? kPositiveSide : 0));
    return {f.v,       f.ids,     d.restricted ? d.sq_radius : (d.even ? kEvenCrossings : -1.0),
            b,         d.queried, d.skipped,
            crossing};
  }

  // Stores facet (c, i)'s ball in both its cells, with its crossing (kCrossedOnce,
  // kPositiveSide; see RefinementCell::crossing_bits).
  void store(Cell_handle c, int i, double sq_radius, std::uint8_t crossing = 0) {
    c->ball_sq_radius[i] = sq_radius;
    const Cell_handle n = c->neighbor(i);
    const int j = n->index(c);
    n->ball_sq_radius[j] = sq_radius;
    set_crossing_bits(c, i, crossing);
    set_crossing_bits(n, j, crossing);
  }

  static void set_crossing_bits(Cell_handle c, int i, std::uint8_t crossing) {
    std::atomic_ref<std::uint8_t> bits(c->crossing_bits);
    const auto mask = static_cast<std::uint8_t>((1u << i) | (1u << (4 + i)));
    const auto value = static_cast<std::uint8_t>(((crossing & kPositiveSide) ? 1u << i : 0u) |
                                                 ((crossing & kCrossedOnce) ? 1u << (4 + i) : 0u));
    if ((bits.load(std::memory_order_relaxed) & mask) == value) return;
    bits.fetch_and(static_cast<std::uint8_t>(~mask), std::memory_order_relaxed);
    bits.fetch_or(value, std::memory_order_relaxed);
  }

  void examine_and_queue(Cell_handle c, int i) {
    if (dt_.is_infinite(c, i)) {
      store(c, i, -1.0);
      return;
    }
    prepare_dual(c, i);
    const Examined e = examine_new(c, i, hits_);
    count(e);
    record(c, i, e);
  }

  // A new or changed facet (c, i) examined: by the voxel grid from its cells' circumcentres,
  // then from its last crossing (kept_ball), then by the oracle. prepare_dual(c, i) must
  // have run; `hits` is scratch. Safe on several threads.
  Examined examine_new(Cell_handle c, int i, std::vector<SurfaceHit>& hits) const {
    if (const DualMiss miss = grid_misses_dual(c, i); miss != DualMiss::Unknown) {
      Examined e;
      e.skipped = miss == DualMiss::ByGrid;
      return e;
    }
    const FacetFrame f = frame(c, i);
    Examined kept;
    if (kept_ball(c, i, f, kept)) {
      if (kept_check_) check_kept(c, i, f, kept);
      return kept;
    }
    const DualResult d = examine_prepared(c, i, f, hits);
    return examined(f, d, badness(d, f));
  }

  // Adds an examination's queries, skipped and spared ones to the stats.
  void count(const Examined& e) {
    stats_.oracle_queries += e.queried;
    stats_.oracle_queries_skipped += e.skipped;
    stats_.oracle_queries_spared += e.spared;
  }

  // Whether the voxel grid shows that the dual of facet (c, i), between two finite cells,
  // misses S, before its frame is made (the frame reads the facet's three vertices, a cache
  // miss each, and most new facets are far from S): the exact dual joins the exact
  // circumcentres, each within its cell's error bound of the cached one, so it lies in the
  // box of the cached ones padded by both bounds. (dual_segment's segment lies on the axis
  // computed from the facet, which differs from the exact dual only by rounding, where the
  // facet is all but degenerate.) OutsideBox: the segment between the cached circumcentres
  // misses the clip box, where dual_segment finds no dual either (then no query is
  // skipped: RefinementStats counts the duals the grid answers that the oracle would have
  // been asked about). Circumcentres cached; safe on several threads.
  enum class DualMiss { Unknown, ByGrid, OutsideBox };
  DualMiss grid_misses_dual(Cell_handle c, int i) const {
    if (!grid_) return DualMiss::Unknown;
    const Cell_handle n = c->neighbor(i);
    if (dt_.is_infinite(c) || dt_.is_infinite(n)) return DualMiss::Unknown;
    const double pad =
        static_cast<double>(c->circumcenter_error) + static_cast<double>(n->circumcenter_error);
    if (!(pad < kInfinity)) return DualMiss::Unknown;
    const Vec3 a = cached_circumcenter(c), b = cached_circumcenter(n);
    const Vec3 lo{std::min(a.x, b.x) - pad, std::min(a.y, b.y) - pad, std::min(a.z, b.z) - pad};
    const Vec3 hi{std::max(a.x, b.x) + pad, std::max(a.y, b.y) + pad, std::max(a.z, b.z) + pad};
    if (!grid_->misses(Segment3{lo, hi})) return DualMiss::Unknown;
    double t0, t1;
    const bool meets_box = (inside_clip_core(a) && inside_clip_core(b)) ||
                           clip_segment(Segment3{a, b}, clip_box_, t0, t1);
    return meets_box ? DualMiss::ByGrid : DualMiss::OutsideBox;
  }

  // A facet (c, i) on the boundary of the holes made since its last examination, whose
  // dual met S once then, at its ball centre x: the dual only shrank since (a Voronoi edge
  // only shrinks when a site is added), so it now meets S at x alone if x is still on it,
  // and nowhere if not. This decides which without a query and fills `out` as examined()
  // would (true), or leaves the question to the oracle (false): when the dual did not meet
  // S once (the neighbour across i holds the last result), when the facet is tiny
  // (tiny_facet: the oracle's answers are not consistent there), with parity(), when x
  // lies within a margin of an end of the dual, and when its distance to the facet's
  // circumcentre is within a margin of the distance bound. x is recovered from the stored
  // radius r and the side bit: it lies on the facet's axis, and r² = R² + s² with R the
  // circumradius (both taken as the largest over the three vertices, as the radius is
  // stored). The circumcentres of c and its neighbour must be cached (prepare_dual); safe
  // on several threads.
  bool kept_ball(Cell_handle c, int i, const FacetFrame& f, Examined& out) const {
    if (parity() || !f.well_conditioned || f.sq_shortest_edge < sq_tiny_edge_) return false;
    const Cell_handle n = c->neighbor(i);
    const int j = n->index(c);
    const double before = n->ball_sq_radius[j];
    if (!(before >= 0.0)) return false;
    const std::uint8_t bits =
        std::atomic_ref<std::uint8_t>(n->crossing_bits).load(std::memory_order_relaxed);
    if ((bits & (1u << (4 + j))) == 0) return false;
    const double sq_circumradius = std::max({squared_distance(f.circumcenter, f.p[0]),
                                             squared_distance(f.circumcenter, f.p[1]),
                                             squared_distance(f.circumcenter, f.p[2])});
    const double offset = std::sqrt(std::max(0.0, before - sq_circumradius));
    const double s = (bits & (1u << j)) != 0 ? offset : -offset;
    double lo, hi;
    dual_range(c, i, f, lo, hi);
    // The error of s, far above its rounding (relative 1e-12 of r², and 1e-13 of r times
    // the coordinates' size, where x's own rounding is 1e-16 of them), plus that of the
    // new end, the circumcentre of c (a bound, Refiner::circumcenter).
    const double scale = std::max({std::abs(f.circumcenter.x), std::abs(f.circumcenter.y),
                                   std::abs(f.circumcenter.z), std::sqrt(before)});
    double margin = std::sqrt(1e-12 * before + 1e-13 * scale * std::sqrt(before));
    if (!dt_.is_infinite(c)) margin += static_cast<double>(c->circumcenter_error);
    if (!(margin < kInfinity)) return false;
    DualResult d;  // not restricted
    if (s > lo + margin && s < hi - margin) {
      d.restricted = true;
      d.hits = 1;
      d.sq_radius = before;
      d.center = f.circumcenter + s * f.axis;
      if (sq_distance_ > 0.0) {
        const double sq_d = squared_distance(d.center, f.circumcenter);
        const double sq_margin = 2.0 * (offset + margin) * margin + 1e-12 * sq_distance_;
        if (std::abs(sq_d - sq_distance_) <= sq_margin) return false;
      }
    } else if (!(s < lo - margin || s > hi + margin)) {
      return false;
    }
    out = examined(f, d, badness(d, f));
    // A dual that no longer meets the clip box is no question spared (dual_segment finds no
    // dual there, and examine() asks nothing).
    Segment3 seg;
    out.spared = d.restricted || dual_segment(c, i, f, seg);
    return true;
  }

  // For probe_kept_balls: kept_ball's decision `kept` against the oracle's answer for the
  // same dual (restricted or not, the same radius to a relative 1e-9, the same badness).
  void check_kept(Cell_handle c, int i, const FacetFrame& f, const Examined& kept) const {
    thread_local std::vector<SurfaceHit> hits;
    const DualResult d = examine_prepared(c, i, f, hits);
    const Badness b = badness(d, f);
    const bool restricted = kept.sq_radius >= 0.0;
    const double error =
        restricted && d.restricted ? std::abs(d.sq_radius - kept.sq_radius) / kept.sq_radius : 0.0;
    const bool agrees = restricted == d.restricted && error <= 1e-9 &&
                        b.bad == kept.badness.bad && (!b.bad || b.reason == kept.badness.reason);
    const std::lock_guard<std::mutex> lock(kept_check_->mutex);
    detail::KeptBallCheck& t = kept_check_->tally;
    ++(restricted ? t.kept : t.lost);
    t.disagreements += agrees ? 0 : 1;
    t.max_radius_error = std::max(t.max_radius_error, error);
  }

  // Stores what the dual of facet (c, i) meets and queues the facet when it is bad.
  void record(Cell_handle c, int i, const Examined& e) {
    store(c, i, e.sq_radius, e.crossing);
    // A new restricted facet changes the links of its three vertices.
    if (e.sq_radius >= 0.0 && criteria_.manifold)
      for (const Vertex_handle u : e.v) mark_dirty(u);
    if (e.badness.bad) enqueue(c, i, e.badness.priority, e.ids, e.sq_radius, false);
  }

  // Queues facet (c, i) through the cell that owns it (owns_facet), never through the other:
  // an entry whose cell dies is dropped (see refine), and which of the two cells dies first
  // is a matter of geometry, whereas which one a facet iterator or the topology repair
  // happens to name depends on where CGAL put them in memory.
  void enqueue(Cell_handle c, int i, double priority, const std::array<std::uint32_t, 3>& ids,
               double sq_radius, bool topology) {
    if (!owns_facet(c, i)) {
      const Cell_handle n = c->neighbor(i);
      i = n->index(c);
      c = n;
    }
    queue_.push({priority, c, c->generation, sq_radius, ids, static_cast<std::uint8_t>(i), topology});
  }

  // Names v by insertion order: the next id, and its place in by_id_.
  void name_next(Vertex_handle v) {
    v->info().id = static_cast<std::uint32_t>(by_id_.size());
    by_id_.push_back(v);
  }

  // Registers a vertex just inserted into the hole whose outer side hole_ lists: names it
  // and marks the facets of its new cells that changed as unexamined (examine_pending asks
  // the oracle about them, a batch at a time). Those through v are new. Those opposite v
  // were facets of the hole's boundary, whose dual lost the end that was a dead cell's
  // circumcentre: a Voronoi edge only shrinks when a site is added, so one that did not meet
  // S before (stored radius -1) does not now, and is not asked again. (One that met S an
  // even number of times, under parity(), may meet it once now.) One that met S once is
  // decided from that crossing (kept_ball).
  void on_new_vertex(Vertex_handle v) {
    if (region_ < 0) {
      name_next(v);
    } else {
      // A part of a split names its vertices from its own range; the parent renumbers
      // them after the split, in the same order (see split).
      v->info().id = id_base_ + static_cast<std::uint32_t>(new_vertices_.size());
      v->info().region = static_cast<std::uint8_t>(region_);
      new_vertices_.push_back(v);
    }
    for (const auto& [outside, j] : hole_) {
      const Cell_handle c = outside->neighbor(j);  // the new cell on this boundary facet
      const int iv = c->index(v);
      if (region_ >= 0 && dt_.is_infinite(c)) last_infinite_cell_ = c;
      c->region = static_cast<std::uint8_t>(region_);  // a part's new cells are its own
      c->ball_sq_radius.fill(kUnexamined);
      const double before = outside->ball_sq_radius[j];
      if (before == -1.0 && !tiny_facet(c, iv))
        c->ball_sq_radius[iv] = -1.0;
      pending_.push_back({c, c->generation});
    }
    ++pending_insertions_;
  }

  // Whether the cell a queue entry or a pending cell remembers is still that cell (its slot
  // in use and carrying the generation it had then).
  bool alive(Cell_handle c, std::uint64_t generation) const {
    return dt_.tds().cells().is_used(c) && c->generation == generation;
  }

  // Whether a queue entry still names its facet as it was queued: the cell alive and the
  // facet not examined again since.
  bool current(const QueueEntry& e) const {
    return alive(e.cell, e.generation) && e.cell->ball_sq_radius[e.index] == e.sq_radius;
  }

  // Examines the unexamined facets of the cells that the insertions since the last call
  // created and that are still alive, each facet once, then stores and queues the results
  // in a fixed order. The oracle queries run in parallel (on the helper thread for an
  // insertion's few dozen facets, through TBB for a large batch); what is
  // examined, and the order in which results are recorded, depend only on the insertions,
  // so the output is the same for any number of threads. A facet created and destroyed
  // within the batch is never asked about.
  void examine_pending() {
    pending_insertions_ = 0;
    if (pending_.empty()) return;
    live_.clear();
    for (const PendingCell& p : pending_)
      if (alive(p.cell, p.generation)) live_.push_back(p.cell);
    pending_.clear();
    // A large batch (the repairs' many insertions) does not keep its buffers for the rest
    // of the run.
    struct Release {
      Refiner& r;
      ~Release() {
        constexpr std::size_t kKeep = 8192;
        if (r.pending_.capacity() > kKeep) std::vector<PendingCell>().swap(r.pending_);
        if (r.live_.capacity() > kKeep) std::vector<Cell_handle>().swap(r.live_);
        if (r.work_.capacity() > kKeep) std::vector<std::pair<Cell_handle, int>>().swap(r.work_);
        if (r.results_.capacity() > kKeep) std::vector<Examined>().swap(r.results_);
      }
    } release{*this};
    // Calls f(c, i) for each unexamined facet of the live cells, in a fixed order; a facet
    // between two new cells once, from its owner, unless its result was stored already.
    const auto each_unexamined = [&](auto&& f) {
      for (const Cell_handle c : live_)
        for (int i = 0; i < 4; ++i) {
          if (c->ball_sq_radius[i] != kUnexamined) continue;
          const Cell_handle n = c->neighbor(i);
          if (n->ball_sq_radius[n->index(c)] == kUnexamined && !owns_facet(c, i)) continue;
          f(c, i);
        }
    };
    // One thread, or too few facets even for the helper: each is examined and recorded in
    // turn, in the order used below, with the same results (a facet seen again from its
    // other cell was stored already, and skipped as the owner rule skips it below).
    // An insertion's few dozen facets go to the helper thread (when measured faster), a
    // larger batch's to TBB.
    const bool short_batch = 2 * live_.size() < kParallelFacets;
    if (!arena_ || 2 * live_.size() < kHelperFacets ||
        (short_batch && !helper_choice_.next(live_.size(), elapsed()))) {
      each_unexamined([&](Cell_handle c, int i) { examine_and_queue(c, i); });
      return;
    }
    const auto pass = [&](std::size_t n, std::size_t grain, auto&& f) {
      if (short_batch)
        helper_->run(n, kHelperChunk, f);
      else
        in_parallel(n, grain, f);
    };
    // Each live cell's circumcentre is written by one task; the old cells next to them are
    // done afterwards, on this thread.
    pass(live_.size(), 64, [&](std::size_t k) {
      if (!dt_.is_infinite(live_[k])) circumcenter(live_[k]);
    });
    work_.clear();
    each_unexamined([&](Cell_handle c, int i) {
      if (dt_.is_infinite(c, i)) {
        store(c, i, -1.0);
        return;
      }
      prepare_dual(c, i);
      work_.push_back({c, i});
    });
    results_.resize(work_.size());
    pass(work_.size(), 32, [&](std::size_t k) {
      thread_local std::vector<SurfaceHit> hits;
      const auto [c, i] = work_[k];
      results_[k] = examine_new(c, i, hits);
    });
    for (std::size_t k = 0; k < work_.size(); ++k) {
      count(results_[k]);
      record(work_[k].first, work_[k].second, results_[k]);
    }
  }

  // f(0), ..., f(n - 1), on the refiner's threads when there are several; f must not
  // depend on the order.
  template <class F>
  void in_parallel(std::size_t n, std::size_t grain, F&& f) {
    if (!arena_ || n <= grain) {
      for (std::size_t k = 0; k < n; ++k) f(k);
      return;
    }
    arena_->execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t k = r.begin(); k != r.end(); ++k) f(k);
                        });
    });
  }

  // A facet with an edge below kTinyEdge of the box's diagonal. At that scale the oracle's
  // answers are not consistent to the end of a segment (Embree tests in single precision:
  // on femur's spike, 1e-7 of the diagonal, a shrunken dual met S where the longer one had
  // not), so the shrinking argument is not trusted there.
  bool tiny_facet(Cell_handle c, int i) const {
    const Point& a = c->vertex((i + 1) & 3)->point();
    const Point& b = c->vertex((i + 2) & 3)->point();
    const Point& d = c->vertex((i + 3) & 3)->point();
    return std::min({CGAL::squared_distance(a, b), CGAL::squared_distance(b, d),
                     CGAL::squared_distance(d, a)}) < sq_tiny_edge_;
  }

  // Which of a facet's two cells speaks for it: the one whose opposite vertex has the
  // smaller id (the infinite vertex last). Not the lower address: cells live in blocks the
  // allocator places anywhere, and the choice decides the hint of the next insertion, hence
  // the permutation of the new cells' vertices and the order of later sums.
  bool owns_facet(Cell_handle c, int i) const {
    const Cell_handle n = c->neighbor(i);
    const auto key = [&](Vertex_handle v) {
      return dt_.is_infinite(v) ? std::numeric_limits<std::uint64_t>::max()
                                : static_cast<std::uint64_t>(v->info().id);
    };
    return key(c->vertex(i)) < key(n->vertex(n->index(c)));
  }

  void mark_dirty(Vertex_handle u) {
    if (dt_.is_infinite(u) || u->info().dirty) return;
    u->info().dirty = true;
    dirty_.push(u->info().id);
  }

  // Inserts p; false when p is already a vertex (nothing changes). The conflict zone is
  // found here rather than inside CGAL's insert, for two things insert does not give: the
  // restricted facets it destroys (their vertices' links change: only those vertices and
  // the vertices of new restricted facets need a manifold check) and the new cells (one on
  // each boundary facet of the zone, without a search around the new vertex).
  //
  // When p is the centre of a surface Delaunay ball of facet (hint, facet), no point location
  // is needed: p lies on the facet's dual strictly inside the circumsphere of one of its two
  // cells (along the dual, the spheres through the facet's circle grow away from its plane,
  // and the cell whose circumcentre is beyond p on p's side of the plane contains p in its
  // sphere), and any cell in conflict starts the search of the zone.
  //
  // A point in a protecting ball of a crease is not inserted: the crease is split next to it
  // (split_instead_), and insert() returns false, or true for a coverage or topology repair
  // (their loops go on while something changes; a split crease's balls shrink). Where the
  // crease is split down to its floor already, the point is inserted after all.
  bool insert(const Vec3& p, Cell_handle hint, Reason why, int facet = -1) {
    split_instead_ = false;
    if (const std::int64_t k = region_ < 0 ? protecting(p) : -1; k >= 0) {
      split_instead_ = split_crease_near(p, k, hint);
      if (split_instead_) return why == Reason::Coverage || why == Reason::Topology;
      ++stats_.protected_points_inserted;  // the crease is split as finely as it goes
    }
    const Point point = to_point(p);
    Cell_handle start = facet >= 0 ? conflict_start(point, hint, facet) : Cell_handle();
    if (start == Cell_handle()) {
      Delaunay::Locate_type lt;
      int li, lj;
      start = dt_.locate(point, lt, li, lj, hint);
      if (lt == Delaunay::VERTEX) {
        ++failed_insertions_;
        return false;
      }
    }
    find_conflicts<false>(point, start);
    fill_hole(point, conflict_cells_, boundary_, why);
    return true;
  }

  // insert() in a part of a split: p, the centre of a surface Delaunay ball of facet
  // (hint, facet), is inserted only when the facet's two cells, the conflict zone and the
  // cells just outside it all belong to this part (owned); false otherwise, and nothing
  // changes.
  bool insert_owned(const Vec3& p, Cell_handle hint, Reason why, int facet) {
    if (!owned(hint) || !owned(hint->neighbor(facet))) return false;
    if (protecting(p) >= 0) return false;
    const Point point = to_point(p);
    const Cell_handle start = conflict_start(point, hint, facet);
    if (start == Cell_handle() || !find_conflicts<true>(point, start)) return false;
    fill_hole(point, conflict_cells_, boundary_, why);
    return true;
  }

  // The cells whose circumsphere holds p (conflict_cells_) and the boundary facets of their
  // union seen from inside (boundary_): CGAL's search (Triangulation_3::find_conflicts, in
  // the same order: a stack from `start`, neighbours 0..3, flags in tds_data, cleared after),
  // with a conflict test that decides from the cached circumcentre when its error bound
  // allows, and asks CGAL's exact predicate otherwise.
  //
  // kOwnedOnly (a part of a split): the search gives up, clearing its marks and returning
  // false, at the first neighbour of the zone that this part does not own, before reading
  // or writing anything else of it; so it marks only cells of its own part.
  template <bool kOwnedOnly>
  bool find_conflicts(const Point& p, Cell_handle start) {
    conflict_cells_.clear();
    boundary_.clear();
    stack_.clear();
    stack_.push_back(start);
    start->tds_data().mark_in_conflict();
    conflict_cells_.push_back(start);
    do {
      const Cell_handle c = stack_.back();
      stack_.pop_back();
      for (int i = 0; i < 4; ++i) {
        const Cell_handle test = c->neighbor(i);
        if constexpr (kOwnedOnly) {
          if (!owned(test)) {
            for (const auto& [b, j] : boundary_) b->neighbor(j)->tds_data().clear();
            for (const Cell_handle z : conflict_cells_) z->tds_data().clear();
            return false;
          }
        }
        if (test->tds_data().is_in_conflict()) continue;
        if (test->tds_data().is_clear()) {
          if (in_conflict(test, p)) {
            stack_.push_back(test);
            test->tds_data().mark_in_conflict();
            conflict_cells_.push_back(test);
            continue;
          }
          test->tds_data().mark_on_boundary();
        }
        boundary_.emplace_back(c, i);
      }
    } while (!stack_.empty());
    for (const auto& [c, i] : boundary_) c->neighbor(i)->tds_data().clear();
    for (const Cell_handle c : conflict_cells_) c->tds_data().clear();
    return true;
  }

  // Whether p lies strictly inside c's circumsphere, with CGAL's symbolic perturbation for
  // the cospherical case (as its own conflict search asks): from the cached centre and its
  // error bound when they decide (inside_sphere), by the exact predicate otherwise.
  bool in_conflict(Cell_handle c, const Point& p) const {
    if (c->circumcenter_valid && !dt_.is_infinite(c)) {
      const std::optional<bool> inside =
          inside_sphere(cached_circumcenter(c), static_cast<double>(c->circumcenter_error),
                        to_vec(c->vertex(0)->point()), to_vec(p));
      if (inside) return *inside;
    }
    return dt_.side_of_sphere(c, p, true) == CGAL::ON_BOUNDED_SIDE;
  }

  // A cell of facet (c, i) whose circumsphere holds p strictly, or none (see insert).
  Cell_handle conflict_start(const Point& p, Cell_handle c, int i) const {
    if (dt_.side_of_sphere(c, p) == CGAL::ON_BOUNDED_SIDE) return c;
    if (dt_.side_of_sphere(c->neighbor(i), p) == CGAL::ON_BOUNDED_SIDE) return c->neighbor(i);
    return Cell_handle();
  }

  // Inserts point into the hole made of the conflict zone `zone` (its boundary facets seen
  // from inside in `boundary`), registers the new vertex and marks the vertices of the
  // restricted facets that die for a manifold check.
  void fill_hole(const Point& point, const std::vector<Cell_handle>& zone,
                 const std::vector<std::pair<Cell_handle, int>>& boundary, Reason why) {
    if (criteria_.manifold)
      for (const Cell_handle z : zone)
        for (int i = 0; i < 4; ++i) {
          if (z->ball_sq_radius[i] < 0.0) continue;
          for (int k = 1; k < 4; ++k) mark_dirty(z->vertex((i + k) & 3));
        }
    hole_.clear();
    for (const auto& [z, i] : boundary) {
      const Cell_handle outside = z->neighbor(i);
      hole_.emplace_back(outside, outside->index(z));
    }
    const Vertex_handle v = insert_in_hole(point, zone, boundary);
    ++stats_.insertions;
    switch (why) {
      case Reason::Size: ++stats_.by_size; break;
      case Reason::Angle: ++stats_.by_angle; break;
      case Reason::Distance: ++stats_.by_distance; break;
      case Reason::Manifold: ++stats_.by_manifold; break;
      case Reason::Coverage: ++stats_.by_coverage; break;
      case Reason::Topology: ++stats_.by_topology; break;
      case Reason::Lone: ++stats_.by_lone; break;
      case Reason::Feature: ++stats_.by_feature; break;
      case Reason::Mirror: ++stats_.by_mirror; break;
      case Reason::Crease: ++stats_.crease_vertices; break;
    }
    on_new_vertex(v);
  }

  // Replaces the conflict zone by the star of a new vertex at `point`, as CGAL's
  // insert_in_hole does, and returns the vertex: one new cell per boundary facet (the zone's
  // cell there, its vertex opposite the facet replaced by the new one), linked to the cell
  // outside and to each other. Two new cells meet across each edge of the zone's boundary
  // (a triangulated sphere: each edge in two boundary facets); they are paired through a
  // small hash table keyed by the edge, instead of CGAL's walk around each edge through the
  // old cells (create_star_3: the largest part of an insertion's cost in the profile). The
  // new vertex points at the cell on the first boundary facet, each vertex of the boundary
  // at a new cell through it, as CGAL leaves them.
  Vertex_handle insert_in_hole(const Point& point, const std::vector<Cell_handle>& zone,
                               const std::vector<std::pair<Cell_handle, int>>& boundary) {
    if (dt_.dimension() != 3)
      return dt_.insert_in_hole(point, zone.begin(), zone.end(), boundary.front().first,
                                boundary.front().second);
    auto& tds = dt_.tds();
    const Vertex_handle v = tds.create_vertex();
    v->set_point(point);
    // Open addressing, linear probing; one slot per edge (its second use pairs with the
    // first), so at most a sixth of the table is used. A slot is in use when it carries this
    // call's stamp.
    const std::size_t edges = 3 * boundary.size();  // half-edges: two per edge
    std::size_t size = 64;
    while (size < 3 * edges) size *= 2;
    if (star_edges_.size() < size) star_edges_.assign(size, StarEdge{});
    if (++star_stamp_ == 0) {  // the stamps wrapped: no slot may look in use
      std::fill(star_edges_.begin(), star_edges_.end(), StarEdge{});
      star_stamp_ = 1;
    }
    const std::size_t mask = size - 1;
    std::size_t paired = 0;
    for (std::size_t k = 0; k < boundary.size(); ++k) {
      const auto& [z, i] = boundary[k];
      const Cell_handle c = tds.create_cell(z->vertex(0), z->vertex(1), z->vertex(2), z->vertex(3));
      c->set_vertex(i, v);
      const auto& [outside, j] = hole_[k];
      c->set_neighbor(i, outside);
      outside->set_neighbor(j, c);
      for (int m = 0; m < 4; ++m) {
        if (m == i) continue;
        c->vertex(m)->set_cell(c);
        // The facet opposite vertex m goes through v and the edge of the two others.
        const int a = m == ((i + 1) & 3) ? (i + 2) & 3 : (i + 1) & 3;
        const int b = 6 - i - m - a;
        auto x = reinterpret_cast<std::uintptr_t>(&*c->vertex(a));
        auto y = reinterpret_cast<std::uintptr_t>(&*c->vertex(b));
        if (x > y) std::swap(x, y);
        std::size_t h = static_cast<std::size_t>((x * 0x9E3779B97F4A7C15ull) ^ (y * 0xC2B2AE3D27D4EB4Full)) >> 7;
        for (;; ++h) {
          StarEdge& e = star_edges_[h & mask];
          if (e.stamp != star_stamp_) {
            e = StarEdge{x, y, c, m, star_stamp_};
            break;
          }
          if (e.x == x && e.y == y) {
            c->set_neighbor(m, e.cell);
            e.cell->set_neighbor(e.index, c);
            e.x = e.y = 0;  // paired (each edge is in two boundary facets): matches nothing now,
                            // and probes still pass it
            ++paired;
            break;
          }
        }
      }
      if (k == 0) v->set_cell(c);
    }
    if (2 * paired != edges)
      throw InternalError("the boundary of a conflict zone is not a closed triangulated surface");
    tds.delete_cells(zone.begin(), zone.end());
    return v;
  }

  // After inserting p to refine a facet whose ball has squared radius sq_radius: near a
  // narrow sharp crease, p's mirror image across it too (SurfaceOracle::
  // mirror_across_sharp_crease), so that the sample stays symmetric there and no Voronoi cell
  // of one side reaches across the wedge to the other. A mirror on top of an existing vertex
  // (p on the crease, or a pair already in place) is skipped.
  void insert_mirror(const Vec3& p, double sq_radius) {
    const std::optional<Vec3> m = oracle_.mirror_across_sharp_crease(p, std::sqrt(sq_radius));
    if (!m || !is_finite(*m)) return;
    if (region_ >= 0) {  // left to the parent, after the split
      mirrors_.push_back({*m, sq_radius, new_vertices_.back()});
      return;
    }
    insert_mirror_point(*m, sq_radius, by_id_.back()->cell());  // p's vertex, just inserted
  }
  void insert_mirror_point(const Vec3& m, double sq_radius, Cell_handle hint) {
    const Vertex_handle near = dt_.nearest_vertex(to_point(m), hint);
    if (squared_distance(to_vec(near->point()), m) < kMirrorGap * kMirrorGap * sq_radius) return;
    if (!budget_left()) return;
    insert(m, near->cell(), Reason::Mirror);
  }

  // The crease vertex whose protecting ball holds p, or -1 (none, or no protection).
  std::int64_t protecting(const Vec3& p) const { return protection_ ? protection_->protecting(p) : -1; }

  // A facet is restricted when its dual meets S an odd number of times: wherever creases
  // are protected (SurfaceOracle::protected_creases).
  bool parity() const { return protection_ != nullptr; }

  // Inserts a crease vertex (no protection applies to it; none where a vertex is already).
  void insert_crease_point(const Vec3& p, Cell_handle hint) {
    const Point point = to_point(p);
    Delaunay::Locate_type lt;
    int li, lj;
    const Cell_handle start = dt_.locate(point, lt, li, lj, hint);
    if (lt == Delaunay::VERTEX) return;
    find_conflicts<false>(point, start);
    fill_hole(point, conflict_cells_, boundary_, Reason::Crease);
  }

  void insert_crease_samples(const std::vector<Vec3>& points) {
    if (points.empty()) return;
    Cell_handle hint = by_id_.back()->cell();
    for (const Vec3& p : points) {
      insert_crease_point(p, hint);
      hint = by_id_.back()->cell();
    }
  }

  // p lies in crease vertex k's protecting ball: the crease next to it is split instead.
  // False when the crease there is split as finely as it goes.
  bool split_crease_near(const Vec3& p, std::int64_t k, Cell_handle hint) {
    const std::vector<Vec3> points = own_protection_->split_around(p, k, kCreaseFloor * criteria_.facet_size);
    for (const Vec3& q : points) {
      if (!budget_left()) return true;
      insert_crease_point(q, hint);
      hint = by_id_.back()->cell();
      ++stats_.crease_splits;
    }
    return !points.empty();
  }

  void insert_initial_sample() {
    const std::vector<Vec3> points =
        oracle_.initial_points(options_.initial_points_per_component, options_.seed);
    Cell_handle hint;
    for (const Vec3& p : points) {
      if (protecting(p) >= 0) continue;
      const std::size_t before = dt_.number_of_vertices();
      const Vertex_handle v = dt_.insert(to_point(p), hint);
      if (dt_.number_of_vertices() == before) continue;
      name_next(v);
      hint = v->cell();
    }
    stats_.initial_points = by_id_.size();
    if (dt_.dimension() < 3) {
      std::ostringstream msg;
      msg << "the initial sample (" << by_id_.size()
          << " points) spans no volume: the surface is flat or degenerate";
      throw InvalidInputError(msg.str());
    }
    for (auto it = dt_.finite_facets_begin(); it != dt_.finite_facets_end(); ++it)
      examine_and_queue(it->first, it->second);
    if (criteria_.manifold)
      for (Vertex_handle v : by_id_) mark_dirty(v);
  }

  // --- the refinement loop -------------------------------------------------------------

  bool budget_left() {
    if (region_ >= 0) return new_vertices_.size() < part_budget_;
    if (by_id_.size() < budget_) return true;
    status_ = Status::VertexLimitReached;
    std::ostringstream msg;
    msg << "stopped at the vertex budget of " << budget_ << " with " << queue_.size()
        << " facets still queued; ";
    const std::size_t repairs = stats_.by_manifold + stats_.by_topology + stats_.by_mirror;
    if (2 * repairs >= stats_.insertions)
      // A thin wall or a narrow gap: the restricted facets become a manifold only once the
      // sample is finer than the gap, whatever the size (a plate 0.2ε thick needs balls of
      // 0.4ε), so the size is not what to change.
      msg << repairs << " of the " << stats_.insertions
          << " insertions repaired the manifold or the topology, where parts of the surface "
             "are nearer each other than the size (a thin wall or a narrow gap) and need a "
             "finer sample there than the size asks for: raise --max-vertices (a larger size "
             "does not help there)";
    else
      msg << "raise --max-vertices or the size";
    reason_ = msg.str();
    return false;
  }

  void refine() {
    std::size_t steps = 0;
    for (;;) {
      if ((++steps & 255) == 0 && !poll()) return;
      if (queue_.empty() || pending_insertions_ >= kBatch) examine_pending();
      if (!split_done_ && by_id_.size() >= split_vertices()) {
        split_done_ = true;
        split();
        if (status_ != Status::Converged) return;
      }
      if (!queue_.empty()) {
        const QueueEntry e = queue_.pop();
        // An entry whose cell is gone is dropped without looking its facet up (the lookup
        // searches the cells around a vertex, and most such facets are gone too): a facet
        // that outlived one of its cells was on the boundary of that insertion's conflict
        // zone, was examined again there, and queued again if still bad. The entry's cell
        // is the facet's owner (enqueue), so whether it is gone depends on the geometry
        // alone. (Naming the facet by either cell made sphere966 — cospherical, centrally
        // symmetric, with antipodal facets whose priorities are a rounding apart — refine
        // antipodal pairs in either order from one run of a process to the next.)
        if (!current(e)) continue;
        const Cell_handle cell = e.cell;
        const int index = e.index;
        const FacetFrame f = frame(cell, index);
        const DualResult d = examine(cell, index, f);
        const Badness b = e.topology ? Badness{d.restricted, e.priority, Reason::Topology}
                                     : badness(d, f);
        if (!b.bad) continue;
        if (!budget_left()) return;
        if (insert(d.center, cell, b.reason, index)) insert_mirror(d.center, d.sq_radius);
        else if (split_instead_ && current(e)) queue_.push(e);
        continue;
      }
      if (criteria_.manifold && fix_one_manifold_violation()) {
        if (status_ != Status::Converged) return;
        continue;
      }
      if (status_ != Status::Converged) return;
      if (cover_surface()) {
        if (status_ != Status::Converged) return;
        continue;
      }
      if (follow_features()) continue;
      if (repair_topology()) continue;
      if (follow_lone_points()) continue;
      break;
    }
    if (status_ == Status::Converged) reason_ = "every criterion holds";
  }

  // --- the split ------------------------------------------------------------------------
  //
  // The loop above inserts one point at a time, and an insertion's own parallel work (its
  // few dozen new facets) is a few microseconds: too little for a second core. Once the
  // sample is dense enough, a split divides the vertices by a plane into two parts and
  // refines both at once on the same triangulation, each part inserting only where all
  // that the insertion reads or writes is its own: a cell belongs to a part when all its
  // finite vertices do (insert_owned). A cell with vertices on both sides (mixed) is
  // written by neither part, so it does not change during the split; a cell of one part
  // never shares a facet with a cell of the other, so neither part ever reaches the other's
  // cells. What a part does therefore depends only on its own cells and its queue: the
  // same with one thread (one part, then the other) as with two, and the output is the
  // same for any number of threads. What a part cannot do (a facet whose ball centre lies
  // on the other side, or whose insertion reaches a mixed cell) is left to the refinement
  // that goes on after the split, with everything that comes after (manifold and topology
  // repairs, coverage). The next round splits across another axis: what a round leaves lies
  // near its plane, and the next plane cuts that band in two.
  //
  // (Four slabs, or four quadrants, per split with the two threads taking the next free
  // part did not pay: at the first split the cells are a few ε long, the interior ones
  // much longer, and the conflict zones of a thin or cornered part reach mixed cells so
  // often that most of its facets were left over; knot1 at 0.5%: 10k of 30k insertions
  // were left to the one-at-a-time refinement with quadrants, 700 with halves.)

  static constexpr std::size_t kParts = 2;

  // From how many vertices on a split happens (never in a part, nor for small outputs).
  std::size_t split_vertices() const {
    if (region_ >= 0 || estimate_ < options_.split_from_estimate)
      return std::numeric_limits<std::size_t>::max();
    return std::max(kSplitMinVertices, estimate_ / kSplitFraction);
  }

  // Whether all finite vertices of c are this part's: read from the cell (set for every cell
  // when the split starts, and for each new cell by on_new_vertex), not from its four vertices.
  bool owned(Cell_handle c) const { return c->region == region_; }

  // The part all finite vertices of c belong to, or kMixed.
  std::uint8_t region_of(Cell_handle c) const {
    int region = -1;
    for (int j = 0; j < 4; ++j) {
      const Vertex_handle v = c->vertex(j);
      if (dt_.is_infinite(v)) continue;
      if (region >= 0 && v->info().region != region) return kMixed;
      region = v->info().region;
    }
    return static_cast<std::uint8_t>(region);
  }

  // The part of p: 1 when its coordinate on the split's axis is at or above the plane's.
  int side_of(const Vec3& p) const { return p[split_axis_] >= split_at_ ? 1 : 0; }

  // Rounds of splits, across the axes in turn, longest side of the vertices' box first.
  void split() {
    Box3 box;
    for (const Vertex_handle v : by_id_) box.extend(to_vec(v->point()));
    const Vec3 extent = box.max - box.min;
    std::array<int, 3> axes{0, 1, 2};
    std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) { return extent[a] > extent[b]; });
    for (int round = 0; round < kSplitRounds && status_ == Status::Converged; ++round) {
      examine_pending();
      if (queue_.size() < kSplitMinQueue) return;
      split_once(axes[static_cast<std::size_t>(round) % 3]);
    }
  }

  // One split across `axis`, where the queued facets' balls' areas (at least ε² each: a
  // ball of radius r becomes about (r/ε)² facets) are half on either side.
  void split_once(int axis) {
    HugeVector<QueueEntry> entries;
    entries.reserve(queue_.size());
    while (!queue_.empty()) {
      const QueueEntry e = queue_.pop();
      if (alive(e.cell, e.generation)) entries.push_back(e);
    }
    std::vector<std::pair<double, double>> weighted;  // (coordinate, weight)
    weighted.reserve(entries.size());
    double total = 0.0;
    for (const QueueEntry& e : entries) {
      weighted.emplace_back(by_id_[e.ids[0]]->point()[axis], std::max(e.sq_radius, sq_size_));
      total += weighted.back().second;
    }
    std::sort(weighted.begin(), weighted.end());
    double at = 0.0, below = 0.0;
    for (const auto& [x, w] : weighted) {
      at = x;
      below += w;
      if (below >= 0.5 * total) break;
    }
    std::array<std::unique_ptr<Refiner>, kParts> part;
    const std::uint32_t n0 = static_cast<std::uint32_t>(by_id_.size());
    std::atomic<std::size_t> inserted{0};
    for (std::size_t r = 0; r < kParts; ++r) {
      part[r].reset(new Refiner(*this, static_cast<int>(r)));
      part[r]->split_axis_ = axis;
      part[r]->split_at_ = at;
      part[r]->id_base_ = n0 + static_cast<std::uint32_t>(r) * kPartIds;
      part[r]->part_budget_ = (budget_ - std::min(budget_, by_id_.size())) / kParts;
      part[r]->progress_base_ = by_id_.size();
      part[r]->split_inserted_ = &inserted;
    }
    for (const Vertex_handle v : by_id_)
      v->info().region = static_cast<std::uint8_t>(part[0]->side_of(to_vec(v->point())));
    // Mixed cells never change during the split: their circumcentres are cached now, and
    // only read by the parts.
    for (auto c = dt_.finite_cells_begin(); c != dt_.finite_cells_end(); ++c) circumcenter(c);
    for (auto c = dt_.all_cells_begin(); c != dt_.all_cells_end(); ++c) c->region = region_of(c);
    // The queued facets with their three vertices on one side go to that part.
    for (const QueueEntry& e : entries) {
      int side = -1;
      for (int j = 1; j < 4 && side != kMixed; ++j) {
        const Vertex_handle v = e.cell->vertex((e.index + j) & 3);
        const int s = dt_.is_infinite(v) ? kMixed : v->info().region;
        side = side < 0 || side == s ? s : kMixed;
      }
      if (side != kMixed)
        part[static_cast<std::size_t>(side)]->queue_.push(e);
      else
        queue_.push(e);
    }

    // Each thread takes the next part not taken; progress and cancellation are reported
    // from the calling thread.
    const Vertex_handle infinite = dt_.infinite_vertex();
    infinite->info().frozen = true;
    std::atomic<bool> stop{false};
    std::atomic<std::size_t> next{0};
    std::array<std::exception_ptr, 2> failure;
    const auto work = [&](std::size_t thread) {
      try {
        for (std::size_t r = next++; r < kParts && !stop.load(); r = next++) {
          part[r]->stop_ = &stop;
          part[r]->polls_ = thread == 0;
          part[r]->run_part();
        }
      } catch (...) {
        failure[thread] = std::current_exception();
        stop.store(true);
      }
    };
    if (arena_) {
      std::thread other(work, 1);
      work(0);
      other.join();
    } else {
      work(0);
    }
    infinite->info().frozen = false;
    for (const std::exception_ptr& f : failure)
      if (f) std::rethrow_exception(f);
    // A part that reached the hull left a live cell of it (see on_new_vertex).
    for (std::size_t r = kParts; r-- > 0;)
      if (part[r]->last_infinite_cell_ != Cell_handle()) infinite->set_cell(part[r]->last_infinite_cell_);

    // The parts' vertices join, part 0's first: the order of their provisional names, so no
    // order among vertices changes.
    std::array<std::uint32_t, kParts> first{};
    for (std::size_t r = 0; r < kParts; ++r) {
      first[r] = static_cast<std::uint32_t>(by_id_.size());
      for (const Vertex_handle v : part[r]->new_vertices_) name_next(v);
    }
    const auto renamed = [&](std::uint32_t id) {
      if (id < n0) return id;
      const std::uint32_t r = (id - n0) / kPartIds;
      return first[r] + (id - n0 - r * kPartIds);
    };
    for (std::size_t r = 0; r < kParts; ++r) {
      Refiner& h = *part[r];
      for (; !h.dirty_.empty(); h.dirty_.pop()) dirty_.push(renamed(h.dirty_.top()));
      for (QueueEntry e : h.deferred_) {
        for (std::uint32_t& id : e.ids) id = renamed(id);
        queue_.push(e);
      }
      add_stats(h.stats_);
      failed_insertions_ += h.failed_insertions_;
      ++stats_.split_parts;
      stats_.split_insertions += h.new_vertices_.size();
      if (h.status_ == Status::Cancelled) {
        status_ = h.status_;
        reason_ = h.reason_;
      }
    }
    if (status_ != Status::Converged) return;
    for (std::size_t r = 0; r < kParts; ++r)
      for (const DeferredMirror& m : part[r]->mirrors_) insert_mirror_point(m.point, m.sq_radius, m.next_to->cell());
  }

  // The refinement of a part: its queue until empty (or its share of the budget, or a
  // stop), leaving what it may not do to the parent (deferred_).
  void run_part() {
    std::size_t steps = 0, reported = 0;
    while (!queue_.empty()) {
      if ((++steps & 255) == 0) {
        split_inserted_->fetch_add(new_vertices_.size() - reported, std::memory_order_relaxed);
        reported = new_vertices_.size();
        if (stop_->load(std::memory_order_relaxed)) break;
        if (polls_ && !poll()) {
          stop_->store(true);
          break;
        }
      }
      const QueueEntry e = queue_.pop();
      if (!current(e)) continue;
      const Cell_handle cell = e.cell;
      const int index = e.index;
      const FacetFrame f = frame(cell, index);
      const DualResult d = examine(cell, index, f);
      const Badness b = badness(d, f);
      if (!b.bad) continue;
      if (e.topology || !budget_left() || side_of(d.center) != region_ ||
          !insert_owned(d.center, cell, b.reason, index)) {
        deferred_.push_back(e);
        continue;
      }
      insert_mirror(d.center, d.sq_radius);
      examine_pending();
    }
    examine_pending();
    while (!queue_.empty()) deferred_.push_back(queue_.pop());
  }

  void add_stats(const RefinementStats& s) {
    stats_.insertions += s.insertions;
    stats_.by_size += s.by_size;
    stats_.by_angle += s.by_angle;
    stats_.by_distance += s.by_distance;
    stats_.by_manifold += s.by_manifold;
    stats_.by_coverage += s.by_coverage;
    stats_.by_lone += s.by_lone;
    stats_.by_feature += s.by_feature;
    stats_.by_topology += s.by_topology;
    stats_.by_mirror += s.by_mirror;
    stats_.manifold_repairs_abandoned += s.manifold_repairs_abandoned;
    stats_.shadow_repairs += s.shadow_repairs;
    stats_.oracle_queries += s.oracle_queries;
    stats_.oracle_queries_skipped += s.oracle_queries_skipped;
    stats_.oracle_queries_spared += s.oracle_queries_spared;
  }

  // Progress and cancellation, about every 0.1 s. False when cancelled.
  bool poll() {
    const double now = elapsed();
    if (now - last_poll_ < 0.1) return true;
    last_poll_ = now;
    const std::size_t vertices =
        region_ < 0 ? by_id_.size() : progress_base_ + split_inserted_->load(std::memory_order_relaxed);
    if (options_.progress) options_.progress({vertices, queue_.size(), now});
    if (options_.cancel && options_.cancel()) {
      status_ = Status::Cancelled;
      reason_ = "cancelled";
      return false;
    }
    return true;
  }

  // One restricted facet incident to a vertex, as seen in its link.
  struct LinkEdge {
    std::uint32_t a, b;  // ids of the two other vertices
    Cell_handle cell;
    int index;
    double sq_radius;
  };

  // What is wrong at a vertex, most urgent first, and the facet to refine for it.
  enum class ViolationKind { SingularEdge = 0, BorderEdge = 1, SeveralFans = 2, None = 3 };
  struct Violation {
    ViolationKind kind = ViolationKind::None;
    LinkEdge facet{};
  };
  struct QueuedViolation {
    ViolationKind kind;
    std::uint32_t vertex;
    bool operator>(const QueuedViolation& o) const {
      return std::tie(kind, vertex) > std::tie(o.kind, o.vertex);
    }
  };

  // Manifold repair, in CGAL Mesh_3's order: first edges in three or more restricted facets,
  // then edges in only one, then vertices whose restricted facets form several fans. Dirty
  // vertices are classified first (in id order); the most urgent violation is then repaired
  // by inserting the centre of the largest ball among the facets concerned. True when
  // something was inserted (or the budget stopped the run).
  bool fix_one_manifold_violation() {
    // The dirty vertices are classified in parallel (each thread with its own scratch).
    dirty_ids_.clear();
    while (!dirty_.empty()) {
      dirty_ids_.push_back(dirty_.top());
      dirty_.pop();
      by_id_[dirty_ids_.back()]->info().dirty = false;
    }
    dirty_kinds_.resize(dirty_ids_.size());
    if (dirty_ids_.size() >= by_id_.size() / kBulkLinks) {
      std::vector<std::uint32_t> start;
      HugeVector<LinkPair> edges;
      collect_links(start, edges);
      in_parallel(dirty_ids_.size(), 64, [&](std::size_t k) {
        thread_local std::vector<std::uint32_t> ends;
        const std::uint32_t id = dirty_ids_[k];
        const std::span<const LinkPair> link(edges.data() + start[id], start[id + 1] - start[id]);
        dirty_kinds_[k] = link_defect(link, ends).first;
      });
    } else {
      in_parallel(dirty_ids_.size(), 64, [&](std::size_t k) {
        thread_local LinkScratch scratch;
        dirty_kinds_[k] = manifold_violation(by_id_[dirty_ids_[k]], scratch, arena_.has_value()).kind;
      });
    }
    for (std::size_t k = 0; k < dirty_ids_.size(); ++k)
      if (dirty_kinds_[k] != ViolationKind::None) violations_.push({dirty_kinds_[k], dirty_ids_[k]});
    while (!violations_.empty()) {
      const auto [kind, id] = violations_.top();
      violations_.pop();
      const Vertex_handle v = by_id_[id];
      const Violation now = manifold_violation(v);  // may have changed since it was queued
      if (now.kind == ViolationKind::None) continue;
      if (now.kind != kind) {
        violations_.push({now.kind, id});
        continue;
      }
      const LinkEdge& worst = now.facet;
      const bool deep = worst.sq_radius < kDeepRepair * kDeepRepair * sq_size_;
      if (worst.sq_radius < kManifoldFloor * kManifoldFloor * sq_size_ ||
          (deep && deep_repairs_ >= deep_repair_allowance_)) {
        // Below the floor the repair is not resolving a feature of S but chasing one that
        // has none at any scale (a sharp blade): leave the vertex; the output is measured.
        ++stats_.manifold_repairs_abandoned;
        continue;
      }
      const FacetFrame f = frame(worst.cell, worst.index);
      const DualResult d = examine(worst.cell, worst.index, f);
      if (!d.restricted) continue;  // cannot happen: the stored state says restricted
      if (!budget_left()) return true;
      mark_dirty(v);  // re-check after the repair
      const Vec3 point = repair_point(v, worst, d);
      if (deep) ++deep_repairs_;
      if (insert(point, worst.cell, Reason::Manifold)) insert_mirror(point, worst.sq_radius);
      return true;
    }
    return false;
  }

  // The cells incident to v (finite), found by a walk that marks nothing in the
  // triangulation (CGAL's incident_cells marks cells): safe on several threads at once.
  void incident_cells(Vertex_handle v, std::vector<Cell_handle>& cells) const {
    thread_local CellSet seen;
    seen.clear();
    cells.assign(1, v->cell());
    seen.insert(&*v->cell());
    for (std::size_t head = 0; head < cells.size(); ++head) {
      const Cell_handle c = cells[head];
      for (int i = 0; i < 4; ++i)
        if (c->vertex(i) != v && seen.insert(&*c->neighbor(i))) cells.push_back(c->neighbor(i));
    }
  }

  // Calls f(c, i, iv) once for each restricted facet (c, i) through v (iv = c->index(v));
  // `cells` is scratch. Concurrent: safe while other threads do the same (slower than
  // CGAL's walk, which marks the cells it visits).
  template <class F>
  void for_each_restricted_facet_around(Vertex_handle v, std::vector<Cell_handle>& cells,
                                        bool concurrent, F&& f) const {
    if (concurrent) {
      incident_cells(v, cells);
    } else {
      cells.clear();
      dt_.incident_cells(v, std::back_inserter(cells));
    }
    for (Cell_handle c : cells) {
      const int iv = c->index(v);
      for (int i = 0; i < 4; ++i) {
        if (i == iv || c->ball_sq_radius[i] < 0.0) continue;
        if (!owns_facet(c, i)) continue;  // each facet once (both cells are incident)
        f(c, i, iv);
      }
    }
  }

  // The scratch of manifold_violation: the link of the vertex and its ends.
  struct LinkScratch {
    std::vector<Cell_handle> cells;
    std::vector<LinkEdge> link;  // sorted by (a, b)
    std::vector<std::uint32_t> ends;
  };

  Violation manifold_violation(Vertex_handle v) { return manifold_violation(v, link_, false); }

  // Reads the triangulation only; concurrent: several threads may classify vertices at
  // once, each with its own scratch. The result does not depend on the order in which the
  // cells around v are found (the link is sorted, ties are broken by ids).
  Violation manifold_violation(Vertex_handle v, LinkScratch& scratch, bool concurrent) const {
    std::vector<LinkEdge>& link = scratch.link;
    std::vector<std::uint32_t>& ends = scratch.ends;
    link.clear();
    for_each_restricted_facet_around(v, scratch.cells, concurrent, [&](Cell_handle c, int i, int iv) {
      std::array<std::uint32_t, 2> other{};
      int k = 0;
      for (int j = 0; j < 4; ++j)
        if (j != i && j != iv) other[k++] = c->vertex(j)->info().id;
      link.push_back({std::min(other[0], other[1]), std::max(other[0], other[1]), c, i,
                       c->ball_sq_radius[i]});
    });
    if (link.empty()) return {};
    // A canonical order, so that sums over the link do not depend on the cells' layout.
    std::sort(link.begin(), link.end(), [](const LinkEdge& x, const LinkEdge& y) {
      return std::tie(x.a, x.b) < std::tie(y.a, y.b);
    });
    // Largest ball first, ties by ids: the choice never depends on memory layout.
    auto larger = [](const LinkEdge& x, const LinkEdge& y) {
      if (x.sq_radius != y.sq_radius) return x.sq_radius > y.sq_radius;
      return std::tie(x.a, x.b) < std::tie(y.a, y.b);
    };
    const auto [kind, w] = link_defect(link, ends);
    if (kind == ViolationKind::None) return {};
    if (kind == ViolationKind::SeveralFans)
      return {kind, *std::min_element(link.begin(), link.end(), larger)};
    std::optional<LinkEdge> best;
    for (const LinkEdge& e : link)
      if ((e.a == w || e.b == w) && (!best || larger(e, *best))) best = e;
    return {kind, *best};
  }

  // What is wrong with a vertex's link, given as its edges (a, b) (the two other vertices of
  // each restricted facet through it), in any order: an edge of the link's vertex w in three
  // or more facets or in one (the first such w by id), several fans, or nothing.
  template <class Edges>
  static std::pair<ViolationKind, std::uint32_t> link_defect(const Edges& link,
                                                             std::vector<std::uint32_t>& ends) {
    if (link.empty()) return {ViolationKind::None, 0};
    // Fans: connected components of the link (facets sharing an edge through v).
    ends.clear();
    for (const auto& e : link) {
      ends.push_back(e.a);
      ends.push_back(e.b);
    }
    std::sort(ends.begin(), ends.end());
    // Degrees of the link vertices: each must be 2 (an edge in exactly two facets).
    std::size_t names = 0;
    for (std::size_t i = 0; i < ends.size();) {
      std::size_t j = i;
      while (j < ends.size() && ends[j] == ends[i]) ++j;
      if (j - i != 2)
        return {j - i > 2 ? ViolationKind::SingularEdge : ViolationKind::BorderEdge, ends[i]};
      ++names;
      i = j;
    }
    // Every link vertex has degree 2: the link is a union of cycles; it must be one. Each
    // name appears twice in `ends`: its slot is its rank among the distinct names.
    std::vector<std::size_t> parent(names);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::size_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    auto slot = [&](std::uint32_t id) {
      return static_cast<std::size_t>(std::lower_bound(ends.begin(), ends.end(), id) -
                                      ends.begin()) / 2;
    };
    std::size_t fans = names;
    for (const auto& e : link) {
      const std::size_t a = find(slot(e.a)), b = find(slot(e.b));
      if (a != b) {
        parent[std::max(a, b)] = std::min(a, b);
        --fans;
      }
    }
    return {fans == 1 ? ViolationKind::None : ViolationKind::SeveralFans, 0};
  }

  // The links of every vertex from one pass over the cells in memory order, for a check
  // that classifies most vertices (the one after refinement classifies them all: a walk
  // around each vertex reaches its cells out of order). The same facets as
  // for_each_restricted_facet_around: each restricted facet once, through its owner, in the
  // link of each of its finite vertices. Vertex id k's edges: edges[start[k]..start[k+1]).
  struct LinkPair {
    std::uint32_t a, b;
  };
  void collect_links(std::vector<std::uint32_t>& start, HugeVector<LinkPair>& edges) {
    // The facets' vertex ids (kNoId for the infinite vertex), read on the refiner's threads.
    HugeVector<std::pair<Cell_handle, int>> listed;
    listed.reserve(restricted_facets_estimate());
    for_each_restricted_facet([&](Cell_handle c, int i) { listed.emplace_back(c, i); });
    HugeVector<std::array<std::uint32_t, 3>> facets(listed.size());
    in_parallel(listed.size(), 1024, [&](std::size_t f) {
      const auto [c, i] = listed[f];
      for (int j = 0, k = 0; j < 4; ++j)
        if (j != i) facets[f][k++] = dt_.is_infinite(c->vertex(j)) ? kNoId : c->vertex(j)->info().id;
    });
    start.assign(by_id_.size() + 1, 0);
    for (const auto& f : facets)
      for (const std::uint32_t u : f)
        if (u != kNoId) ++start[u + 1];
    for (std::size_t k = 0; k < by_id_.size(); ++k) start[k + 1] += start[k];
    edges.resize(start.back());
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const auto& f : facets)
      for (int j = 0; j < 3; ++j) {
        if (f[j] == kNoId) continue;
        // The infinite vertex by its info().id, as the walk names it: both paths give the
        // same links.
        const std::uint32_t x = f[(j + 1) % 3] == kNoId ? infinite_id() : f[(j + 1) % 3];
        const std::uint32_t y = f[(j + 2) % 3] == kNoId ? infinite_id() : f[(j + 2) % 3];
        edges[fill[f[j]]++] = {std::min(x, y), std::max(x, y)};
      }
  }
  // Calls f(c, i) for each restricted facet once: from the cell below the other in memory
  // (as finite_facets() lists them; infinite facets are never restricted, so the stored
  // ball radii alone select them), in the cells' order in memory.
  // About as many restricted facets as that, on a closed surface (F = 2V + 4(g − 1)): what
  // the lists of them reserve (growing them copied and faulted in tens of MB at 200k vertices).
  std::size_t restricted_facets_estimate() const { return 2 * by_id_.size() + 64; }
  template <class F>
  void for_each_restricted_facet(F&& f) const {
    for (auto c = dt_.tds().cells().begin(); c != dt_.tds().cells().end(); ++c)
      for (int i = 0; i < 4; ++i)
        if (c->ball_sq_radius[i] >= 0.0 && Cell_handle(c->neighbor(i)) > Cell_handle(c)) f(c, i);
  }
  std::uint32_t infinite_id() const { return dt_.infinite_vertex()->info().id; }
  static constexpr std::uint32_t kNoId = std::numeric_limits<std::uint32_t>::max();

  // Where to insert to repair a violation at v (link_ describes v's facets).
  //
  // Near a sharp blade (two sheets of S meeting at a dihedral angle below 90 degrees), a
  // sample v on one sheet is nearer to part of the other sheet than any sample there: v's
  // restricted Voronoi region has a second piece, the "shadow", and v gets a second fan of
  // facets whose ball centres lie on the other sheet. Inserting a corner of the shadow (a
  // ball centre) shrinks it but leaves a smaller shadow, at every scale; inserting the
  // point of the other sheet nearest to the shadow's middle gives v a mirror partner that
  // takes the whole shadow, and whose own shadow v covers. So: when v has several fans and
  // one of them faces away from v's own normal, insert the surface point nearest to the
  // centroid of that fan's ball centres; otherwise the centre of the largest ball.
  Vec3 repair_point(Vertex_handle v, const LinkEdge& largest, const DualResult& largest_dual) {
    const Vec3 pv = to_vec(v->point());
    // Only near a sharp crease: elsewhere (two sheets close together across a thin gap)
    // the other sheet needs samples at the gap's scale, which the largest ball gives.
    if (!oracle_.nearest_sharp_crease_point(pv, 4.0 * std::sqrt(largest.sq_radius)))
      return largest_dual.center;
    const Vec3 nv = oracle_.closest_point(pv).normal;
    Vec3 sum;
    std::size_t count = 0;
    double min_sq_radius = kInfinity;
    for (const LinkEdge& e : link_.link) {
      const FacetFrame f = frame(e.cell, e.index);
      const DualResult d = examine(e.cell, e.index, f);
      if (!d.restricted) continue;
      min_sq_radius = std::min(min_sq_radius, d.sq_radius);
      // cos 60°: a ball centre whose normal deviates more is on another sheet.
      if (dot(d.normal, nv) < 0.5) {
        sum = sum + d.center;
        ++count;
      }
    }
    if (count == 0 || count == link_.link.size()) return largest_dual.center;
    const Vec3 target = oracle_.closest_point(sum / static_cast<double>(count)).point;
    const Vertex_handle near = dt_.nearest_vertex(to_point(target), largest.cell);
    // A point on top of an existing vertex repairs nothing: fall back on the largest ball.
    if (squared_distance(to_vec(near->point()), target) < 1e-6 * min_sq_radius)
      return largest_dual.center;
    ++stats_.shadow_repairs;
    return target;
  }

  // Topology repair. Size, angle and manifold criteria do not see a handle or a thin part
  // smaller than ε: the restricted facets may form a closed manifold of another topology.
  // When the oracle knows S's topology and the restricted facets disagree with it, refine
  // where the restricted triangulation visibly breaks the topological ball property
  // (Edelsbrunner–Shah): facets whose dual crosses S more than once, facets turned more
  // than 60° away from S's normal at their ball centre, and all facets of a component that
  // encloses negative volume. Round k refines only balls of radius ≥ ε/2^k, so the work is
  // bounded and sharp edges (where these tests never settle) cannot run away.
  // True when facets were queued.
  bool repair_topology() {
    if (!criteria_.manifold || !input_topology_ || topology_round_ >= kMaxTopologyRounds)
      return false;
    // An abandoned manifold repair leaves a violation no topology repair can remove.
    if (stats_.manifold_repairs_abandoned > 0) return false;
    Snapshot snap = snapshot();
    const MeshTopology topo = analyze_topology(snap.mesh);
    if (topo.closed() && topo.manifold() && input_topology_->matched_by(topo)) {
      // Refinement is over: this is the output, unless something is inserted after all.
      final_snapshot_ = std::move(snap);
      final_snapshot_insertions_ = stats_.insertions;
      return false;
    }
    // S's narrow places first (tunnels and tubes narrower than ε, holes through thin
    // walls), where the restricted facets are likeliest to skip a handle: inserting there
    // changes the mesh in a few places, where refining every ball and sample of a round
    // changes it everywhere.
    if (follow_narrow_places(snap)) return true;
    ++topology_round_;
    const double sq_floor = sq_size_ / std::pow(4.0, topology_round_);
    const std::vector<std::uint32_t> component = component_ids(snap.mesh);
    std::size_t queued = 0;
    for (std::size_t k = 0; k < snap.facets.size(); ++k) {
      const ExtractedFacet& e = snap.facets[k];
      const double sq_radius = e.cell->ball_sq_radius[e.index];
      if (sq_radius < sq_floor) continue;
      const auto& t = snap.mesh.triangles[k];
      const Vec3& a = snap.mesh.vertices[t[0]];
      const Vec3 n = normalized(cross(snap.mesh.vertices[t[1]] - a, snap.mesh.vertices[t[2]] - a));
      const bool suspicious = e.hits >= 2 || dot(n, e.surface_normal) < 0.5 ||
                              topo.components[component[k]].signed_volume < 0.0;
      if (!suspicious) continue;
      const FacetFrame f = frame(e.cell, e.index);
      enqueue(e.cell, e.index, std::sqrt(sq_radius / sq_size_), f.ids, sq_radius, true);
      ++queued;
    }
    ensure_samples();
    const double tolerance = criteria_.facet_size / std::pow(2.0, topology_round_);
    return follow(samples_, tolerance, Reason::Topology) || queued > 0;
  }

  // Inserts the input's vertices at its narrow places (narrow_places at scale ε) where the
  // restricted facets' patch around the same point holds another number of handles than the
  // input's, when they lie farther than ε/kNarrowTolerance from the facets. True when
  // something was inserted; at most kNarrowPasses calls insert.
  bool follow_narrow_places(const Snapshot& snap) {
    const TriangleMesh* mesh = oracle_.triangle_mesh();
    if (!mesh || narrow_passes_ >= kNarrowPasses) return false;
    const double size = criteria_.facet_size;
    if (!narrow_) narrow_ = narrow_places(*mesh, size);
    if (narrow_->empty()) return false;
    MeshPatches facets(snap.mesh);
    std::vector<std::uint32_t> ids;
    for (const NarrowPlace& place : *narrow_) {
      const Vec3& p = mesh->vertices[place.seed];
      const std::uint32_t start = facets.nearest_vertex(p, size);
      if (start == UINT32_MAX || facets.topology(start, p, size).handles == place.handles) continue;
      ids.insert(ids.end(), place.vertices.begin(), place.vertices.end());
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<Vec3> points;
    for (const std::uint32_t v : ids) points.push_back(mesh->vertices[v]);
    if (points.empty() || !follow(points, size / kNarrowTolerance, Reason::Topology)) return false;
    ++narrow_passes_;
    return true;
  }

  // Lone points: vertices in no restricted facet, so not in the output. The part of S
  // nearest to one is followed by the facets around it, or not: femur's thin spike at 1% of
  // the diagonal (with the facet distance 0.1%) kept its tip 1.26ε from the facets around
  // a lone vertex, the rest of S being within 0.74ε of them. Inserts the samples nearest to
  // a lone vertex that lie farther than ε/2 from the facets around its neighbours; at most
  // kLoneRounds times. True when something was inserted.
  bool follow_lone_points() {
    if (lone_rounds_ >= kLoneRounds) return false;
    // The topology check's snapshot, when it is current, has counted them.
    if (final_snapshot_ && final_snapshot_insertions_ == stats_.insertions &&
        final_snapshot_->lone == 0)
      return false;
    std::vector<char> in_facet(by_id_.size(), 0);
    for_each_restricted_facet([&](Cell_handle c, int i) {
      for (int j = 0; j < 4; ++j)
        if (j != i) in_facet[c->vertex(j)->info().id] = 1;
    });
    std::vector<Vec3> lone;
    for (std::uint32_t id = 0; id < by_id_.size(); ++id)
      if (!in_facet[id]) lone.push_back(to_vec(by_id_[id]->point()));
    if (lone.empty()) return false;
    ensure_samples();
    // A sample's nearest vertex is within 1.3ε of it (the coverage pass), so only samples
    // within 2ε of a lone vertex can have one for nearest vertex. Lone vertices are few
    // (at most 15 on the shared meshes); with many, every sample is looked at.
    const bool few = lone.size() <= kFewLone;
    const double sq_reach = 4.0 * sq_size_;
    std::vector<Vec3> points;
    Cell_handle hint;
    for (const Vec3& sample : samples_) {
      if (few && std::none_of(lone.begin(), lone.end(), [&](const Vec3& v) {
            return squared_distance(v, sample) <= sq_reach;
          }))
        continue;
      const Point p = to_point(sample);
      hint = dt_.locate(p, hint);
      const Vertex_handle nearest = dt_.nearest_vertex(p, hint);
      if (!in_facet[nearest->info().id]) points.push_back(sample);
    }
    ++lone_rounds_;
    return follow(points, criteria_.facet_size / 2, Reason::Lone);
  }

  // The input's creases and corners (SurfaceOracle::feature_samples, every ε/8): the
  // distance criterion looks at each facet's ball centre, and a facet across a crease can
  // pass it while cutting the crease off by several times the bound (cube-meshed at 0.5%:
  // its corner 2.8δ from the facets). Inserts the samples farther than
  // kFeatureTolerance × δ from the facets around their nearest vertex, after the first
  // look only those near the vertices inserted since (the facets elsewhere are the same);
  // at most kFeatureRounds times. Needs a facet distance δ. True when something was
  // inserted.
  bool follow_features() {
    if (sq_distance_ <= 0.0 || feature_rounds_ >= kFeatureRounds) return false;
    if (by_id_.size() == features_checked_at_) return false;
    if (!features_) {
      features_ = oracle_.feature_samples(kFeatureSpacing * criteria_.facet_size);
      // Consecutive samples close together: each nearest-vertex walk starts near its end.
      CGAL::hilbert_sort(features_->begin(), features_->end(), HilbertTraits{});
    }
    if (features_->empty()) return false;
    const std::size_t since = features_checked_at_;
    features_checked_at_ = by_id_.size();
    std::vector<Vec3> points;
    if (since == 0 || 8 * (by_id_.size() - since) > by_id_.size()) {
      points = *features_;
    } else {
      // The cells of side 4ε around each vertex inserted since the last look. Every ball is
      // at most ε now (the queue is empty), and a restricted facet that an insertion at p
      // removes, or leaves with another ball, had p in its ball: its vertices lie within 2ε
      // of p. New facets have p for a vertex. A sample's nearest vertex is within 1.3ε of
      // it (the coverage pass), or is new. So a sample whose distance to the facets around
      // its nearest vertex changed lies within 3.3ε of a new vertex. (A grid coarser than
      // 4ε, over a box too large for its keys, only looks at more samples.)
      const GridKey key(clip_box_, 4.0 * criteria_.facet_size);
      std::unordered_set<std::uint64_t> changed;
      for (std::size_t id = since; id < by_id_.size(); ++id)
        changed.insert(key(to_vec(by_id_[id]->point())));
      for (const Vec3& p : *features_) {
        const auto c = key.at(p);
        bool near = false;
        for (int dx = -1; dx <= 1 && !near; ++dx)
          for (int dy = -1; dy <= 1 && !near; ++dy)
            for (int dz = -1; dz <= 1 && !near; ++dz)
              near = changed.count(GridKey::pack(c[0] + dx, c[1] + dy, c[2] + dz)) > 0;
        if (near) points.push_back(p);
      }
    }
    ++feature_rounds_;
    return !points.empty() &&
           follow(points, kFeatureTolerance * std::sqrt(sq_distance_), Reason::Feature);
  }

  // Inserts the points of S farther than `tolerance` from the restricted facets around
  // their nearest vertex (farthest first, none within tolerance/2 of a vertex): the parts of
  // S that the facets do not follow, such as the wall of a tunnel whose mouth the facets
  // close. True when something was inserted. For the lone points and the topology repair's
  // rounds (`why` Lone or Topology) the distance looks past a lone nearest vertex to its
  // neighbours' facets. (For the rounds it once ended bones in --solid mode at 61k vertices
  // with a bone merged into another and an inside-out tetrahedron making the count up: the
  // genera alone agreed. With the side each component faces compared too
  // (SurfaceTopology::matched_by), bones converges with 283k vertices instead of 363k,
  // verify --solid missing 28 restricted facets instead of 46.)
  bool follow(const std::vector<Vec3>& points, double tolerance, Reason why) {
    struct Far {
      double distance;
      std::size_t point;  // index in points
      Vertex_handle nearest;
    };
    std::vector<Far> far;
    Neighbourhoods around(by_id_.size());
    std::uint32_t nearest = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      nearest = nearest_vertex(points[k], nearest, around);
      const double d = distance_to_facets_around(points[k], nearest, around,
                                                 why == Reason::Lone || why == Reason::Topology);
      if (d > tolerance) far.push_back({d, k, by_id_[nearest]});
    }
    std::sort(far.begin(), far.end(), [](const Far& x, const Far& y) {
      return x.distance != y.distance ? x.distance > y.distance : x.point < y.point;
    });
    bool inserted = false;
    const double sq_min = 0.25 * tolerance * tolerance;
    for (const Far& candidate : far) {
      const Point p = to_point(points[candidate.point]);
      const Vertex_handle near = dt_.nearest_vertex(p, candidate.nearest->cell());
      if (CGAL::squared_distance(near->point(), p) <= sq_min) continue;
      if (!budget_left()) return true;
      inserted |= insert(points[candidate.point], near->cell(), why);
    }
    return inserted;
  }

  void ensure_samples() {
    if (!samples_.empty()) return;
    // Samples every ε/2: with every sample within ε of a vertex, every point of S is within
    // ε(1 + 1/(2√3)) ≈ 1.29ε of one (a mesh oracle's grid puts each point of S within
    // spacing/√3 of a sample). A finer grid costs more than the meshing on coarse inputs.
    samples_ = samples_ahead_.valid() ? samples_ahead_.get()
                                      : oracle_.surface_samples(kSampleSpacing * criteria_.facet_size);
    all_uncovered_ = true;  // uncovered_ is every sample, not listed (see cover_surface)
  }

  // Marks (near[k] = 1) every sample k within ε of a vertex (squared distance ≤ ε²),
  // looking from each sample at the vertices in the grid cells around it: cells of side ε,
  // or coarser where the box is too large for the keys (grid_key.h), so that the vertices
  // within ε of a sample lie in its cell's column and the eight around it, one cell up or
  // down. The grid lives only during the call.
  void mark_samples_near_vertices(std::vector<char>& near) {
    const GridKey grid(clip_box_, criteria_.facet_size);
    // The vertices sorted by cell, and where each cell's run starts in that order (one
    // entry per non-empty cell, searched by bisection). There are several times fewer
    // vertices than samples, so this grid is the small one.
    std::vector<std::pair<std::uint64_t, Vec3>> vertices(by_id_.size());
    for (std::uint32_t k = 0; k < by_id_.size(); ++k) {
      const Vec3 p = to_vec(by_id_[k]->point());
      vertices[k] = {grid(p), p};
    }
    // (Which of a cell's vertices comes first does not matter: any one within ε will do.)
    std::sort(vertices.begin(), vertices.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::pair<std::uint64_t, std::uint32_t>> runs;  // (cell key, first position)
    for (std::uint32_t j = 0; j < vertices.size(); ++j)
      if (runs.empty() || runs.back().first != vertices[j].first) runs.emplace_back(vertices[j].first, j);
    near.assign(samples_.size(), 0);
    const auto within = [&](const Vec3& s, const Vec3& v) {
      return CGAL::squared_distance(to_point(s), to_point(v)) <= sq_size_;
    };
    // The position in `vertices` of a vertex within ε of s, or npos. The three cells of a
    // column (x, y, z-1..z+1) have consecutive keys, so one bisection finds them; the
    // sample's own column first.
    constexpr std::size_t npos = ~std::size_t{0};
    const auto find_near = [&](const Vec3& s) {
      const auto c = grid.at(s);
      for (const auto& [dx, dy] : {std::pair{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1},
                                  {-1, 1}, {1, -1}, {1, 1}}) {
        if (c[0] + dx < 0 || c[1] + dy < 0) continue;
        const std::uint64_t first =
            GridKey::pack(c[0] + dx, c[1] + dy, std::max<std::int64_t>(c[2] - 1, 0));
        const std::uint64_t last = GridKey::pack(c[0] + dx, c[1] + dy, c[2] + 1);
        auto it = std::lower_bound(
            runs.begin(), runs.end(), first,
            [](const std::pair<std::uint64_t, std::uint32_t>& r, std::uint64_t x) { return r.first < x; });
        for (; it != runs.end() && it->first <= last; ++it) {
          const std::size_t end = it + 1 == runs.end() ? vertices.size() : (it + 1)->second;
          for (std::size_t j = it->second; j < end; ++j)
            if (within(s, vertices[j].second)) return j;
        }
      }
      return npos;
    };
    // Whether a sample is marked depends on it and the vertices only, so chunks of samples
    // can be done in any order, on any thread. Consecutive samples are close (a mesh
    // oracle lists them triangle by triangle), so the vertex that covered the last one is
    // tried first.
    constexpr std::size_t kChunk = 4096;
    in_parallel((samples_.size() + kChunk - 1) / kChunk, 1, [&](std::size_t chunk) {
      std::size_t last = npos;
      const std::size_t end = std::min(samples_.size(), (chunk + 1) * kChunk);
      for (std::size_t k = chunk * kChunk; k < end; ++k) {
        const Vec3& s = samples_[k];
        if (last != npos && within(s, vertices[last].second)) {
          near[k] = 1;
          continue;
        }
        const std::size_t j = find_near(s);
        if (j == npos) continue;
        near[k] = 1;
        last = j;
      }
    });
  }

  // The finite neighbours of each vertex and the restricted facets around it (their
  // vertices' ids, ascending), listed the first time a sample needs them: consecutive
  // samples share their nearest vertex (about nine samples per vertex at the coverage
  // spacing), and the triangulation does not change while the samples are looked at.
  // (The facets held as coordinates were no faster and 3.7 MB more at femur 1%'s peak.)
  struct Neighbourhoods {
    explicit Neighbourhoods(std::size_t vertices)
        : first(vertices), listed(vertices, 0), seen_by(vertices, UINT32_MAX) {}
    struct Runs {
      std::uint32_t neighbours = 0, facets = 0;  // where the vertex's runs start
      std::uint32_t neighbour_count = 0, facet_count = 0;
    };
    std::vector<Runs> first;  // by vertex id
    std::vector<char> listed;
    std::vector<std::uint32_t> seen_by;  // per vertex: the last vertex whose listing met it
    std::vector<std::uint32_t> neighbours;
    std::vector<std::array<std::uint32_t, 3>> facets;
  };

  void list_neighbourhood(std::uint32_t id, Neighbourhoods& around) {
    if (around.listed[id]) return;
    around.listed[id] = 1;
    Neighbourhoods::Runs& runs = around.first[id];
    runs.neighbours = static_cast<std::uint32_t>(around.neighbours.size());
    runs.facets = static_cast<std::uint32_t>(around.facets.size());
    const Vertex_handle v = by_id_[id];
    for_each_restricted_facet_around(v, cells_, false, [&](Cell_handle c, int i, int) {
      std::array<std::uint32_t, 3> ids;
      for (int j = 0, k = 0; j < 4; ++j)
        if (j != i) ids[k++] = c->vertex(j)->info().id;
      std::sort(ids.begin(), ids.end());  // frame's order: reproducible rounding
      around.facets.push_back(ids);
    });
    // The cells around v, which that call listed in cells_.
    for (const Cell_handle c : cells_)
      for (int i = 0; i < 4; ++i) {
        const Vertex_handle w = c->vertex(i);
        if (w == v || dt_.is_infinite(w)) continue;
        std::uint32_t& seen = around.seen_by[w->info().id];
        if (seen == id) continue;
        seen = id;
        around.neighbours.push_back(w->info().id);
      }
    runs.neighbour_count = static_cast<std::uint32_t>(around.neighbours.size() - runs.neighbours);
    runs.facet_count = static_cast<std::uint32_t>(around.facets.size() - runs.facets);
  }

  // The vertex nearest to p, by a walk from `start` to ever nearer neighbours: in a Delaunay
  // triangulation a vertex that is not the nearest has a neighbour nearer than itself.
  std::uint32_t nearest_vertex(const Vec3& p, std::uint32_t start, Neighbourhoods& around) {
    std::uint32_t v = start;
    double best = squared_distance(p, to_vec(by_id_[v]->point()));
    for (bool moved = true; moved;) {
      moved = false;
      list_neighbourhood(v, around);
      const Neighbourhoods::Runs runs = around.first[v];
      for (std::uint32_t k = 0; k < runs.neighbour_count; ++k) {
        const std::uint32_t w = around.neighbours[runs.neighbours + k];
        const double d = squared_distance(p, to_vec(by_id_[w]->point()));
        if (d < best) {
          best = d;
          v = w;
          moved = true;
        }
      }
    }
    return v;
  }

  // Distance from p to the restricted facets incident to vertex `id` (to the vertex when it
  // has none). A lone vertex (in no restricted facet) is not in the output: with
  // `past_lone`, the distance to the facets of its neighbours then, when they have some.
  double distance_to_facets_around(const Vec3& p, std::uint32_t id, Neighbourhoods& around,
                                   bool past_lone) {
    list_neighbourhood(id, around);
    const Neighbourhoods::Runs runs = around.first[id];
    if (past_lone && runs.facet_count == 0) {
      double best = std::numeric_limits<double>::infinity();
      for (std::uint32_t k = 0; k < runs.neighbour_count; ++k) {
        const std::uint32_t w = around.neighbours[runs.neighbours + k];
        list_neighbourhood(w, around);
        if (around.first[w].facet_count > 0)
          best = std::min(best, distance_to_facets_around(p, w, around, false));
      }
      if (best < std::numeric_limits<double>::infinity()) return best;
    }
    const auto at = [&](std::uint32_t vertex) { return to_vec(by_id_[vertex]->point()); };
    double best = squared_distance(p, at(id));
    for (std::uint32_t k = 0; k < runs.facet_count; ++k) {
      const std::array<std::uint32_t, 3>& t = around.facets[runs.facets + k];
      const Vec3 q = closest_point_on_triangle(p, at(t[0]), at(t[1]), at(t[2]));
      best = std::min(best, squared_distance(p, q));
    }
    return std::sqrt(best);
  }

  // Inserts the surface samples that lie farther than ε from every vertex (farthest
  // first). This makes every point of S within ε (plus the sample spacing) of the sample,
  // whatever the restricted facets say: a region of S that no Voronoi edge crosses yet is
  // found here. True when something was inserted.
  bool cover_surface() {
    ensure_samples();
    // Inserting points only brings vertices closer: a sample once within ε of a vertex
    // stays so, and only the others are looked at again.
    struct Far {
      double sq_distance;
      std::size_t sample;
      Vertex_handle nearest;
    };
    // The first time, every sample is looked at: when there are more samples than
    // vertices, those within ε of a vertex are found from the vertices' side instead,
    // through a grid of the vertices (the same test, squared distance ≤ ε², as below), and
    // only the others are listed and go on.
    if (all_uncovered_) {
      all_uncovered_ = false;
      std::vector<char> near;
      const bool marked = samples_.size() > by_id_.size();
      if (marked) mark_samples_near_vertices(near);
      uncovered_.clear();
      for (std::uint32_t k = 0; k < samples_.size(); ++k)
        if (!marked || !near[k]) uncovered_.push_back(k);
    }
    std::vector<Far> far;
    Cell_handle hint;
    for (const std::uint32_t k : uncovered_) {
      const Point p = to_point(samples_[k]);
      // Consecutive samples are close to each other: the last cell is a good start. A vertex
      // of the cell containing p within ε settles it without a nearest-vertex search.
      hint = dt_.locate(p, hint);
      bool covered = false;
      for (int j = 0; j < 4 && !covered; ++j)
        covered = !dt_.is_infinite(hint->vertex(j)) &&
                  CGAL::squared_distance(hint->vertex(j)->point(), p) <= sq_size_;
      if (covered) continue;
      const Vertex_handle nearest = dt_.nearest_vertex(p, hint);
      const double sq = CGAL::squared_distance(nearest->point(), p);
      if (sq > sq_size_) far.push_back({sq, k, nearest});
    }
    uncovered_.clear();
    for (const Far& f : far) uncovered_.push_back(static_cast<std::uint32_t>(f.sample));
    std::sort(far.begin(), far.end(), [](const Far& x, const Far& y) {
      return x.sq_distance != y.sq_distance ? x.sq_distance > y.sq_distance : x.sample < y.sample;
    });
    bool inserted = false;
    for (const Far& candidate : far) {
      const std::size_t k = candidate.sample;
      const Point p = to_point(samples_[k]);
      const Vertex_handle near = dt_.nearest_vertex(p, candidate.nearest->cell());
      if (CGAL::squared_distance(near->point(), p) <= sq_size_) continue;
      if (!budget_left()) return true;
      inserted |= insert(samples_[k], near->cell(), Reason::Coverage);
    }
    return inserted;
  }

  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  const SurfaceOracle& oracle_;
  const Criteria criteria_;
  const Options& options_;
  const std::size_t budget_;
  // Crease protection (SurfaceOracle::protected_creases): the refinement's own, or its
  // parent's in a part of a split (read only there: a part never splits a crease).
  std::optional<CreaseProtection> own_protection_;
  const CreaseProtection* protection_ = nullptr;
  // Voxels of S's triangles, when the oracle has them (SurfaceOracle::triangle_mesh): most
  // duals that miss S are shown to by it without a query. A part of a split reads its
  // parent's.
  std::optional<SurfaceGrid> own_grid_;
  const SurfaceGrid* grid_ = nullptr;
  // Set by probe_kept_balls only: the tally of kept_ball's decisions checked by the oracle.
  struct KeptCheck {
    std::mutex mutex;
    detail::KeptBallCheck tally;
  };
  KeptCheck* kept_check_ = nullptr;
  // Voxel side, times ε: at 2ε the single bit test of SurfaceGrid::misses proves a quarter
  // fewer misses on pinion (0.80M queries left at 0.5 % against 0.64M).
  static constexpr double kGridCell = 1.0;
  bool split_instead_ = false;   // the last insert() split a crease instead
  Box3 clip_box_;
  Box3 clip_core_;  // clip_box_ shrunk by a millionth of the diagonal (dual_segment)
  static constexpr double kTinyEdge = 1e-5;
  double sq_tiny_edge_ = 0.0;
  double sq_size_ = 0.0;
  double sq_sin_angle_ = 0.0;
  double sq_distance_ = 0.0;

  std::unique_ptr<Delaunay> own_dt_;  // none in a part of a split
  Delaunay& dt_;
  std::vector<Vertex_handle> by_id_;
  FacetQueue queue_;
  std::priority_queue<std::uint32_t, std::vector<std::uint32_t>, std::greater<>> dirty_;
  std::priority_queue<QueuedViolation, std::vector<QueuedViolation>, std::greater<>> violations_;
  std::vector<Vec3> samples_;
  std::future<std::vector<Vec3>> samples_ahead_;  // the samples, being made on another thread
  std::vector<std::uint32_t> uncovered_;  // samples not yet within ε of a vertex (ascending)
  bool all_uncovered_ = false;            // every sample, before the first coverage pass

  // The batch of insertions whose new facets are not examined yet (examine_pending).
  struct PendingCell {
    Cell_handle cell;
    std::uint64_t generation;
  };
  // Insertions per batch in the refinement loop. One: the new facets of an insertion are
  // queued before the next one, as in a one-at-a-time refinement; the phases that insert
  // many points at once (coverage, the topology repair's samples) make larger batches.
  // Larger batches in the loop itself (16, 64: more work per parallel pass) change the
  // order of insertions: the outputs differ, and on the shared meshes some hard cases
  // (femur's spike, a solid whose parts touch at an edge) came out worse; not used.
  static constexpr std::size_t kBatch = 1;
  // From this many new facets (about two per new cell) up, a batch's facets are examined
  // through TBB: a TBB pass over fewer costs more than it saves.
  static constexpr std::size_t kParallelFacets = 256;
  // From this many up (and below kParallelFacets) the helper thread may take part, when
  // helper_choice_ has measured it faster, kHelperChunk items per claim (a claim moves a
  // cache line between the cores; a facet costs a few tenths of a microsecond). An
  // insertion makes about 40 new facets; a pass over fewer than this is left to the calling
  // thread (a chosen value, not tuned: 8 and 32 facets, or n/4 per claim, were within the
  // noise).
  static constexpr std::size_t kHelperFacets = 16;
  static constexpr std::size_t kHelperChunk = 2;
  static constexpr double kUnexamined = -2.0;  // in ball_sq_radius: not asked yet
  // In ball_sq_radius: the dual meets S an even number of times (with parity()), so the facet
  // is not restricted, though a shorter dual may be.
  static constexpr double kEvenCrossings = -3.0;
  std::vector<PendingCell> pending_;
  std::size_t pending_insertions_ = 0;
  std::vector<Cell_handle> live_;
  std::vector<std::pair<Cell_handle, int>> work_;
  std::vector<Examined> results_;
  std::optional<tbb::task_arena> arena_;  // set when more than one thread is allowed
  std::optional<PassHelper> helper_;      // likewise (set exactly when arena_ is)
  HelperChoice helper_choice_;            // whether an insertion's facets go to it

  // Scratch buffers, kept to avoid allocations in the hot loop.
  std::vector<SurfaceHit> hits_;
  std::vector<Cell_handle> cells_;
  std::vector<Cell_handle> conflict_cells_;
  std::vector<Cell_handle> stack_;  // find_conflicts' search
  std::vector<std::pair<Cell_handle, int>> boundary_;  // the conflict zone's boundary facets
  std::vector<std::pair<Cell_handle, int>> hole_;      // the same facets from outside
  // insert_in_hole's table of the boundary's edges (by their vertices' addresses).
  struct StarEdge {
    std::uintptr_t x = 0, y = 0;
    Cell_handle cell;
    int index = 0;
    std::uint32_t stamp = 0;
  };
  std::vector<StarEdge> star_edges_;
  std::uint32_t star_stamp_ = 0;
  LinkScratch link_;  // the last vertex manifold_violation(v) looked at
  std::vector<std::uint32_t> dirty_ids_;
  std::vector<ViolationKind> dirty_kinds_;
  // A check with at least 1/kBulkLinks of the vertices dirty collects every link in one
  // pass over the cells (collect_links) instead of walking around each dirty vertex.
  static constexpr std::size_t kBulkLinks = 8;
  // Manifold repairs refine balls down to ε/2^20: thin gaps and short blades need little
  // depth, but a spike or a corner where sharp creases meet can need balls of ε/1000 and
  // less before the link of the vertex there is one disc (femur at 1%: down to about
  // ε/3e5 at a four-faced spike whose creases are 63-72 degrees). A violation that persists
  // below the floor is abandoned, and the result says so. At a long blade the repair refines
  // the whole crease towards the floor, so repairs below ε/64 ("deep") are limited to half
  // the estimated vertex count (at least 1000); beyond, deep violations are abandoned too.
  static constexpr double kManifoldFloor = 1.0 / 1048576.0;
  static constexpr double kDeepRepair = 1.0 / 64.0;
  std::size_t deep_repairs_ = 0;
  std::size_t deep_repair_allowance_ = 0;
  // Topology repair: the input's genera (sorted; empty when unknown) and rounds done.
  static constexpr int kMaxTopologyRounds = 8;
  // A mirror is not inserted when an existing vertex is within this many ball radii of it.
  static constexpr double kMirrorGap = 0.25;
  // Crease protection. The first sample of a crease is at most kCreaseSpacing × ε apart along
  // it; a crease vertex's protecting ball has kProtectionRatio times the distance to the
  // nearest other crease vertex for radius (more than half, so that the balls along a crease
  // overlap and cover it); splits stop at intervals of kCreaseFloor × ε.
  // Measured: on shared meshes with turned copies of themselves, a spacing of 0.5 gave 5–25%
  // fewer vertices than 0.35, the same runs converging; the ratio was picked on bones among
  // 0.6–0.9 (0.7: the fewest non-manifold edges left, before the floor below was raised).
  // The floor: at ε/10^4 bones crowded at sharp corners of its smallest crossing loops
  // (0.02–0.09 long, the polyline turning by 130–160° there) and abandoned 22 manifold
  // repairs; at ε/10^3 it converges (363k vertices then, 283k since the topology repair
  // looks past lone points). The other solid inputs measured
  // converge alike with either.
  static constexpr double kCreaseSpacing = 0.5;
  static constexpr double kProtectionRatio = 0.7;
  static constexpr double kCreaseFloor = 1e-3;
  std::optional<SurfaceTopology> input_topology_;  // S's, when the oracle knows it
  int topology_round_ = 0;
  // The input's narrow places (found at the first topology repair), the distance from the
  // facets (ε/kNarrowTolerance) beyond which their vertices are inserted, and the passes
  // that inserted some.
  std::optional<std::vector<NarrowPlace>> narrow_;
  static constexpr double kNarrowTolerance = 16.0;
  static constexpr int kNarrowPasses = 8;
  int narrow_passes_ = 0;
  // Rounds of follow_lone_points.
  static constexpr int kLoneRounds = 4;
  static constexpr std::size_t kFewLone = 64;
  int lone_rounds_ = 0;
  // follow_features: the samples (Hilbert order), how many vertices there were at the last
  // look, and the looks so far.
  static constexpr double kFeatureSpacing = 1.0 / 8;  // × ε
  // × δ. About as near as the facets come to S elsewhere: the Hausdorff distance of the
  // shared meshes' smooth parts is 1–2.8δ. With 2δ, hand at 1% took 9% more vertices.
  static constexpr double kFeatureTolerance = 2.5;
  static constexpr int kFeatureRounds = 8;
  std::optional<std::vector<Vec3>> features_;
  std::size_t features_checked_at_ = 0;
  int feature_rounds_ = 0;
  // The restricted facets as the last topology check saw them, and when.
  std::optional<Snapshot> final_snapshot_;
  std::size_t final_snapshot_insertions_ = 0;

  // The splits (see split()).
  std::size_t estimate_ = 0;
  static constexpr std::size_t kSplitMinVertices = 2000;
  static constexpr std::size_t kSplitFraction = 8;  // the first split at estimate / kSplitFraction vertices
  static constexpr double kSampleSpacing = 0.5;     // of the coverage samples, times ε
  static constexpr std::uint8_t kMixed = 255;                // a facet with vertices on both sides
  static constexpr std::uint32_t kPartIds = 1u << 30;  // provisional names: part r's from n0 + r·2^30
  static constexpr int kSplitRounds = 4;
  static constexpr std::size_t kSplitMinQueue = 256;  // fewer queued facets: no further round
  bool split_done_ = false;
  int region_ = -1;  // in a part of a split, its side (0, 1)
  int split_axis_ = 0;
  double split_at_ = 0.0;
  std::uint32_t id_base_ = 0;
  std::size_t part_budget_ = 0;
  std::vector<Vertex_handle> new_vertices_;  // a part's insertions, in order
  std::vector<QueueEntry> deferred_;          // what a part leaves to its parent
  struct DeferredMirror {
    Vec3 point;
    double sq_radius;
    Vertex_handle next_to;  // the vertex whose insertion asked for the mirror
  };
  std::vector<DeferredMirror> mirrors_;
  Cell_handle last_infinite_cell_;
  std::atomic<bool>* stop_ = nullptr;
  bool polls_ = false;
  std::size_t progress_base_ = 0;
  std::atomic<std::size_t>* split_inserted_ = nullptr;  // by all parts, as last reported

  Status status_ = Status::Converged;
  std::string reason_;
  RefinementStats stats_;
  Timings timings_;
  std::size_t failed_insertions_ = 0;
  std::chrono::steady_clock::time_point start_;
  double last_poll_ = 0.0;
};

Snapshot Refiner::snapshot() {
  Snapshot snap;
  // Output vertices: those of restricted facets, numbered by insertion order.
  std::vector<std::uint32_t> out_index(by_id_.size(), UINT32_MAX);
  HugeVector<ExtractedFacet> facets;
  // The restricted facets in the triangulation's order (their circumcentres cached), then
  // examined again on the refiner's threads, each task writing its own facet (recomputed
  // from the final triangulation, not read back from the refinement). Nothing per facet
  // beyond the output's own record and one byte: this runs when the triangulation is at
  // its largest. The maxima do not depend on the order in which the threads raise them.
  facets.reserve(restricted_facets_estimate());
  for_each_restricted_facet([&](Cell_handle c, int i) {
    ExtractedFacet& e = facets.emplace_back();
    e.cell = c;
    e.index = i;
  });
  // bit 0: queried; bit 1: no longer restricted; bit 2: skipped (SurfaceGrid)
  std::vector<char> outcome(facets.size());
  // Every restricted facet was examined during refinement, so its cells' circumcentres are
  // cached; any that are not are computed here, on one thread (they are written).
  in_parallel(facets.size(), 1024, [&](std::size_t k) {
    outcome[k] = !has_circumcenters(facets[k].cell, facets[k].index);
  });
  for (std::size_t k = 0; k < facets.size(); ++k)
    if (outcome[k]) prepare_dual(facets[k].cell, facets[k].index);
  std::atomic<double> max_sq_radius{snap.max_sq_radius};
  std::atomic<double> max_center_distance{snap.max_center_distance};
  const auto raise = [](std::atomic<double>& m, double v) {
    double current = m.load(std::memory_order_relaxed);
    while (v > current && !m.compare_exchange_weak(current, v, std::memory_order_relaxed)) {
    }
  };
  in_parallel(facets.size(), 256, [&](std::size_t k) {
    thread_local std::vector<SurfaceHit> hits;
    ExtractedFacet& e = facets[k];
    const FacetFrame f = frame(e.cell, e.index);
    const DualResult d = examine_prepared(e.cell, e.index, f, hits);
    outcome[k] =
        static_cast<char>((d.queried ? 1 : 0) | (d.restricted ? 0 : 2) | (d.skipped ? 4 : 0));
    if (!d.restricted) return;
    raise(max_sq_radius, d.sq_radius);
    raise(max_center_distance, distance(d.center, f.circumcenter));
    e.v = f.ids;
    e.surface_normal = d.normal;
    e.hits = d.hits;
    // Orient by the surface normal at the ball centre.
    const Vec3 n = cross(f.p[1] - f.p[0], f.p[2] - f.p[0]);
    if (dot(n, d.normal) < 0.0) std::swap(e.v[1], e.v[2]);
  });
  for (std::size_t k = 0; k < facets.size(); ++k) {
    stats_.oracle_queries += outcome[k] & 1;
    stats_.oracle_queries_skipped += (outcome[k] & 4) != 0;
    if (outcome[k] & 2) {
      const FacetFrame f = frame(facets[k].cell, facets[k].index);
      std::ostringstream msg;
      msg << "facet " << format_point(f.p[0]) << " " << format_point(f.p[1]) << " "
          << format_point(f.p[2]) << " was restricted during refinement but its dual no "
          << "longer meets the surface (seed " << options_.seed << ")";
      throw InternalError(msg.str());
    }
    for (std::uint32_t id : facets[k].v) out_index[id] = 0;
  }
  snap.max_sq_radius = max_sq_radius.load();
  snap.max_center_distance = max_center_distance.load();
  TriangleMesh& mesh = snap.mesh;
  for (std::uint32_t id = 0; id < by_id_.size(); ++id) {
    if (out_index[id] == UINT32_MAX) {
      ++snap.lone;
      continue;
    }
    out_index[id] = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(to_vec(by_id_[id]->point()));
  }
  for (ExtractedFacet& e : facets)
    for (std::uint32_t& v : e.v) v = out_index[v];
  orient_components(mesh.vertices, facets);
  // Canonical order: each triangle starts at its smallest index (orientation kept), then
  // triangles sorted.
  for (ExtractedFacet& e : facets)
    while (e.v[0] > e.v[1] || e.v[0] > e.v[2]) e.v = {e.v[1], e.v[2], e.v[0]};
  sort_by_triangle(facets, mesh.vertices.size());
  mesh.triangles.reserve(facets.size());
  for (const ExtractedFacet& e : facets) mesh.triangles.push_back(e.v);
  snap.facets = std::move(facets);
  return snap;
}

Result Refiner::extract() {
  const auto t0 = std::chrono::steady_clock::now();
  Result result;
  result.status = status_;
  result.reason = reason_;
  result.criteria = criteria_;
  Snapshot snap = final_snapshot_ && final_snapshot_insertions_ == stats_.insertions
                      ? std::move(*final_snapshot_)
                      : snapshot();
  result.mesh = std::move(snap.mesh);
  stats_.lone_points = snap.lone;
  const double max_sq_radius = snap.max_sq_radius;
  const double max_center_distance = snap.max_center_distance;

  result.quality.max_ball_radius = std::sqrt(max_sq_radius);
  result.quality.max_center_distance = max_center_distance;
  result.stats = stats_;
  result.timings = timings_;
  result.timings.extraction_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (result.status == Status::Converged && (failed_insertions_ > 0 || snap.lone > 0)) {
    std::ostringstream msg;
    msg << "every criterion holds";
    if (failed_insertions_ > 0)
      msg << "; " << failed_insertions_ << " insertions found their point already in the sample";
    // Where S has detail far finer than the sample that no criterion saw (a spike, a
    // crumpled patch of a scan), a sample point can end with its region of S bounded by
    // Voronoi facets alone: in no restricted facet, so not an output vertex. The output is
    // then the restricted Delaunay triangulation of a sample that includes those points,
    // and may differ from that of its own vertices next to them (verify's `complete`).
    if (snap.lone > 0)
      msg << "; " << snap.lone
          << " sample points are in no restricted facet (detail of the surface finer than "
             "the sample) and are not output vertices";
    result.reason = msg.str();
  }
  return result;
}

std::vector<detail::FacetDual> Refiner::probe(const std::vector<Vec3>& points) {
  for (const Vec3& p : points) {
    name_next(dt_.insert(to_point(p)));
  }
  if (dt_.dimension() < 3) throw InvalidInputError("probe: the points span no volume");
  std::vector<detail::FacetDual> out;
  for (auto it = dt_.finite_facets_begin(); it != dt_.finite_facets_end(); ++it) {
    const Cell_handle c = it->first;
    const int i = it->second;
    const Cell_handle n = c->neighbor(i);
    const FacetFrame f = frame(c, i);
    detail::FacetDual d;
    d.vertices = f.ids;
    d.ray = dt_.is_infinite(c) || dt_.is_infinite(n);
    if (d.ray) {
      const Cell_handle fin = dt_.is_infinite(c) ? n : c;
      d.cell_circumcenters[0] = circumcenter(fin);
      d.finite_opposite = to_vec(fin->vertex(dt_.is_infinite(c) ? n->index(c) : i)->point());
    } else {
      d.cell_circumcenters = {circumcenter(c), circumcenter(n)};
    }
    d.has_dual = dual_segment(c, i, f, d.dual);
    const DualResult r = examine(c, i, f);
    d.restricted = r.restricted;
    d.center = r.center;
    d.radius = r.restricted ? std::sqrt(r.sq_radius) : 0.0;
    out.push_back(d);
  }
  return out;
}

detail::InsertionProbe Refiner::probe_insertions(const std::vector<Vec3>& points) {
  std::size_t k = 0;
  for (; k < points.size() && dt_.dimension() < 3; ++k) name_next(dt_.insert(to_point(points[k])));
  for (; k < points.size(); ++k)
    if (!insert(points[k], Cell_handle(), Reason::Size))
      throw InvalidInputError("probe_insertions: a point is given twice");
  const auto sorted_cells = [](const auto& dt, const auto& id) {
    std::vector<std::array<std::uint32_t, 4>> cells;
    for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
      std::array<std::uint32_t, 4> t{id(c->vertex(0)), id(c->vertex(1)), id(c->vertex(2)), id(c->vertex(3))};
      std::sort(t.begin(), t.end());
      cells.push_back(t);
    }
    std::sort(cells.begin(), cells.end());
    return cells;
  };
  detail::InsertionProbe out;
  out.valid = dt_.is_valid();
  out.cells = sorted_cells(dt_, [](Vertex_handle v) { return v->info().id; });
  using Reference = CGAL::Delaunay_triangulation_3<
      K, CGAL::Triangulation_data_structure_3<CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>>>;
  Reference reference;
  for (std::uint32_t j = 0; j < points.size(); ++j) reference.insert(to_point(points[j]))->info() = j;
  out.reference = sorted_cells(reference, [](Reference::Vertex_handle v) { return v->info(); });
  return out;
}

std::vector<std::uint32_t> Refiner::probe_nearest_vertices(const std::vector<Vec3>& points,
                                                           const std::vector<Vec3>& queries) {
  for (const Vec3& p : points) name_next(dt_.insert(to_point(p)));
  if (by_id_.size() != points.size())
    throw InvalidInputError("probe_nearest_vertices: a point is given twice");
  Neighbourhoods around(by_id_.size());
  std::vector<std::uint32_t> out;
  std::uint32_t nearest = 0;
  for (const Vec3& q : queries) out.push_back(nearest = nearest_vertex(q, nearest, around));
  return out;
}

detail::KeptBallCheck Refiner::probe_kept_balls() {
  KeptCheck check;
  kept_check_ = &check;
  run();
  kept_check_ = nullptr;
  return check.tally;
}

// f(refiner) for a refiner as the test probes use it: ε the box's diagonal, default options.
template <class F>
auto with_probe_refiner(const SurfaceOracle& oracle, std::size_t points, F&& f) {
  Criteria criteria;
  criteria.facet_size = oracle.bounding_box().diagonal();
  const Options options;
  Refiner refiner(oracle, criteria, options, points, oracle.protected_creases());
  return f(refiner);
}

}  // namespace

detail::InsertionProbe detail::probe_insertions(const std::vector<Vec3>& points,
                                                const SurfaceOracle& oracle) {
  return with_probe_refiner(oracle, points.size(),
                            [&](Refiner& refiner) { return refiner.probe_insertions(points); });
}

std::vector<std::uint32_t> detail::probe_nearest_vertices(const std::vector<Vec3>& points,
                                                         const std::vector<Vec3>& queries,
                                                         const SurfaceOracle& oracle) {
  return with_probe_refiner(oracle, points.size(), [&](Refiner& refiner) {
    return refiner.probe_nearest_vertices(points, queries);
  });
}

detail::KeptBallCheck detail::probe_kept_balls(const SurfaceOracle& oracle,
                                               const Criteria& criteria, int threads) {
  Options options;
  options.threads = threads;
  const std::size_t budget =
      default_vertex_budget(estimate_vertex_count(oracle.area(), criteria.facet_size));
  Refiner refiner(oracle, criteria, options, budget, oracle.protected_creases());
  return refiner.probe_kept_balls();
}

std::vector<detail::FacetDual> detail::probe_facet_duals(const std::vector<Vec3>& points,
                                                         const SurfaceOracle& oracle) {
  return with_probe_refiner(oracle, points.size(),
                            [&](Refiner& refiner) { return refiner.probe(points); });
}

Result mesh_surface(const SurfaceOracle& oracle, const Criteria& criteria,
                    const Options& options) {
  validate_criteria(criteria, options.force);
  const Box3 box = oracle.bounding_box();
  if (box.empty() || !(box.diagonal() > 0.0))
    throw InvalidInputError("the surface has an empty or degenerate bounding box");
  const double area = oracle.area();
  const std::size_t estimate = estimate_vertex_count(area, criteria.facet_size);
  std::size_t budget = options.max_vertices.value_or(default_vertex_budget(estimate));
  std::vector<std::vector<Vec3>> creases = oracle.protected_creases();
  if (!options.max_vertices && !creases.empty())
    budget = std::min(std::max(budget, kMinProtectedBudget), kMaxDefaultVertices);
  if (estimate > budget) {
    std::ostringstream msg;
    msg << "a facet size of " << criteria.facet_size << " needs at least about " << estimate
        << " vertices (surface area " << area << " / (2.6 × size²)), more than the budget of "
        << budget << "; raise the size or --max-vertices";
    throw CriteriaError(msg.str());
  }

  Refiner refiner(oracle, criteria, options, budget, std::move(creases));
  refiner.run();
  Result result = refiner.extract();
  result.stats.estimated_vertices = estimate;

  const auto t0 = std::chrono::steady_clock::now();
  Quality& q = result.quality;
  const AngleRange angles = angle_range(result.mesh);
  q.min_angle_deg = angles.min_deg;
  q.max_angle_deg = angles.max_deg;
  const MeshTopology topo = analyze_topology(result.mesh);
  q.closed = !result.mesh.triangles.empty() && topo.closed();
  q.manifold = topo.manifold();
  q.oriented = topo.oriented();
  q.components = topo.components.size();
  q.component_genus = topo.sorted_genera();
  q.components_facing_in = static_cast<std::size_t>(
      std::count_if(topo.components.begin(), topo.components.end(),
                    [](const ComponentTopology& c) { return c.signed_volume < 0.0; }));
  if (const std::optional<SurfaceTopology> input = oracle.topology()) {
    q.input_component_genus = input->component_genus;
    std::sort(q.input_component_genus.begin(), q.input_component_genus.end());
    if (input->component_orientation.size() == input->component_genus.size())
      q.input_components_facing_in = static_cast<std::size_t>(
          std::count(input->component_orientation.begin(), input->component_orientation.end(), -1));
    q.topology_matches_input = q.closed && q.manifold && input->matched_by(topo);
  }
  q.max_vertex_distance = max_vertex_distance(result.mesh, oracle, options.threads);
  if (result.status == Status::Converged && !(q.closed && q.manifold && q.oriented)) {
    result.status = Status::NotManifold;
    std::ostringstream msg;
    msg << "size and angle criteria hold, but " << result.stats.manifold_repairs_abandoned
        << " manifold repairs were abandoned (their balls below size/2^20, or below size/64 once the allowance for such small repairs was spent) (sharp creases, where faces "
           "meet at less than 90 degrees, make them repeat at every scale): the output has "
        << topo.border_edges << " border and " << topo.non_manifold_edges
        << " non-manifold edges, " << topo.non_manifold_vertices
        << " non-manifold vertices; "
        << (result.stats.crease_vertices > 0
                ? "the narrow grooves are protected, and repairs still failed next to them "
                  "(where sheets barely overlap, a groove is nearly tangential)"
                : "an input's own sharp creases are not protected");
    result.reason = msg.str();
  }
  result.timings.measurement_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace rdmesh
