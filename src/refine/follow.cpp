// Following S with the restricted facets (see follow.h).

#include "refine/follow.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "refine/refiner.h"

namespace rdmesh::refine {

// (For the topology repair's rounds, looking past a lone nearest vertex once ended bones in
// --solid mode at 61k vertices with a bone merged into another and an inside-out
// tetrahedron making the count up: the genera alone agreed. With the side each component
// faces compared too (SurfaceTopology::matched_by), bones converges with 283k vertices
// instead of 363k, verify --solid missing 28 restricted facets instead of 46.)
bool Follower::follow(const std::vector<Vec3>& points, double tolerance, Reason why) {
  struct Far {
    double distance;
    std::size_t point;  // index in points
    Vertex_handle nearest;
  };
  Triangulation& tri = host_.tri();
  std::vector<Far> far;
  Neighbourhoods around(tri.named());
  std::uint32_t nearest = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    nearest = nearest_vertex(points[k], nearest, around);
    const double d = distance_to_facets_around(points[k], nearest, around,
                                               why == Reason::Lone || why == Reason::Topology);
    if (d > tolerance) far.push_back({d, k, tri.vertex(nearest)});
  }
  std::sort(far.begin(), far.end(), [](const Far& x, const Far& y) {
    return x.distance != y.distance ? x.distance > y.distance : x.point < y.point;
  });
  bool inserted = false;
  const double sq_min = 0.25 * tolerance * tolerance;
  for (const Far& candidate : far) {
    const Point p = to_point(points[candidate.point]);
    const Vertex_handle near = tri.dt().nearest_vertex(p, candidate.nearest->cell());
    if (CGAL::squared_distance(near->point(), p) <= sq_min) continue;
    if (!host_.budget_left()) return true;
    inserted |= host_.insert(points[candidate.point], near->cell(), why);
  }
  return inserted;
}

void Follower::list_neighbourhood(std::uint32_t id, Neighbourhoods& around) {
  if (around.listed[id]) return;
  around.listed[id] = 1;
  Neighbourhoods::Runs& runs = around.first[id];
  runs.neighbours = static_cast<std::uint32_t>(around.neighbours.size());
  runs.facets = static_cast<std::uint32_t>(around.facets.size());
  Triangulation& tri = host_.tri();
  const Vertex_handle v = tri.vertex(id);
  host_.facets().for_each_around(v, cells_, false, [&](Cell_handle c, int i, int) {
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
      if (w == v || tri.is_infinite(w)) continue;
      std::uint32_t& seen = around.seen_by[w->info().id];
      if (seen == id) continue;
      seen = id;
      around.neighbours.push_back(w->info().id);
    }
  runs.neighbour_count = static_cast<std::uint32_t>(around.neighbours.size() - runs.neighbours);
  runs.facet_count = static_cast<std::uint32_t>(around.facets.size() - runs.facets);
}

std::uint32_t Follower::nearest_vertex(const Vec3& p, std::uint32_t start, Neighbourhoods& around) {
  const Triangulation& tri = host_.tri();
  std::uint32_t v = start;
  double best = squared_distance(p, to_vec(tri.vertex(v)->point()));
  for (bool moved = true; moved;) {
    moved = false;
    list_neighbourhood(v, around);
    const Neighbourhoods::Runs runs = around.first[v];
    for (std::uint32_t k = 0; k < runs.neighbour_count; ++k) {
      const std::uint32_t w = around.neighbours[runs.neighbours + k];
      const double d = squared_distance(p, to_vec(tri.vertex(w)->point()));
      if (d < best) {
        best = d;
        v = w;
        moved = true;
      }
    }
  }
  return v;
}

double Follower::distance_to_facets_around(const Vec3& p, std::uint32_t id, Neighbourhoods& around,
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
  const Triangulation& tri = host_.tri();
  const auto at = [&](std::uint32_t vertex) { return to_vec(tri.vertex(vertex)->point()); };
  double best = squared_distance(p, at(id));
  for (std::uint32_t k = 0; k < runs.facet_count; ++k) {
    const std::array<std::uint32_t, 3>& t = around.facets[runs.facets + k];
    const Vec3 q = closest_point_on_triangle(p, at(t[0]), at(t[1]), at(t[2]));
    best = std::min(best, squared_distance(p, q));
  }
  return std::sqrt(best);
}

}  // namespace rdmesh::refine
