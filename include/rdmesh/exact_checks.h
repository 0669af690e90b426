#pragma once
/// \file exact_checks.h
/// Checks with exact predicates (CGAL), for certificates and tests.

#include <array>
#include <cstdint>
#include <optional>
#include <utility>

#include "rdmesh/mesh.h"

namespace rdmesh {

/// A pair of triangles of `mesh` that intersect other than in a shared vertex or a shared
/// edge, if any (CGAL Polygon_mesh_processing's rules, exact predicates). Shared means the
/// same vertex index: two vertices at the same place touch. Works on any triangle soup
/// (non-manifold, unoriented). Returns the smallest such pair (first < second, in
/// lexicographic order), so the answer is deterministic; a degenerate (zero-area) triangle t
/// is reported as (t, t), as CGAL does.
/// \throws InvalidInputError on an index out of range or a non-finite coordinate.
std::optional<std::pair<std::uint32_t, std::uint32_t>> find_self_intersection(
    const TriangleMesh& mesh);

}  // namespace rdmesh
