// The test probes of refine_probe.h: windows on the refiner's dual construction, its
// insertion, its nearest-vertex walk and its kept balls.

#include <algorithm>

#include "refine/refiner.h"
#include "refine_probe.h"

namespace rdmesh::refine {

struct Probes {
  // The duals of all finite facets of the triangulation of `points`.
  static std::vector<detail::FacetDual> facet_duals(Refiner& r, const std::vector<Vec3>& points) {
    Triangulation& tri = r.tri_;
    Delaunay& dt = tri.dt();
    for (const Vec3& p : points) tri.name_next(dt.insert(to_point(p)));
    if (dt.dimension() < 3) throw InvalidInputError("probe: the points span no volume");
    std::vector<detail::FacetDual> out;
    for (auto it = dt.finite_facets_begin(); it != dt.finite_facets_end(); ++it) {
      const Cell_handle c = it->first;
      const int i = it->second;
      const Cell_handle n = c->neighbor(i);
      const FacetFrame f = r.facets_.frame(c, i);
      detail::FacetDual d;
      d.vertices = f.ids;
      d.ray = dt.is_infinite(c) || dt.is_infinite(n);
      if (d.ray) {
        const Cell_handle fin = dt.is_infinite(c) ? n : c;
        d.cell_circumcenters[0] = tri.circumcenter(fin);
        d.finite_opposite = to_vec(fin->vertex(dt.is_infinite(c) ? n->index(c) : i)->point());
      } else {
        d.cell_circumcenters = {tri.circumcenter(c), tri.circumcenter(n)};
      }
      d.has_dual = r.facets_.dual_segment(c, i, f, d.dual);
      const DualResult res = r.examine(c, i, f);
      d.restricted = res.restricted;
      d.center = res.center;
      d.radius = res.restricted ? std::sqrt(res.sq_radius) : 0.0;
      out.push_back(d);
    }
    return out;
  }

  // The triangulation of `points` inserted through insert().
  static detail::InsertionProbe insertions(Refiner& r, const std::vector<Vec3>& points) {
    Triangulation& tri = r.tri_;
    Delaunay& dt = tri.dt();
    std::size_t k = 0;
    for (; k < points.size() && dt.dimension() < 3; ++k) tri.name_next(dt.insert(to_point(points[k])));
    for (; k < points.size(); ++k)
      if (!r.insert(points[k], Cell_handle(), Reason::Size))
        throw InvalidInputError("probe_insertions: a point is given twice");
    const auto sorted_cells = [](const auto& t, const auto& id) {
      std::vector<std::array<std::uint32_t, 4>> cells;
      for (auto c = t.finite_cells_begin(); c != t.finite_cells_end(); ++c) {
        std::array<std::uint32_t, 4> v{id(c->vertex(0)), id(c->vertex(1)), id(c->vertex(2)), id(c->vertex(3))};
        std::sort(v.begin(), v.end());
        cells.push_back(v);
      }
      std::sort(cells.begin(), cells.end());
      return cells;
    };
    detail::InsertionProbe out;
    out.valid = dt.is_valid();
    out.cells = sorted_cells(dt, [](Vertex_handle v) { return v->info().id; });
    using Reference = CGAL::Delaunay_triangulation_3<
        K, CGAL::Triangulation_data_structure_3<CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>>>;
    Reference reference;
    for (std::uint32_t j = 0; j < points.size(); ++j) reference.insert(to_point(points[j]))->info() = j;
    out.reference = sorted_cells(reference, [](Reference::Vertex_handle v) { return v->info(); });
    return out;
  }

  // The nearest-vertex walk from each query to the next.
  static std::vector<std::uint32_t> nearest_vertices(Refiner& r, const std::vector<Vec3>& points,
                                                     const std::vector<Vec3>& queries) {
    Triangulation& tri = r.tri_;
    for (const Vec3& p : points) tri.name_next(tri.dt().insert(to_point(p)));
    if (tri.named() != points.size())
      throw InvalidInputError("probe_nearest_vertices: a point is given twice");
    Neighbourhoods around(tri.named());
    std::vector<std::uint32_t> out;
    std::uint32_t nearest = 0;
    for (const Vec3& q : queries) out.push_back(nearest = r.follower_.nearest_vertex(q, nearest, around));
    return out;
  }

  // run() with every decision of kept_ball checked by the oracle.
  static detail::KeptBallCheck kept_balls(Refiner& r) {
    KeptCheck check;
    r.facets_.set_kept_check(&check);
    r.run();
    r.facets_.set_kept_check(nullptr);
    return check.tally;
  }
};

namespace {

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

}  // namespace rdmesh::refine

namespace rdmesh {

using refine::Probes;
using refine::Refiner;

detail::InsertionProbe detail::probe_insertions(const std::vector<Vec3>& points,
                                                const SurfaceOracle& oracle) {
  return refine::with_probe_refiner(oracle, points.size(),
                                    [&](Refiner& r) { return Probes::insertions(r, points); });
}

std::vector<std::uint32_t> detail::probe_nearest_vertices(const std::vector<Vec3>& points,
                                                         const std::vector<Vec3>& queries,
                                                         const SurfaceOracle& oracle) {
  return refine::with_probe_refiner(oracle, points.size(), [&](Refiner& r) {
    return Probes::nearest_vertices(r, points, queries);
  });
}

detail::KeptBallCheck detail::probe_kept_balls(const SurfaceOracle& oracle,
                                               const Criteria& criteria, int threads) {
  Options options;
  options.threads = threads;
  const std::size_t budget =
      default_vertex_budget(estimate_vertex_count(oracle.area(), criteria.facet_size));
  Refiner refiner(oracle, criteria, options, budget, oracle.protected_creases());
  return Probes::kept_balls(refiner);
}

std::vector<detail::FacetDual> detail::probe_facet_duals(const std::vector<Vec3>& points,
                                                         const SurfaceOracle& oracle) {
  return refine::with_probe_refiner(oracle, points.size(),
                                    [&](Refiner& r) { return Probes::facet_duals(r, points); });
}

}  // namespace rdmesh
