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
  /// The curve segments sampled: the polylines' segments of nonzero length (for
  /// crease_distance, the sharp input edges).
  std::size_t segments = 0;
  double length = 0.0;  ///< the total length of those segments
  Vec3 max_at;          ///< the sample at distance `max` (the first in sample order)
  Vec3 max_nearest;     ///< its nearest point on an output edge
};

/// The distance from the sharp creases of `input` to the edges of `output`: the curves of
/// Kind::Sharp that detect_features(input, {.angle_deg = angle_deg}) finds (edges of two
/// triangles whose normals, made consistent across the edge, are more than `angle_deg`
/// apart; see detect_features for zero-area triangles), measured by curve_distance. Each
/// crease edge is one segment, so it is sampled at most `spacing` apart along its length
/// (ceil(length / spacing) equal pieces), and each input vertex on a crease once.
/// Border and non-manifold edges are not creases (curve_polylines gives them).
/// \param input   the surface whose creases are measured (indexed; detect_features' \pre)
/// \param angle_deg  the sharpness threshold, degrees, in (0, 180); 60 as MeshJob's default
/// \param output  the mesh measured; with no triangle, every distance is +infinity
/// \param spacing the largest distance between consecutive samples, > 0 (the benchmark
///                and FeatureQuality use ε / 50)
/// \param threads 0: all; the result does not depend on it
/// 	hrows InvalidInputError when `angle_deg` is outside (0, 180), `spacing` is not positive
///         and finite, an index of either mesh is out of range, a coordinate is not finite,
///         or the sampling would make more than 1e8 samples.
CurveDistance crease_distance(const TriangleMesh& input, double angle_deg,
                              const TriangleMesh& output, double spacing, int threads = 0);

/// The distance from the polylines `curves` (each its points in order; a closed one
/// repeats its first point at the end) to the edges of `output`. Each segment between
/// consecutive points is sampled at most `spacing` apart (ceil(length / spacing) equal
/// pieces, their inner ends), and every point of the polylines once (points equal to the
/// last bit count once, so curves that share an end sample it once); each sample's
/// distance to the nearest output edge is measured (a hashed uniform grid over the
/// output's edges, searched ring by ring around the sample until no nearer edge can
/// remain: exact up to rounding). Deterministic: the result does not depend on `threads`.
/// 	hrows InvalidInputError when `spacing` is not positive and finite, a point is not
///         finite, an index of `output` is out of range or a coordinate of it is not finite,
///         or the sampling would make more than 1e8 samples.
CurveDistance curve_distance(const std::vector<Polyline>& curves, const TriangleMesh& output,
                             double spacing, int threads = 0);

/// The curves of `features` as polylines of the points of `features.mesh`: all of them, or
/// only those of `kind`. What curve_distance measures for FeatureQuality::curve_distance_*
/// (all curves) and for an open input's border (Kind::Border).
std::vector<Polyline> curve_polylines(const FeatureSet& features);
std::vector<Polyline> curve_polylines(const FeatureSet& features, FeatureCurve::Kind kind);

}  // namespace rdmesh
