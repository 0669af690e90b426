#pragma once
/// \file solid.h
/// Solid mode: the surface meshed is the boundary of the solid a closed (possibly
/// self-intersecting, overlapping) triangle mesh encloses, {x : winding number(x) ≥ 1/2},
/// not the triangle mesh itself. Where two sheets cross, the parts buried inside the solid
/// are not surface.
///
/// Three pieces, in three targets:
///  - `orient_for_solid` (rdmesh::core): makes the winding number mean what the user meant,
///    from each component's nesting depth;
///  - `make_solid_oracle` (rdmesh::oracle_solid): the SurfaceOracle the refiner uses, a
///    winding-number filter over the Embree oracle;
///  - `solid_boundary_reference` (rdmesh::verify): the same boundary computed another way
///    (the input's triangles split exactly where they meet, buried pieces removed by exact
///    winding numbers), for `verify` and for the solid's topology.

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "rdmesh/mesh.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/oracle.h"

namespace rdmesh {

/// The input with each component's orientation fixed for the solid it bounds.
struct SolidOrientation {
  TriangleMesh mesh;                  ///< same vertices and triangles, some flipped
  std::vector<int> nesting_depth;     ///< per component (component_ids order)
  std::vector<bool> flipped;          ///< per component: its triangles were reversed
  std::size_t flipped_components = 0;
  /// Triangles turned to agree with their neighbours before the components were oriented
  /// (in each patch joined by two-triangle edges, the orientation most of them had wins).
  std::size_t reoriented_triangles = 0;
  /// Holes closed (loops of border edges, each capped by a cone from its centroid; the cone
  /// triangles are appended to `mesh`, the apexes to its vertices), their border edges and
  /// the area of the cones.
  std::size_t holes_closed = 0;
  std::size_t hole_edges = 0;
  double hole_area = 0.0;
  /// Pairs of components whose triangles meet (they overlap or touch), sorted.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> intersecting_components;
};

/// First makes the orientation consistent across every edge of exactly two triangles
/// (turning the fewer triangles of each patch), then closes the holes: each loop of edges
/// where the triangles do not cancel is capped by a cone from its centroid (a flat hole by
/// its flat patch), so that the winding number is an integer everywhere — the solid of a
/// surface with small gaps is that of the surface with the gaps closed across. Then orients
/// every edge-connected
/// component of `mesh` by its nesting depth: the number of
/// other components that enclose it entirely (every one of its vertices inside, exact
/// parity test, and no contact between the two). A component at even depth is made to
/// enclose a positive volume (normals out), one at odd depth a negative one (a cavity).
/// So an inside-out component standing alone is turned right way out, a shell inside a
/// shell bounds the material between them whichever way the input oriented it, and
/// overlapping components (depth 0, touching) all point outward and their union is the
/// solid.
/// An edge shared by three or more triangles (two parts exported touching along an edge)
/// joins them into one component but links none of them for the orientation: which of them
/// continue each other is not decided, and the winding number does not depend on it.
/// \throws InvalidInputError when triangles joined by two-triangle edges cannot be oriented
///         consistently (a one-sided band), or when the holes' cones would add more than 5%
///         to the surface's area (an open surface, not one with small gaps).
SolidOrientation orient_for_solid(TriangleMesh mesh);

/// What the solid oracle found out about its input at construction.
struct SolidInputInfo {
  std::size_t triangles = 0;
  std::size_t buried_triangles = 0;         ///< no sample of the triangle is on the boundary
  std::size_t partly_buried_triangles = 0;  ///< some samples are, some are not
  double boundary_area = 0.0;               ///< estimated from the samples of each triangle
  /// Crossing segments of two sheets whose outward normals are more than 90 degrees apart,
  /// on the boundary: narrow grooves, reported as sharp creases.
  std::size_t groove_segments = 0;
};

/// The solid-boundary oracle. Its hits are the crossings of an input triangle where the
/// winding number steps between 0 and 1 (inside on one side, outside on the other), with the
/// normal pointing out of the solid.
class SolidSurfaceOracle : public SurfaceOracle {
 public:
  virtual const SolidInputInfo& solid_info() const = 0;
};

struct SolidOracleOptions {
  EmbreeOracleOptions embree;
  /// The solid boundary's topology, when known (e.g. from `solid_boundary_reference`): the
  /// refiner's topology repair then aims at it.
  std::optional<SurfaceTopology> topology;
};

/// Solid-boundary oracle over `oriented` (the mesh of `orient_for_solid`). The winding
/// number of a point is the signed count of the crossings of a ray from it (Embree, each
/// hit recomputed in double precision), the majority of up to three rays; along a query
/// segment it then changes by ±1 at each input crossing, so one winding number per segment
/// (only for segments that meet the input at all) classifies every crossing.
/// \throws as make_embree_oracle.
std::unique_ptr<SolidSurfaceOracle> make_solid_oracle(TriangleMesh oriented,
                                                      const SolidOracleOptions& options = {});

/// The boundary of the solid computed independently of the oracle. `oriented` is taken as a
/// soup of oriented triangles (edges of three or more triangles and copies of a point are
/// allowed; flat triangles are left out). Each triangle that meets another other than at
/// shared corners or along a shared edge is split where they meet (exact intersections,
/// an exact constrained Delaunay triangulation in its plane, the pieces rounded to double
/// once), so that no two pieces cross; each piece, and each triangle that needed no split,
/// is kept when the exact winding number is 0 just in front of it and 1 or more just behind
/// it (signed ray crossings with exact predicates through a CGAL AABB tree), once where
/// coplanar triangles overlap facing the same way; copies of the crossing-curve points are
/// merged. Enclosed air pockets are cavities: their walls are kept.
/// \throws InvalidInputError when no part of the input is on the boundary, or when CGAL
///         cannot complete the splitting (the message says so).
TriangleMesh solid_boundary_reference(const TriangleMesh& oriented);

}  // namespace rdmesh
