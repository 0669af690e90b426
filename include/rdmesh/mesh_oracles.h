#pragma once
/// \file mesh_oracles.h
/// Oracles over a triangle mesh: Embree (production) and CGAL AABB tree (exact reference).
/// Each factory lives in its own library target (rdmesh::oracle_embree,
/// rdmesh::oracle_aabb); no Embree or CGAL type appears here.

#include <memory>

#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"

namespace rdmesh {

struct EmbreeOracleOptions {
  /// Threads Embree may use to build its BVH; 0 = all hardware threads.
  int threads = 0;
};

/// Ray-casting oracle over `mesh`, built on Embree's single-precision BVH.
/// The mesh is recentred on its bounding box before the float conversion; every hit Embree
/// proposes is recomputed in double precision on its triangle (and on the triangles around
/// it when the crossing is near an edge or vertex), classified with exact predicates.
/// \pre coordinates finite, indices valid (see `prepare_input`).
/// \throws InvalidInputError if the mesh has no triangle, an index out of range or a
///         non-finite coordinate (checked once, in linear time).
/// \throws OracleError if the Embree device or scene cannot be created.
std::unique_ptr<SurfaceOracle> make_embree_oracle(TriangleMesh mesh,
                                                  const EmbreeOracleOptions& options = {});

/// Reference oracle over `mesh` on CGAL's AABB_tree with exact predicates (slower; used by
/// tests and by independent checks).
/// \pre coordinates finite, indices valid.
/// \throws InvalidInputError as make_embree_oracle.
std::unique_ptr<SurfaceOracle> make_aabb_oracle(TriangleMesh mesh);

}  // namespace rdmesh
