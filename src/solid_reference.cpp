// The solid's boundary computed without the mesher's oracle (see solid.h): the reference
// that `verify --solid` checks a mesh against, and the source of the solid's topology.
//
// The input is taken as a soup of oriented triangles: no halfedge structure, so edges of
// three or more triangles (parts exported touching along an edge) and copies of a point
// (split pinched vertices) are simply part of it.
//
// 1. Candidate pairs of triangles are those whose boxes meet (CGAL's box intersection). A
//    pair that meets only at shared corners or along a shared edge adds nothing (decided
//    combinatorially and by exact predicates, see needs_refinement); any other contact is
//    computed exactly (Epeck) and kept, on both triangles, as points and segments.
// 2. A triangle with no such contact is wholly on the boundary or wholly buried, and is
//    taken as it is. A triangle with some is split by them: its contacts are the
//    constraints of an exact constrained Delaunay triangulation in its plane (projected by
//    dropping the dominant coordinate of its normal; crossings of constraints computed
//    exactly), each sub-triangle lifted back onto the plane exactly, then rounded to double
//    once. Every point a triangle gets on its edges is also a contact of the triangles
//    across them, so the pieces meet edge to edge (in exact arithmetic).
// 3. Each piece is then wholly on the boundary or wholly buried. It is on the boundary when
//    the winding number just in front of it is 0 and just behind it 1 or more, counted
//    exactly: signed crossings of a ray through the input triangles (CGAL AABB tree, exact
//    orientation predicates; a ray through an edge or a vertex is replaced by another).
//    Where coplanar triangles overlap facing the same way, the boundary is taken from the
//    first of them (in input order) only.
// 4. The kept pieces' copies of a point are merged by coordinates.
// Until 2026-12 step 1–2 was CGAL 5.5's experimental autorefine on a halfedge mesh: it
// could not take an edge of three or more triangles, and with such a triangle given its own
// copies of its corners it crashed (faces coinciding along whole edges without sharing
// vertices).

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>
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

// Exact constructions for the contacts and the splitting.
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
// Each vertex of a split's triangulation remembers its point in 3D, rounded (once).
using RoundedVertex = CGAL::Triangulation_vertex_base_with_info_2<std::optional<Point>, EK>;
using Tds = CGAL::Triangulation_data_structure_2<RoundedVertex,
                                                 CGAL::Constrained_triangulation_face_base_2<EK>>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<EK, Tds, CGAL::Exact_intersections_tag>;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::uint32_t>;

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

EK::Point_3 exact_point(const Vec3& v) { return {v.x, v.y, v.z}; }
Point inexact_point(const Vec3& v) { return {v.x, v.y, v.z}; }

// What the other triangles leave on one triangle: the points and segments where they meet
// it beyond shared corners and edges, and the earlier coplanar triangles facing the same way
// that overlap it.
struct Contacts {
  std::vector<EK::Point_3> points;
  std::vector<EK::Segment_3> segments;
  std::vector<std::uint32_t> same_sheet_before;
};

// The input as the splitting sees it: its points numbered by coordinates (copies of a point
// are one point), each triangle flat or not.
struct Soup {
  std::vector<std::array<std::uint32_t, 3>> corners;  // by coordinates
  std::vector<std::array<Point, 3>> points;
  std::vector<char> flat;  // collinear corners: a segment or a point, never split or kept
};

Soup soup_of(const TriangleMesh& mesh) {
  std::map<std::tuple<double, double, double>, std::uint32_t> id;
  std::vector<std::uint32_t> same(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3& p = mesh.vertices[v];
    same[v] = id.emplace(std::make_tuple(p.x, p.y, p.z), static_cast<std::uint32_t>(id.size()))
                  .first->second;
  }
  Soup s;
  for (const auto& t : mesh.triangles) {
    s.corners.push_back({same[t[0]], same[t[1]], same[t[2]]});
    s.points.push_back({inexact_point(mesh.vertices[t[0]]), inexact_point(mesh.vertices[t[1]]),
                        inexact_point(mesh.vertices[t[2]])});
    s.flat.push_back(CGAL::collinear(s.points.back()[0], s.points.back()[1], s.points.back()[2]));
  }
  return s;
}

// Whether triangles s and t (neither flat) meet other than at shared corners or along a
// shared edge (exact predicates):
//  - sharing an edge, they meet only along it unless they are coplanar with their third
//    corners on the same side (one folded onto the other);
//  - sharing a corner v, they meet elsewhere iff the edge of one opposite v meets the
//    other: a point x ≠ v of both lies on a ray from v that leaves each triangle through
//    its edge opposite v, and the nearer of those two exits is in both triangles;
//  - sharing nothing, they meet iff they intersect.
bool needs_refinement(const Soup& soup, std::uint32_t s, std::uint32_t t) {
  const auto &cs = soup.corners[s], &ct = soup.corners[t];
  const auto &ps = soup.points[s], &pt = soup.points[t];
  std::array<int, 3> in_t{-1, -1, -1};  // for each corner of s, its position in t
  int shared = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (cs[i] == ct[j]) {
        in_t[i] = j;
        ++shared;
      }
  if (shared == 3) return true;
  if (shared == 2) {
    const int i = static_cast<int>(std::find(in_t.begin(), in_t.end(), -1) - in_t.begin());
    int j = 0;
    while (std::find(in_t.begin(), in_t.end(), j) != in_t.end()) ++j;
    const Point &p = ps[(i + 1) % 3], &q = ps[(i + 2) % 3];
    if (CGAL::orientation(p, q, ps[i], pt[j]) != CGAL::COPLANAR) return false;
    return CGAL::coplanar_orientation(p, q, ps[i], pt[j]) == CGAL::POSITIVE;
  }
  const Triangle ts(ps[0], ps[1], ps[2]), tt(pt[0], pt[1], pt[2]);
  if (shared == 1) {
    const int i = static_cast<int>(std::find_if(in_t.begin(), in_t.end(), [](int k) { return k >= 0; }) -
                                   in_t.begin());
    const int j = in_t[i];
    return CGAL::do_intersect(Kernel::Segment_3(ps[(i + 1) % 3], ps[(i + 2) % 3]), tt) ||
           CGAL::do_intersect(Kernel::Segment_3(pt[(j + 1) % 3], pt[(j + 2) % 3]), ts);
  }
  return CGAL::do_intersect(ts, tt);
}

EK::Triangle_3 exact_triangle(const TriangleMesh& mesh, std::uint32_t t) {
  const auto& tri = mesh.triangles[t];
  return {exact_point(mesh.vertices[tri[0]]), exact_point(mesh.vertices[tri[1]]),
          exact_point(mesh.vertices[tri[2]])};
}

// A flat triangle as the segment between its two farthest corners (or a point).
EK::Segment_3 flat_as_segment(const TriangleMesh& mesh, std::uint32_t t) {
  const auto& tri = mesh.triangles[t];
  std::array<EK::Point_3, 3> p{exact_point(mesh.vertices[tri[0]]), exact_point(mesh.vertices[tri[1]]),
                              exact_point(mesh.vertices[tri[2]])};
  std::sort(p.begin(), p.end());  // lexicographic: along the line, the extremes are first and last
  return {p[0], p[2]};
}

void add_contact(Contacts& c, const EK::Point_3& p) { c.points.push_back(p); }
void add_contact(Contacts& c, const EK::Segment_3& s) { c.segments.push_back(s); }
void add_contact(Contacts& c, const EK::Triangle_3& t) {
  for (int k = 0; k < 3; ++k) c.segments.emplace_back(t.vertex(k), t.vertex((k + 1) % 3));
}
void add_contact(Contacts& c, const std::vector<EK::Point_3>& polygon) {
  for (std::size_t k = 0; k < polygon.size(); ++k)
    c.segments.emplace_back(polygon[k], polygon[(k + 1) % polygon.size()]);
}

// Records, on both triangles, where s and t meet (they are known to, beyond shared corners
// and edges).
void record_contact(const TriangleMesh& mesh, std::uint32_t s, std::uint32_t t,
                    std::vector<Contacts>& contacts) {
  const EK::Triangle_3 es = exact_triangle(mesh, s), et = exact_triangle(mesh, t);
  const auto result = CGAL::intersection(es, et);
  if (!result) return;
  bool area = false;
  const auto record = [&](const auto& piece) {
    add_contact(contacts[s], piece);
    add_contact(contacts[t], piece);
  };
  if (const auto* p = boost::get<EK::Point_3>(&*result)) record(*p);
  else if (const auto* g = boost::get<EK::Segment_3>(&*result)) record(*g);
  else if (const auto* r = boost::get<EK::Triangle_3>(&*result)) { record(*r); area = true; }
  else if (const auto* v = boost::get<std::vector<EK::Point_3>>(&*result)) { record(*v); area = true; }
  // Coplanar and overlapping: the same sheet where their normals agree.
  const auto ns = CGAL::cross_product(es[1] - es[0], es[2] - es[0]);
  const auto nt = CGAL::cross_product(et[1] - et[0], et[2] - et[0]);
  if (area && CGAL::is_positive(ns * nt)) contacts[std::max(s, t)].same_sheet_before.push_back(std::min(s, t));
}

// Records on the (not flat) triangle t where the flat triangle f meets it: f's segment and
// those of its corners that are on t (a corner in the middle of a zero-area seam triangle
// is where t's neighbours are split).
void record_flat_contact(const TriangleMesh& mesh, std::uint32_t f, std::uint32_t t,
                         std::vector<Contacts>& contacts) {
  const EK::Triangle_3 et = exact_triangle(mesh, t);
  const EK::Segment_3 seg = flat_as_segment(mesh, f);
  if (seg.is_degenerate()) {
    if (CGAL::do_intersect(seg.source(), et)) add_contact(contacts[t], seg.source());
    return;
  }
  const auto result = CGAL::intersection(seg, et);
  if (!result) return;
  if (const auto* p = boost::get<EK::Point_3>(&*result)) add_contact(contacts[t], *p);
  else if (const auto* g = boost::get<EK::Segment_3>(&*result)) add_contact(contacts[t], *g);
  for (std::uint32_t v : mesh.triangles[f]) {
    const EK::Point_3 p = exact_point(mesh.vertices[v]);
    if (CGAL::do_intersect(p, et)) add_contact(contacts[t], p);
  }
}

// The contacts of every triangle.
std::vector<Contacts> find_contacts(const TriangleMesh& mesh, const Soup& soup) {
  std::vector<Box> boxes;
  boxes.reserve(mesh.triangles.size());
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& p = soup.points[t];
    boxes.emplace_back(p[0].bbox() + p[1].bbox() + p[2].bbox(), t);
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& a, const Box& b) {
    pairs.emplace_back(std::min(a.info(), b.info()), std::max(a.info(), b.info()));
  });
  std::sort(pairs.begin(), pairs.end());  // the order of the contacts: the input's, not the boxes'
  std::vector<Contacts> contacts(mesh.triangles.size());
  for (const auto& [s, t] : pairs) {
    if (soup.flat[s] && soup.flat[t]) continue;
    if (soup.flat[s] || soup.flat[t]) {
      record_flat_contact(mesh, soup.flat[s] ? s : t, soup.flat[s] ? t : s, contacts);
      continue;
    }
    if (needs_refinement(soup, s, t)) record_contact(mesh, s, t, contacts);
  }
  return contacts;
}

// One piece of the refined soup, oriented as its input triangle.
struct Piece {
  std::array<Point, 3> corner;
};

// Splits triangle t by its contacts (see the file's comment), appending the pieces.
void split(const TriangleMesh& mesh, std::uint32_t t, const Contacts& contacts,
           std::vector<Piece>& out) {
  const EK::Triangle_3 tri = exact_triangle(mesh, t);
  const auto normal = CGAL::cross_product(tri[1] - tri[0], tri[2] - tri[0]);
  // The dominant axis of the normal is dropped (exactly nonzero: the triangle is not flat).
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (CGAL::compare(CGAL::abs(normal[k]), CGAL::abs(normal[axis])) == CGAL::LARGER) axis = k;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const auto project = [&](const EK::Point_3& p) { return EK::Point_2(p[u], p[v]); };
  // On the plane n · (x − a) = 0: x[axis] = a[axis] − (n[u] (x[u] − a[u]) + n[v] (x[v] − a[v])) / n[axis].
  const EK::Point_3& a = tri[0];
  const auto lift = [&](const EK::Point_2& q) {
    std::array<EK::FT, 3> x;
    x[u] = q.x();
    x[v] = q.y();
    x[axis] = a[axis] - (normal[u] * (q.x() - a[u]) + normal[v] * (q.y() - a[v])) / normal[axis];
    return EK::Point_3(x[0], x[1], x[2]);
  };
  const bool counter_clockwise = CGAL::is_positive(normal[axis]);  // (u, v) keep the turn
  Cdt cdt;
  const auto& corners = mesh.triangles[t];
  for (int k = 0; k < 3; ++k)
    cdt.insert(project(tri[k]))->info() = inexact_point(mesh.vertices[corners[k]]);
  for (const EK::Point_3& p : contacts.points) cdt.insert(project(p));
  for (const EK::Segment_3& s : contacts.segments)
    cdt.insert_constraint(project(s.source()), project(s.target()));
  std::vector<EK::Triangle_2> earlier;  // the earlier coplanar sheets, projected alike
  for (std::uint32_t e : contacts.same_sheet_before) {
    const EK::Triangle_3 o = exact_triangle(mesh, e);
    earlier.emplace_back(project(o[0]), project(o[1]), project(o[2]));
  }
  // From the exact value, so that every copy of a point rounds alike.
  const auto rounded = [](const EK::Point_3& p) {
    const auto& e = CGAL::exact(p);
    return Point(CGAL::to_double(e.x()), CGAL::to_double(e.y()), CGAL::to_double(e.z()));
  };
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
    if (!v->info()) v->info() = rounded(lift(v->point()));
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    const EK::Point_2 &p0 = f->vertex(0)->point(), &p1 = f->vertex(1)->point(),
                      &p2 = f->vertex(2)->point();
    if (!earlier.empty()) {
      // Wholly inside an earlier sheet or wholly outside it: its centroid says which.
      const EK::Point_2 centre = CGAL::centroid(p0, p1, p2);
      if (std::any_of(earlier.begin(), earlier.end(), [&](const EK::Triangle_2& o) {
            return o.bounded_side(centre) == CGAL::ON_BOUNDED_SIDE;
          }))
        continue;
    }
    Piece piece{{*f->vertex(0)->info(), *f->vertex(1)->info(), *f->vertex(2)->info()}};
    if (!counter_clockwise) std::swap(piece.corner[1], piece.corner[2]);
    out.push_back(piece);
  }
}

// Whether the piece p is on the solid's boundary, facing out: the exact winding number is
// 0 or less just in front of it and 1 or more just behind it.
bool on_boundary(const Tree& tree, double reach, const std::array<Point, 3>& p) {
  if (CGAL::collinear(p[0], p[1], p[2])) return false;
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
  if (!probed) return false;
  return winding_number(tree, reach, front) <= 0 && winding_number(tree, reach, back) >= 1;
}

}  // namespace

TriangleMesh solid_boundary_reference(const TriangleMesh& oriented) {
  const Soup soup = soup_of(oriented);
  // Pieces of each triangle, on both cores (Epeck's lazy numbers are thread-safe in CGAL
  // 5.5), gathered in the input's order: the result does not depend on the threads.
  std::vector<std::vector<Piece>> pieces_of(oriented.triangles.size());
  try {
    const std::vector<Contacts> contacts = find_contacts(oriented, soup);
    tbb::parallel_for(std::size_t{0}, oriented.triangles.size(), [&](std::size_t t) {
      if (soup.flat[t]) return;
      const Contacts& c = contacts[t];
      if (c.points.empty() && c.segments.empty())
        pieces_of[t].push_back({soup.points[t]});
      else
        split(oriented, static_cast<std::uint32_t>(t), c, pieces_of[t]);
    });
  } catch (const CGAL::Failure_exception& e) {
    throw InvalidInputError(std::string("solid reference: the exact splitting failed: ") +
                            e.what());
  }
  std::vector<Piece> pieces;
  for (const auto& p : pieces_of) pieces.insert(pieces.end(), p.begin(), p.end());
  pieces_of = {};

  // The winding number is that of the input triangles (the pieces cover the same set).
  std::vector<Triangle> input;
  input.reserve(oriented.triangles.size());
  Box3 box;
  for (const auto& p : soup.points) {
    input.emplace_back(p[0], p[1], p[2]);
    for (const Point& q : p) box.extend(Vec3{q.x(), q.y(), q.z()});
  }
  Tree tree(input.begin(), input.end());
  tree.build();  // before the threads query it
  const double reach = 4.0 * box.diagonal() + 1.0;
  std::vector<char> kept(pieces.size(), 0);
  tbb::parallel_for(std::size_t{0}, pieces.size(), [&](std::size_t k) {
    kept[k] = on_boundary(tree, reach, pieces[k].corner);
  });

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
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    if (!kept[k]) continue;
    const std::array<Point, 3>& p = pieces[k].corner;
    std::array<std::uint32_t, 3> tri{vertex(p[0]), vertex(p[1]), vertex(p[2])};
    // Overlapping coplanar sheets facing the same way keep the first one's pieces (split);
    // two copies of one triangle, should the input hold them, give one.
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
