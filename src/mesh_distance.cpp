// The distance to a triangle mesh (mesh_distance.h).

#include "mesh_distance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <vector>

#include "rdmesh/errors.h"

namespace rdmesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

class MeshDistance final : public SurfaceOracle {
 public:
  explicit MeshDistance(const TriangleMesh& mesh) : mesh_(mesh), box_(bounding_box_of(mesh)) {
    triangles_.reserve(mesh_.triangles.size());
    for (const auto& t : mesh_.triangles)
      triangles_.emplace_back(to_cgal(mesh_.vertices[t[0]]), to_cgal(mesh_.vertices[t[1]]),
                              to_cgal(mesh_.vertices[t[2]]));
    for (auto it = triangles_.cbegin(); it != triangles_.cend(); ++it)
      if (!it->is_degenerate()) tree_.insert(Primitive(it));
    if (tree_.empty()) throw InternalError("make_mesh_distance: no triangle of positive area");
    // Built now: CGAL builds them lazily on the first query, which is not safe from threads.
    tree_.build();
    tree_.accelerate_distance_queries();
  }

  Box3 bounding_box() const override { return box_; }
  void all_hits(const Segment3&, std::vector<SurfaceHit>&) const override {
    throw InternalError("make_mesh_distance answers closest_point only");
  }
  ClosestPoint closest_point(const Vec3& p) const override {
    const auto [point, id] = tree_.closest_point_and_primitive(to_cgal(p));
    ClosestPoint result;
    result.point = {point.x(), point.y(), point.z()};
    result.distance = distance(p, result.point);
    result.primitive = id - triangles_.begin();
    return result;
  }
  std::vector<Vec3> initial_points(std::size_t, std::uint64_t) const override {
    throw InternalError("make_mesh_distance answers closest_point only");
  }
  std::vector<Vec3> surface_samples(double) const override {
    throw InternalError("make_mesh_distance answers closest_point only");
  }
  const TriangleMesh* triangle_mesh() const override { return &mesh_; }
  double area() const override { return surface_area(mesh_); }
  std::string description() const override { return "distance to a mesh"; }

 private:
  static Point to_cgal(const Vec3& v) { return Point(v.x, v.y, v.z); }
  static Box3 bounding_box_of(const TriangleMesh& m) { return rdmesh::bounding_box(m); }

  TriangleMesh mesh_;
  Box3 box_;
  std::vector<Triangle> triangles_;
  Tree tree_;
};

}  // namespace

std::unique_ptr<SurfaceOracle> make_mesh_distance(const TriangleMesh& mesh) {
  return std::make_unique<MeshDistance>(mesh);
}

}  // namespace rdmesh
