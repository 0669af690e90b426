// The independent certificate (verify.h). It rebuilds what it needs from the mesh's
// vertices alone — their Delaunay triangulation, with exact predicates — and asks the
// reference surface, never the mesher, where the surface is.
//
// Surface Delaunay balls. A point x lies on the Voronoi edge dual to a triangle t = (a, b, c)
// exactly when x is on the line through t's circumcentre normal to t (equidistant from a, b,
// c) and no vertex is nearer to x than a. So t is a restricted Delaunay facet when some
// point where that line meets the surface has a ball through a, b, c with no vertex inside.
// The first meeting point along the line, or the nearest to the circumcentre, need not be
// one: every meeting point is tried, smallest ball first.

#include "rdmesh/verify.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <tuple>
#include <unordered_set>

#include "rdmesh/certify.h"
#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/mesh_oracles.h"
#include "feature_curves.h"
#include "verify_parts.h"

namespace rdmesh {
namespace verify_parts {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
using Point = K::Point_3;

// Tolerances of the empty-ball test: a vertex inside the ball by less than this fraction of
// r², or by less than kCoordinateUlps units in the last place of the largest coordinate, is
// taken to lie on its sphere (the coordinates and the ball centre are rounded; the mesher
// decided on exact predicates). The second matters for the smallest balls only: at a spike
// the manifold repair can leave balls of 1e-7 of the diagonal, where one rounding of a
// coordinate is already 1e-9 of r.
constexpr double kBallTolerance = 1e-9;
constexpr double kCoordinateUlps = 64.0;

// The id of a vertex far off a flat patch (far_points_off_plane), no vertex of the mesh.
constexpr std::uint32_t kFarVertex = 0xFFFFFFFEu;

// --- closed_oriented_manifold --------------------------------------------------------

}  // namespace

bool check_combinatorics(const TriangleMesh& m, const SurfaceOracle& surface, CheckVerdict& v,
                         const EdgeAllowance* allowed) {
  const auto allows = [](const auto& rule, auto... ids) { return rule && rule(ids...); };
  Tally tally{v};
  const std::size_t n = m.vertices.size();
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (std::uint32_t i : m.triangles[f])
      if (i >= n) {
        tally.fail("facet " + std::to_string(f) + " uses vertex " + std::to_string(i) +
                       ", out of range (" + std::to_string(n) + " vertices)",
                   std::nullopt, static_cast<std::int64_t>(f));
        return false;
      }
  for (const Vec3& p : m.vertices)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      tally.fail("a vertex has a non-finite coordinate", std::nullopt);
      return false;
    }
  if (m.triangles.empty()) {
    tally.fail("the mesh has no facet", std::nullopt);
    return true;
  }

  // Degenerate facets: a repeated vertex, or three collinear corners (exact).
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
        CGAL::collinear(Point(a.x, a.y, a.z), Point(b.x, b.y, b.z), Point(c.x, c.y, c.z)))
      tally.fail("facet " + std::to_string(f) + " is degenerate (zero area)", centroid(m, f),
                 static_cast<std::int64_t>(f));
  }
  // Duplicate facets (same three vertices, in any order).
  {
    std::vector<std::pair<Triple, std::uint32_t>> keys;
    for (std::size_t f = 0; f < m.triangles.size(); ++f)
      keys.push_back({sorted(m.triangles[f]), static_cast<std::uint32_t>(f)});
    std::sort(keys.begin(), keys.end());
    for (std::size_t k = 1; k < keys.size(); ++k)
      if (keys[k].first == keys[k - 1].first)
        tally.fail("facets " + std::to_string(keys[k - 1].second) + " and " +
                       std::to_string(keys[k].second) + " have the same vertices",
                   centroid(m, keys[k].second), keys[k].second);
  }
  // Coincident and unused vertices.
  {
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    auto key = [&](std::uint32_t i) {
      return std::tie(m.vertices[i].x, m.vertices[i].y, m.vertices[i].z);
    };
    std::sort(order.begin(), order.end(),
              [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
    for (std::size_t k = 1; k < n; ++k)
      if (key(order[k]) == key(order[k - 1]))
        tally.fail("vertices " + std::to_string(order[k - 1]) + " and " +
                       std::to_string(order[k]) + " coincide",
                   m.vertices[order[k]], -1, order[k]);
    std::vector<char> used(n, 0);
    for (const auto& t : m.triangles)
      for (std::uint32_t i : t) used[i] = 1;
    for (std::size_t i = 0; i < n; ++i)
      if (!used[i])
        tally.fail("vertex " + std::to_string(i) + " is used by no facet", m.vertices[i], -1,
                   static_cast<std::int64_t>(i));
  }
  // Edges: each in exactly two facets, traversed once in each direction.
  struct Half {
    std::uint32_t lo, hi, facet;
    bool forward;  // traversed lo → hi
  };
  std::vector<Half> halves;
  halves.reserve(3 * m.triangles.size());
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = m.triangles[f][k], b = m.triangles[f][(k + 1) % 3];
      if (a == b) continue;
      halves.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(f), a < b});
    }
  std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
    return std::tie(x.lo, x.hi, x.facet) < std::tie(y.lo, y.hi, y.facet);
  });
  bool edges_ok = true;
  for (std::size_t i = 0; i < halves.size();) {
    std::size_t j = i;
    while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi) ++j;
    const Half& h = halves[i];
    const Vec3 mid = (m.vertices[h.lo] + m.vertices[h.hi]) / 2.0;
    const std::string edge = "edge " + std::to_string(h.lo) + "-" + std::to_string(h.hi);
    if (j - i == 1) {
      if (!(allowed && allows(allowed->border, h.lo, h.hi))) {
        tally.fail(edge + " is a border (in facet " + std::to_string(h.facet) + " only)" +
                       (allowed ? ", not along the input's border" : ""),
                   mid, h.facet);
        edges_ok = false;
      }
    } else if (j - i > 2) {
      if (!(allowed && allows(allowed->non_manifold, h.lo, h.hi))) {
        tally.fail(edge + " is in " + std::to_string(j - i) + " facets", mid, h.facet);
        edges_ok = false;
      }
    } else if (halves[i].forward == halves[i + 1].forward) {
      tally.fail(edge + ": facets " + std::to_string(h.facet) + " and " +
                     std::to_string(halves[i + 1].facet) + " are oriented inconsistently",
                 mid, halves[i + 1].facet);
      edges_ok = false;
    }
    i = j;
  }
  // Vertex links: with every edge in two facets, the link of v is a union of cycles; it
  // must be one (on the input's border: one cycle or one path, a fan).
  if (edges_ok) {
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> link(n);
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) link[t[k]].push_back({t[(k + 1) % 3], t[(k + 2) % 3]});
    for (std::size_t v0 = 0; v0 < n; ++v0) {
      auto& l = link[v0];
      if (l.empty()) continue;
      const auto id = static_cast<std::uint32_t>(v0);
      if (allowed && allows(allowed->any_link, id)) continue;
      std::sort(l.begin(), l.end());
      // A fan starts where no link edge ends; a cycle anywhere.
      std::uint32_t start = l[0].first;
      std::size_t starts = 0;
      if (allowed && allows(allowed->fan, id)) {
        std::vector<std::uint32_t> ends;
        for (const auto& e : l) ends.push_back(e.second);
        std::sort(ends.begin(), ends.end());
        for (const auto& e : l)
          if (!std::binary_search(ends.begin(), ends.end(), e.first)) start = e.first, ++starts;
      }
      std::size_t steps = 0;
      std::uint32_t at = start;
      do {
        const auto it = std::lower_bound(l.begin(), l.end(), std::make_pair(at, 0u));
        if (it == l.end() || it->first != at) break;
        at = it->second;
        ++steps;
      } while (at != start && steps <= l.size());
      if (steps != l.size() || starts > 1)
        tally.fail("the facets around vertex " + std::to_string(v0) +
                       " form several fans (a pinched vertex)",
                   m.vertices[v0], -1, static_cast<std::int64_t>(v0));
    }
  }
  // Orientation of each component: its facets face the way the surface's normals do
  // (outward, as the input is oriented), by area-weighted majority.
  if (v.passed) {
    const std::vector<std::uint32_t> comp = component_ids(m);
    std::vector<double> vote;
    std::vector<std::size_t> first;
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const std::uint32_t c = comp[f];
      if (c >= vote.size()) vote.resize(c + 1, 0.0), first.resize(c + 1, f);
      const auto& t = m.triangles[f];
      const Vec3 n = cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]);
      vote[c] += dot(n, surface.closest_point(centroid(m, f)).normal);
    }
    for (std::size_t c = 0; c < vote.size(); ++c)
      if (!(vote[c] > 0))
        tally.fail("component " + std::to_string(c) +
                       " is oriented against the surface (its facets face the other way)",
                   centroid(m, first[c]), static_cast<std::int64_t>(first[c]));
  }
  if (v.passed) {
    std::ostringstream s;
    s << m.vertices.size() << " vertices, " << m.triangles.size() << " facets: "
      << (allowed ? "a manifold but along the input's border and non-manifold curves, "
                    "oriented as the surface, every vertex a disk (a half-disk on the border)"
                  : "closed, oriented as the surface, every vertex a disk");
    v.detail = s.str();
  }
  return true;
}

namespace {

// --- facet geometry ------------------------------------------------------------------

struct AxisLine {
  Vec3 center;  // circumcentre of the triangle
  Vec3 normal;  // unit normal, orientation of (a, b, c)
  double sq_circumradius = 0.0;
  bool ok = false;
};

AxisLine axis_of(const Vec3& a, const Vec3& b, const Vec3& c) {
  AxisLine l;
  const Vec3 u = b - a, v = c - a, n = cross(u, v);
  const double n2 = squared_norm(n);
  if (!(n2 > 0)) return l;
  l.center = a + cross(squared_norm(u) * v - squared_norm(v) * u, n) / (2 * n2);
  l.normal = n / std::sqrt(n2);
  l.sq_circumradius = squared_distance(l.center, a);
  l.ok = std::isfinite(l.center.x) && std::isfinite(l.center.y) && std::isfinite(l.center.z);
  return l;
}

class BallChecker {
 public:
  // The triangulation of `vertices` of m (all of them when null), and with `far_if_flat`, of
  // far_points_off_plane when they are coplanar (as the mesher does for a flat patch).
  BallChecker(const TriangleMesh& m, const SurfaceOracle& surface,
              const std::vector<std::uint32_t>* vertices = nullptr, bool far_if_flat = false)
      : m_(m), surface_(surface) {
    const Box3 box = surface.bounding_box();
    clip_ = box.inflated(0.01 * box.diagonal());
    const double magnitude =
        std::max({std::abs(clip_.min.x), std::abs(clip_.min.y), std::abs(clip_.min.z),
                  std::abs(clip_.max.x), std::abs(clip_.max.y), std::abs(clip_.max.z)});
    slack_ = kCoordinateUlps * std::numeric_limits<double>::epsilon() * magnitude;
    std::vector<std::pair<Point, std::uint32_t>> points;
    const auto add = [&](std::uint32_t i) {
      points.push_back({Point(m.vertices[i].x, m.vertices[i].y, m.vertices[i].z), i});
    };
    if (vertices) {
      points.reserve(vertices->size());
      for (const std::uint32_t i : *vertices) add(i);
    } else {
      points.reserve(m.vertices.size());
      for (std::uint32_t i = 0; i < m.vertices.size(); ++i) add(i);
    }
    expected_ = points.size();
    dt_.insert(points.begin(), points.end());
    if (far_if_flat && dt_.dimension() == 2) {
      std::vector<Vec3> flat;
      for (const auto& [q, i] : points) flat.push_back(m.vertices[i]);
      for (const Vec3& far : far_points_off_plane(flat, box)) {
        dt_.insert(Point(far.x, far.y, far.z))->info() = kFarVertex;
        ++expected_;
      }
    }
  }

  const Delaunay& triangulation() const { return dt_; }
  // The vertices inserted (the triangulation has fewer when some coincide).
  std::size_t expected_vertices() const { return expected_; }

  // Radius of the smallest empty ball centred on S along the axis of (a, b, c), if any.
  // `reach`: consider only centres within this distance of the circumcentre (infinity: the
  // whole line across the box).
  // With a size field (set_field), the ball of smallest radius / ε(centre) instead.
  void set_field(const SizeField* field) { field_ = field; }
  std::optional<double> smallest_empty_ball(const Triple& t, double reach) {
    const Vec3 &a = m_.vertices[t[0]], &b = m_.vertices[t[1]], &c = m_.vertices[t[2]];
    const AxisLine l = axis_of(a, b, c);
    if (!l.ok) return std::nullopt;
    const double span = std::min(reach, distance(l.center, clip_.center()) + clip_.diagonal());
    if (const auto r = empty_ball_along(l.center, l.normal, span, a, b, c)) return r;
    // The axis is computed in floating point. Where the exact axis meets S within rounding
    // of an edge between two faces (a ball centred on a crease, as at the edges of a box,
    // where the sample is symmetric), the rounded line can pass just outside the face the
    // exact one meets, and meet only the other face where no ball is empty. So lines moved
    // across the axis by the tolerance of the empty-ball test are tried too.
    for (const Vec3& d : across(l.normal))
      if (const auto r = empty_ball_along(l.center + slack_ * d, l.normal, span, a, b, c)) return r;
    return std::nullopt;
  }

  // For a facet of the triangulation: the centre of an empty ball on S by a clear margin
  // (the facet is restricted), if its dual Voronoi edge meets S.
  // With `odd_only` (the boundary of a solid), only a dual edge that meets S an odd number
  // of times counts: one between a Voronoi vertex inside the solid and one outside.
  std::optional<std::pair<Vec3, double>> restricted_dual_hit(Delaunay::Cell_handle cell, int i,
                                                             bool odd_only) {
    std::array<Vec3, 3> p;
    for (int k = 0; k < 3; ++k) {
      const Point& q = cell->vertex((i + 1 + k) & 3)->point();
      p[k] = {q.x(), q.y(), q.z()};
    }
    const AxisLine l = axis_of(p[0], p[1], p[2]);
    if (!l.ok) return std::nullopt;
    // Along x = centre + s·normal, vertex q is no nearer than p0 while
    // α + β s ≥ 0, α = |centre − q|² − |centre − p0|², β = 2 normal·(p0 − q).
    double lo = -kInf, hi = kInf;
    std::array<std::pair<double, double>, 2> constraints;
    int nc = 0;
    const Delaunay::Cell_handle other = cell->neighbor(i);
    for (const auto& [cc, opposite] :
         {std::make_pair(cell, cell->vertex(i)),
          std::make_pair(other, other->vertex(other->index(cell)))}) {
      if (dt_.is_infinite(opposite)) continue;
      (void)cc;
      const Vec3 q{opposite->point().x(), opposite->point().y(), opposite->point().z()};
      const double alpha = squared_distance(l.center, q) - l.sq_circumradius;
      const double beta = 2 * dot(l.normal, p[0] - q);
      constraints[nc++] = {alpha, beta};
      if (beta > 0)
        lo = std::max(lo, -alpha / beta);
      else if (beta < 0)
        hi = std::min(hi, -alpha / beta);
      else if (alpha < 0)
        return std::nullopt;
    }
    if (!(lo < hi)) return std::nullopt;
    const double span = distance(l.center, clip_.center()) + clip_.diagonal();
    const double s0 = std::max(lo, -span), s1 = std::min(hi, span);
    if (!(s0 < s1)) return std::nullopt;
    // The first meeting point with an empty ball by a clear margin, along the dual edge
    // moved across itself by `offset`.
    const auto clear_hit = [&](const Vec3& offset) -> std::optional<std::pair<Vec3, double>> {
      const Segment3 seg{l.center + offset + s0 * l.normal, l.center + offset + s1 * l.normal};
      double t0, t1;
      if (!clip_segment(seg, clip_, t0, t1)) return std::nullopt;
      surface_.all_hits({seg.point(t0), seg.point(t1)}, hits_);
      if (odd_only && hits_.size() % 2 == 0) return std::nullopt;
      for (const SurfaceHit& h : hits_) {
        const double s = dot(h.point - l.center, l.normal);
        const double r2 = l.sq_circumradius + s * s;
        bool clear = true;
        for (int k = 0; k < nc; ++k)
          if (constraints[k].first + constraints[k].second * s <= 1e-6 * r2) clear = false;
        if (clear) return std::make_pair(h.point, std::sqrt(r2));
      }
      return std::nullopt;
    };
    const auto hit = clear_hit({});
    if (!hit) return std::nullopt;
    // A dual edge that only touches S, within rounding (lying in the plane of a face, or
    // meeting S on an edge between two faces and going on along one: at the edges of a box,
    // where the sample is symmetric), meets it or not as its rounded ends fall: the mesh may
    // leave such a facet out. It is demanded only when the edge moved across itself by the
    // tolerance of the empty-ball test, every way, still meets S with a clear empty ball.
    for (const Vec3& d : across(l.normal))
      if (!clear_hit(slack_ * d)) return std::nullopt;
    return hit;
  }

 private:
  // Four unit directions across a line of direction `normal` (unit), two by two opposite.
  static std::array<Vec3, 4> across(const Vec3& normal) {
    const Vec3 helper = std::abs(normal.x) < 0.5 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 u = normalized(cross(normal, helper)), v = cross(normal, u);
    return {u, -1.0 * u, v, -1.0 * v};
  }

  // The smallest ball through a, b and c centred where the line centre + s·normal
  // (|s| ≤ span) meets S and holding no vertex (within the tolerances), if any.
  std::optional<double> empty_ball_along(const Vec3& center, const Vec3& normal, double span,
                                         const Vec3& a, const Vec3& b, const Vec3& c) {
    const Segment3 line{center - span * normal, center + span * normal};
    double t0, t1;
    if (!clip_segment(line, clip_, t0, t1)) return std::nullopt;
    surface_.all_hits({line.point(t0), line.point(t1)}, hits_);
    radii_.clear();
    for (const SurfaceHit& h : hits_)
      radii_.push_back({std::max({squared_distance(h.point, a), squared_distance(h.point, b),
                                  squared_distance(h.point, c)}),
                        h.point});
    if (field_) {
      // Smallest radius over ε(centre) first: the ball the size bound is best met by.
      keyed_.clear();
      for (const auto& [r2, p] : radii_) {
        const double e = field_->at(p);
        keyed_.push_back({r2 / (e * e), r2, p, e});
      }
      std::sort(keyed_.begin(), keyed_.end(),
                [](const Keyed& x, const Keyed& y) { return x.key < y.key; });
      for (const Keyed& k : keyed_)
        if (is_empty(k.p, k.r2)) {
          last_size_ = k.size;
          return std::sqrt(k.r2);
        }
      return std::nullopt;
    }
    std::sort(radii_.begin(), radii_.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& [r2, p] : radii_) {
      const Point q(p.x, p.y, p.z);
      const auto v = dt_.nearest_vertex(q, hint_);
      hint_ = v->cell();
      const Vec3 w{v->point().x(), v->point().y(), v->point().z()};
      const double r = std::sqrt(r2);
      if (squared_distance(w, p) >= r2 * (1 - kBallTolerance) - 2 * r * slack_) return r;
    }
    return std::nullopt;
  }

  static constexpr double kInf = std::numeric_limits<double>::infinity();
  const TriangleMesh& m_;
  std::size_t expected_ = 0;
  const SurfaceOracle& surface_;
  Box3 clip_;
  double slack_ = 0.0;  // absolute tolerance of the empty-ball test (kCoordinateUlps)
  Delaunay dt_;
  Delaunay::Cell_handle hint_;
  std::vector<SurfaceHit> hits_;
  std::vector<std::pair<double, Vec3>> radii_;
  struct Keyed {
    double key, r2;
    Vec3 p;
    double size;
  };
  std::vector<Keyed> keyed_;
  const SizeField* field_ = nullptr;
  double last_size_ = 0.0;

  // Whether the ball of centre p and squared radius r2 holds no vertex (the tolerances of
  // empty_ball_along).
  bool is_empty(const Vec3& p, double r2) {
    const Point q(p.x, p.y, p.z);
    const auto v = dt_.nearest_vertex(q, hint_);
    hint_ = v->cell();
    const Vec3 w{v->point().x(), v->point().y(), v->point().z()};
    const double r = std::sqrt(r2);
    return squared_distance(w, p) >= r2 * (1 - kBallTolerance) - 2 * r * slack_;
  }

 public:
  // ε(centre) of the ball smallest_empty_ball last returned (with a size field).
  double last_size() const { return last_size_; }

 private:
};

}  // namespace

CheckVerdict make(const std::string& name) {
  CheckVerdict v;
  v.name = name;
  return v;
}

CheckVerdict skipped(const std::string& name, const std::string& why) {
  CheckVerdict v = make(name);
  v.skipped = true;
  v.detail = why;
  return v;
}


std::string point_text(const Vec3& p) {
  std::ostringstream s;
  s << std::setprecision(9) << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

Vec3 centroid(const TriangleMesh& m, std::size_t f) {
  const auto& t = m.triangles[f];
  return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}


void check_self_intersection(const TriangleMesh& mesh, bool any_facet, const VerifyOptions& options,
                             VerifyReport& report) {
  if (!options.self_intersection) {
    report.checks.push_back(skipped("self_intersection", "not requested"));
    return;
  }
  if (!any_facet) {
    report.checks.push_back(skipped("self_intersection", kNeedsIndices));
    return;
  }
  CheckVerdict v = make("self_intersection");
  if (const auto pair = find_self_intersection(mesh)) {
    v.passed = false;
    v.failures = 1;
    v.facet = pair->first;
    v.where = centroid(mesh, pair->first);
    v.detail = pair->first == pair->second
                   ? "facet " + std::to_string(pair->first) + " is degenerate"
                   : "facets " + std::to_string(pair->first) + " and " +
                         std::to_string(pair->second) + " intersect";
  } else {
    v.detail = "no two facets meet except in shared vertices and edges (exact predicates)";
  }
  report.checks.push_back(v);
}

double check_angles(const TriangleMesh& mesh, bool any_facet, const VerifyOptions& options,
                    const std::string& name, const std::function<bool(std::size_t)>& exempt,
                    std::size_t& exempted, VerifyReport& report) {
  exempted = 0;
  if (!any_facet) {
    report.checks.push_back(skipped(name, kNeedsIndices));
    return 180.0;
  }
  CheckVerdict v = make(name);
  Tally tally{v};
  double lo = 180.0, hi = 0.0, lo_elsewhere = 180.0;
  std::size_t worst = 0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    const auto a = triangle_angles_deg(mesh.vertices[t[0]], mesh.vertices[t[1]],
                                       mesh.vertices[t[2]]);
    const double m = std::min({a[0], a[1], a[2]});
    lo = std::min(lo, m);
    hi = std::max({hi, a[0], a[1], a[2]});
    if (m < options.angle_deg - options.angle_tolerance_deg && exempt && exempt(f)) {
      ++exempted;
      continue;
    }
    if (m < lo_elsewhere) lo_elsewhere = m, worst = f;
    if (m < options.angle_deg - options.angle_tolerance_deg) {
      std::ostringstream s;
      s << "facet " << f << " has an angle of " << std::setprecision(9) << m << " deg < "
        << options.angle_deg;
      tally.fail(s.str(), centroid(mesh, f), static_cast<std::int64_t>(f), -1, -m);
    }
  }
  report.min_angle_deg = lo;
  report.max_angle_deg = hi;
  if (v.passed) {
    std::ostringstream s;
    s << "smallest angle " << std::setprecision(9) << lo_elsewhere << " deg (facet " << worst
      << ") >= " << options.angle_deg;
    if (exempted > 0)
      s << " but for " << exempted
        << " facets at the input's small corners (where its own angle is below it)";
    v.detail = s.str();
    v.facet = static_cast<std::int64_t>(worst);
  }
  report.checks.push_back(v);
  return lo_elsewhere;
}

void check_restricted(const TriangleMesh& mesh, const SurfaceOracle& surface,
                      const RestrictedScope& scope, const VerifyOptions& options,
                      RestrictedTallies& out) {
  BallChecker balls(mesh, surface, scope.vertices, scope.far_points_if_flat);
  balls.set_field(options.size_field.get());
  const double reach = 4 * options.size;
  std::unordered_set<Triple, TripleHash> facets;
  const std::size_t count = scope.facets ? scope.facets->size() : mesh.triangles.size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t f = scope.facets ? (*scope.facets)[k] : k;
    const Triple& t = mesh.triangles[f];
    facets.insert(sorted(t));
    // Balls up to about 4ε first (a short query); the whole line only when none is empty.
    std::optional<double> r = balls.smallest_empty_ball(t, reach);
    if (!r) r = balls.smallest_empty_ball(t, std::numeric_limits<double>::infinity());
    if (!r) {
      out.rd.fail("facet " + std::to_string(f) + scope.label +
                      " has no empty ball centred on the surface: it is not a restricted "
                      "Delaunay facet",
                  centroid(mesh, f), static_cast<std::int64_t>(f));
      continue;
    }
    if (*r > out.max_ball_radius) out.max_ball_radius = *r, out.worst_facet = static_cast<std::int64_t>(f);
    const double eps = options.size_field ? balls.last_size() : options.size;
    if (*r / eps > out.max_size_ratio) out.max_size_ratio = *r / eps;
    if (*r > eps * (1 + 1e-9)) {
      std::ostringstream s;
      s << "facet " << f << scope.label << " has its smallest surface Delaunay ball of radius "
        << std::setprecision(9) << *r << " = " << *r / eps
        << (options.size_field ? " x the size field at its centre (" : " x size");
      if (options.size_field) s << eps << ")";
      out.ball.fail(s.str(), centroid(mesh, f), static_cast<std::int64_t>(f), -1, *r);
    }
  }
  const Delaunay& dt = balls.triangulation();
  if (dt.number_of_vertices() != balls.expected_vertices()) {
    if (out.complete_skipped.empty())
      out.complete_skipped = "coincident vertices: the triangulation of the vertices merged some";
    return;
  }
  if (dt.dimension() < 3) {
    if (out.complete_skipped.empty()) out.complete_skipped = "the vertices span no volume";
    return;
  }
  for (auto it = dt.finite_facets_begin(); it != dt.finite_facets_end(); ++it) {
    const auto [cell, i] = *it;
    Triple t;
    for (int k = 0; k < 3; ++k) t[k] = cell->vertex((i + 1 + k) & 3)->info();
    if (facets.count(sorted(t))) {
      ++out.restricted_facets;
      continue;
    }
    if (const auto hit = balls.restricted_dual_hit(cell, i, options.solid)) {
      ++out.restricted_facets;
      ++out.missing_facets;
      std::ostringstream s;
      s << "the restricted Delaunay facet (" << t[0] << ", " << t[1] << ", " << t[2] << ")"
        << scope.label << ", ball radius " << std::setprecision(9) << hit->second << ", centre "
        << point_text(hit->first) << ", is missing";
      out.full.fail(s.str(), hit->first, -1, -1, hit->second);
    }
  }
}

void add_restricted(RestrictedTallies& t, double size, bool field,
                    const std::string& complete_what, VerifyReport& report) {
  if (t.restricted.passed) t.restricted.detail = "every facet has an empty ball centred on the surface";
  if (t.radius.passed) {
    std::ostringstream s;
    s << "largest ball radius " << std::setprecision(9) << t.max_ball_radius << " = "
      << t.max_ball_radius / size << " x size (facet " << t.worst_facet << ")";
    if (field) s << "; largest radius over the size field at its centre " << t.max_size_ratio;
    t.radius.detail = s.str();
    t.radius.facet = t.worst_facet;
  }
  if (!t.complete_skipped.empty()) {
    t.complete.skipped = true;
    t.complete.detail = t.complete_skipped;
    // A check that could not be made fails only by what it found before.
  } else if (t.complete.passed) {
    t.complete.detail = complete_what + " (" + std::to_string(t.restricted_facets) + ")";
  }
  report.max_ball_radius = t.max_ball_radius;
  report.restricted_facets = t.restricted_facets;
  report.missing_restricted_facets = t.missing_facets;
  report.checks.push_back(t.restricted);
  report.checks.push_back(t.radius);
  report.checks.push_back(t.complete);
}

void check_on_surface(const TriangleMesh& mesh, const SurfaceOracle& reference, bool indices_ok,
                      const VerifyOptions& options, VerifyReport& report) {
  if (!indices_ok || mesh.vertices.empty()) {
    report.checks.push_back(skipped("on_surface", kNeedsIndices));
    return;
  }
  CheckVerdict v = make("on_surface");
  Tally tally{v};
  const double tolerance = options.surface_tolerance * report.diagonal;
  std::size_t worst = 0;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const double d = reference.closest_point(mesh.vertices[i]).distance;
    if (d > report.max_vertex_distance) report.max_vertex_distance = d, worst = i;
    if (d > tolerance) {
      std::ostringstream s;
      s << "vertex " << i << " is " << std::setprecision(6) << d << " ("
        << d / report.diagonal << " x diagonal) off the surface";
      tally.fail(s.str(), mesh.vertices[i], -1, static_cast<std::int64_t>(i), d);
    }
  }
  if (v.passed) {
    std::ostringstream s;
    s << "largest vertex distance " << std::setprecision(6) << report.max_vertex_distance
      << " (" << report.max_vertex_distance / report.diagonal << " x diagonal)";
    v.detail = s.str();
    v.vertex = static_cast<std::int64_t>(worst);
  }
  report.checks.push_back(v);
}

void check_topology(const TriangleMesh& mesh, const SurfaceOracle& reference, bool indices_ok,
                    bool manifold, const VerifyOptions& options, VerifyReport& report) {
  const auto genera_text = [](const std::vector<int>& g) {
    std::ostringstream s;
    s << g.size() << " component" << (g.size() == 1 ? "" : "s") << ", genus";
    for (std::size_t k = 0; k < g.size(); ++k) s << (k ? " " : " ") << g[k];
    return s.str();
  };
  if (indices_ok) report.mesh_genera = analyze_topology(mesh).sorted_genera();
  if (const auto t = reference.topology()) {
    report.reference_genera = t->component_genus;
    std::sort(report.reference_genera.begin(), report.reference_genera.end());
  }
  if (!options.topology || report.reference_genera.empty()) {
    report.checks.push_back(skipped("topology", options.topology
                                                    ? "the reference's topology is unknown"
                                                    : "not requested"));
  } else if (!indices_ok || !manifold) {
    report.checks.push_back(
        skipped("topology", "genus is defined for closed oriented manifolds only"));
  } else {
    CheckVerdict v = make("topology");
    if (report.mesh_genera != report.reference_genera) {
      v.passed = false;
      v.failures = 1;
      v.detail = "the mesh has " + genera_text(report.mesh_genera) + "; the surface has " +
                 genera_text(report.reference_genera);
    } else {
      v.detail = genera_text(report.mesh_genera) + ", as the surface";
    }
    report.checks.push_back(v);
  }
}

void check_hausdorff(const TriangleMesh& mesh, const SurfaceOracle& reference, bool any_facet,
                     const VerifyOptions& options, VerifyReport& report) {
  if (!options.hausdorff) {
    report.checks.push_back(skipped("hausdorff", "not requested"));
    return;
  }
  if (!any_facet) {
    report.checks.push_back(skipped("hausdorff", kNeedsIndices));
    return;
  }
  CheckVerdict v = make("hausdorff");
  // With a bound, measured to a twentieth of it too (a quarter on an analytic surface's
  // samples): a mesh made for `mesh --hausdorff H` (certified below 0.95 H) then passes.
  const double bound = options.max_hausdorff.value_or(std::numeric_limits<double>::infinity());
  const double spacing = options.hausdorff_spacing > 0 ? options.hausdorff_spacing
                                                       : std::min(options.size, bound) / 20;
  const std::unique_ptr<SurfaceOracle> mesh_oracle = make_aabb_oracle(mesh);
  const double sample_spacing = options.hausdorff_sample_spacing > 0
                                    ? options.hausdorff_sample_spacing
                                    : std::min(options.size / 10, bound / 4);
  const HausdorffDistance h =
      hausdorff_distance(mesh, *mesh_oracle, reference, spacing, 0, sample_spacing);
  report.hausdorff_forward = h.forward;
  report.hausdorff_backward = h.backward;
  std::ostringstream s;
  s << std::setprecision(6) << "two-sided " << h.value() << " = " << h.value() / options.size
    << " x size = " << h.value() / report.diagonal << " x diagonal (mesh to surface "
    << h.forward << ", surface to mesh " << h.backward;
  if (!h.within_tolerance)
    s << "; upper bounds, wider than " << spacing
      << ": the query budget ran out before that tolerance)";
  else if (reference.triangle_mesh())
    s << "; upper bounds, each within " << spacing << " of the true distance)";
  else
    s << "; mesh to surface an upper bound within " << spacing
      << ", surface to mesh sampled every " << sample_spacing << ")";
  if (options.max_hausdorff && h.value() > *options.max_hausdorff) {
    v.passed = false;
    v.failures = 1;
    s << " > " << *options.max_hausdorff;
  }
  v.detail = s.str();
  report.checks.push_back(v);
}

}  // namespace verify_parts

bool VerifyReport::passed() const {
  return std::all_of(checks.begin(), checks.end(),
                     [](const CheckVerdict& c) { return c.passed; });
}

const CheckVerdict* VerifyReport::find(const std::string& name) const {
  for (const CheckVerdict& c : checks)
    if (c.name == name) return &c;
  return nullptr;
}

std::string VerifyReport::failed_names() const {
  std::string s;
  for (const CheckVerdict& c : checks)
    if (!c.passed) s += (s.empty() ? "" : ", ") + c.name;
  return s;
}

VerifyReport verify_mesh(const TriangleMesh& mesh, const SurfaceOracle& reference,
                         const VerifyOptions& options) {
  using namespace verify_parts;
  if (!(options.size > 0) || !std::isfinite(options.size))
    throw CriteriaError("verify: the size bound must be positive and finite");
  if (options.size_field && options.size_field->max() != options.size)
    throw CriteriaError("verify: with a size field the size must be its largest value");
  const auto start = std::chrono::steady_clock::now();
  VerifyReport report;
  report.diagonal = reference.bounding_box().diagonal();

  CheckVerdict manifold = make("closed_oriented_manifold");
  const bool indices_ok = check_combinatorics(mesh, reference, manifold);
  report.checks.push_back(manifold);
  const bool any_facet = indices_ok && !mesh.triangles.empty();

  check_self_intersection(mesh, any_facet, options, report);
  std::size_t exempted = 0;
  check_angles(mesh, any_facet, options, "min_angle", nullptr, exempted, report);
  if (!any_facet) {
    for (const char* n : {"restricted_delaunay", "ball_radius", "complete"})
      report.checks.push_back(skipped(n, kNeedsIndices));
  } else {
    RestrictedTallies tallies;
    check_restricted(mesh, reference, {}, options, tallies);
    add_restricted(tallies, options.size, options.size_field != nullptr,
                   "every restricted facet of the Delaunay triangulation of the vertices is in "
                   "the mesh",
                   report);
  }
  check_on_surface(mesh, reference, indices_ok, options, report);
  check_topology(mesh, reference, indices_ok, report.checks[0].passed, options, report);
  check_hausdorff(mesh, reference, any_facet, options, report);

  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

std::string format_verdicts(const VerifyReport& report) {
  std::ostringstream s;
  for (const CheckVerdict& c : report.checks) {
    s << (c.skipped ? "SKIP " : c.passed ? "PASS " : "FAIL ") << c.name << ": " << c.detail;
    if (!c.passed && c.failures > 1) s << " (and " << c.failures - 1 << " more)";
    if (!c.passed && c.where) s << " at " << verify_parts::point_text(*c.where);
    s << "\n";
  }
  return s.str();
}

}  // namespace rdmesh
