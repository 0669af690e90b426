// The topology of small patches of a triangle mesh: where S is narrower than a length, and
// whether another mesh shows the same patch there (internal to the engine).
#pragma once

#include <cstdint>
#include <vector>

#include "rdmesh/mesh.h"

namespace rdmesh {

/// Patches of a mesh around points. The patch at centre c from vertex s is the set of
/// triangles reached from s's fan through triangles that have a corner within the radius
/// of c; edges in other than two triangles bound it. Its Euler characteristic counts a
/// vertex once per fan of patch triangles around it (a patch whose border touches itself at
/// a vertex is still a disk): 1 for a disk, 0 for an annulus, 2 for a whole closed
/// component. An annulus is a tunnel's wall, a hole through a wall, a tube or a thin spike
/// leaving the ball, or a fold of a wrinkled surface: only the handles tell a tunnel. The
/// mesh must outlive the object; one query at a time.
struct LocalTopology {
  int euler_characteristic = 1;
  /// loops of edges with no patch triangle across (counted with the handles)
  int border_loops = 0;
  /// Handles of the mesh that the patch holds or that pass through it: the patch's genus,
  /// plus its border loops less the components of the rest of the mesh that they bound
  /// (two loops joined outside the patch are a handle through it, a loop around a spike
  /// bounds a component of its own).
  int handles = 0;
};

class MeshPatches {
 public:
  explicit MeshPatches(const TriangleMesh& mesh);

  /// The patch's topology; its triangles in `triangles` when given. The handles are counted
  /// only when the Euler characteristic is at most 0 (else there are none); that count
  /// floods the rest of the mesh until at most one of its parts touching the patch is left
  /// growing, or until a budget of 64 triangles per patch triangle (at least 16384) is spent:
  /// then the parts still growing count as one (a handle that may not be there).
  LocalTopology topology(std::uint32_t start, const Vec3& centre, double radius,
                         std::vector<std::uint32_t>* triangles = nullptr);

  /// The used vertex nearest to p (the smallest id on ties); UINT32_MAX when none is used.
  /// The first call builds a grid of side `cell`, kept for the later calls.
  std::uint32_t nearest_vertex(const Vec3& p, double cell);

  /// One used vertex per cell of a grid of side `cell` (the smallest id), by cell.
  std::vector<std::uint32_t> spread_vertices(double cell) const;

  const TriangleMesh& mesh() const { return mesh_; }

 private:
  const TriangleMesh& mesh_;
  std::vector<std::uint32_t> across_;  // by corner: the triangle across its edge to the next
  std::vector<std::uint32_t> first_;   // each vertex's run in star_
  std::vector<std::uint32_t> star_;    // the triangles of each vertex
  std::vector<char> closed_;           // every edge at the vertex has a triangle across
  std::vector<std::uint32_t> in_patch_, counted_;  // stamps of the current query
  std::uint32_t stamp_ = 0;
  std::vector<std::uint32_t> stack_, patch_;
  // The handle count's state: border corners walked, flood owners (loop + 1, by stamp)
  std::vector<std::uint32_t> walked_, owner_stamp_, owner_;
  int count_handles(int euler_characteristic, int& loops);
  // nearest_vertex's grid: used vertices by cell key, the cell side and the grid's origin
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cells_;
  double cell_ = 0.0;
  Vec3 origin_;
};

/// The input's narrow places at scale `radius`: patches at the vertices spread_vertices
/// (radius / 4) picks, centred there, that hold or are passed through by a handle. Points
/// `radius` apart cannot tell S's topology there.
struct NarrowPlace {
  std::uint32_t seed;  ///< the vertex the patch starts from and is centred at
  int handles;
  std::vector<std::uint32_t> vertices;  ///< the patch's vertices, ascending
};
std::vector<NarrowPlace> narrow_places(const TriangleMesh& mesh, double radius);

}  // namespace rdmesh
