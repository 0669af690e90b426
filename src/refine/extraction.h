#pragma once
// Extraction: the restricted facets as an oriented triangle mesh. Every facet is examined
// again from the final triangulation (its ball recomputed, never read back from the
// refinement), the output vertices are those of restricted facets numbered by insertion
// order, each edge-connected component is oriented consistently and then by the surface
// normals at the ball centres, and the triangles are put in a canonical order.
//
// Owns: nothing beyond the snapshot it returns. May not touch: the triangulation (it reads
// it, and caches circumcentres it finds missing), the queue.

#include <array>
#include <cstdint>

#include "page_arena.h"
#include "rdmesh/mesh.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

class Refiner;

struct ExtractedFacet {
  std::array<std::uint32_t, 3> v;  // output vertex indices
  Vec3 surface_normal;
  Cell_handle cell;  // the facet in the triangulation
  int index = 0;
  std::size_t hits = 0;
};

// The restricted facets as an oriented mesh, with where each triangle comes from.
struct Snapshot {
  TriangleMesh mesh;
  HugeVector<ExtractedFacet> facets;  // parallel to mesh.triangles
  std::vector<std::uint32_t> vertex_ids;  // parallel to mesh.vertices: the refiner's names
  double max_sq_radius = 0.0;
  double max_center_distance = 0.0;
  // Each facet's ball radius over ε at its centre (ε(c) with a size field): the largest,
  // and how many in each tenth of [0, 1), the last bin for 1 and above (Quality).
  double max_size_ratio = 0.0;
  std::vector<std::size_t> size_ratio_histogram = std::vector<std::size_t>(11, 0);
  std::size_t lone = 0;  // sample points in no restricted facet (not output vertices;
                         // a flat patch's far vertices are not counted)
};

// The restricted facets of `refiner`'s triangulation now (counting its queries in its stats).
// \throws InternalError when a facet restricted during refinement is no longer restricted.
Snapshot take_snapshot(Refiner& refiner);

}  // namespace rdmesh::refine
