// The solid's boundary by CGAL's autorefinement (see solid.h): the reference that `verify
// --solid` checks a mesh against, computed without the winding-number oracle the mesher
// uses. Its own translation unit: the corefinement headers are the slowest to compile.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Surface_mesh.h>

#include <string>
#include <vector>

#include "rdmesh/errors.h"
#include "rdmesh/solid.h"

namespace rdmesh {

TriangleMesh solid_boundary_reference(const TriangleMesh& oriented) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  Mesh m;
  std::vector<Mesh::Vertex_index> handle;
  handle.reserve(oriented.vertices.size());
  for (const Vec3& v : oriented.vertices) handle.push_back(m.add_vertex({v.x, v.y, v.z}));
  for (std::size_t t = 0; t < oriented.triangles.size(); ++t) {
    const auto& tri = oriented.triangles[t];
    if (m.add_face(handle[tri[0]], handle[tri[1]], handle[tri[2]]) == Mesh::null_face())
      throw InvalidInputError("solid reference: triangle " + std::to_string(t) +
                              " cannot join a halfedge mesh (the input is not a manifold "
                              "surface there)",
                              static_cast<std::int64_t>(t));
  }
  bool fixed = false;
  try {
    fixed = CGAL::Polygon_mesh_processing::experimental::autorefine_and_remove_self_intersections(m);
  } catch (const std::exception& e) {
    throw InvalidInputError(std::string("solid reference: CGAL's autorefinement failed: ") +
                            e.what());
  }
  if (!fixed)
    throw InvalidInputError(
        "solid reference: CGAL's autorefinement could not remove every self-intersection "
        "(non-manifold contact between the pieces of the solid's boundary)");
  m.collect_garbage();
  TriangleMesh out;
  out.vertices.reserve(m.number_of_vertices());
  for (Mesh::Vertex_index v : m.vertices()) {
    const Kernel::Point_3& p = m.point(v);
    out.vertices.push_back({p.x(), p.y(), p.z()});
  }
  out.triangles.reserve(m.number_of_faces());
  for (Mesh::Face_index f : m.faces()) {
    std::array<std::uint32_t, 3> tri{};
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (k == 3) throw InternalError("solid reference: CGAL returned a face that is not a triangle");
      tri[k++] = static_cast<std::uint32_t>(v.idx());
    }
    out.triangles.push_back(tri);
  }
  return out;
}

}  // namespace rdmesh
