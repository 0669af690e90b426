#pragma once
/// \file mesh.h
/// The triangle mesh type used for inputs and outputs, and its combinatorial analysis.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rdmesh/geometry.h"

namespace rdmesh {

/// An indexed triangle mesh: `vertices` is #V points, `triangles` is #F triples of indices
/// into `vertices`, each oriented counter-clockwise seen from outside (normal = (b−a)×(c−a)).
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// One edge-connected component of a mesh.
struct ComponentTopology {
  std::size_t vertices = 0;
  std::size_t edges = 0;
  std::size_t triangles = 0;
  std::size_t border_edges = 0;       ///< edges in exactly one triangle
  std::size_t non_manifold_edges = 0; ///< edges in three or more triangles
  int euler_characteristic = 0;       ///< V − E + F of the component
  /// Closed chains of border edges (the components of the graph of its border edges): the
  /// holes of a surface with boundary; 0 for a closed one.
  std::size_t border_loops = 0;
  /// Genus (2 − χ − border_loops)/2; meaningful only for a manifold (with or without
  /// boundary).
  int genus() const { return (2 - euler_characteristic - static_cast<int>(border_loops)) / 2; }
  bool closed_manifold() const { return border_edges == 0 && non_manifold_edges == 0; }
  /// Signed volume enclosed (divergence theorem): > 0 when the normals point outward.
  double signed_volume = 0.0;
  double area = 0.0;
};

/// Combinatorial summary of a mesh. Components are edge-connected sets of triangles;
/// vertices used by no triangle are counted in `isolated_vertices` only.
struct MeshTopology {
  std::size_t vertices = 0;           ///< vertices used by at least one triangle
  std::size_t isolated_vertices = 0;  ///< vertices used by no triangle
  std::size_t edges = 0;
  std::size_t triangles = 0;
  std::size_t border_edges = 0;
  std::size_t non_manifold_edges = 0;
  /// Vertices whose incident triangles form more than one fan (or an open fan at an
  /// interior vertex): the link is not a single cycle or path.
  std::size_t non_manifold_vertices = 0;
  /// Edges shared by two triangles that traverse them in the same direction.
  std::size_t inconsistently_oriented_edges = 0;
  std::vector<ComponentTopology> components;

  bool closed() const { return border_edges == 0; }
  bool manifold() const { return non_manifold_edges == 0 && non_manifold_vertices == 0; }
  bool oriented() const { return inconsistently_oriented_edges == 0; }
  /// Sum of the genera of the components (each assumed closed and manifold).
  int total_genus() const;
  /// Genus of each component, sorted ascending (a multiset that identifies the topology of
  /// a closed orientable surface up to homeomorphism).
  std::vector<int> sorted_genera() const;
};

/// One use of an undirected edge by a triangle.
struct EdgeUse {
  std::uint32_t lo, hi;    ///< the edge's vertex ids, lo < hi
  std::uint32_t triangle;  ///< the triangle using it
  std::uint32_t corner;    ///< the edge runs from the triangle's corner `corner` to the next
  bool forward;            ///< the triangle runs lo -> hi
  /// The triangle's corner (3 × triangle + local index) at the edge's `lo` end (at_lo) or
  /// at its `hi` end.
  std::uint32_t corner_at(bool at_lo) const {
    return 3 * triangle + (forward == at_lo ? corner : (corner + 1) % 3);
  }
};

/// Every use of an edge by the triangles (collapsed edges, a == b, are skipped), ordered by
/// (lo, hi, triangle, corner): the uses of one edge are consecutive. Linear time (counting
/// sort by the lower vertex), no hashing, so the order never depends on memory layout.
std::vector<EdgeUse> sorted_edge_uses(const std::vector<std::array<std::uint32_t, 3>>& triangles);

/// Computes the topology summary. Linear time, hash-free (counting sort of the edges).
/// \pre every index in `mesh.triangles` is < `mesh.vertices.size()`.
MeshTopology analyze_topology(const TriangleMesh& mesh);

/// Sum of triangle areas.
double surface_area(const TriangleMesh& mesh);

/// Bounding box of the vertices (used or not).
Box3 bounding_box(const TriangleMesh& mesh);

/// For each triangle, the id (0-based, in order of first triangle) of its edge-connected
/// component. Same components as `analyze_topology`.
std::vector<std::uint32_t> component_ids(const TriangleMesh& mesh);

}  // namespace rdmesh
