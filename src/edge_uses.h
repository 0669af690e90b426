// sorted_edge_uses (rdmesh/mesh.h) into a buffer on huge pages, for the engine's own
// topology checks of large meshes (internal to the engine).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "page_arena.h"
#include "rdmesh/mesh.h"

namespace rdmesh {

/// The same uses in the same order as sorted_edge_uses(triangles).
HugeVector<EdgeUse> sorted_edge_uses_on_huge_pages(
    std::span<const std::array<std::uint32_t, 3>> triangles);

}  // namespace rdmesh
