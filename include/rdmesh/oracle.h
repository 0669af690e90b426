#pragma once
/// \file oracle.h
/// The surface oracle: everything the refiner may ask of the surface S it meshes.
/// The refiner knows nothing else about S; an oracle knows nothing of Delaunay.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"

namespace rdmesh {

/// A point where a segment or ray meets the surface.
struct SurfaceHit {
  Vec3 point;        ///< on S to double precision (recomputed exactly on the primitive)
  double t = 0.0;    ///< parameter along the query: point ≈ query.point(t)
  Vec3 normal;       ///< unit normal of S at `point`, pointing outward as the input orients S
  std::int64_t primitive = -1;  ///< input triangle id, or implicit shape id
};

/// The point of S closest to a query point.
struct ClosestPoint {
  Vec3 point;
  double distance = 0.0;
  Vec3 normal;
  std::int64_t primitive = -1;
};

/// Topology of S when the oracle knows it: one genus per connected component, and the way
/// each component faces.
struct SurfaceTopology {
  std::vector<int> component_genus;
  /// In step with component_genus, or empty (unknown): +1 where the component's normals
  /// point out of the volume it encloses, −1 where they point into it (the wall of a cavity,
  /// as a solid's boundary orients it), 0 where it encloses too little volume for a side to
  /// mean anything (see orientation_of).
  std::vector<int> component_orientation;
  /// In step with component_genus, or empty (every component closed): the border loops of
  /// each component of a surface with boundary (a patch of a piecewise-smooth surface).
  std::vector<int> component_border_loops;

  /// +1, −1 or 0 for a closed component of an input, as component_orientation has it: 0 when
  /// |signed volume| < kFlatVolume × area^1.5 (a sphere's ratio is 0.094, a square plate's
  /// 0.35 × thickness / side).
  static int orientation_of(const ComponentTopology& c);
  static constexpr double kFlatVolume = 1e-3;

  /// The genus, orientation_of and border loops of each component of a manifold mesh (as
  /// S's when S is that mesh); a component with a border has orientation 0.
  static SurfaceTopology of(const MeshTopology& mesh);

  /// Whether a mesh's components (manifold ones, as analyze_topology counts them) match
  /// S's: as many of each genus and number of border loops and, where the orientations are
  /// known, for each genus at least as many facing out and at least as many facing in as S
  /// has (S's flat components, and those with a border, match either side). A mesh component faces out when its signed volume is
  /// positive. Genera alone miss what the two together catch: a component merged into
  /// another whose count a spurious tiny component made up, facing the wrong way.
  bool matched_by(const MeshTopology& mesh) const;
};

/// The surface S to be meshed, seen through queries only.
///
/// Every method is const and safe to call from several threads at once.
/// "Meets" means: the closed segment and S share a point. A segment that touches S
/// tangentially, or lies in S, may or may not report a hit (grazing cases); every
/// reported hit lies on S.
class SurfaceOracle {
 public:
  virtual ~SurfaceOracle() = default;

  /// A box containing S.
  virtual Box3 bounding_box() const = 0;

  /// The first point (smallest t ∈ [0,1]) where the segment meets S, if any.
  /// Default: the first of `all_hits` (oracles with a faster first-hit query override it).
  virtual std::optional<SurfaceHit> first_hit(const Segment3& segment) const;

  /// The first point (smallest t ≥ 0) where the ray meets S, if any.
  /// Default: the ray clipped to an inflated bounding box, as a segment; t is rescaled to
  /// the ray's own parameter.
  virtual std::optional<SurfaceHit> first_hit(const Ray3& ray) const;

  /// Every point where the segment meets S, sorted by t ascending, each crossing once
  /// (a crossing through an edge shared by two input triangles is reported once).
  /// \param hits cleared, then filled.
  virtual void all_hits(const Segment3& segment, std::vector<SurfaceHit>& hits) const = 0;

  /// Every crossing of the segment with a primitive of S, one per primitive, sorted by t
  /// then primitive id, not merged: where several sheets cross the segment at one point
  /// (coplanar overlapping triangles, two faces in contact) each gives its own hit, which
  /// is what a winding number over a dirty input has to count.
  /// \param on_edge cleared, then filled in step with `hits`: 1 where the hit lies on an
  ///        edge or a vertex of its primitive, so that the primitives around it report the
  ///        same crossing.
  /// Default: `all_hits`, none marked (an oracle whose crossings are never shared).
  virtual void all_crossings(const Segment3& segment, std::vector<SurfaceHit>& hits,
                             std::vector<char>& on_edge) const;

  /// The point of S nearest to `p`.
  virtual ClosestPoint closest_point(const Vec3& p) const = 0;

  /// At least `per_component` well-spread points on every connected component of S
  /// (fewer only when a component has fewer distinct points to offer), for the initial
  /// sample. Deterministic for a given `seed`.
  virtual std::vector<Vec3> initial_points(std::size_t per_component,
                                           std::uint64_t seed) const = 0;

  /// Points on S such that every point of S is within about `spacing` of one of them
  /// (for mesh inputs: the vertices, and on each triangle a barycentric grid or a square
  /// lattice projected onto it, whichever has fewer points; within spacing/√3).
  /// Deterministic.
  /// \pre spacing > 0.
  virtual std::vector<Vec3> surface_samples(double spacing) const = 0;

  /// The point of a sharp crease of S nearest to `p`, if one lies within `radius`: a crease
  /// is an edge where S turns by more than 90 degrees, so that its two sides meet at an
  /// acute angle (a blade, or a narrow groove). Smooth surfaces have none (the default).
  virtual std::optional<Vec3> nearest_sharp_crease_point(const Vec3& p, double radius) const {
    (void)p;
    (void)radius;
    return std::nullopt;
  }

  /// The point of S mirroring `p` across a narrow sharp crease near it, if the oracle knows
  /// one: `p` reflected in the plane that bisects the crease's wedge, then brought back onto
  /// S. `scale` is the radius of the surface Delaunay ball whose refinement inserted `p`; the
  /// oracle decides from it and the wedge's angle whether `p` is near enough to need a
  /// mirror. The refiner then inserts the mirror too, so that the sample is locally
  /// symmetric and no sample's Voronoi cell reaches across the wedge to the other side.
  /// Default: none.
  virtual std::optional<Vec3> mirror_across_sharp_crease(const Vec3& p, double scale) const {
    (void)p;
    (void)scale;
    return std::nullopt;
  }

  /// Points on S's creases and corners: for mesh inputs, the edges where the two triangles'
  /// normals are more than 30 degrees apart, sampled at most `spacing` apart along each
  /// edge, its ends included (each vertex once). The refiner keeps the facets near them
  /// (Criteria::facet_distance). Default: none (smooth surfaces).
  /// \pre spacing > 0.
  virtual std::vector<Vec3> feature_samples(double spacing) const {
    (void)spacing;
    return {};
  }

  /// Curves of S where it turns sharply and that the refiner protects, as polylines on S
  /// (a closed one ends at its first point). When there are any, S is taken to bound a
  /// solid, and the refiner meshes that solid's boundary: a facet is restricted when its
  /// dual meets S an odd number of times (between a Voronoi vertex inside and one outside),
  /// so that a facet reaching across a narrow groove, whose dual meets S twice, is not part
  /// of the surface; and the creases are sampled first, each crease vertex with a
  /// protecting ball in which no other point is inserted (the crease is split there
  /// instead). Default: none.
  virtual std::vector<std::vector<Vec3>> protected_creases() const { return {}; }

  /// The triangles S is made of, when S is a triangle mesh the oracle answers for exactly
  /// (so that measurements can bound distances over them instead of sampling S). Default:
  /// none (analytic surfaces, or a surface derived from the triangles).
  virtual const TriangleMesh* triangle_mesh() const { return nullptr; }

  /// Area of S (exact for meshes and spheres, within 1% otherwise).
  virtual double area() const = 0;

  /// Components and genera of S, when known.
  virtual std::optional<SurfaceTopology> topology() const { return std::nullopt; }

  /// One line naming the oracle and its surface, for reports.
  virtual std::string description() const = 0;
};

/// An oracle that answers every query by another's (which must outlive it): the base for an
/// oracle that changes one answer (a patch's topology, a test's counted queries).
class ForwardingOracle : public SurfaceOracle {
 public:
  explicit ForwardingOracle(const SurfaceOracle& inner) : inner_(inner) {}
  Box3 bounding_box() const override { return inner_.bounding_box(); }
  std::optional<SurfaceHit> first_hit(const Segment3& s) const override { return inner_.first_hit(s); }
  std::optional<SurfaceHit> first_hit(const Ray3& r) const override { return inner_.first_hit(r); }
  void all_hits(const Segment3& s, std::vector<SurfaceHit>& hits) const override {
    inner_.all_hits(s, hits);
  }
  void all_crossings(const Segment3& s, std::vector<SurfaceHit>& hits,
                     std::vector<char>& on_edge) const override {
    inner_.all_crossings(s, hits, on_edge);
  }
  ClosestPoint closest_point(const Vec3& p) const override { return inner_.closest_point(p); }
  std::vector<Vec3> initial_points(std::size_t n, std::uint64_t seed) const override {
    return inner_.initial_points(n, seed);
  }
  std::vector<Vec3> surface_samples(double spacing) const override {
    return inner_.surface_samples(spacing);
  }
  std::optional<Vec3> nearest_sharp_crease_point(const Vec3& p, double r) const override {
    return inner_.nearest_sharp_crease_point(p, r);
  }
  std::optional<Vec3> mirror_across_sharp_crease(const Vec3& p, double scale) const override {
    return inner_.mirror_across_sharp_crease(p, scale);
  }
  std::vector<Vec3> feature_samples(double spacing) const override {
    return inner_.feature_samples(spacing);
  }
  std::vector<std::vector<Vec3>> protected_creases() const override {
    return inner_.protected_creases();
  }
  const TriangleMesh* triangle_mesh() const override { return inner_.triangle_mesh(); }
  double area() const override { return inner_.area(); }
  std::optional<SurfaceTopology> topology() const override { return inner_.topology(); }
  std::string description() const override { return inner_.description(); }

 private:
  const SurfaceOracle& inner_;
};

/// `inner`, answering topology() with `topology`: a patch's or an open surface's, which an
/// oracle over its triangles does not know (it knows the genera of closed surfaces only).
std::unique_ptr<SurfaceOracle> with_topology(std::unique_ptr<SurfaceOracle> inner,
                                             SurfaceTopology topology);

}  // namespace rdmesh
