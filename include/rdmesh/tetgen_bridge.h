#pragma once
/// \file tetgen_bridge.h
/// Tetrahedral meshing of a closed surface by TetGen 1.5, in-process (target rdmesh::tetgen,
/// linked with Debian's libtet), and measurements of the tetrahedral mesh. No TetGen type
/// appears here.

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

#include "rdmesh/export.h"
#include "rdmesh/mesh.h"

namespace rdmesh {

/// TetGen stopped with an error code (its `terminatetetgen`); the message gives TetGen's
/// meaning of the code.
class TetgenError : public std::runtime_error {
 public:
  TetgenError(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

/// TetGen's meaning of one of its error codes (see terminatetetgen in tetgen.h): 1 out of
/// memory, 2 internal error, 3 self-intersection, 4 small feature size, 5 two very close
/// facets, 10 input error.
std::string tetgen_error_meaning(int code);

struct TetgenOptions {
  /// Quality switches added to `pY` (TetGen's syntax without the dash), e.g. "q1.414a0.1".
  std::string switches = "q1.414";
  /// Adds `Q` (TetGen prints nothing). When false, TetGen prints its progress on stdout.
  bool quiet = true;
};

/// The problem with user switches, if any: only quality, volume, tolerance, optimisation and
/// verbosity switches (letters q a A T O o S M V C and numbers) are accepted, since the others
/// change what TetGen reads or returns.
std::optional<std::string> check_tetgen_switches(const std::string& switches);

/// The full switch string passed to TetGen: "pYA" + the user's switches + "Q" when quiet.
/// `-p` meshes the surface as a piecewise linear complex, `-Y` keeps its facets as they are
/// (no Steiner point on the boundary), `-A` numbers the tetrahedra by region.
std::string tetgen_switches(const TetgenOptions& options);

/// Tetrahedralizes the solid bounded by `surface` with TetGen: one facet per triangle with
/// marker component + 1, the holes and regions of `regions` (region i + 1 at
/// `regions.region_components[i]`). Returns the tetrahedra (positively oriented), their
/// region, and TetGen's boundary faces with their markers.
/// \pre `regions == find_solid_regions(surface)`.
/// \throws TetgenError when TetGen fails (it throws an int) or rejects the switches.
/// \throws InvalidInputError when `check_tetgen_switches` finds a problem.
TetMesh tetrahedralize(const TriangleMesh& surface, const SolidRegions& regions,
                       const TetgenOptions& options = {});

/// Same, with the facet markers patch + 1 (`labels.facet_patch`), so that the boundary
/// faces' markers are the patches of the surface's triangles they are (TetGen copies a
/// facet's marker to its faces, and `-Y` keeps each triangle one face). The curves play no
/// part. `options` has no default, so that `tetrahedralize(s, r, {})` stays the call
/// above.
/// \pre `regions == find_solid_regions(surface)`.
/// \throws InvalidInputError when a triangle's index is out of range, when
///         `check_surface_labels(surface, labels)` finds a problem, or when
///         `check_tetgen_switches` does; TetgenError as above.
TetMesh tetrahedralize(const TriangleMesh& surface, const SolidRegions& regions,
                       const SurfaceLabels& labels, const TetgenOptions& options);

/// Quality of a tetrahedral mesh. The radius-edge ratio is circumradius / shortest edge
/// (√6/4 ≈ 0.612 for the regular tetrahedron); the dihedral angles are the six per
/// tetrahedron, histogram in 10° bins [0, 10), [10, 20), …, [170, 180].
struct TetQuality {
  std::size_t tetrahedra = 0;
  double min_radius_edge_ratio = 0.0;
  double max_radius_edge_ratio = 0.0;
  double mean_radius_edge_ratio = 0.0;
  double min_dihedral_deg = 0.0;
  double max_dihedral_deg = 0.0;
  std::array<std::size_t, 18> dihedral_histogram{};
  double volume = 0.0;  ///< sum of the tetrahedra's volumes
};

TetQuality measure_tet_mesh(const TetMesh& mesh);

/// Whether the boundary of the tetrahedral mesh is the surface, compared as places
/// (coordinates), not indices.
struct BoundaryComparison {
  std::size_t surface_vertices_missing = 0;  ///< surface vertices not on the boundary
  std::size_t extra_boundary_vertices = 0;   ///< boundary vertices not in the surface
  std::size_t surface_facets_missing = 0;    ///< surface triangles not boundary faces
  std::size_t extra_boundary_faces = 0;      ///< boundary faces not surface triangles
  bool vertices_preserved() const {
    return surface_vertices_missing + extra_boundary_vertices == 0;
  }
  bool facets_preserved() const { return surface_facets_missing + extra_boundary_faces == 0; }
  bool preserved() const { return vertices_preserved() && facets_preserved(); }
};

BoundaryComparison compare_boundary(const TriangleMesh& surface, const TetMesh& mesh);

}  // namespace rdmesh
