#pragma once
// Internal: a window on the refiner's dual-edge construction, for unit tests only.

#include <array>
#include <cstdint>
#include <vector>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/oracle.h"

namespace rdmesh::detail {

/// One finite facet of the Delaunay triangulation of given points, as the refiner sees it.
struct FacetDual {
  std::array<std::uint32_t, 3> vertices;  ///< indices into the points, ascending
  bool ray = false;           ///< one of the two cells is infinite: the dual is a ray
  std::array<Vec3, 2> cell_circumcenters;  ///< [1] unset when `ray`
  Vec3 finite_opposite;       ///< when `ray`: the fourth vertex of the finite cell
  bool has_dual = false;      ///< the dual meets the clip box
  Segment3 dual;              ///< the dual clipped to the box, when has_dual
  bool restricted = false;
  Vec3 center;                ///< surface Delaunay ball centre, when restricted
  double radius = 0.0;
};

/// Builds the Delaunay triangulation of `points` (distinct, spanning a volume) and
/// reports every finite facet's dual and its meeting with the surface of `oracle`.
std::vector<FacetDual> probe_facet_duals(const std::vector<Vec3>& points,
                                         const SurfaceOracle& oracle);

/// The Delaunay triangulation of `points` built one point at a time through the refiner's
/// own insertion (its conflict search and its construction of the new cells; the points
/// before the triangulation spans a volume go through CGAL), beside CGAL's own incremental
/// build of the same points in the same order. Cells as ascending point indices, sorted.
struct InsertionProbe {
  bool valid = false;  ///< CGAL's is_valid() of the refiner's triangulation (combinatorics and the empty spheres)
  std::vector<std::array<std::uint32_t, 4>> cells;      ///< the refiner's finite cells
  std::vector<std::array<std::uint32_t, 4>> reference;  ///< CGAL's
};
InsertionProbe probe_insertions(const std::vector<Vec3>& points, const SurfaceOracle& oracle);

/// For each query in turn, the index of the point the refiner's nearest-vertex walk (the
/// one of the topology repair's scan of the samples) finds in the Delaunay triangulation
/// of `points`, each walk starting where the last one ended.
std::vector<std::uint32_t> probe_nearest_vertices(const std::vector<Vec3>& points,
                                                  const std::vector<Vec3>& queries,
                                                  const SurfaceOracle& oracle);

/// The refinement of `oracle` to `criteria` (on `threads` threads) with each decision of
/// its kept balls checked: a facet on the boundary of an insertion's hole whose dual met S
/// once is decided from that crossing, without a query (RefinementStats::
/// oracle_queries_spared); here the oracle is asked too, and the answers compared.
struct KeptBallCheck {
  std::size_t kept = 0;           ///< decided still restricted, with the same ball
  std::size_t lost = 0;           ///< decided no longer restricted
  std::size_t disagreements = 0;  ///< decisions the oracle's answer contradicts
  double max_radius_error = 0.0;  ///< largest relative difference of the kept squared radii
};
KeptBallCheck probe_kept_balls(const SurfaceOracle& oracle, const Criteria& criteria,
                               int threads);

}  // namespace rdmesh::detail
