#pragma once
// The input as a CGAL Surface_mesh, and the surface of a CGAL Mesh_3 complex as an indexed
// mesh: shared by the two translation units that include Mesh_3 (cgal_mesh3.cpp without
// features, cgal_mesh3_features.cpp with them); CGAL types, so never included elsewhere.

#include <array>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"

namespace rdmesh::bench {

template <class Point>
Vec3 to_vec(const Point& p) {
  return {p.x(), p.y(), p.z()};  // Epick: double coordinates
}

/// `mesh` as a CGAL::Surface_mesh (vertices and faces in the same order).
template <class SurfaceMesh>
SurfaceMesh to_surface_mesh(const TriangleMesh& mesh) {
  using Point = typename SurfaceMesh::Point;
  SurfaceMesh sm;
  std::vector<typename SurfaceMesh::Vertex_index> vs;
  vs.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) vs.push_back(sm.add_vertex(Point(p.x, p.y, p.z)));
  for (const auto& t : mesh.triangles) sm.add_face(vs[t[0]], vs[t[1]], vs[t[2]]);
  return sm;
}

/// The facets in the complex `c3t3` as triangles of `surface` (vertices those used by a
/// facet, in triangulation order), each oriented with its normal pointing from the cell
/// inside the domain to the cell outside; returns the facets in the same order.
template <class C3t3>
std::vector<typename C3t3::Triangulation::Facet> extract_complex_surface(const C3t3& c3t3,
                                                                         TriangleMesh& surface) {
  using Tr = typename C3t3::Triangulation;
  const Tr& tr = c3t3.triangulation();
  std::unordered_map<typename Tr::Vertex_handle, std::uint32_t> index;
  std::vector<typename Tr::Facet> facets;
  for (auto it = c3t3.facets_in_complex_begin(); it != c3t3.facets_in_complex_end(); ++it) {
    typename Tr::Facet f = *it;
    // Take the facet from the side of the cell in the domain, when one is.
    if (!c3t3.is_in_complex(f.first)) f = tr.mirror_facet(f);
    const auto c = f.first;
    const int i = f.second;
    std::array<std::uint32_t, 3> t{};
    std::array<Vec3, 3> p;
    for (int k = 0; k < 3; ++k) {
      const auto v = c->vertex((i + 1 + k) % 4);
      auto [pos, inserted] = index.try_emplace(v, static_cast<std::uint32_t>(index.size()));
      if (inserted) surface.vertices.push_back(to_vec(tr.point(v).point()));
      t[k] = pos->second;
      p[k] = surface.vertices[t[k]];
    }
    // Normal away from the cell's fourth vertex (which lies inside).
    const Vec3 inner = to_vec(tr.point(c->vertex(i)).point());
    if (dot(cross(p[1] - p[0], p[2] - p[0]), inner - p[0]) > 0.0) std::swap(t[1], t[2]);
    surface.triangles.push_back(t);
    facets.push_back(f);
  }
  return facets;
}

}  // namespace rdmesh::bench
