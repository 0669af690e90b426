#pragma once
// The user's feature polylines laid into a triangle mesh (internal to the engine, for
// detect_features): every point inserted as a vertex, every segment traced across the
// triangles, so that each polyline is a chain of the mesh's edges.

#include <array>
#include <cstdint>
#include <vector>

#include "rdmesh/features.h"
#include "rdmesh/mesh.h"

namespace rdmesh {

struct PolylineEdit {
  TriangleMesh mesh;
  std::vector<std::uint32_t> triangle_origin;  // #F: the input triangle of each
  std::vector<std::array<std::uint32_t, 2>> user_edges;  // (lo, hi), lo < hi, sorted, unique
};

/// Lays options.polylines into `mesh` (validated: indices in range, three distinct
/// vertices, finite coordinates). Points within kPolylineOnSurface × the diagonal of the
/// surface are projected onto it and inserted (snapped to a vertex or an edge within that
/// distance, else splitting the triangle); each segment is traced from its first end along
/// the section of the surface by the plane through both ends that holds the surface's mean
/// normal at them, inserting a vertex at every edge it crosses.
/// \throws InvalidInputError naming the polyline and the point or segment (see
///         detect_features).
PolylineEdit insert_polylines(const TriangleMesh& mesh, const FeatureOptions& options);

/// Polyline points farther than this fraction of the bounding-box diagonal from the surface
/// are refused: points computed on the mesh and written with 17 digits lie within about
/// 1e-16 of its coordinates, while points written with 7 (single precision) can be 1e-7 off
/// and are refused rather than guessed at. The same distance snaps a point to a vertex or an
/// edge within it, and counts a vertex within it of a segment's cutting plane as on the
/// plane, so that no edge shorter than it is made.
constexpr double kPolylineOnSurface = 1e-9;

}  // namespace rdmesh
