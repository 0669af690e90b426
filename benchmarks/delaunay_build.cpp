#include "delaunay_build.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/spatial_sort.h>

#include <cstdint>
#include <limits>
#include <utility>

#include "dual_like_segments.h"

namespace rdmesh::bench {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Dt = CGAL::Delaunay_triangulation_3<K>;
using Point = K::Point_3;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
}  // namespace

std::size_t build_delaunay(const std::vector<Vec3>& points, InsertionOrder order) {
  std::vector<Point> pts;
  pts.reserve(points.size());
  for (const Vec3& p : points) pts.emplace_back(p.x, p.y, p.z);
  Dt dt;
  switch (order) {
    case InsertionOrder::BulkRange:
      dt.insert(pts.begin(), pts.end());
      break;
    case InsertionOrder::GivenNoHint:
      for (const Point& p : pts) dt.insert(p);
      break;
    case InsertionOrder::SortedWithHint:
      CGAL::spatial_sort(pts.begin(), pts.end());
      [[fallthrough]];
    case InsertionOrder::GivenWithHint: {
      Dt::Vertex_handle hint;
      for (const Point& p : pts) {
        hint = hint == Dt::Vertex_handle() ? dt.insert(p) : dt.insert(p, hint->cell());
      }
      break;
    }
  }
  return dt.number_of_vertices();
}

RestrictedDelaunayCheck check_restricted_delaunay(const TriangleMesh& mesh,
                                                  const SurfaceOracle& surface, const Box3& clip) {
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
  using Tds = CGAL::Triangulation_data_structure_3<Vb, CGAL::Delaunay_triangulation_cell_base_3<K>>;
  using DtInfo = CGAL::Delaunay_triangulation_3<K, Tds>;
  std::vector<std::pair<Point, std::uint32_t>> pts;
  pts.reserve(mesh.vertices.size());
  for (std::uint32_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& p = mesh.vertices[i];
    pts.emplace_back(Point(p.x, p.y, p.z), i);
  }
  const DtInfo dt(pts.begin(), pts.end());
  std::vector<DtInfo::Vertex_handle> handle(mesh.vertices.size());
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
    handle[v->info()] = v;

  RestrictedDelaunayCheck out;
  std::vector<SurfaceHit> hits;
  for (const auto& t : mesh.triangles) {
    ++out.facets;
    DtInfo::Cell_handle c;
    int i = 0, j = 0, k = 0;
    const DtInfo::Vertex_handle none;
    if (handle[t[0]] == none || handle[t[1]] == none || handle[t[2]] == none ||
        !dt.is_facet(handle[t[0]], handle[t[1]], handle[t[2]], c, i, j, k)) {
      ++out.not_delaunay;
      continue;
    }
    // The dual lies on the facet's axis: the line through its circumcentre, normal to it,
    // which the facet's own (well-shaped) vertices give to full precision. Only the
    // interval comes from the cells' circumcentres, constructed exactly (Epeck) and
    // projected on the axis. (Taking the segment between the two rounded circumcentres
    // instead, as this check once did, loses every digit when a nearly flat cell puts one
    // of them 1e15 away: clipping such a segment to the box leaves endpoints off the axis by
    // ~1e15 × 1e-16, and the crossing, with its ball, lands far from the facet's true one.)
    const int l = 6 - i - j - k;
    const DtInfo::Cell_handle n = c->neighbor(l);
    const Point& a = c->vertex((l + 1) % 4)->point();
    const Point& b = c->vertex((l + 2) % 4)->point();
    const Point& d = c->vertex((l + 3) % 4)->point();
    const EK::Point_3 ea(a.x(), a.y(), a.z()), eb(b.x(), b.y(), b.z()), ed(d.x(), d.y(), d.z());
    const EK::Point_3 ecc = CGAL::circumcenter(ea, eb, ed);
    const Vec3 centre{CGAL::to_double(ecc.x()), CGAL::to_double(ecc.y()), CGAL::to_double(ecc.z())};
    const Vec3 pa{a.x(), a.y(), a.z()}, pb{b.x(), b.y(), b.z()}, pd{d.x(), d.y(), d.z()};
    const Vec3 axis = normalized(cross(pb - pa, pd - pa));
    // Position along the axis of a cell's circumcentre, exactly, then rounded.
    auto along = [&](DtInfo::Cell_handle cell) {
      const auto e = [&](int m) {
        const Point& p = cell->vertex(m)->point();
        return EK::Point_3(p.x(), p.y(), p.z());
      };
      const EK::Point_3 o = CGAL::circumcenter(e(0), e(1), e(2), e(3));
      const EK::Vector_3 u(axis.x, axis.y, axis.z);
      return CGAL::to_double((o - ecc) * u);
    };
    double lo = 0.0, hi = 0.0;
    if (!dt.is_infinite(c) && !dt.is_infinite(n)) {
      lo = along(c);
      hi = along(n);
      if (hi < lo) std::swap(lo, hi);
    } else {
      const DtInfo::Cell_handle fin = dt.is_infinite(c) ? n : c;
      const int opposite = dt.is_infinite(c) ? n->index(c) : l;
      const double s0 = along(fin);
      // The ray leaves the finite cell's circumcentre away from its fourth vertex; the
      // side is decided exactly.
      const Point& q = fin->vertex(opposite)->point();
      const bool q_above = CGAL::orientation(a, b, d, q) == CGAL::POSITIVE;
      lo = q_above ? -std::numeric_limits<double>::infinity() : s0;
      hi = q_above ? s0 : std::numeric_limits<double>::infinity();
    }
    Segment3 s;
    double t0 = 0.0, t1 = 0.0;
    // The axis clipped to the box, then to the interval.
    const double reach = 2.0 * clip.diagonal() + distance(centre, clip.center());
    const Segment3 line{centre - reach * axis, centre + reach * axis};
    bool ok = clip_segment(line, clip, t0, t1);
    if (ok) {
      const double from = std::max(lo, -reach + 2.0 * reach * t0);
      const double to = std::min(hi, -reach + 2.0 * reach * t1);
      ok = from <= to;
      if (ok) s = {centre + from * axis, centre + to * axis};
    }
    if (ok) surface.all_hits(s, hits);
    if (!ok || hits.empty()) {
      ++out.dual_misses_surface;
      continue;
    }
    out.multiple_crossings += hits.size() > 1;
    double smallest = std::numeric_limits<double>::infinity();
    for (const SurfaceHit& h : hits) {
      double r = 0.0;
      for (std::uint32_t v : t) r = std::max(r, distance(h.point, mesh.vertices[v]));
      out.max_ball_radius = std::max(out.max_ball_radius, r);
      smallest = std::min(smallest, r);
    }
    out.max_smallest_ball_radius = std::max(out.max_smallest_ball_radius, smallest);
  }
  return out;
}

}  // namespace rdmesh::bench
