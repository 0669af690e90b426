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
/// edge, if any (CGAL Polygon_mesh_processing, exact predicates).
std::optional<std::pair<std::uint32_t, std::uint32_t>> find_self_intersection(
    const TriangleMesh& mesh);

}  // namespace rdmesh
