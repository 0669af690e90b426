#pragma once
/// \file lfs.h
/// An estimate of the local feature size at the vertices of a triangle mesh: the size field
/// of `--lfs F`, ε(x) = F × lfs(x) (SizeField, limit_sizes).
///
/// The local feature size lfs(x) of a surface S at x is the distance from x to the medial
/// axis of S (Amenta–Bern 1999); Boissonnat–Oudot's surface Delaunay refinement keeps the
/// topology when every surface Delaunay ball B(c, r) has r ≤ F × lfs(c) for F small enough
/// (their proofs ask F of the order of 0.1; in practice 0.3–0.5 keeps thin parts). A
/// triangle mesh has no medial axis worth the name (it reaches every convex edge), so the
/// estimate is of the smooth surface the mesh stands for, side by side of its sharp edges:
///
///   1. **Tangent balls (curvature).** A medial ball tangent to S at a vertex v, of normal n,
///      holds no point of S; through a point u of S it has radius
///          r(u) = |u − v|² / (2 |(u − v)·n|),
///      so lfs(v) ≤ min r(u) over the vertices u of v's triangles: on a sphere of radius R
///      whose vertices lie on it, R (the shrinking-ball radius of Ma, Bae, Choi and Xia 2012
///      over v's neighbours, on both sides of the tangent plane).
///   2. **Normal rays (thickness and gaps).** The ray from v along −n (and along +n) meets S
///      again at distance d: the tangent ball through that point has radius d/2, so
///      lfs(v) ≤ d/2 (a plate of thickness t: t/2; a gap of width g: g/2). The rays are cast
///      through `rays` (first hits not on v's own triangles, nor grazing a triangle's plane).
///   3. **Sharp edges are not features of the size.** Around v its triangles are split into
///      sectors at the edges whose normals turn by more than `crease_angle_deg` (the
///      feature angle: those edges are kept as curves, each patch meshed on its own); each
///      sector gets its own normal and its own terms 1 and 2, and lfs(v) is the least over
///      its sectors. So a box's lfs is half its thickness, not 0 at its edges; a crease
///      gentler than the angle is curvature, and gives a size of the order of its edges.
///   4. **Lipschitz.** lfs is 1-Lipschitz (Amenta–Bern, Lemma 1): each value is lowered to
///      min_u (lfs(u) + d(u, v)), d along the mesh's edges (limit_sizes with gradation 1),
///      so a thin part's size reaches its surroundings gradually.
///
/// What bounds none of the terms (a flat open sheet alone) is the bounding-box diagonal.
/// Each term is an upper bound on the true lfs of the smooth surface the vertices sample,
/// with exact normals; the normals are averages (by angle) over a sector, so a term errs by
/// the normal's error (on a curved sector of edge h, relative error O(h/R)). Points that lie
/// on S but not at a vertex are not seen: a thin part between two vertices' rays, narrower
/// than the input's own edges, is missed (the refiner's topology repairs remain). Noise at
/// the scale of the edges reads as curvature; bound the sizes below (`--min-size`).
///
/// \cite Amenta, Bern. Surface reconstruction by Voronoi filtering. Discrete & Computational
///       Geometry 22 (1999) 481–504.
/// \cite Boissonnat, Oudot. Provably good sampling and meshing of surfaces. Graphical
///       Models 67 (2005) 405–451.
/// \cite Ma, Bae, Choi, Xia. 3D medial axis point approximation using nearest neighbors and
///       the normal field. The Visual Computer 28 (2012) 7–19.

#include <cstddef>
#include <vector>

#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"

namespace rdmesh {

/// How estimate_lfs works.
struct LfsOptions {
  /// Sectors around a vertex are split at edges whose two triangles' normals are more than
  /// this many degrees apart, in (0, 180): the feature angle (`--features`, 60 by default).
  double crease_angle_deg = 60.0;
  /// Threads (0: TBB's default). The estimate does not depend on it.
  int threads = 0;
};

/// Which term gave each vertex its value.
struct LfsCounts {
  std::size_t curvature = 0;  ///< a tangent ball through a neighbour (term 1)
  std::size_t thickness = 0;  ///< half a normal ray's length (term 2)
  std::size_t lipschitz = 0;  ///< lowered from a neighbour by the 1-Lipschitz bound
  std::size_t unbounded = 0;  ///< none: the bounding-box diagonal
};

/// The estimate, at each vertex of the mesh.
struct LfsEstimate {
  /// #V values, positive and finite (a vertex no triangle uses gets the diagonal).
  std::vector<double> lfs;
  double min = 0.0;  ///< over the vertices triangles use
  double max = 0.0;
  double diagonal = 0.0;  ///< of the mesh's bounding box: the cap
  LfsCounts counts;       ///< over the vertices triangles use, coincident ones once each
  std::size_t rays = 0;   ///< normal rays cast
};

/// lfs at every vertex of `mesh`, as the file comment says. Vertices at the same
/// coordinates are one point (an STL's copies of a corner): they share their triangles and
/// get the same value. Deterministic: the same values, to the bit, for any thread count.
/// \param mesh #V vertices, #F triangles; degenerate triangles are ignored.
/// \param rays an oracle over exactly `mesh` (its primitive ids are `mesh`'s triangle ids),
///        for the normal rays; its answers must not depend on the thread count (the exact
///        AABB oracle's do not).
/// \pre coordinates finite, indices valid.
/// \throws CriteriaError when the crease angle is not in (0, 180).
/// \throws InvalidInputError when the mesh has no triangle of positive area.
LfsEstimate estimate_lfs(const TriangleMesh& mesh, const SurfaceOracle& rays,
                         const LfsOptions& options = {});

}  // namespace rdmesh
