// The TetGen-ready checklist (see tetgen_ready.h). Combinatorial items come from
// analyze_topology; coincidence is exact equality of coordinates; intersections use the
// exact predicates of exact_checks.cpp (for rdmesh's own output, only between facets of
// different triangulations: docs/guarantees.md says why).

#include "rdmesh/tetgen_ready.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"

namespace rdmesh {
namespace {

// For each vertex, the smallest index of a vertex at the same place (itself when none).
std::vector<std::uint32_t> place_ids(const std::vector<Vec3>& vertices, std::size_t& coincident) {
  std::vector<std::uint32_t> order(vertices.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](std::uint32_t i) {
    return std::array<double, 3>{vertices[i].x, vertices[i].y, vertices[i].z};
  };
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return key(a) != key(b) ? key(a) < key(b) : a < b;
  });
  std::vector<std::uint32_t> place(vertices.size());
  coincident = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i > 0 && vertices[order[i]] == vertices[order[i - 1]]) {
      place[order[i]] = place[order[i - 1]];
      ++coincident;
    } else {
      place[order[i]] = order[i];
    }
  }
  return place;
}

// The checklist; with `facet_triangulation`, the facets' triangulations (empty: one).
TetgenReadiness check(const TriangleMesh& mesh,
                      const std::vector<std::uint32_t>* facet_triangulation) {
  TetgenReadiness r;
  check_indices_and_coordinates(mesh, "check_tetgen_ready");
  const MeshTopology topo = analyze_topology(mesh);

  r.border_edges = topo.border_edges;
  r.non_manifold_edges = topo.non_manifold_edges;
  r.non_manifold_vertices = topo.non_manifold_vertices;
  r.closed_manifold = !mesh.triangles.empty() && topo.closed() && topo.manifold();

  r.inconsistently_oriented_edges = topo.inconsistently_oriented_edges;
  for (const ComponentTopology& c : topo.components) {
    r.signed_volume += c.signed_volume;
    if (!(c.signed_volume > 0.0)) ++r.components_with_nonpositive_volume;
  }
  r.oriented_positive_volume =
      !mesh.triangles.empty() && topo.oriented() && r.components_with_nonpositive_volume == 0;

  if (!facet_triangulation)
    r.intersecting_pair = find_self_intersection(mesh);
  else if (facet_triangulation->empty())
    r.intersecting_pair = find_self_intersection_across_groups(
        mesh, std::vector<std::uint32_t>(mesh.triangles.size(), 0));
  else
    r.intersecting_pair = find_self_intersection_across_groups(mesh, *facet_triangulation);
  r.no_self_intersection = !r.intersecting_pair;

  const std::vector<std::uint32_t> place = place_ids(mesh.vertices, r.coincident_vertices);
  std::vector<std::array<std::uint32_t, 3>> facet_places;
  facet_places.reserve(mesh.triangles.size());
  for (const auto& tri : mesh.triangles) {
    std::array<std::uint32_t, 3> f{place[tri[0]], place[tri[1]], place[tri[2]]};
    std::sort(f.begin(), f.end());
    if (f[0] == f[1] || f[1] == f[2]) ++r.collapsed_facets;
    facet_places.push_back(f);
  }
  std::sort(facet_places.begin(), facet_places.end());
  for (std::size_t i = 1; i < facet_places.size(); ++i)
    if (facet_places[i] == facet_places[i - 1]) ++r.duplicate_facets;
  r.no_duplicates =
      r.coincident_vertices == 0 && r.duplicate_facets == 0 && r.collapsed_facets == 0;

  // Facets around each edge (by vertex index), every pair of them.
  struct EdgeUse {
    std::uint32_t lo, hi, apex;
    bool operator<(const EdgeUse& o) const {
      return lo != o.lo ? lo < o.lo : (hi != o.hi ? hi < o.hi : apex < o.apex);
    }
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * mesh.triangles.size());
  for (const auto& tri : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tri[k];
      const std::uint32_t b = tri[(k + 1) % 3];
      if (a != b) uses.push_back({std::min(a, b), std::max(a, b), tri[(k + 2) % 3]});
    }
  std::sort(uses.begin(), uses.end());
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    bool folded = false;
    bool flat = false;
    for (std::size_t x = i; x < j; ++x)
      for (std::size_t y = x + 1; y < j; ++y) {
        const double angle =
            dihedral_angle_deg(mesh.vertices[uses[i].lo], mesh.vertices[uses[i].hi],
                               mesh.vertices[uses[x].apex], mesh.vertices[uses[y].apex]);
        r.min_facet_pair_angle_deg = std::min(r.min_facet_pair_angle_deg, angle);
        folded = folded || angle < kFoldedFacetAngleDeg;
        flat = flat || angle > kNearlyFlatFacetAngleDeg;
      }
    r.folded_edges += folded ? 1 : 0;
    r.nearly_flat_edges += flat ? 1 : 0;
    i = j;
  }
  r.no_folded_facets = r.folded_edges == 0;

  r.components = topo.components.size();
  const std::vector<std::uint32_t> component = component_ids(mesh);
  // The component of each place; a place used by two components is shared (by index or by
  // coincident vertices).
  constexpr std::uint32_t kNone = ~std::uint32_t{0};
  std::vector<std::uint32_t> component_at(mesh.vertices.size(), kNone);
  std::vector<char> shared(mesh.vertices.size(), 0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t]) {
      std::uint32_t& c = component_at[place[v]];
      if (c == kNone)
        c = component[t];
      else if (c != component[t])
        shared[place[v]] = 1;
    }
  r.vertices_shared_by_components =
      static_cast<std::size_t>(std::count(shared.begin(), shared.end(), 1));
  // Two components meet only where two triangles do, and find_self_intersection above tried
  // every pair with the same exact test: without a self-intersection there is nothing to
  // look for (the second pass over all box pairs was over a third of this check's time:
  // knot1 at 0.5%, 60k facets, 0.30 -> 0.19 s).
  if (r.intersecting_pair)
    if (const auto pair = find_intersection_between_groups(mesh, component))
      r.intersecting_components_pair = std::pair{component[pair->first], component[pair->second]};
  r.components_disjoint = r.vertices_shared_by_components == 0 && !r.intersecting_components_pair;
  return r;
}

}  // namespace

TetgenReadiness check_tetgen_ready(const TriangleMesh& mesh) { return check(mesh, nullptr); }

TetgenReadiness check_tetgen_ready(const TriangleMesh& mesh,
                                   const std::vector<std::uint32_t>& facet_triangulation) {
  if (!facet_triangulation.empty() && facet_triangulation.size() != mesh.triangles.size())
    throw InvalidInputError("check_tetgen_ready: " + std::to_string(facet_triangulation.size()) +
                            " triangulation labels for " + std::to_string(mesh.triangles.size()) +
                            " facets");
  return check(mesh, &facet_triangulation);
}

}  // namespace rdmesh
