#pragma once
/// \file tetgen_ready.h
/// The TetGen-ready checklist: what a surface must satisfy for `tetgen -pY` to accept it as
/// the boundary of a piecewise linear complex, each item measured on the mesh.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "rdmesh/mesh.h"

namespace rdmesh {

/// The two facets at an edge are *folded* when the angle between them (between the two
/// half-planes they span from the edge, 0° = lying on each other, 180° = flat) is below this.
/// TetGen's tolerance for adjacent facets is 0.1°: the default of its `-p` dihedral angle
/// tolerance is 179.9° (`facet_ang_tol` in tetgen.h), adjacent facets at more than that are
/// taken as one plane. The same 0.1° at the other end, facets lying almost on each other, is
/// where TetGen sees two overlapping facets ("two very close input facets", its code 5, or
/// a self-intersection, code 3).
constexpr double kFoldedFacetAngleDeg = 0.1;

/// Adjacent facets whose angle is above this are nearly coplanar: TetGen merges such facets
/// for its own bookkeeping (harmless with `-Y`); reported for information, never a failure.
constexpr double kNearlyFlatFacetAngleDeg = 180.0 - 0.1;

/// Each item of the checklist, with the counts behind it.
struct TetgenReadiness {
  // Closed 2-manifold.
  std::size_t border_edges = 0;
  std::size_t non_manifold_edges = 0;
  std::size_t non_manifold_vertices = 0;
  bool closed_manifold = false;
  // Consistently oriented, bounding a positive volume (each component encloses a positive
  // volume: its normals point out of it, as rdmesh writes them).
  std::size_t inconsistently_oriented_edges = 0;
  std::size_t components_with_nonpositive_volume = 0;
  double signed_volume = 0.0;  ///< the whole surface's, divergence theorem
  bool oriented_positive_volume = false;
  // No self-intersection (exact predicates).
  std::optional<std::pair<std::uint32_t, std::uint32_t>> intersecting_pair;
  bool no_self_intersection = false;
  // No duplicate or coincident vertices or facets.
  std::size_t coincident_vertices = 0;  ///< vertices at the place of an earlier vertex
  std::size_t duplicate_facets = 0;     ///< facets on the same three places as an earlier one
  std::size_t collapsed_facets = 0;     ///< facets with two corners at one place
  bool no_duplicates = false;
  // No pair of adjacent facets folded onto each other (angle < kFoldedFacetAngleDeg).
  std::size_t folded_edges = 0;
  std::size_t nearly_flat_edges = 0;        ///< angle > kNearlyFlatFacetAngleDeg (information)
  double min_facet_pair_angle_deg = 180.0;  ///< smallest angle between adjacent facets
  bool no_folded_facets = false;
  // Components pairwise disjoint: no shared vertex, no vertex of one at the place of a
  // vertex of another, no triangle of one meeting a triangle of another.
  std::size_t components = 0;
  std::size_t vertices_shared_by_components = 0;
  std::optional<std::pair<std::uint32_t, std::uint32_t>> intersecting_components_pair;
  bool components_disjoint = false;

  /// Every item holds.
  bool ready() const {
    return closed_manifold && oriented_positive_volume && no_self_intersection && no_duplicates &&
           no_folded_facets && components_disjoint;
  }
};

/// Runs the checklist. O(F log F) plus the exact self-intersection test.
/// \throws InvalidInputError on an index out of range or a non-finite coordinate.
TetgenReadiness check_tetgen_ready(const TriangleMesh& mesh);

/// Runs the checklist on a surface rdmesh made: facet f is a face of the Delaunay
/// triangulation `facet_triangulation[f]` (with features, its patch's; an empty vector: every
/// facet of one triangulation, as in the smooth and solid modes). Two facets of one
/// triangulation meet only in the vertices and edges they share (docs/guarantees.md, "The
/// output's TetGen-ready check"), so the self-intersection item tests only pairs of facets of
/// different triangulations, and each facet for degeneracy; every other item is as above.
/// O(F log F).
/// \pre `facet_triangulation` is empty or has #F entries.
/// \throws InvalidInputError as above, or on a wrong `facet_triangulation` size.
TetgenReadiness check_tetgen_ready(const TriangleMesh& mesh,
                                   const std::vector<std::uint32_t>& facet_triangulation);

}  // namespace rdmesh
