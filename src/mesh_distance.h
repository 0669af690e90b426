#pragma once
// The distance to a triangle mesh, for measurements inside the library (the Hausdorff
// certification's side from S to the output): CGAL's AABB tree over the mesh's triangles,
// behind the oracle interface the branch and bound of certify.h asks. Only closest_point,
// triangle_mesh, bounding_box, area and description answer; the rest are not for it.
//
// The oracles proper (rdmesh::oracle_aabb) are targets of their own that the core does not
// link; this is the one query the core needs of a mesh it made itself.

#include <memory>

#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"

namespace rdmesh {

/// An oracle answering closest_point over `mesh` (exact predicates, CGAL's constructions;
/// `primitive` is the triangle's index, normal unset); copies the mesh. Degenerate
/// triangles are left out, as make_aabb_oracle does. Safe on several threads.
/// \pre mesh has a triangle of positive area.
std::unique_ptr<SurfaceOracle> make_mesh_distance(const TriangleMesh& mesh);

}  // namespace rdmesh
