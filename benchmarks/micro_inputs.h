#pragma once
// The input and the run the micro-benchmarks share: elephant.off, meshed by rdmesh at
// ε = 0.5% of the diagonal, angle 30°, distance 0.1%, one thread.

#include <string>

#include "rdmesh/io.h"
#include "rdmesh/mesh_surface.h"

namespace rdmesh::bench {

inline TriangleMesh micro_input() {
  return prepare_input(read_polygon_soup(std::string(RDMESH_MESHES_DIR) + "/elephant.off")).mesh;
}

inline Result micro_run(const SurfaceOracle& oracle) {
  const double diag = oracle.bounding_box().diagonal();
  Criteria criteria;
  criteria.facet_size = 0.005 * diag;
  criteria.facet_distance = 0.001 * diag;
  Options options;
  options.threads = 1;
  return mesh_surface(oracle, criteria, options);
}

}  // namespace rdmesh::bench
