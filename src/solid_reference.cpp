// The solid's boundary computed without the mesher's oracle (see solid.h): the reference
// that `verify --solid` checks a mesh against, and the source of the solid's topology.
//
// 1. CGAL's autorefinement (exact predicates and constructions, rounded once) splits the
//    triangles so that no two cross any more: every crossing curve becomes edges.
// 2. Each refined triangle is then wholly on the boundary or wholly buried. It is on the
//    boundary when the winding number just in front of it is 0 and just behind it 1,
//    counted exactly: signed crossings of a ray through the input triangles (CGAL AABB tree,
//    exact orientation predicates; a ray through an edge or a vertex is replaced by another).
// 3. The kept triangles' copies of the crossing-curve points are merged by coordinates.
// Its own translation unit: the corefinement headers are the slowest to compile.

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "rdmesh/errors.h"
#include "rdmesh/solid.h"

namespace rdmesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

// Exact winding number of q with respect to the (oriented, closed) triangles: the signed
// crossings of a segment from q to beyond the box, in the first direction of a fixed
// spiral that meets no edge, vertex or plane degenerately.
int winding_number(const Tree& tree, double reach, const Point& q) {
  constexpr int kDirections = 64;
  constexpr double kGoldenAngle = 2.39996322972865332;
  std::vector<TriangleIterator> hit;
  for (int k = 0; k < kDirections; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kDirections;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = kGoldenAngle * (k + 0.5);
    const Point far(q.x() + reach * r * std::cos(phi), q.y() + reach * r * std::sin(phi),
                    q.z() + reach * z);
    hit.clear();
    tree.all_intersected_primitives(Kernel::Segment_3(q, far), std::back_inserter(hit));
    int w = 0;
    bool degenerate = false;
    for (TriangleIterator t : hit) {
      const Point &a = t->vertex(0), &b = t->vertex(1), &c = t->vertex(2);
      const CGAL::Orientation oq = CGAL::orientation(a, b, c, q);
      const CGAL::Orientation of = CGAL::orientation(a, b, c, far);
      const CGAL::Orientation e0 = CGAL::orientation(q, far, a, b);
      const CGAL::Orientation e1 = CGAL::orientation(q, far, b, c);
      const CGAL::Orientation e2 = CGAL::orientation(q, far, c, a);
      if (oq == CGAL::COPLANAR || of == CGAL::COPLANAR || e0 == CGAL::COPLANAR ||
          e1 == CGAL::COPLANAR || e2 == CGAL::COPLANAR) {
        degenerate = true;
        break;
      }
      if (oq == of || !(e0 == e1 && e1 == e2)) continue;  // no crossing after all
      // Behind the triangle (against its normal) is inside: leaving through its front.
      w += oq == CGAL::NEGATIVE ? 1 : -1;
    }
    if (!degenerate) return w;
  }
  throw InternalError("solid reference: every ray from a point meets an edge or a vertex");
}

}  // namespace

TriangleMesh solid_boundary_reference(const TriangleMesh& oriented) {
  using Mesh = CGAL::Surface_mesh<Point>;
  Mesh m;
  std::vector<Mesh::Vertex_index> handle;
  handle.reserve(oriented.vertices.size());
  for (const Vec3& v : oriented.vertices) handle.push_back(m.add_vertex({v.x, v.y, v.z}));
  for (std::size_t t = 0; t < oriented.triangles.size(); ++t) {
    const auto& tri = oriented.triangles[t];
    if (m.add_face(handle[tri[0]], handle[tri[1]], handle[tri[2]]) == Mesh::null_face())
      throw InvalidInputError("solid reference: triangle " + std::to_string(t) +
                                  " cannot join a halfedge mesh (the input is not a manifold "
                                  "surface there)",
                              static_cast<std::int64_t>(t));
  }
  try {
    CGAL::Polygon_mesh_processing::experimental::autorefine(m);
  } catch (const std::exception& e) {
    throw InvalidInputError(std::string("solid reference: CGAL's autorefinement failed: ") +
                            e.what());
  }

  // The winding number is that of the input triangles (the refined ones cover the same set).
  std::vector<Triangle> input;
  input.reserve(oriented.triangles.size());
  Box3 box;
  for (const auto& t : oriented.triangles) {
    const Vec3 &a = oriented.vertices[t[0]], &b = oriented.vertices[t[1]], &c = oriented.vertices[t[2]];
    input.emplace_back(Point(a.x, a.y, a.z), Point(b.x, b.y, b.z), Point(c.x, c.y, c.z));
    box.extend(a);
    box.extend(b);
    box.extend(c);
  }
  const Tree tree(input.begin(), input.end());
  const double reach = 4.0 * box.diagonal() + 1.0;

  TriangleMesh out;
  std::map<std::tuple<double, double, double>, std::uint32_t> index;
  auto vertex = [&](const Point& p) {
    const auto key = std::make_tuple(p.x(), p.y(), p.z());
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    out.vertices.push_back({p.x(), p.y(), p.z()});
    return index[key] = static_cast<std::uint32_t>(out.vertices.size() - 1);
  };
  std::set<std::array<std::uint32_t, 3>> seen;  // kept triangles, smallest vertex first
  for (Mesh::Face_index f : m.faces()) {
    std::array<Point, 3> p;
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (k == 3) throw InternalError("solid reference: CGAL returned a face that is not a triangle");
      p[k++] = m.point(v);
    }
    if (CGAL::collinear(p[0], p[1], p[2])) continue;
    // Probe points in front of and behind the triangle's centroid, closer than its edges.
    const Vec3 a{p[0].x(), p[0].y(), p[0].z()}, b{p[1].x(), p[1].y(), p[1].z()},
        c{p[2].x(), p[2].y(), p[2].z()};
    const Vec3 n = cross(b - a, c - a);
    const double area2 = norm(n);
    const double perimeter = norm(b - a) + norm(c - b) + norm(a - c);
    const double inradius = area2 / perimeter;
    const Vec3 centre = (a + b + c) / 3.0;
    // The offset grows until both probes are strictly off the triangle's plane (a tiny
    // refined triangle's offset can round away). A sliver that rounding made flat (two
    // vertices a few ulps apart) has no side to probe: it is left out.
    Point front, back;
    bool probed = false;
    for (double scale = 1e-3; scale <= 0.25 && !probed; scale *= 2.0) {
      const Vec3 offset = (scale * inradius / area2) * n;
      const Vec3 f = centre + offset, k = centre - offset;
      front = Point(f.x, f.y, f.z);
      back = Point(k.x, k.y, k.z);
      probed = CGAL::orientation(p[0], p[1], p[2], front) == CGAL::POSITIVE &&
               CGAL::orientation(p[0], p[1], p[2], back) == CGAL::NEGATIVE;
    }
    if (!probed) continue;
    const int w_front = winding_number(tree, reach, front);
    const int w_back = winding_number(tree, reach, back);
    if (!(w_front <= 0 && w_back >= 1)) continue;  // buried (or facing into the solid)
    std::array<std::uint32_t, 3> tri{vertex(p[0]), vertex(p[1]), vertex(p[2])};
    // Coplanar sheets that overlap facing the same way are refined into the same triangles
    // twice: the boundary keeps one copy.
    std::array<std::uint32_t, 3> key = tri;
    std::rotate(key.begin(), std::min_element(key.begin(), key.end()), key.end());
    if (!seen.insert(key).second) continue;
    out.triangles.push_back(tri);
  }
  if (out.triangles.empty())
    throw InvalidInputError("solid reference: no part of the input is on the solid's boundary");
  return out;
}

}  // namespace rdmesh
