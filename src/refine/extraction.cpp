// Extraction (see extraction.h).

#include "refine/extraction.h"

#include <algorithm>
#include <atomic>
#include <numeric>
#include <sstream>

#include "edge_uses.h"
#include "refine/refiner.h"

namespace rdmesh::refine {

namespace {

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

}  // namespace

Snapshot take_snapshot(Refiner& refiner) {
  Triangulation& tri = refiner.tri();
  RestrictedFacets& restricted = refiner.facets();
  RefinementStats& stats = refiner.stats();
  const std::vector<Vertex_handle>& by_id = tri.by_id();
  Snapshot snap;
  // Output vertices: those of restricted facets, numbered by insertion order.
  std::vector<std::uint32_t> out_index(by_id.size(), UINT32_MAX);
  HugeVector<ExtractedFacet> facets;
  // The restricted facets in the triangulation's order (their circumcentres cached), then
  // examined again on the refiner's threads, each task writing its own facet (recomputed
  // from the final triangulation, not read back from the refinement). Nothing per facet
  // beyond the output's own record and one byte: this runs when the triangulation is at
  // its largest. The maxima do not depend on the order in which the threads raise them.
  facets.reserve(restricted.estimate(by_id.size()));
  restricted.for_each([&](Cell_handle c, int i) {
    ExtractedFacet& e = facets.emplace_back();
    e.cell = c;
    e.index = i;
  });
  // bit 0: queried; bit 1: no longer restricted; bit 2: skipped (SurfaceGrid)
  std::vector<char> outcome(facets.size());
  // Every restricted facet was examined during refinement, so its cells' circumcentres are
  // cached; any that are not are computed here, on one thread (they are written).
  refiner.in_parallel(facets.size(), 1024, [&](std::size_t k) {
    outcome[k] = !restricted.has_circumcenters(facets[k].cell, facets[k].index);
  });
  for (std::size_t k = 0; k < facets.size(); ++k)
    if (outcome[k]) restricted.prepare_dual(facets[k].cell, facets[k].index);
  std::atomic<double> max_sq_radius{snap.max_sq_radius};
  std::atomic<double> max_center_distance{snap.max_center_distance};
  const auto raise = [](std::atomic<double>& m, double v) {
    double current = m.load(std::memory_order_relaxed);
    while (v > current && !m.compare_exchange_weak(current, v, std::memory_order_relaxed)) {
    }
  };
  std::atomic<double> max_size_ratio{snap.max_size_ratio};
  std::vector<std::atomic<std::size_t>> ratio_bins(snap.size_ratio_histogram.size());
  const Criteria& criteria = refiner.criteria();
  refiner.in_parallel(facets.size(), 256, [&](std::size_t k) {
    thread_local std::vector<SurfaceHit> hits;
    ExtractedFacet& e = facets[k];
    const FacetFrame f = restricted.frame(e.cell, e.index);
    const DualResult d = restricted.examine_prepared(e.cell, e.index, f, hits);
    outcome[k] =
        static_cast<char>((d.queried ? 1 : 0) | (d.restricted ? 0 : 2) | (d.skipped ? 4 : 0));
    if (!d.restricted) return;
    raise(max_sq_radius, d.sq_radius);
    raise(max_center_distance, distance(d.center, f.circumcenter));
    const double eps = criteria.facet_size_field ? criteria.facet_size_field->at(d.center)
                                                 : criteria.facet_size;
    const double ratio = std::sqrt(d.sq_radius) / eps;
    raise(max_size_ratio, ratio);
    const std::size_t last = ratio_bins.size() - 1;
    ratio_bins[ratio >= 1.0 ? last : std::min(last - 1, static_cast<std::size_t>(ratio * 10.0))]
        .fetch_add(1, std::memory_order_relaxed);
    e.v = f.ids;
    e.surface_normal = d.normal;
    e.hits = d.hits;
    // Orient by the surface normal at the ball centre.
    const Vec3 n = cross(f.p[1] - f.p[0], f.p[2] - f.p[0]);
    if (dot(n, d.normal) < 0.0) std::swap(e.v[1], e.v[2]);
  });
  for (std::size_t k = 0; k < facets.size(); ++k) {
    stats.oracle_queries += outcome[k] & 1;
    stats.oracle_queries_skipped += (outcome[k] & 4) != 0;
    if (outcome[k] & 2) {
      const FacetFrame f = restricted.frame(facets[k].cell, facets[k].index);
      std::ostringstream msg;
      msg << "facet " << format_point(f.p[0]) << " " << format_point(f.p[1]) << " "
          << format_point(f.p[2]) << " was restricted during refinement but its dual no "
          << "longer meets the surface (seed " << refiner.options().seed
          << (refiner.patch() ? ", patch " + std::to_string(refiner.patch()->patch) : std::string())
          << ", stored squared radius " << facets[k].cell->ball_sq_radius[facets[k].index] << ")";
      throw InternalError(msg.str());
    }
    for (std::uint32_t id : facets[k].v) out_index[id] = 0;
  }
  snap.max_sq_radius = max_sq_radius.load();
  snap.max_center_distance = max_center_distance.load();
  snap.max_size_ratio = max_size_ratio.load();
  for (std::size_t b = 0; b < ratio_bins.size(); ++b) snap.size_ratio_histogram[b] = ratio_bins[b].load();
  TriangleMesh& mesh = snap.mesh;
  const PatchState* patch = refiner.patch();
  for (std::uint32_t id = 0; id < by_id.size(); ++id) {
    if (out_index[id] == UINT32_MAX) {
      if (!patch || !patch->is_far(id)) ++snap.lone;
      continue;
    }
    out_index[id] = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(to_vec(by_id[id]->point()));
    snap.vertex_ids.push_back(id);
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

}  // namespace rdmesh::refine
