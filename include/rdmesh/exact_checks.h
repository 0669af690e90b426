#pragma once
/// \file exact_checks.h
/// Checks with exact predicates (CGAL), for certificates and tests.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rdmesh/mesh.h"

namespace rdmesh {

/// Checks what every exact check presumes: each index < #V and each coordinate finite.
/// \throws InvalidInputError naming `who`, the offending triangle or vertex.
void check_indices_and_coordinates(const TriangleMesh& mesh, const std::string& who);

/// A pair of triangles of `mesh` that intersect other than in a shared vertex or a shared
/// edge, if any (CGAL Polygon_mesh_processing's rules, exact predicates). Shared means the
/// same vertex index: two vertices at the same place touch. Works on any triangle soup
/// (non-manifold, unoriented). Returns the smallest such pair (first < second, in
/// lexicographic order), so the answer is deterministic; a degenerate (zero-area) triangle t
/// is reported as (t, t), as CGAL does.
/// \throws InvalidInputError on an index out of range or a non-finite coordinate.
std::optional<std::pair<std::uint32_t, std::uint32_t>> find_self_intersection(
    const TriangleMesh& mesh);

/// A pair of triangles that cross: an edge of one passes through the interior of the other
/// (exact predicates). Weaker than `find_self_intersection`: contacts that only touch
/// (a vertex on another triangle's edge, as zero-area seam triangles leave) and degenerate
/// triangles do not count; sheets passing through each other do. The smallest such pair.
/// \throws InvalidInputError as find_self_intersection.
std::optional<std::pair<std::uint32_t, std::uint32_t>> find_crossing(const TriangleMesh& mesh);

/// Like `find_self_intersection`, but only pairs of triangles in different groups count:
/// `group` gives each triangle's group (#F entries, e.g. `component_ids(mesh)`). Degenerate
/// triangles are ignored. Returns the smallest such pair.
/// \pre `group.size() == mesh.triangles.size()`.
/// \throws InvalidInputError as find_self_intersection, or on a wrong `group` size.
std::optional<std::pair<std::uint32_t, std::uint32_t>> find_intersection_between_groups(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& group);

/// `find_self_intersection` for a mesh whose triangles of one group are known to meet only in
/// the vertices and edges they share by index, as the facets of one Delaunay triangulation
/// do (rdmesh's output: one group, or one per patch; see docs/guarantees.md): only pairs of
/// triangles in different groups, and each triangle for degeneracy (reported as (t, t)), are
/// tested. With one group that is a linear pass. The answer is `find_self_intersection`'s
/// whenever the premise holds.
/// \pre `group.size() == mesh.triangles.size()`.
/// \throws InvalidInputError as find_intersection_between_groups.
std::optional<std::pair<std::uint32_t, std::uint32_t>> find_self_intersection_across_groups(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& group);

/// The smallest pair of triangles that cross (as `find_crossing`) within a group, or meet
/// at all (as `find_intersection_between_groups`) across two groups: one pass for both.
/// With `shallow` > 0, a crossing within a group counts only when it is deeper than
/// `shallow`: the piercing edge's ends are both farther than that from the other
/// triangle's plane, and the crossing point farther than that from its edges (crossings
/// that move of less than `shallow` would undo, as the rounding of a zero-area seam
/// triangle's corner leaves). Contacts across groups always count.
/// \pre `group.size() == mesh.triangles.size()`.
/// \throws InvalidInputError as find_intersection_between_groups.
std::optional<std::pair<std::uint32_t, std::uint32_t>> find_crossing_or_contact_between_groups(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& group, double shallow = 0.0);

/// Every pair of groups (g, h), g < h, that have triangles meeting each other (the contacts
/// `find_intersection_between_groups` counts), sorted. Degenerate triangles are ignored.
/// \pre `group.size() == mesh.triangles.size()`.
/// \throws InvalidInputError as find_intersection_between_groups.
std::vector<std::pair<std::uint32_t, std::uint32_t>> intersecting_group_pairs(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& group);

/// Where two triangles cross: the segment they share (computed with exact predicates,
/// endpoints rounded to double).
struct CrossingSegment {
  Vec3 a, b;
  std::uint32_t first = 0, second = 0;  ///< the two triangles, first < second
};

/// The crossing segments of every pair of triangles that cross (as `find_crossing` counts
/// them), sorted by triangle pair: the curves along which the sheets of a self-intersecting
/// surface pass through each other.
/// \throws InvalidInputError as find_self_intersection.
std::vector<CrossingSegment> crossing_segments(const TriangleMesh& mesh);

/// Whether `point` lies inside the solid bounded by the triangles `triangles` of `mesh` (a
/// closed surface; its orientation does not matter), by the parity of the crossings of a ray
/// from `point`, decided with exact orientation predicates. A ray that passes through an edge
/// or a vertex, or runs in a triangle's plane, is discarded for another direction.
/// \pre `point` is not on the surface; indices are valid and coordinates finite.
/// \throws InternalError when no direction out of many is free of degeneracies (the point is
///         on the surface).
bool is_inside_closed_surface(const TriangleMesh& mesh,
                              const std::vector<std::uint32_t>& triangles, const Vec3& point);

}  // namespace rdmesh
