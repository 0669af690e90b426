#pragma once
// Following S with the restricted facets: for points of S, their nearest vertex (a walk
// over the triangulation's neighbours) and their distance to the restricted facets around
// it; the points farther than a tolerance are inserted. The topology repair's narrow
// places and rounds, the lone points and the creases and corners each give it their points.
//
// Owns: the neighbourhood lists of one pass (listed when first needed, dropped after). May
// not touch: the queue or the criteria; it inserts through the driver (Refiner::insert).

#include <array>
#include <cstdint>
#include <vector>

#include "refine/criteria_rules.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

class Refiner;

// The finite neighbours of each vertex and the restricted facets around it (their
// vertices' ids, ascending), listed the first time a point needs them: consecutive
// points share their nearest vertex (about nine samples per vertex at the coverage
// spacing), and the triangulation does not change while the points are looked at.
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

class Follower {
 public:
  explicit Follower(Refiner& host) : host_(host) {}

  // Inserts the points of S farther than `tolerance` from the restricted facets around
  // their nearest vertex (farthest first, none within tolerance/2 of a vertex): the parts of
  // S that the facets do not follow, such as the wall of a tunnel whose mouth the facets
  // close. True when something was inserted. For the lone points and the topology repair's
  // rounds (`why` Lone or Topology) the distance looks past a lone nearest vertex to its
  // neighbours' facets.
  bool follow(const std::vector<Vec3>& points, double tolerance, Reason why);

  // The vertex nearest to p, by a walk from `start` to ever nearer neighbours: in a Delaunay
  // triangulation a vertex that is not the nearest has a neighbour nearer than itself.
  std::uint32_t nearest_vertex(const Vec3& p, std::uint32_t start, Neighbourhoods& around);

 private:
  void list_neighbourhood(std::uint32_t id, Neighbourhoods& around);
  // Distance from p to the restricted facets incident to vertex `id` (to the vertex when it
  // has none). A lone vertex (in no restricted facet) is not in the output: with
  // `past_lone`, the distance to the facets of its neighbours then, when they have some.
  double distance_to_facets_around(const Vec3& p, std::uint32_t id, Neighbourhoods& around,
                                   bool past_lone);

  Refiner& host_;
  std::vector<Cell_handle> cells_;
};

}  // namespace rdmesh::refine
