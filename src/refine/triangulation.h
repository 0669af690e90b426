#pragma once
// The Delaunay kernel of the refinement: the triangulation (CGAL's data structure with the
// refiner's own cells and vertices), the names of its vertices, the cells' circumcentres,
// the conflict search and the construction of an insertion's new cells (its star).
//
// Owns: the triangulation (in a part of a split, a reference to its parent's), the
// vertices' insertion-order names, the conflict search's and the star's scratch.
// May not touch: anything about S, restricted facets, criteria or the queue. It answers
// "which cells does p conflict with" and "replace them by the star of p"; what a cell's
// facets mean is the restricted facets' business (restricted_facets.h), which reads and
// writes the per-facet fields of the cells defined here.
//
// This header and the ones that include it are the only ones that see CGAL's
// triangulation; they are included by the refiner's translation units only.

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <tbb/scalable_allocator.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "circumcenter.h"
#include "page_arena.h"
#include "rdmesh/errors.h"
#include "rdmesh/geometry.h"

namespace rdmesh::refine {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct VertexInfo {
  std::uint32_t id = 0;  // insertion order: the deterministic name of a vertex
  bool dirty = false;    // waiting for a manifold check
  std::uint8_t region = 0;  // the side of the split its point lies on (see split.h)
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
  // kMixed (see split.h); meaningless outside a split.
  std::uint8_t region;
  bool circumcenter_valid;
  // Per facet i, set with its ball (RestrictedFacets::store): bit 4 + i, the dual met S once
  // (and the facet is well-conditioned), at a point on the positive side of the facet's axis
  // (FacetFrame::axis) when bit i is set (see RestrictedFacets::kept_ball). Changed by
  // atomic read-modify-writes: during a split both parts may write other facets of a mixed
  // cell.
  std::uint8_t crossing_bits;
  // A bound on the distance from circumcenter_cache to the exact circumcentre (a posteriori,
  // see Triangulation::circumcenter, rounded up to a float: it fits beside the flag); it lets
  // the conflict test decide most cells without the exact predicate.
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

}  // namespace rdmesh::refine

// The triangulation data structure takes its cells and vertices from tbb::scalable_allocator
// (Parallel_tag); for the refiner's own cell and vertex types that allocator is the page
// arena's (page_arena.h: huge pages, a fault per 2 MiB). TBB's other uses are unchanged.
template <class GT, class Cb>
class tbb::detail::d1::scalable_allocator<rdmesh::refine::RefinementCell<GT, Cb>>
    : public rdmesh::PageArenaAllocator<rdmesh::refine::RefinementCell<GT, Cb>> {
 public:
  scalable_allocator() noexcept = default;
  template <class U>
  scalable_allocator(const scalable_allocator<U>&) noexcept {}
};
template <class GT, class Vb0>
class tbb::detail::d1::scalable_allocator<rdmesh::refine::RefinementVertex<GT, Vb0>>
    : public rdmesh::PageArenaAllocator<rdmesh::refine::RefinementVertex<GT, Vb0>> {
 public:
  scalable_allocator() noexcept = default;
  template <class U>
  scalable_allocator(const scalable_allocator<U>&) noexcept {}
};

namespace rdmesh::refine {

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

inline Vec3 to_vec(const Point& p) { return {p.x(), p.y(), p.z()}; }
inline Point to_point(const Vec3& p) { return {p.x, p.y, p.z}; }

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

inline std::string format_point(const Vec3& p) {
  std::ostringstream s;
  s << std::setprecision(17) << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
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

// The triangulation and the insertion of a point into it. A part of a split works on its
// parent's triangulation through a Triangulation of its own (own scratch, no names).
class Triangulation {
 public:
  // `shared`: the parent's triangulation in a part of a split; null for a triangulation of
  // its own.
  explicit Triangulation(Delaunay* shared)
      : own_dt_(shared ? nullptr : std::make_unique<Delaunay>()), dt_(shared ? *shared : *own_dt_) {}

  Delaunay& dt() { return dt_; }
  const Delaunay& dt() const { return dt_; }
  bool is_infinite(Cell_handle c) const { return dt_.is_infinite(c); }
  bool is_infinite(Vertex_handle v) const { return dt_.is_infinite(v); }

  // --- names ----------------------------------------------------------------------------

  // The vertices by name (insertion order); a part of a split names none (see split.h).
  const std::vector<Vertex_handle>& by_id() const { return by_id_; }
  Vertex_handle vertex(std::uint32_t id) const { return by_id_[id]; }
  std::size_t named() const { return by_id_.size(); }
  // Names v by insertion order: the next id, and its place in by_id().
  void name_next(Vertex_handle v) {
    v->info().id = static_cast<std::uint32_t>(by_id_.size());
    by_id_.push_back(v);
  }
  // Names the vertices of a triangulation built by CGAL's range insertion of `count` distinct
  // points, each vertex's id already its point's place in the range (VertexInfo through
  // insert): by_id() then lists them in the range's order, not in CGAL's spatial one.
  // \pre no vertex named yet
  void name_inserted(std::size_t count) {
    if (dt_.number_of_vertices() != count)
      throw InternalError("a range insertion of distinct points lost " +
                          std::to_string(count - dt_.number_of_vertices()) + " of them");
    by_id_.assign(count, Vertex_handle());
    for (auto v = dt_.finite_vertices_begin(); v != dt_.finite_vertices_end(); ++v)
      by_id_[v->info().id] = v;
  }
  std::uint32_t infinite_id() const { return dt_.infinite_vertex()->info().id; }

  // --- cells ----------------------------------------------------------------------------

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

  // Whether the cell a queue entry or a pending cell remembers is still that cell (its slot
  // in use and carrying the generation it had then).
  bool alive(Cell_handle c, std::uint64_t generation) const {
    return dt_.tds().cells().is_used(c) && c->generation == generation;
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

  // --- insertion ------------------------------------------------------------------------

  // The cells whose circumsphere holds p (conflict_zone()) and the boundary facets of their
  // union seen from inside (zone_boundary()): CGAL's search (Triangulation_3::find_conflicts,
  // in the same order: a stack from `start`, neighbours 0..3, flags in tds_data, cleared
  // after), with a conflict test that decides from the cached circumcentre when its error
  // bound allows, and asks CGAL's exact predicate otherwise.
  //
  // kOwnedOnly (a part of a split): the search gives up, clearing its marks and returning
  // false, at the first neighbour of the zone whose region is not `region` (split.h),
  // before reading or writing anything else of it; so it marks only cells of its own part.
  template <bool kOwnedOnly>
  bool find_conflicts(const Point& p, Cell_handle start, int region = -1) {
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
          if (test->region != region) {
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

  // The last find_conflicts' zone and its boundary facets (seen from inside).
  const std::vector<Cell_handle>& conflict_zone() const { return conflict_cells_; }
  const std::vector<std::pair<Cell_handle, int>>& zone_boundary() const { return boundary_; }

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

  // A cell of facet (c, i) whose circumsphere holds p strictly, or none. When p is the centre
  // of a surface Delaunay ball of facet (c, i), no point location is needed: p lies on the
  // facet's dual strictly inside the circumsphere of one of its two cells (along the dual,
  // the spheres through the facet's circle grow away from its plane, and the cell whose
  // circumcentre is beyond p on p's side of the plane contains p in its sphere), and any
  // cell in conflict starts the search of the zone.
  Cell_handle conflict_start(const Point& p, Cell_handle c, int i) const {
    if (dt_.side_of_sphere(c, p) == CGAL::ON_BOUNDED_SIDE) return c;
    if (dt_.side_of_sphere(c->neighbor(i), p) == CGAL::ON_BOUNDED_SIDE) return c->neighbor(i);
    return Cell_handle();
  }

  // Replaces the last find_conflicts' zone by the star of a new vertex at `point` and returns
  // the vertex; hole() then lists the zone's boundary facets from outside, in the order of
  // zone_boundary(), the new cell on each being hole()[k].first->neighbor(hole()[k].second).
  Vertex_handle fill_zone(const Point& point) {
    hole_.clear();
    for (const auto& [z, i] : boundary_) {
      const Cell_handle outside = z->neighbor(i);
      hole_.emplace_back(outside, outside->index(z));
    }
    return insert_in_hole(point, conflict_cells_, boundary_);
  }
  const std::vector<std::pair<Cell_handle, int>>& hole() const { return hole_; }

 private:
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

  std::unique_ptr<Delaunay> own_dt_;  // none in a part of a split
  Delaunay& dt_;
  std::vector<Vertex_handle> by_id_;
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
};

}  // namespace rdmesh::refine
