#pragma once
// Geometry shared by the two mesh oracles (Embree and CGAL AABB tree): the double-precision
// segment–triangle crossing classified with exact predicates, point–triangle closest point,
// hit deduplication, vertex→triangle adjacency, and the queries that do not need a spatial
// index (initial points, surface samples, area, topology). Internal to the oracle targets:
// no public header includes this one.

#include <cstddef>
#include <cstdint>
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>
#include <string>
#include <vector>

#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"

namespace rdmesh::mesh_queries {

/// Where the closed segment [a, b] crosses the closed triangle (p, q, r).
struct Crossing {
  double t = 0.0;  ///< a + t (b − a), t ∈ [0, 1]
  Vec3 point;
  /// The crossing is on an edge or a vertex of the triangle (or an end of the segment is on
  /// its plane): the triangles around it cross there too.
  bool on_boundary = false;
};

/// The crossing of segment [a, b] with triangle (p, q, r), if any.
///
/// Classification (exact, CGAL::orientation on Epick): a and b are on opposite sides of
/// the triangle's plane, and the line (a, b) does not pass strictly outside one edge while
/// strictly inside another, i.e. orient(a,b,p,q), orient(a,b,q,r), orient(a,b,r,p) are not
/// of strictly mixed signs. An end exactly on the plane counts as lying on the side a fixed
/// direction points to (so it is on the same side for every segment it ends). Crossings
/// through an edge or a vertex count (both triangles of an edge report them). A segment in
/// the plane of the triangle (both ends on it), or a degenerate triangle, gives no crossing
/// (grazing).
///
/// Construction (double): t = v_a / (v_a − v_b) with v_x the signed volume of (p, q, r, x),
/// clamped to [0, 1] and exactly 0 or 1 when an end is exactly on the plane; the point
/// a + t (b − a) lies on the plane to rounding, and is replaced by the nearest point of the
/// triangle when it lies off the triangle by more than rounding (a segment lying in the
/// plane to rounding, where t means nothing).
std::optional<Crossing> segment_triangle_crossing(const Vec3& a, const Vec3& b, const Vec3& p,
                                                  const Vec3& q, const Vec3& r);

using rdmesh::closest_point_on_triangle;  // in geometry.h

/// (b − a) × (c − a) normalised: the outward normal of a triangle oriented as the mesh
/// orients it; the zero vector for a degenerate triangle.
Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c);

/// Sorts `hits` by t and reports each physical crossing once: a hit is dropped when its
/// triangle already produced a hit, or when it is within `merge_distance` of the previous
/// kept hit (a crossing through an edge or a vertex is found on every triangle around it).
/// Ties in t are broken by primitive id, so the result does not depend on the input order.
void sort_and_merge_hits(std::vector<SurfaceHit>& hits, double merge_distance);

/// Triangles around each vertex, in compressed-row form: the triangles of vertex v are
/// `triangles[offsets[v] .. offsets[v+1])`, ascending.
struct VertexTriangles {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> triangles;
};
VertexTriangles vertex_triangles(const TriangleMesh& mesh);

/// Farthest-point sampling over the vertices of each edge-connected component: the first
/// point of a component is a vertex picked by std::mt19937_64 seeded with `seed` (mixed
/// with the component id), then each next point is the vertex farthest from those already
/// picked. Fewer than `per_component` points only when the component has fewer distinct
/// vertex positions. Components in order of their first triangle.
std::vector<Vec3> farthest_point_initial_points(const TriangleMesh& mesh,
                                                std::size_t per_component, std::uint64_t seed);

/// All vertices of `mesh` (used by a triangle) followed by, for each triangle, the points
/// of its barycentric grid with n = ceil(longest edge / spacing) subdivisions (the corners
/// excepted). Every point of the mesh is within spacing / √3 of a sample: a point of a grid
/// cell (a copy of the triangle scaled by 1/n, longest edge ≤ spacing) is at most the
/// cell's longest edge / √3 from one of its corners. Points on an edge shared by two
/// triangles may appear twice. Deterministic.
/// \throws InvalidInputError unless spacing > 0 and finite.
std::vector<Vec3> mesh_surface_samples(const TriangleMesh& mesh, double spacing);

/// Genus of each component, or nullopt when a component is not a closed manifold (then
/// genus is not defined by χ alone).
std::optional<SurfaceTopology> mesh_surface_topology(const TriangleMesh& mesh);

/// Throws InvalidInputError (with the face id) when `mesh` has no triangle, an index out of
/// range or a non-finite coordinate (with the vertex id).
void validate_mesh(const TriangleMesh& mesh, const std::string& who);

/// Sharp crease segments where two sheets meet at a wedge narrower than 90 degrees (an
/// input edge whose triangles' normals are more than 90 degrees apart, or the crossing of
/// two sheets), each with its wedge angle and the bisector plane's normal, and a uniform
/// grid over them for nearest-point queries. Shared by the mesh oracles (input creases) and
/// the solid oracle (grooves between crossing sheets).
class CreaseIndex {
 public:
  struct Nearest {
    std::uint32_t crease;
    Vec3 point;
  };
  /// Adds the crease [a, b] between sheets with unit outward normals na and nb.
  void add(const Vec3& a, const Vec3& b, const Vec3& na, const Vec3& nb);
  /// Builds the grid (call once, after the last add): cells as long as the mean crease
  /// segment, at least `min_cell`, counted from `origin`; and the index of the creases
  /// `mirror` reflects across, those with a wedge in [mirror_min_wedge_deg,
  /// mirror_max_wedge_deg] (by default none: an index for nearest points and polylines only).
  void build(const Vec3& origin, double min_cell, double mirror_min_wedge_deg = 0.0,
             double mirror_max_wedge_deg = kNoMirror);
  std::size_t size() const { return segments_.size(); }
  /// The creases chained into polylines (a closed one ends where it starts), those with a
  /// segment narrower than `narrower_than_deg` (all by default).
  std::vector<std::vector<Vec3>> polylines(
      double narrower_than_deg = std::numeric_limits<double>::infinity()) const;
  /// The crease nearest to p within `radius` and its point nearest to p (ties: lowest id).
  std::optional<Nearest> nearest(const Vec3& p, double radius) const;
  /// `p` mirrored across a crease in build's mirror range near it, brought onto
  /// the surface by `closest` (see SurfaceOracle::mirror_across_sharp_crease): the
  /// reflection in the wedge's bisector plane through the nearest crease point, for points
  /// within kMirrorReach × scale / sin(wedge) of it (where the other sheet is nearer than a
  /// ball radius); none when the surface point is more than kMirrorOffSurface × p's
  /// distance to the crease from the reflection (the sheets curve away there).
  /// Creases with a wedge outside build's mirror range are left alone.
  std::optional<Vec3> mirror(const SurfaceOracle& closest, const Vec3& p, double scale) const;

  /// build's default upper end of the mirror range: below any wedge, so nothing is mirrored.
  static constexpr double kNoMirror = -1.0;
  /// An input's own creases are mirrored across up to this wedge (MeshOracleBase). Measured
  /// on the shared meshes turned by 1.3e-7 to 5.2e-7 rad (4 turns of 11 meshes at 0.5% and
  /// 1% of the diagonal with a facet distance of 0.1%): up to 40 degrees, hand at 0.5%
  /// ended NotManifold in 3 of 4 turns (24k abandoned manifold repairs next to its 41° and
  /// 46° creases, beside a 2.1° fold); up to 50, 88 of 88 converge, hand and femur with
  /// 1–5% more vertices, the 9 others unchanged. Wider is worse: up to 60 femur at 0.5%
  /// ends NotManifold (its creases of 50–60°), up to 90 hand and femur do in most runs.
  static constexpr double kMirrorMaxInputWedgeDeg = 50.0;
  /// Input creases narrower than this are not mirrored across (MeshOracleBase): in a
  /// triangle mesh they are folds of a few slivers rather than blades (hand: two edges of
  /// 2.1°), and mirroring there fed the angle repairs without end (hand at 1% with a facet
  /// distance of 0.1%: 79k vertices at the budget, 11k vertices converged without).
  static constexpr double kMirrorMinInputWedgeDeg = 15.0;
  static constexpr double kMirrorReach = 2.0;
  static constexpr double kMirrorOffSurface = 0.25;

 private:
  std::array<long, 3> cell(const Vec3& p) const;
  static std::uint64_t key(const std::array<long, 3>& c);
  std::vector<std::array<Vec3, 2>> segments_;
  std::vector<double> wedge_deg_;
  std::vector<Vec3> mirror_normal_;  // unit normal of each crease's bisector plane
  double mirror_min_wedge_deg_ = 0.0, mirror_max_wedge_deg_ = kNoMirror;
  // The creases in the mirror range alone: where none lies within a query's radius, the
  // nearest crease is none of them, and mirror answers without the full search (most
  // creases of a CAD model are right angles, and most insertions ask).
  std::unique_ptr<CreaseIndex> mirrorable_;
  Vec3 origin_;
  double cell_ = 1.0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
};

/// The part of SurfaceOracle that needs no spatial index, shared by the mesh oracles.
/// Holds the mesh and the quantities computed once from it.
class MeshOracleBase : public SurfaceOracle {
 public:
  /// \throws InvalidInputError (see validate_mesh).
  MeshOracleBase(TriangleMesh mesh, const std::string& who);

  Box3 bounding_box() const override { return box_; }
  std::vector<Vec3> initial_points(std::size_t per_component,
                                   std::uint64_t seed) const override;
  std::vector<Vec3> surface_samples(double spacing) const override;
  double area() const override { return area_; }
  std::optional<SurfaceTopology> topology() const override { return topology_; }
  std::optional<Vec3> nearest_sharp_crease_point(const Vec3& p, double radius) const override;
  /// Mirrors across the input's blades and grooves narrower than
  /// CreaseIndex::kMirrorMaxInputWedgeDeg and at least kMirrorMinInputWedgeDeg (CreaseIndex::mirror).
  std::optional<Vec3> mirror_across_sharp_crease(const Vec3& p, double scale) const override;
  /// The input's edges of exactly two triangles whose normals (made consistent as for the
  /// sharp creases) are more than kFeatureTurnDeg apart, sampled.
  std::vector<Vec3> feature_samples(double spacing) const override;
  static constexpr double kFeatureTurnDeg = 30.0;
  static constexpr double kFeatureCosTurn = 0.86602540378443865;  // cos(kFeatureTurnDeg)
  /// Number of sharp crease edges found in the input.
  std::size_t sharp_crease_edges() const { return creases_.size(); }

  const TriangleMesh& mesh() const { return mesh_; }
  const TriangleMesh* triangle_mesh() const override { return &mesh_; }

 protected:
  /// Hits closer than this are one physical crossing: 1e-10 × the bounding box diagonal,
  /// far above the rounding of a crossing recomputed on two triangles of one edge (~1e-16
  /// relative) and far below any feature a mesher resolves.
  double merge_distance() const { return merge_distance_; }
  /// Unit normal of input triangle `t`, as oriented.
  Vec3 normal_of(std::uint32_t t) const { return normals_[t]; }
  std::string size_text() const;

 private:
  TriangleMesh mesh_;
  Box3 box_;
  double area_ = 0.0;
  double merge_distance_ = 0.0;
  std::optional<SurfaceTopology> topology_;
  std::vector<Vec3> normals_;
  CreaseIndex creases_;  // input edges whose triangles' normals are > 90 degrees apart
  std::vector<std::array<std::uint32_t, 2>> feature_edges_;  // > kFeatureTurnDeg apart
  void find_sharp_creases();
};

}  // namespace rdmesh::mesh_queries
