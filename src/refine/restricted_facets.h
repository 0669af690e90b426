#pragma once
// Restricted facets: what the dual of each facet of the triangulation meets, and where the
// answer is kept. A facet's dual is the Voronoi edge between its two cells' circumcentres
// (a ray when one is infinite), clipped to a box around S; the facet is restricted when the
// dual meets S (an odd number of times where creases are protected), and the meeting point
// farthest from the facet is the centre of its surface Delaunay ball.
//
// Owns: the clip box, the voxel grid test (SurfaceGrid), the oracle queries, the kept-ball
// decision (a facet decided from its last crossing without a query) and the facet store
// (each cell's ball_sq_radius and crossing_bits per facet). May not touch: the queue, the
// statistics, insertion. Every method but store() and prepare_dual() reads only, and is
// safe on several threads.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <vector>

#include "rdmesh/oracle.h"
#include "refine/criteria_rules.h"
#include "refine/triangulation.h"
#include "refine_probe.h"
#include "surface_grid.h"

namespace rdmesh::refine {

// Range of s for which origin + s·dir lies in the box (Liang–Barsky on a line).
inline bool clip_line(const Vec3& origin, const Vec3& dir, const Box3& box, double& lo, double& hi) {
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

// What the driver needs of an examined facet (small: a large batch holds one per facet).
struct Examined {
  std::array<Vertex_handle, 3> v;  // in id order
  std::array<std::uint32_t, 3> ids;
  double sq_radius = -1.0;  // the surface Delaunay ball's; < 0 when not restricted
  Badness badness;
  bool queried = false;
  bool skipped = false;
  std::uint8_t crossing = 0;  // kCrossedOnce, kPositiveSide (see RestrictedFacets::store)
  bool spared = false;        // decided by kept_ball, on a dual that meets the clip box
};

// The probe of kept_ball's decisions (detail::probe_kept_balls): each one checked by the
// oracle, tallied under a lock.
struct KeptCheck {
  std::mutex mutex;
  detail::KeptBallCheck tally;
};

class RestrictedFacets {
 public:
  static constexpr double kUnexamined = -2.0;  // in ball_sq_radius: not asked yet
  // In ball_sq_radius: the dual meets S an even number of times (with parity()), so the facet
  // is not restricted, though a shorter dual may be.
  static constexpr double kEvenCrossings = -3.0;
  static constexpr std::uint8_t kCrossedOnce = 1;   // the dual met S once (well-conditioned)
  static constexpr std::uint8_t kPositiveSide = 2;  // at a point on the axis's positive side
  static constexpr double kTinyEdge = 1e-5;

  // `parity`: a facet is restricted when its dual meets S an odd number of times (where
  // creases are protected, SurfaceOracle::protected_creases).
  RestrictedFacets(Triangulation& tri, const SurfaceOracle& oracle, const FacetRules& rules,
                   bool parity)
      : tri_(tri), oracle_(oracle), rules_(rules), parity_(parity) {
    const Box3 box = oracle.bounding_box();
    // S lies in its box; the margin keeps crossings on the box faces inside the clip.
    clip_box_ = box.inflated(0.01 * box.diagonal());
    clip_core_ = clip_box_.inflated(-1e-6 * box.diagonal());
    sq_tiny_edge_ = kTinyEdge * kTinyEdge * box.diagonal() * box.diagonal();
  }

  void set_grid(const SurfaceGrid* grid) { grid_ = grid; }
  const SurfaceGrid* grid() const { return grid_; }
  void set_kept_check(KeptCheck* check) { kept_check_ = check; }
  KeptCheck* kept_check() const { return kept_check_; }
  bool parity() const { return parity_; }
  const Box3& clip_box() const { return clip_box_; }

  // --- geometry of facets and duals -----------------------------------------------------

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
    const bool c_inf = tri_.is_infinite(c);
    const bool n_inf = tri_.is_infinite(n);
    if (!f.well_conditioned) {
      // No reliable axis: fall back on the raw segment between the circumcentres.
      if (c_inf || n_inf) return false;
      Vec3 a = Triangulation::cached_circumcenter(c), b = Triangulation::cached_circumcenter(n);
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
    const bool c_inf = tri_.is_infinite(c);
    const bool n_inf = tri_.is_infinite(n);
    if (!c_inf && !n_inf) {
      const double s1 = dot(Triangulation::cached_circumcenter(c) - f.circumcenter, f.axis);
      const double s2 = dot(Triangulation::cached_circumcenter(n) - f.circumcenter, f.axis);
      lo = std::min(s1, s2);
      hi = std::max(s1, s2);
      return;
    }
    const Cell_handle fin = c_inf ? n : c;
    const int j = c_inf ? n->index(c) : i;
    const double s0 = dot(Triangulation::cached_circumcenter(fin) - f.circumcenter, f.axis);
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
    return (tri_.is_infinite(c) || c->circumcenter_valid) && (tri_.is_infinite(n) || n->circumcenter_valid);
  }

  void prepare_dual(Cell_handle c, int i) {
    if (!tri_.is_infinite(c)) tri_.circumcenter(c);
    const Cell_handle n = c->neighbor(i);
    if (!tri_.is_infinite(n)) tri_.circumcenter(n);
  }

  // --- what the dual meets ---------------------------------------------------------------

  // The dual of (c, i) against S, once prepare_dual(c, i) has run; `hits` is scratch. Safe
  // on several threads.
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
    if (parity_ && hits.size() % 2 == 0) {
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

  static Examined examined(const FacetFrame& f, const DualResult& d, const Badness& b) {
    std::uint8_t crossing = 0;
    if (d.restricted && d.hits == 1 && f.well_conditioned)
      crossing = static_cast<std::uint8_t>(
          kCrossedOnce | (dot(d.center - f.circumcenter, f.axis) > 0.0 ? kPositiveSide : 0));
    return {f.v,       f.ids,     d.restricted ? d.sq_radius : (d.even ? kEvenCrossings : -1.0),
            b,         d.queried, d.skipped,
            crossing};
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
    return examined(f, d, rules_.badness(d, f));
  }

  // --- the store -------------------------------------------------------------------------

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

  // Calls f(c, i) for each restricted facet once: from the cell below the other in memory
  // (as finite_facets() lists them; infinite facets are never restricted, so the stored
  // ball radii alone select them), in the cells' order in memory.
  template <class F>
  void for_each(F&& f) const {
    const Delaunay& dt = tri_.dt();
    for (auto c = dt.tds().cells().begin(); c != dt.tds().cells().end(); ++c)
      for (int i = 0; i < 4; ++i)
        if (c->ball_sq_radius[i] >= 0.0 && Cell_handle(c->neighbor(i)) > Cell_handle(c)) f(c, i);
  }
  // About as many restricted facets as that, on a closed surface (F = 2V + 4(g − 1)): what
  // the lists of them reserve (growing them copied and faulted in tens of MB at 200k vertices).
  std::size_t estimate(std::size_t vertices) const { return 2 * vertices + 64; }

  // Calls f(c, i, iv) once for each restricted facet (c, i) through v (iv = c->index(v));
  // `cells` is scratch. Concurrent: safe while other threads do the same (slower than
  // CGAL's walk, which marks the cells it visits).
  template <class F>
  void for_each_around(Vertex_handle v, std::vector<Cell_handle>& cells, bool concurrent,
                       F&& f) const {
    if (concurrent) {
      tri_.incident_cells(v, cells);
    } else {
      cells.clear();
      tri_.dt().incident_cells(v, std::back_inserter(cells));
    }
    for (Cell_handle c : cells) {
      const int iv = c->index(v);
      for (int i = 0; i < 4; ++i) {
        if (i == iv || c->ball_sq_radius[i] < 0.0) continue;
        if (!tri_.owns_facet(c, i)) continue;  // each facet once (both cells are incident)
        f(c, i, iv);
      }
    }
  }

 private:
  static void set_crossing_bits(Cell_handle c, int i, std::uint8_t crossing) {
    std::atomic_ref<std::uint8_t> bits(c->crossing_bits);
    const auto mask = static_cast<std::uint8_t>((1u << i) | (1u << (4 + i)));
    const auto value = static_cast<std::uint8_t>(((crossing & kPositiveSide) ? 1u << i : 0u) |
                                                 ((crossing & kCrossedOnce) ? 1u << (4 + i) : 0u));
    if ((bits.load(std::memory_order_relaxed) & mask) == value) return;
    bits.fetch_and(static_cast<std::uint8_t>(~mask), std::memory_order_relaxed);
    bits.fetch_or(value, std::memory_order_relaxed);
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
    if (tri_.is_infinite(c) || tri_.is_infinite(n)) return DualMiss::Unknown;
    const double pad =
        static_cast<double>(c->circumcenter_error) + static_cast<double>(n->circumcenter_error);
    if (!(pad < kInfinity)) return DualMiss::Unknown;
    const Vec3 a = Triangulation::cached_circumcenter(c), b = Triangulation::cached_circumcenter(n);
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
    if (parity_ || !f.well_conditioned || f.sq_shortest_edge < sq_tiny_edge_) return false;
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
    // new end, the circumcentre of c (a bound, Triangulation::circumcenter).
    const double scale = std::max({std::abs(f.circumcenter.x), std::abs(f.circumcenter.y),
                                   std::abs(f.circumcenter.z), std::sqrt(before)});
    double margin = std::sqrt(1e-12 * before + 1e-13 * scale * std::sqrt(before));
    if (!tri_.is_infinite(c)) margin += static_cast<double>(c->circumcenter_error);
    if (!(margin < kInfinity)) return false;
    DualResult d;  // not restricted
    if (s > lo + margin && s < hi - margin) {
      d.restricted = true;
      d.hits = 1;
      d.sq_radius = before;
      d.center = f.circumcenter + s * f.axis;
      // The distance rule and the Hausdorff rule's first pass bound the same distance.
      for (const double sq_distance : {rules_.distance().sq_bound(), rules_.hausdorff().sq_bound()}) {
        if (!(sq_distance > 0.0)) continue;
        const double sq_d = squared_distance(d.center, f.circumcenter);
        const double sq_margin = 2.0 * (offset + margin) * margin + 1e-12 * sq_distance;
        if (std::abs(sq_d - sq_distance) <= sq_margin) return false;
      }
    } else if (!(s < lo - margin || s > hi + margin)) {
      return false;
    }
    out = examined(f, d, rules_.badness(d, f));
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
    const Badness b = rules_.badness(d, f);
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

  Triangulation& tri_;
  const SurfaceOracle& oracle_;
  const FacetRules& rules_;
  const bool parity_;
  // Voxels of S's triangles, when the oracle has them (SurfaceOracle::triangle_mesh): most
  // duals that miss S are shown to by it without a query. A part of a split reads its
  // parent's.
  const SurfaceGrid* grid_ = nullptr;
  KeptCheck* kept_check_ = nullptr;  // set by probe_kept_balls only
  Box3 clip_box_;
  Box3 clip_core_;  // clip_box_ shrunk by a millionth of the diagonal (dual_segment)
  double sq_tiny_edge_ = 0.0;
};

}  // namespace rdmesh::refine
