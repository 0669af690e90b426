#pragma once
/// \file feature_measures.h
/// How closely an output mesh follows the feature curves of its input: the distance from
/// points sampled along the input's sharp creases (or along any polylines: borders, the
/// user's curves) to the nearest edge of the output. A mesh that keeps a crease as a chain
/// of its own edges is at distance 0 from it (to rounding); a mesh that cuts the crease off
/// is as far from it as the cut is deep. The benchmark and the mesher's report use this one
/// definition (FeatureQuality::curve_distance_mean and _max).

#include <cstddef>
#include <vector>

#include "rdmesh/features.h"
#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"

namespace rdmesh {

/// Distances from the samples of some curves to the nearest output edge (a closed
/// segment between the two vertices of an edge of an output triangle).
struct CurveDistance {
  double mean = 0.0;  ///< over the samples; 0 when there are none
  double max = 0.0;   ///< over the samples; 0 when there are none
  std::size_t samples = 0;
  /// The curve segments sampled: for crease_distance the sharp input edges, for
  /// curve_distance the polylines' segments of nonzero length.
  std::size_t segments = 0;
  double length = 0.0;  ///< the total length of those segments
  Vec3 max_at;          ///< the sample at distance `max` (the first in sample order)
  Vec3 max_nearest;     ///< its nearest point on an output edge
};

/// The distance from the sharp creases of `input` to the edges of `output`.
///
/// A crease is an edge of exactly two input triangles whose unit normals are more than
/// `angle_deg` apart, the normals made consistent first as detect_features makes them:
/// when the two triangles run along the edge the same way (one is turned against the
/// other), the second's normal is reversed, so a turned triangle makes no crease. A
/// triangle whose height is below 1e-12 of its longest edge has no normal of its own, and
/// its edges are not creases. Each crease is sampled at most `spacing` apart along its
/// length, ends included (ceil(length / spacing) equal pieces; each input vertex once),
/// and each sample's distance to the nearest output edge is measured (a uniform grid over
/// the output's edges, searched ring by ring until no nearer edge can remain; exact up
/// to rounding). Border and non-manifold edges are not creases (see curve_distance).
/// Deterministic: the result does not depend on `threads` (0: all).
/// \param input   the surface whose creases are measured (indexed, any orientation)
/// \param angle_deg  the sharpness threshold, degrees, in (0, 180); 60 as detect_features
/// \param output  the mesh measured; with no triangle, every distance is +infinity
/// \param spacing the largest distance between consecutive samples, > 0 (the benchmark
///                and the report use ε / 50)
/// \throws InvalidInputError when `angle_deg` is outside (0, 180), `spacing` is not positive
///         and finite, an index of either mesh is out of range, a coordinate is not finite,
///         or the sampling would make more than 1e8 samples.
CurveDistance crease_distance(const TriangleMesh& input, double angle_deg,
                              const TriangleMesh& output, double spacing, int threads = 0);

/// The distance from the polylines `curves` (each its points in order; a closed one
/// repeats its first point at the end) to the edges of `output`, sampled and measured as in
/// crease_distance: each segment at most `spacing` apart, the polylines' points included,
/// a point equal to another polyline point sampled once (so border edges given one
/// polyline each count their shared ends once).
/// \throws InvalidInputError as crease_distance (for the angle: never).
CurveDistance curve_distance(const std::vector<Polyline>& curves, const TriangleMesh& output,
                             double spacing, int threads = 0);

/// The border edges of `mesh` (edges of exactly one triangle), each as a two-point
/// polyline from its lower vertex id to its higher, in order of those ids: what
/// curve_distance measures for an open input's border.
std::vector<Polyline> border_edge_polylines(const TriangleMesh& mesh);

}  // namespace rdmesh
