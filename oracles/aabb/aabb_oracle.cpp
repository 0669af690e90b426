// The reference mesh oracle: CGAL's AABB_tree over the input triangles, with CGAL's exact
// predicates deciding every intersection (Epick) and CGAL's own constructions computing the
// points. It shares no intersection code with the Embree oracle, so agreement between the
// two is evidence, not tautology.

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mesh_queries.h"
#include "rdmesh/mesh_oracles.h"

namespace rdmesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Segment = Kernel::Segment_3;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Traits = CGAL::AABB_traits<Kernel, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Point to_cgal(const Vec3& v) { return Point(v.x, v.y, v.z); }
Vec3 from_cgal(const Point& p) { return {p.x(), p.y(), p.z()}; }

class AabbOracle final : public mesh_queries::MeshOracleBase {
 public:
  explicit AabbOracle(TriangleMesh input) : MeshOracleBase(std::move(input), "make_aabb_oracle") {
    const TriangleMesh& m = mesh();
    triangles_.reserve(m.triangles.size());
    for (const auto& tri : m.triangles)
      triangles_.emplace_back(to_cgal(m.vertices[tri[0]]), to_cgal(m.vertices[tri[1]]),
                              to_cgal(m.vertices[tri[2]]));
    // Zero-area triangles (kept by prepare_input for connectivity) are left out: they hold
    // no crossing, their points lie on their neighbours' edges, and CGAL's triangle
    // intersection code requires non-degenerate triangles.
    for (auto it = triangles_.cbegin(); it != triangles_.cend(); ++it)
      if (!it->is_degenerate()) tree_.insert(Primitive(it));
    // Build both the tree and the distance-query search structure now: CGAL builds them
    // lazily on the first query otherwise, which is not safe from several threads.
    tree_.build();
    tree_.accelerate_distance_queries();
  }

  std::optional<SurfaceHit> first_hit(const Segment3& segment) const override {
    std::vector<SurfaceHit> hits;
    collect(segment, hits);
    if (hits.empty()) return std::nullopt;
    // The smallest t; ties broken by triangle id, as in all_hits.
    std::size_t best = 0;
    for (std::size_t i = 1; i < hits.size(); ++i)
      if (hits[i].t < hits[best].t ||
          (hits[i].t == hits[best].t && hits[i].primitive < hits[best].primitive))
        best = i;
    return hits[best];
  }

  void all_hits(const Segment3& segment, std::vector<SurfaceHit>& hits) const override {
    hits.clear();
    collect(segment, hits);
    mesh_queries::sort_and_merge_hits(hits, merge_distance());
  }

  ClosestPoint closest_point(const Vec3& p) const override {
    const auto [point, id] = tree_.closest_point_and_primitive(to_cgal(p));
    ClosestPoint result;
    result.point = from_cgal(point);
    result.distance = distance(p, result.point);
    const auto t = static_cast<std::uint32_t>(id - triangles_.begin());
    result.primitive = t;
    result.normal = normal_of(t);
    return result;
  }

  std::string description() const override { return "aabb: mesh of " + size_text(); }

 private:
  // Every crossing of the segment with a triangle, unsorted, one per triangle.
  //
  // CGAL returns a Point_3 for a proper crossing (through the interior, an edge or a
  // vertex) and a Segment_3 when the query segment lies in the triangle's plane and
  // overlaps it. The latter is skipped as grazing: the Embree oracle does the same, and a
  // segment lying in S carries no crossing to place a sample at.
  void collect(const Segment3& segment, std::vector<SurfaceHit>& hits) const {
    const Vec3 d = segment.target - segment.source;
    const double len2 = squared_norm(d);
    if (!(len2 > 0.0)) return;  // a point: "meets" only tangentially, grazing
    using Intersection = Tree::Intersection_and_primitive_id<Segment>::Type;
    std::vector<Intersection> found;
    tree_.all_intersections(Segment(to_cgal(segment.source), to_cgal(segment.target)),
                            std::back_inserter(found));
    for (const Intersection& x : found) {
      const Point* p = boost::get<Point>(&x.first);
      if (!p) continue;
      SurfaceHit hit;
      hit.point = from_cgal(*p);
      const auto t = static_cast<std::uint32_t>(x.second - triangles_.begin());
      // A segment lying in the triangle's plane to rounding, that the exact predicates still
      // find crossing it, gets a constructed point anywhere along it, even far outside the
      // triangle (a vertical line in the plane of a side of a turned box, through its top
      // edge: 0.045 above the box). The point is then the nearest one of the triangle. Only
      // such a grazing segment: across the plane the constructed point is exact to rounding,
      // while the nearest point of a needle (a CAD export's 56 × 0.002 triangle) is itself
      // off by 1e-7 and would move a crossing well inside it.
      const Triangle& tri = triangles_[t];
      const Vec3 n = normal_of(t);
      const bool grazing = !(std::abs(dot(d, n)) > kGrazingSine * std::sqrt(len2));
      const Vec3 on_triangle =
          grazing ? closest_point_on_triangle(hit.point, from_cgal(tri[0]), from_cgal(tri[1]), from_cgal(tri[2]))
                  : hit.point;
      const double tolerance =
          1e-9 * (std::sqrt(len2) + std::max({std::abs(segment.source.x), std::abs(segment.source.y),
                                              std::abs(segment.source.z)}));
      if (squared_distance(on_triangle, hit.point) > tolerance * tolerance) hit.point = on_triangle;
      // The projection parameter of the point; it lies on the segment's line up to rounding
      // (or to the nearness of a grazing segment).
      hit.t = std::clamp(dot(hit.point - segment.source, d) / len2, 0.0, 1.0);
      hit.primitive = t;
      hit.normal = normal_of(t);
      hits.push_back(hit);
    }
  }

  // A segment whose direction makes a sine below this with a triangle's plane lies in it.
  static constexpr double kGrazingSine = 1e-6;
  std::vector<Triangle> triangles_;
  Tree tree_;
};

}  // namespace

std::unique_ptr<SurfaceOracle> make_aabb_oracle(TriangleMesh mesh) {
  return std::make_unique<AabbOracle>(std::move(mesh));
}

}  // namespace rdmesh
