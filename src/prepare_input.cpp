// From a polygon soup to the closed manifold triangle mesh the mesher needs: validation,
// triangulation of polygons, merging of coincident points, removal of collapsed, duplicate and
// unused elements, then the topological checks. Every step sorts rather than hashes, so the
// output depends on the input only (never on addresses or hash order), and every message
// names elements by their 0-based position in the input soup.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "rdmesh/errors.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh.h"
#include "union_find.h"

namespace rdmesh {
namespace {

// ---------------------------------------------------------------------------------------
// Exact sign of a 2x2 determinant of coordinate differences.
//
//   sign( (a0 − a1)(b0 − b1) + (c0 − c1)(d0 − d1) )
//
// Shewchuk's orient2d filter first ("Adaptive Precision Floating-Point Arithmetic and Fast
// Robust Geometric Predicates", 1997): the rounded value has the right sign when it exceeds
// (3 + 16ε)ε (|left| + |right|), ε = 2^-53. Otherwise the differences are split exactly into
// two doubles each (Two-Diff), the products into two doubles each (fma), and the 16 terms
// summed exactly (Grow-Expansion); the sign is that of the largest nonzero component.
// Exact unless a product underflows, that is for coordinates roughly within [1e-140, 1e150].

struct TwoTerms {
  double hi;
  double lo;
};

TwoTerms two_sum(double a, double b) {
  const double x = a + b;
  const double b_virtual = x - a;
  const double a_virtual = x - b_virtual;
  return {x, (a - a_virtual) + (b - b_virtual)};
}

TwoTerms two_diff(double a, double b) {
  const double x = a - b;
  const double b_virtual = a - x;
  const double a_virtual = x + b_virtual;
  return {x, (a - a_virtual) + (b_virtual - b)};
}

TwoTerms two_product(double a, double b) {
  const double x = a * b;
  return {x, std::fma(a, b, -x)};
}

constexpr double kEpsilon = 0x1p-53;
constexpr double kOrientErrorBound = (3.0 + 16.0 * kEpsilon) * kEpsilon;

int exact_sign_of_sum(const std::array<double, 16>& terms) {
  std::array<double, 17> expansion{};
  std::size_t n = 0;
  for (double term : terms) {
    double q = term;
    for (std::size_t i = 0; i < n; ++i) {
      const TwoTerms s = two_sum(q, expansion[i]);
      expansion[i] = s.lo;
      q = s.hi;
    }
    expansion[n++] = q;
  }
  for (std::size_t i = n; i-- > 0;)
    if (expansion[i] != 0.0) return expansion[i] > 0.0 ? 1 : -1;
  return 0;
}

int sign_of_products(double a0, double a1, double b0, double b1, double c0, double c1, double d0,
                     double d1) {
  const double left = (a0 - a1) * (b0 - b1);
  const double right = (c0 - c1) * (d0 - d1);
  const double sum = left + right;
  const double bound = kOrientErrorBound * (std::fabs(left) + std::fabs(right));
  if (sum > bound) return 1;
  if (-sum > bound) return -1;
  const TwoTerms a = two_diff(a0, a1);
  const TwoTerms b = two_diff(b0, b1);
  const TwoTerms c = two_diff(c0, c1);
  const TwoTerms d = two_diff(d0, d1);
  std::array<double, 16> terms{};
  std::size_t k = 0;
  for (const auto& [x, y] : {std::pair{a, b}, std::pair{c, d}}) {
    for (double xi : {x.hi, x.lo}) {
      for (double yi : {y.hi, y.lo}) {
        const TwoTerms p = two_product(xi, yi);
        terms[k++] = p.hi;
        terms[k++] = p.lo;
      }
    }
  }
  return exact_sign_of_sum(terms);
}

using Point2 = std::array<double, 2>;

// +1 when a, b, c turn counter-clockwise, −1 clockwise, 0 when collinear (exact).
int orient2d(const Point2& a, const Point2& b, const Point2& c) {
  //   (ax − cx)(by − cy) − (ay − cy)(bx − cx)
  // = (ax − cx)(by − cy) + (ay − cy)(cx − bx)
  return sign_of_products(a[0], c[0], b[1], c[1], a[1], c[1], c[0], b[0]);
}

// True when the three points are exactly collinear: every coordinate projection is.
bool is_zero_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3;
    const int v = (axis + 2) % 3;
    if (orient2d({a[u], a[v]}, {b[u], b[v]}, {c[u], c[v]}) != 0) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// Polygon triangulation.

std::string format_point(const Vec3& p) {
  std::ostringstream os;
  os.precision(17);
  os << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return os.str();
}

[[noreturn]] void refuse_polygon(std::size_t face, std::size_t corners, const std::string& why) {
  throw InvalidInputError("face " + std::to_string(face) + " (a polygon with " +
                              std::to_string(corners) + " corners) cannot be triangulated: " + why,
                          static_cast<std::int64_t>(face));
}

bool on_segment(const Point2& p, const Point2& a, const Point2& b) {
  // p is collinear with a and b; is it within their bounding box?
  return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
         std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1]);
}

bool closed_segments_meet(const Point2& p1, const Point2& p2, const Point2& q1, const Point2& q2) {
  const int o1 = orient2d(p1, p2, q1);
  const int o2 = orient2d(p1, p2, q2);
  const int o3 = orient2d(q1, q2, p1);
  const int o4 = orient2d(q1, q2, p2);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on_segment(q1, p1, p2)) || (o2 == 0 && on_segment(q2, p1, p2)) ||
         (o3 == 0 && on_segment(p1, q1, q2)) || (o4 == 0 && on_segment(p2, q1, q2));
}

// Two consecutive edges (a, b), (b, c) overlap when c goes back along the line towards a.
bool folds_back(const Point2& a, const Point2& b, const Point2& c) {
  if (orient2d(a, b, c) != 0) return false;
  const int axis = a[0] != b[0] ? 0 : 1;
  return (a[axis] < b[axis]) == (c[axis] < b[axis]) && c[axis] != b[axis];
}

// O(n²) test of the projected polygon; above this many corners it is skipped (about 50 ms per
// polygon at this size) and only ear clipping's own failure detects a self-overlap.
constexpr std::size_t kMaxCornersForSimplicityCheck = 2048;

bool is_simple(const std::vector<Point2>& q) {
  const std::size_t n = q.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& a = q[i];
    const Point2& b = q[(i + 1) % n];
    if (folds_back(a, b, q[(i + 2) % n])) return false;
    // Edges i and j are not adjacent: j from i + 2 to i − 2 (mod n).
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (closed_segments_meet(a, b, q[j], q[(j + 1) % n])) return false;
    }
  }
  return true;
}

// Ear clipping of a counter-clockwise polygon. Returns triples of local corner numbers, or
// nullopt when no ear is found (the polygon overlaps itself or is degenerate).
//
// An ear (u, v, w) is a strictly convex corner v whose triangle holds no other corner, on its
// boundary included. Only reflex or flat corners can lie in such a triangle, so only they are
// tested; clipping never makes a convex corner reflex in a simple polygon, so a convex polygon
// is triangulated in linear time.
std::optional<std::vector<std::array<std::uint32_t, 3>>> ear_clip(const std::vector<Point2>& q) {
  const auto n = static_cast<std::uint32_t>(q.size());
  std::vector<std::uint32_t> prev(n);
  std::vector<std::uint32_t> next(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    prev[i] = (i + n - 1) % n;
    next[i] = (i + 1) % n;
  }
  std::vector<char> reflex(n, 0);
  std::vector<char> removed(n, 0);
  std::vector<std::uint32_t> reflex_list;
  auto update = [&](std::uint32_t v) {
    const bool is_reflex = orient2d(q[prev[v]], q[v], q[next[v]]) <= 0;
    if (is_reflex && !reflex[v]) reflex_list.push_back(v);
    reflex[v] = is_reflex;
  };
  for (std::uint32_t i = 0; i < n; ++i) update(i);

  auto is_ear = [&](std::uint32_t v) {
    const std::uint32_t u = prev[v];
    const std::uint32_t w = next[v];
    if (reflex[v]) return false;
    for (std::uint32_t r : reflex_list) {
      if (removed[r] || !reflex[r] || r == u || r == w) continue;
      if (orient2d(q[u], q[v], q[r]) >= 0 && orient2d(q[v], q[w], q[r]) >= 0 &&
          orient2d(q[w], q[u], q[r]) >= 0)
        return false;
    }
    return true;
  };

  std::vector<std::array<std::uint32_t, 3>> triangles;
  triangles.reserve(n - 2);
  std::uint32_t remaining = n;
  std::uint32_t v = 0;
  std::uint32_t misses = 0;
  while (remaining > 3) {
    if (is_ear(v)) {
      const std::uint32_t u = prev[v];
      const std::uint32_t w = next[v];
      triangles.push_back({u, v, w});
      removed[v] = 1;
      next[u] = w;
      prev[w] = u;
      --remaining;
      update(u);
      update(w);
      v = w;
      misses = 0;
    } else {
      v = next[v];
      if (++misses > remaining) return std::nullopt;
    }
  }
  const std::uint32_t u = prev[v];
  const std::uint32_t w = next[v];
  if (orient2d(q[u], q[v], q[w]) < 0) return std::nullopt;
  triangles.push_back({u, v, w});
  return triangles;
}

// Appends the triangles of face `face` to `out`; returns false when the face collapses
// (fewer than three distinct consecutive corners).
bool triangulate_face(std::size_t face, std::span<const std::size_t> corners,
                      const std::vector<Vec3>& points,
                      std::vector<std::array<std::size_t, 3>>& out) {
  // Consecutive corners at the same place (a repeated index, or a quad written for a
  // triangle) are one corner.
  std::vector<std::size_t> c;
  c.reserve(corners.size());
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const std::size_t next = corners[(k + 1) % corners.size()];
    if (points[corners[k]] != points[next]) c.push_back(corners[k]);
  }
  if (c.size() < 3) return false;
  if (c.size() == 3) {
    out.push_back({c[0], c[1], c[2]});
    return true;
  }

  // Newell's normal (the normal of the best-fit plane, |n| = twice the area), from corners
  // taken relative to the first one for accuracy.
  const Vec3 origin = points[c[0]];
  Vec3 normal;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const Vec3 p = points[c[k]] - origin;
    const Vec3 q = points[c[(k + 1) % c.size()]] - origin;
    normal.x += (p.y - q.y) * (p.z + q.z);
    normal.y += (p.z - q.z) * (p.x + q.x);
    normal.z += (p.x - q.x) * (p.y + q.y);
  }
  if (normal == Vec3{})
    refuse_polygon(face, corners.size(), "its corners are collinear (the polygon has no area)");

  // Project by dropping the coordinate along which the normal is largest: the projection of
  // the best-fit plane is then one-to-one, and the coordinates stay exact for the predicates.
  // (u, v) follow the cyclic order, so the projection is counter-clockwise iff the normal's
  // component is positive; otherwise swap them.
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(normal[k]) > std::fabs(normal[axis])) axis = k;
  int u = (axis + 1) % 3;
  int v = (axis + 2) % 3;
  if (normal[axis] < 0) std::swap(u, v);
  std::vector<Point2> projected(c.size());
  for (std::size_t k = 0; k < c.size(); ++k) projected[k] = {points[c[k]][u], points[c[k]][v]};

  if (projected.size() <= kMaxCornersForSimplicityCheck && !is_simple(projected))
    refuse_polygon(face, corners.size(),
                   "its edges cross or touch each other (the polygon overlaps itself)");
  const auto triangles = ear_clip(projected);
  if (!triangles)
    refuse_polygon(face, corners.size(), "the polygon overlaps itself or is degenerate");
  for (const auto& t : *triangles) out.push_back({c[t[0]], c[t[1]], c[t[2]]});
  return true;
}

// ---------------------------------------------------------------------------------------
// Validation.

std::int64_t as_id(std::size_t i) {
  return i <= static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max())
             ? static_cast<std::int64_t>(i)
             : -1;
}

void validate(const PolygonSoup& soup) {
  if (soup.points.empty()) throw InvalidInputError("the mesh is empty: it has no vertices");
  if (soup.faces.empty()) throw InvalidInputError("the mesh is empty: it has no faces");
  // Indices are stored as 32-bit integers after preparation.
  if (soup.points.size() > std::numeric_limits<std::uint32_t>::max())
    throw InvalidInputError("the mesh has " + std::to_string(soup.points.size()) +
                            " vertices, more than the 4294967295 rdmesh supports");
  for (std::size_t f = 0; f < soup.faces.size(); ++f)
    for (std::size_t index : soup.faces[f])
      if (index >= soup.points.size())
        throw InvalidInputError("face " + std::to_string(f) + " uses vertex " +
                                    std::to_string(index) + ", but the mesh has only " +
                                    std::to_string(soup.points.size()) +
                                    " vertices (index out of range; indices are 0-based)",
                                as_id(f), as_id(index));
  for (std::size_t f = 0; f < soup.faces.size(); ++f)
    if (soup.faces[f].size() < 3)
      throw InvalidInputError("face " + std::to_string(f) + " has " +
                                  std::to_string(soup.faces[f].size()) +
                                  " corners; a face needs at least 3",
                              as_id(f));
  for (std::size_t v = 0; v < soup.points.size(); ++v) {
    const Vec3& p = soup.points[v];
    if (std::isnan(p.x) || std::isnan(p.y) || std::isnan(p.z))
      throw InvalidInputError(
          "vertex " + std::to_string(v) + " has a NaN coordinate: " + format_point(p), -1,
          as_id(v));
    if (!is_finite(p))
      throw InvalidInputError(
          "vertex " + std::to_string(v) + " has an infinite coordinate: " + format_point(p), -1,
          as_id(v));
  }
}

// The first edge (in the order of its vertex numbers) used by exactly one triangle
// (`border`) or by three or more; with its use count and one of its triangles.
struct EdgeExample {
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  std::uint32_t triangle = 0;
  std::size_t uses = 0;
};

std::optional<EdgeExample> first_edge(const TriangleMesh& mesh, bool border) {
  const std::vector<EdgeUse> edges = sorted_edge_uses(mesh.triangles);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const std::size_t uses = j - i;
    if (border ? uses == 1 : uses >= 3)
      return EdgeExample{edges[i].lo, edges[i].hi, edges[i].triangle, uses};
    i = j;
  }
  return std::nullopt;
}

std::string plural(std::size_t n, const char* singular, const char* plural_form) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural_form);
}

// Solid mode: points on border edges (edges of one triangle) closer than this (× the
// diagonal of the points' box) are one point. A crack between two patches whose copies of
// the shared points differ by rounding would otherwise be two holes, each closed by its own
// cone, with a sliver of the wrong winding number between the cones.
constexpr double kWeldTolerance = 1e-6;

// Welds the border points of `triangles` (after `representative`) that lie within
// kWeldTolerance × diagonal of each other into the smallest of them; returns how many were
// moved onto another.
std::size_t weld_border_points(const std::vector<Vec3>& points,
                               const std::vector<std::array<std::size_t, 3>>& triangles,
                               std::vector<std::uint32_t>& representative) {
  std::vector<std::array<std::uint32_t, 3>> mapped;
  mapped.reserve(triangles.size());
  for (const auto& t : triangles)
    mapped.push_back({representative[t[0]], representative[t[1]], representative[t[2]]});
  const std::vector<EdgeUse> edges = sorted_edge_uses(mapped);
  std::vector<std::uint32_t> border;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    if (j - i == 1) {
      border.push_back(edges[i].lo);
      border.push_back(edges[i].hi);
    }
    i = j;
  }
  std::sort(border.begin(), border.end());
  border.erase(std::unique(border.begin(), border.end()), border.end());
  if (border.size() < 2) return 0;
  Box3 box;
  for (const Vec3& p : points) box.extend(p);
  const double tol = kWeldTolerance * box.diagonal();
  if (!(tol > 0.0)) return 0;
  auto cell = [&](const Vec3& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor((p.x - box.min.x) / tol)),
                                    static_cast<long long>(std::floor((p.y - box.min.y) / tol)),
                                    static_cast<long long>(std::floor((p.z - box.min.z) / tol))};
  };
  std::map<std::array<long long, 3>, std::vector<std::uint32_t>> grid;
  for (std::uint32_t v : border) grid[cell(points[v])].push_back(v);
  UnionFind welded(points.size());  // each border point joins the smallest near it
  for (std::uint32_t v : border) {
    const auto c = cell(points[v]);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (std::uint32_t u : it->second) {
            if (u <= v || squared_distance(points[u], points[v]) > tol * tol) continue;
            welded.unite(u, v);
          }
        }
  }
  std::size_t moved = 0;
  for (std::uint32_t v : border) moved += welded.find(v) != v;
  for (std::uint32_t& r : representative) r = welded.find(r);
  return moved;
}

// Vertices whose triangles form more than one fan (joined across shared edges).
struct PinchedVertex {
  std::size_t count = 0;     // pinched vertices
  std::uint32_t example = 0;  // the first of them
  std::size_t fans = 0;      // its fans
  std::size_t copies = 0;    // fans after the first, over all pinched vertices
};

// Finds the pinched vertices of `mesh` (every edge in at most two triangles); with `split`,
// gives every fan but the first (in triangle order) its own copy of the vertex.
PinchedVertex find_pinched_vertices(TriangleMesh& mesh, bool split) {
  const std::size_t corners = 3 * mesh.triangles.size();
  UnionFind fan(corners);  // corners of one fan around their vertex
  const std::vector<EdgeUse> halves = sorted_edge_uses(mesh.triangles);
  for (std::size_t i = 0; i + 1 < halves.size(); ++i)
    if (halves[i].lo == halves[i + 1].lo && halves[i].hi == halves[i + 1].hi) {
      fan.unite(halves[i].corner_at(true), halves[i + 1].corner_at(true));
      fan.unite(halves[i].corner_at(false), halves[i + 1].corner_at(false));
    }
  PinchedVertex out;
  // The fan (root corner) that keeps each vertex, and the copies of the others.
  std::vector<std::uint32_t> keeper(mesh.vertices.size(), UINT32_MAX);
  std::vector<std::size_t> fans(mesh.vertices.size(), 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> copies;  // (root corner, new vertex)
  for (std::uint32_t c = 0; c < corners; ++c) {
    const std::uint32_t v = mesh.triangles[c / 3][c % 3];
    const std::uint32_t root = fan.find(c);
    if (keeper[v] == UINT32_MAX) {
      keeper[v] = root;
      fans[v] = 1;
      continue;
    }
    if (keeper[v] == root) continue;
    auto it = std::find_if(copies.begin(), copies.end(),
                           [&](const auto& p) { return p.first == root; });
    if (it == copies.end()) {  // a further fan of v
      if (++fans[v] == 2 && out.count++ == 0) out.example = v;
      if (out.example == v) out.fans = fans[v];
      const auto copy = static_cast<std::uint32_t>(mesh.vertices.size() + (split ? 0 : copies.size()));
      if (split) mesh.vertices.push_back(mesh.vertices[v]);
      copies.push_back({root, copy});
      it = copies.end() - 1;
    }
    if (split) mesh.triangles[c / 3][c % 3] = it->second;
  }
  out.copies = copies.size();
  return out;
}

}  // namespace

PreparedInput prepare_input(PolygonSoup soup, const PrepareOptions& options) {
  validate(soup);
  PreparedInput result;
  InputRepairs& repairs = result.repairs;

  // 1. Triangles, each remembering the face it comes from.
  std::vector<std::array<std::size_t, 3>> triangles;
  std::vector<std::size_t> source_face;
  triangles.reserve(soup.faces.size());
  for (std::size_t f = 0; f < soup.faces.size(); ++f) {
    const std::span<const std::size_t> face = soup.faces[f];
    if (face.size() == 3) {
      triangles.push_back({face[0], face[1], face[2]});
    } else if (!triangulate_face(f, face, soup.points, triangles)) {
      ++repairs.collapsed_triangles_removed;  // a polygon with fewer than 3 distinct corners
    } else {
      ++repairs.polygons_triangulated;
    }
    source_face.resize(triangles.size(), f);
  }

  // 2. Merge points with equal coordinates (how STL connectivity is recovered) into the first
  // of them. Sorting by coordinates then index makes the choice independent of memory layout.
  // The points are sorted with their indices beside them (a comparison reads no other
  // memory), on every thread TBB allows: the order is total, so the result is the same for
  // any thread count. On 4.9M points (2.94M triangles) an index sort reading the points took
  // most of this step.
  const std::size_t n_points = soup.points.size();
  struct Keyed {
    Vec3 p;
    std::uint32_t index;
  };
  std::vector<Keyed> order(n_points);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_points, 1 << 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        order[i] = {soup.points[i], static_cast<std::uint32_t>(i)};
                    });
  tbb::parallel_sort(order.begin(), order.end(), [](const Keyed& a, const Keyed& b) {
    if (a.p.x != b.p.x) return a.p.x < b.p.x;
    if (a.p.y != b.p.y) return a.p.y < b.p.y;
    if (a.p.z != b.p.z) return a.p.z < b.p.z;
    return a.index < b.index;
  });
  std::vector<std::uint32_t> representative(n_points);
  for (std::size_t k = 0; k < n_points;) {
    std::size_t end = k;
    while (end < n_points && order[end].p == order[k].p) {
      representative[order[end].index] = order[k].index;
      ++end;
    }
    repairs.duplicate_points_merged += end - k - 1;
    k = end;
  }
  std::vector<Keyed>().swap(order);

  // Both modes: only border points move, so a closed input is untouched, and an open one
  // that the weld does not close is refused below as before.
  repairs.border_points_welded = weld_border_points(soup.points, triangles, representative);

  // 3. Drop triangles that collapse once their corners are merged.
  std::vector<std::array<std::uint32_t, 3>> merged;
  std::vector<std::size_t> merged_source;
  merged.reserve(triangles.size());
  merged_source.reserve(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const std::array<std::uint32_t, 3> tri = {representative[triangles[t][0]],
                                              representative[triangles[t][1]],
                                              representative[triangles[t][2]]};
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) {
      ++repairs.collapsed_triangles_removed;
      continue;
    }
    merged.push_back(tri);
    merged_source.push_back(source_face[t]);
  }

  // 4. Drop triangles with the same three vertices as an earlier one, whatever their
  // orientation.
  // As the points: keys sorted with their triangles beside them, in parallel (a total order).
  struct VertexSet {
    std::array<std::uint32_t, 3> key;  // the corners, sorted
    std::uint32_t t;
    bool operator<(const VertexSet& o) const { return key != o.key ? key < o.key : t < o.t; }
  };
  std::vector<VertexSet> sets(merged.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, merged.size(), 1 << 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t t = r.begin(); t != r.end(); ++t) {
                        sets[t] = {merged[t], static_cast<std::uint32_t>(t)};
                        std::sort(sets[t].key.begin(), sets[t].key.end());
                      }
                    });
  tbb::parallel_sort(sets.begin(), sets.end());
  std::vector<std::uint32_t> by_vertex_set(merged.size());
  std::vector<std::array<std::uint32_t, 3>> keys(merged.size());
  for (std::size_t k = 0; k < sets.size(); ++k) {
    by_vertex_set[k] = sets[k].t;
    keys[sets[k].t] = sets[k].key;
  }
  std::vector<VertexSet>().swap(sets);
  std::vector<char> keep(merged.size(), 1);
  // Whether a triangle's corners are an even permutation of its sorted key.
  auto even = [&](std::uint32_t t) {
    const auto& tri = merged[t];
    const int first = static_cast<int>(std::min_element(tri.begin(), tri.end()) - tri.begin());
    return tri[(first + 1) % 3] < tri[(first + 2) % 3];
  };
  for (std::size_t k = 0; k < by_vertex_set.size();) {
    std::size_t end = k + 1;
    while (end < by_vertex_set.size() && keys[by_vertex_set[end]] == keys[by_vertex_set[k]]) ++end;
    if (!options.solid) {
      for (std::size_t i = k + 1; i < end; ++i) {
        keep[by_vertex_set[i]] = 0;
        ++repairs.duplicate_triangles_removed;
      }
    } else if (end - k > 1) {
      // Opposite copies cancel in pairs; one of the rest (the first in input order) stays.
      std::vector<std::uint32_t> up, down;
      for (std::size_t i = k; i < end; ++i)
        (even(by_vertex_set[i]) ? up : down).push_back(by_vertex_set[i]);
      const std::size_t pairs = std::min(up.size(), down.size());
      repairs.opposite_triangle_pairs_removed += pairs;
      const std::vector<std::uint32_t>& rest = up.size() > down.size() ? up : down;
      for (std::uint32_t t : up) keep[t] = 0;
      for (std::uint32_t t : down) keep[t] = 0;
      if (up.size() != down.size()) keep[rest.front()] = 1;
      repairs.duplicate_triangles_removed += end - k - 2 * pairs - (up.size() != down.size() ? 1 : 0);
    }
    k = end;
  }

  if (std::count(keep.begin(), keep.end(), 1) == 0)
    throw InvalidInputError("the mesh is empty: all its " + std::to_string(soup.faces.size()) +
                            " faces collapse to a point or a segment once coincident vertices "
                            "are merged" +
                            std::string(repairs.opposite_triangle_pairs_removed > 0
                                            ? ", or cancel with a copy facing the other way"
                                            : ""));
  if (merged.size() > std::numeric_limits<std::uint32_t>::max())
    throw InvalidInputError("the mesh has " + std::to_string(merged.size()) +
                            " triangles, more than the 4294967295 rdmesh supports");

  // 5. Renumber the used vertices in their input order; drop the others.
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> new_index(n_points, kUnused);
  for (std::size_t t = 0; t < merged.size(); ++t)
    if (keep[t])
      for (std::uint32_t v : merged[t]) new_index[v] = 0;
  std::vector<std::uint32_t> original_of;  // new vertex -> input vertex
  for (std::uint32_t v = 0; v < n_points; ++v) {
    if (representative[v] != v) continue;
    if (new_index[v] == kUnused) {
      ++repairs.unused_points_removed;
      continue;
    }
    new_index[v] = static_cast<std::uint32_t>(original_of.size());
    original_of.push_back(v);
  }
  TriangleMesh& mesh = result.mesh;
  mesh.vertices.reserve(original_of.size());
  for (std::uint32_t v : original_of) mesh.vertices.push_back(soup.points[v]);
  std::vector<std::size_t> mesh_source;
  for (std::size_t t = 0; t < merged.size(); ++t) {
    if (!keep[t]) continue;
    const auto& tri = merged[t];
    mesh.triangles.push_back({new_index[tri[0]], new_index[tri[1]], new_index[tri[2]]});
    mesh_source.push_back(merged_source[t]);
    if (is_zero_area(soup.points[tri[0]], soup.points[tri[1]], soup.points[tri[2]]))
      ++repairs.zero_area_triangles;
  }

  // 6. The mesher needs a closed manifold surface.
  MeshTopology& topology = result.topology;
  topology = analyze_topology(mesh);
  // Solid mode closes holes itself; with features a border is a feature curve.
  if (topology.border_edges > 0 && !options.solid && !options.features) {
    const EdgeExample e = *first_edge(mesh, true);
    throw InvalidInputError(
        "the surface is open: " + plural(topology.border_edges, "border edge", "border edges") +
            " (for example the edge between vertices " + std::to_string(original_of[e.a]) +
            " and " + std::to_string(original_of[e.b]) +
            "); without features (--no-features) rdmesh meshes closed surfaces only: with them (the default) a border is kept as a feature curve, and --solid closes holes by cones",
        as_id(mesh_source[e.triangle]), original_of[e.a]);
  }
  // The solid mode takes them as part of the soup: the winding number is defined for any set
  // of oriented triangles (two parts exported touching along an edge give four there).
  if (topology.non_manifold_edges > 0 && !options.features && !options.solid) {
    const EdgeExample e = *first_edge(mesh, false);
    throw InvalidInputError(
        (topology.non_manifold_edges == 1
             ? std::string("1 edge is shared")
             : std::to_string(topology.non_manifold_edges) + " edges are shared") +
            " by three or more triangles (for example the edge between vertices " +
            std::to_string(original_of[e.a]) + " and " + std::to_string(original_of[e.b]) +
            " is shared by " + std::to_string(e.uses) +
            " triangles); rdmesh meshes manifold surfaces",
        as_id(mesh_source[e.triangle]), original_of[e.a]);
  }

  // 7. Pinched vertices: the triangles around a vertex must form one fan. Where two parts of
  // the surface share only a point, the plain mode refuses; the solid mode gives each fan
  // its own copy of the point (the parts then touch there, as two components). The topology
  // above counted them (its non-manifold vertices, the edges being manifold by now): the
  // second pairing of the edges is done only when there is one.
  const PinchedVertex pinched = topology.non_manifold_vertices > 0 && topology.non_manifold_edges == 0
                                    ? find_pinched_vertices(mesh, options.solid)
                                    : PinchedVertex{};
  if (pinched.count > 0 && !options.solid)
    throw InvalidInputError(
        "vertex " + std::to_string(original_of[pinched.example]) + " is pinched: the triangles "
            "around it form " + std::to_string(pinched.fans) + " fans that share only that point"
            " (" + plural(pinched.count, "pinched vertex", "pinched vertices") +
            "); rdmesh meshes manifold surfaces",
        -1, original_of[pinched.example]);
  repairs.pinched_vertices_split = options.solid ? pinched.copies : 0;
  if (repairs.pinched_vertices_split > 0) topology = analyze_topology(mesh);  // new vertices
  return result;
}

}  // namespace rdmesh
