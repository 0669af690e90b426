// Geometry shared by the mesh oracles. CGAL appears here only for its exact orientation
// predicate (Epick: static filters, then exact arithmetic when the filter cannot decide).

#include "mesh_queries.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "rdmesh/errors.h"

namespace rdmesh::mesh_queries {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

Point to_cgal(const Vec3& v) { return Point(v.x, v.y, v.z); }

}  // namespace

std::optional<Crossing> segment_triangle_crossing(const Vec3& a, const Vec3& b, const Vec3& p,
                                                  const Vec3& q, const Vec3& r) {
  const Point ca = to_cgal(a);
  const Point cb = to_cgal(b);
  const Point cp = to_cgal(p);
  const Point cq = to_cgal(q);
  const Point cr = to_cgal(r);
  const CGAL::Orientation on_a = CGAL::orientation(cp, cq, cr, ca);
  const CGAL::Orientation on_b = CGAL::orientation(cp, cq, cr, cb);
  // Both on the plane: the segment lies in it (or the triangle is degenerate): grazing.
  if (on_a == CGAL::COPLANAR && on_b == CGAL::COPLANAR) return std::nullopt;
  // An end exactly on the plane is taken to lie on one side of it: the side a fixed
  // direction points to (an infinitesimal step along it, as in simulation of simplicity).
  // So a point of S that ends several segments (a Voronoi vertex on S) is on the same side
  // for all of them, and only those going to the other side cross there; taking every
  // segment that touches S at an end as crossing it made the Voronoi edges around such a
  // vertex all restricted, and at the edges of an axis-aligned box (where ball centres fall
  // exactly on the faces' planes) the restricted facets met three or four to an edge at
  // every scale.
  const Vec3 n = cross(q - p, r - p);
  const auto lean = [&](CGAL::Orientation o) {
    if (o != CGAL::COPLANAR) return o;
    const double s = dot(n, Vec3{0.5772156649015329, 0.3183098861837907, 0.7853981633974483});
    const double s2 = dot(n, Vec3{0.2718281828459045, -0.6931471805599453, 0.1414213562373095});
    const double pick = s != 0.0 ? s : s2;
    return pick < 0.0 ? CGAL::NEGATIVE : CGAL::POSITIVE;
  };
  const CGAL::Orientation side_a = lean(on_a);
  const CGAL::Orientation side_b = lean(on_b);
  // Same side: no crossing.
  if (side_a == side_b) return std::nullopt;

  const CGAL::Orientation e0 = CGAL::orientation(ca, cb, cp, cq);
  const CGAL::Orientation e1 = CGAL::orientation(ca, cb, cq, cr);
  const CGAL::Orientation e2 = CGAL::orientation(ca, cb, cr, cp);
  const bool has_positive =
      e0 == CGAL::POSITIVE || e1 == CGAL::POSITIVE || e2 == CGAL::POSITIVE;
  const bool has_negative =
      e0 == CGAL::NEGATIVE || e1 == CGAL::NEGATIVE || e2 == CGAL::NEGATIVE;
  if (has_positive && has_negative) return std::nullopt;

  /* With n = (q − p) × (r − p), v_x = n · (x − p) is the signed volume (×6) of (p, q, r, x),
     affine along the segment: v(t) = (1 − t) v_a + t v_b, zero at t = v_a / (v_a − v_b).
     The point is built from the end nearer the plane, so its error is relative to the
     short part of the segment. */
  Crossing crossing;
  crossing.on_boundary = e0 == CGAL::COPLANAR || e1 == CGAL::COPLANAR || e2 == CGAL::COPLANAR ||
                         on_a == CGAL::COPLANAR || on_b == CGAL::COPLANAR;
  if (on_a == CGAL::COPLANAR) {
    crossing.t = 0.0;
    crossing.point = a;
    return crossing;
  }
  if (on_b == CGAL::COPLANAR) {
    crossing.t = 1.0;
    crossing.point = b;
    return crossing;
  }
  const double va = dot(n, a - p);
  const double vb = dot(n, b - p);
  const double denom = va - vb;
  double t = denom != 0.0 ? va / denom : 0.5;  // both rounded to zero: any t is on the plane
  if (!(t >= 0.0)) t = 0.0;
  if (!(t <= 1.0)) t = 1.0;
  crossing.t = t;
  if (std::abs(va) <= std::abs(vb) || denom == 0.0) {
    crossing.point = a + t * (b - a);
  } else {
    const double s = std::clamp(vb / (vb - va), 0.0, 1.0);
    crossing.point = b + s * (a - b);
  }
  // A segment lying in the triangle's plane to rounding (its ends on either side by less
  // than the error of v_a and v_b: a Voronoi edge in the plane of a face, as when a facet's
  // circumcentre is on an edge of a box) gives a t that means nothing, and a point along
  // the segment that can be far outside the triangle. The point is then the nearest one of
  // the triangle: on S, and on the segment's line where it enters the triangle.
  // (Only a segment within a microradian of the plane is looked at: elsewhere t is sound.)
  const double length = norm(b - a);
  if (std::abs(denom) < 1e-6 * norm(n) * length) {
    const double tolerance = 1e-9 * (length + std::max({std::abs(a.x), std::abs(a.y), std::abs(a.z)}));
    const Vec3 on_triangle = closest_point_on_triangle(crossing.point, p, q, r);
    if (squared_distance(on_triangle, crossing.point) > tolerance * tolerance)
      crossing.point = on_triangle;
  }
  // A triangle in a coordinate plane (a face of an axis-aligned box): the point is put on
  // it exactly, not a rounding off it. (Left a rounding off, ball centres near z = 0 got
  // coordinates such as 1e-109, and the exact circumcentres of the flat cells they made
  // spent their time in numbers spanning 1e4 to 1e-126.)
  if (p.x == q.x && q.x == r.x) crossing.point.x = p.x;
  if (p.y == q.y && q.y == r.y) crossing.point.y = p.y;
  if (p.z == q.z && q.z == r.z) crossing.point.z = p.z;
  return crossing;
}

Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  return normalized(cross(b - a, c - a));
}

void sort_and_merge_hits(std::vector<SurfaceHit>& hits, double merge_distance) {
  std::sort(hits.begin(), hits.end(), [](const SurfaceHit& x, const SurfaceHit& y) {
    if (x.t != y.t) return x.t < y.t;
    return x.primitive < y.primitive;
  });
  const double merge2 = merge_distance * merge_distance;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    bool duplicate = kept > 0 && squared_distance(hits[i].point, hits[kept - 1].point) <= merge2;
    for (std::size_t k = 0; k < kept && !duplicate; ++k)
      duplicate = hits[k].primitive == hits[i].primitive;
    if (!duplicate) hits[kept++] = hits[i];
  }
  hits.resize(kept);
}

VertexTriangles vertex_triangles(const TriangleMesh& mesh) {
  VertexTriangles adj;
  adj.offsets.assign(mesh.vertices.size() + 1, 0);
  for (const auto& tri : mesh.triangles)
    for (std::uint32_t v : tri) ++adj.offsets[v + 1];
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) adj.offsets[v + 1] += adj.offsets[v];
  adj.triangles.resize(adj.offsets.back());
  std::vector<std::uint32_t> fill(adj.offsets.begin(), adj.offsets.end() - 1);
  // Triangles in ascending order, so each row comes out sorted.
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t]) adj.triangles[fill[v]++] = t;
  return adj;
}

std::vector<Vec3> farthest_point_initial_points(const TriangleMesh& mesh,
                                                std::size_t per_component, std::uint64_t seed) {
  std::vector<Vec3> points;
  if (per_component == 0 || mesh.triangles.empty()) return points;
  const std::vector<std::uint32_t> component = component_ids(mesh);
  const std::uint32_t count = *std::max_element(component.begin(), component.end()) + 1;
  // The vertices of each component in ascending id order (a vertex of several components,
  // a pinched one, in each): the components of each vertex's triangles, vertex by vertex.
  const VertexTriangles around = vertex_triangles(mesh);
  std::vector<std::vector<std::uint32_t>> members(count);
  for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v)
    for (std::uint32_t i = around.offsets[v]; i < around.offsets[v + 1]; ++i) {
      std::vector<std::uint32_t>& m = members[component[around.triangles[i]]];
      if (m.empty() || m.back() != v) m.push_back(v);
    }

  std::vector<double> nearest2;
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::vector<std::uint32_t>& verts = members[k];
    // One generator per component, so adding a component does not move the others' points.
    // The golden-ratio constant spreads consecutive component ids over the seed space.
    std::mt19937_64 rng(seed + 0x9E3779B97F4A7C15ull * (k + 1));
    // Modulo rather than std::uniform_int_distribution: the latter's output is not specified
    // by the standard, and the sample must be the same with every standard library.
    std::size_t pick = static_cast<std::size_t>(rng() % verts.size());
    nearest2.assign(verts.size(), std::numeric_limits<double>::infinity());
    for (std::size_t n = 0; n < per_component; ++n) {
      const Vec3 chosen = mesh.vertices[verts[pick]];
      points.push_back(chosen);
      std::size_t farthest = 0;
      double farthest2 = -1.0;
      for (std::size_t i = 0; i < verts.size(); ++i) {
        nearest2[i] = std::min(nearest2[i], squared_distance(mesh.vertices[verts[i]], chosen));
        if (nearest2[i] > farthest2) {
          farthest2 = nearest2[i];
          farthest = i;
        }
      }
      if (!(farthest2 > 0.0)) break;  // every vertex position of the component is taken
      pick = farthest;
    }
  }
  return points;
}

namespace {

// Longest-edge bisection of triangle (a, b, c) until every piece's longest edge is at most
// `spacing`: calls emit(m) for the midpoint made by each bisection, and returns how many.
// Each piece's corners are then among a, b, c and the points emitted, so every point of
// the triangle is within spacing/√3 of one (a piece's farthest point from its corners is
// its circumcentre when acute, R ≤ longest/√3, else the middle of its longest edge). For
// degenerate (collinear) triangles, where it samples the segment.
template <class Emit>
std::size_t bisect_to(const Vec3& a, const Vec3& b, const Vec3& c, double spacing, Emit&& emit) {
  const double sq_spacing = spacing * spacing;
  std::size_t count = 0;
  std::vector<std::array<Vec3, 3>> stack{{a, b, c}};
  while (!stack.empty()) {
    const std::array<Vec3, 3> t = stack.back();
    stack.pop_back();
    int longest = 0;
    double sq_longest = -1.0;
    for (int k = 0; k < 3; ++k) {
      const double sq = squared_distance(t[k], t[(k + 1) % 3]);
      if (sq > sq_longest) {
        sq_longest = sq;
        longest = k;
      }
    }
    if (sq_longest <= sq_spacing) continue;
    const Vec3& p = t[longest];
    const Vec3& q = t[(longest + 1) % 3];
    const Vec3& r = t[(longest + 2) % 3];
    const Vec3 m = 0.5 * (p + q);
    emit(m);
    ++count;
    stack.push_back({p, m, r});
    stack.push_back({m, q, r});
  }
  return count;
}

// A square lattice of step s = spacing·√(2/3) in the plane of triangle (a, b, c), anchored
// at a and aligned with ab: each lattice point within s/√2 of the triangle, moved to its
// closest point of the triangle, is emitted; returns how many. Every point p of the
// triangle is within s/√2 = spacing/√3 of a lattice point q (the square's covering radius),
// which is then emitted as its projection, no farther from p than q (projection onto a
// convex set never increases distances, and p projects to itself). About area/s² points
// plus a band along the edges, whatever the shape. False through `ok` when the triangle
// has no reliable plane.
template <class Emit>
std::size_t lattice_cover(const Vec3& a, const Vec3& b, const Vec3& c, double spacing,
                          bool& ok, Emit&& emit) {
  const Vec3 ab = b - a, ac = c - a;
  const double len_ab = norm(ab);
  ok = false;
  if (!(len_ab > 0.0)) return 0;
  const Vec3 u = ab / len_ab;
  const Vec3 w = ac - dot(ac, u) * u;
  const double len_w = norm(w);
  if (!(len_w > 1e-9 * std::max(len_ab, norm(ac)))) return 0;
  ok = true;
  const Vec3 v = w / len_w;
  const double step = spacing * std::sqrt(2.0 / 3.0);
  const double reach = step / std::sqrt(2.0);
  const double cx = dot(ac, u), cy = len_w;  // c in the (u, v) frame; a = (0, 0), b = (|ab|, 0)
  const auto i0 = static_cast<long long>(std::floor((std::min(0.0, cx) - reach) / step));
  const auto i1 = static_cast<long long>(std::ceil((std::max(len_ab, cx) + reach) / step));
  const auto j0 = static_cast<long long>(std::floor(-reach / step));
  const auto j1 = static_cast<long long>(std::ceil((cy + reach) / step));
  std::size_t count = 0;
  for (long long i = i0; i <= i1; ++i)
    for (long long j = j0; j <= j1; ++j) {
      const Vec3 q = a + (static_cast<double>(i) * step) * u + (static_cast<double>(j) * step) * v;
      const Vec3 on = closest_point_on_triangle(q, a, b, c);
      if (squared_distance(q, on) > reach * reach) continue;
      emit(on);
      ++count;
    }
  return count;
}

// Asks for transparent huge pages on the 2 MiB-aligned part of a large buffer about to be
// filled (advice only): one page fault per 2 MiB instead of one per 4 KiB, which on a
// virtual machine that backs memory lazily costs 5-10 us each (knot1 at 1/200 of the
// diagonal: 9.8 MB of samples, 2,400 faults).
void advise_huge_pages(void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto at = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (at + kHuge - 1) / kHuge * kHuge;
  const std::uintptr_t end = (at + bytes) / kHuge * kHuge;
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace

std::vector<Vec3> mesh_surface_samples(const TriangleMesh& mesh, double spacing) {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw InvalidInputError("surface_samples: spacing must be positive and finite");
  // 1e9 points are 24 GB of coordinates: a spacing that small is a caller's mistake, and
  // failing early beats exhausting memory.
  constexpr double kMaxSamples = 1e9;
  // Each triangle is sampled by whichever cover gives fewer points: the barycentric grid of
  // n = ⌈longest edge / spacing⌉ steps ((n+1)(n+2)/2 points whatever the area: the best on
  // a well-shaped triangle), or a square lattice in its plane (lattice_cover: about
  // 1.5·area/spacing² points plus a band along the edges, whatever the shape; pinion's long
  // thin triangles took 4.5 million grid points at a spacing of 1/400 of the diagonal, 120
  // per output vertex). A degenerate triangle is bisected instead (bisect_to). Each cover
  // puts every point of the triangle within spacing/√3 of a sample. A triangle whose grid
  // would be over 64 points has its lattice counted first (a pass without storing).
  constexpr double kCompareAbove = 64.0;
  enum class Cover : std::uint8_t { Grid, Lattice, Bisection };
  std::vector<std::uint32_t> subdivisions(mesh.triangles.size());
  std::vector<Cover> cover(mesh.triangles.size(), Cover::Grid);
  double total = static_cast<double>(mesh.vertices.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3& a = mesh.vertices[tri[0]];
    const Vec3& b = mesh.vertices[tri[1]];
    const Vec3& c = mesh.vertices[tri[2]];
    const double longest =
        std::max({distance(a, b), distance(b, c), distance(c, a)});
    const double n = std::max(1.0, std::ceil(longest / spacing));
    const double grid = 0.5 * (n + 1.0) * (n + 2.0);
    if (total + grid > kMaxSamples)
      throw InvalidInputError("surface_samples: spacing too small (over 1e9 samples)");
    subdivisions[t] = static_cast<std::uint32_t>(n);
    double count = grid;
    if (grid > kCompareAbove) {
      bool ok = false;
      const double lattice =
          static_cast<double>(lattice_cover(a, b, c, spacing, ok, [](const Vec3&) {}));
      if (ok && lattice < grid) {
        cover[t] = Cover::Lattice;
        count = lattice;
      } else if (!ok) {
        cover[t] = Cover::Bisection;
        count = static_cast<double>(bisect_to(a, b, c, spacing, [](const Vec3&) {}));
      }
    }
    total += count;
  }

  std::vector<Vec3> samples;
  samples.reserve(static_cast<std::size_t>(total));
  advise_huge_pages(samples.data(), samples.capacity() * sizeof(Vec3));
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const auto& tri : mesh.triangles)
    for (std::uint32_t v : tri) used[v] = 1;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (used[v]) samples.push_back(mesh.vertices[v]);

  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const std::uint32_t n = subdivisions[t];
    const auto& tri = mesh.triangles[t];
    const auto keep = [&](const Vec3& p) { samples.push_back(p); };
    if (cover[t] == Cover::Lattice) {
      bool ok = false;
      lattice_cover(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]], spacing,
                    ok, keep);
      continue;
    }
    if (cover[t] == Cover::Bisection) {
      bisect_to(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]], spacing,
                keep);
      continue;
    }
    if (n < 2) continue;  // the corners alone
    const Vec3& a = mesh.vertices[tri[0]];
    const Vec3 ab = mesh.vertices[tri[1]] - a;
    const Vec3 ac = mesh.vertices[tri[2]] - a;
    const double inv = 1.0 / n;
    for (std::uint32_t i = 0; i <= n; ++i) {
      for (std::uint32_t j = 0; i + j <= n; ++j) {
        const bool corner = (i == 0 && j == 0) || i == n || j == n;
        if (corner) continue;
        samples.push_back(a + (i * inv) * ab + (j * inv) * ac);
      }
    }
  }
  return samples;
}

std::optional<SurfaceTopology> mesh_surface_topology(const TriangleMesh& mesh) {
  const MeshTopology topo = analyze_topology(mesh);
  for (const ComponentTopology& c : topo.components)
    if (!c.closed_manifold()) return std::nullopt;
  return SurfaceTopology::of(topo);
}

void validate_mesh(const TriangleMesh& mesh, const std::string& who) {
  if (mesh.triangles.empty()) throw InvalidInputError(who + ": the mesh has no triangle");
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      if (v >= mesh.vertices.size())
        throw InvalidInputError(who + ": vertex index out of range in triangle " +
                                    std::to_string(t),
                                static_cast<std::int64_t>(t), static_cast<std::int64_t>(v));
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!is_finite(mesh.vertices[v]))
      throw InvalidInputError(who + ": non-finite coordinate at vertex " + std::to_string(v),
                              -1, static_cast<std::int64_t>(v));
}

MeshOracleBase::MeshOracleBase(TriangleMesh mesh, const std::string& who)
    : mesh_(std::move(mesh)) {
  validate_mesh(mesh_, who);
  box_ = rdmesh::bounding_box(mesh_);
  area_ = surface_area(mesh_);
  merge_distance_ = 1e-10 * box_.diagonal();
  topology_ = mesh_surface_topology(mesh_);
  normals_.reserve(mesh_.triangles.size());
  for (const auto& tri : mesh_.triangles)
    normals_.push_back(
        triangle_normal(mesh_.vertices[tri[0]], mesh_.vertices[tri[1]], mesh_.vertices[tri[2]]));
  find_sharp_creases();
}

void MeshOracleBase::find_sharp_creases() {
  // Edges of exactly two triangles whose normals are more than 90 degrees apart (and, for
  // feature_samples, those more than kFeatureTurnDeg apart). Where the
  // two run along the edge the same way (one of them faces against the other: an input
  // oriented inconsistently), the second's normal is turned first: the surface has no
  // crease there, and a turned triangle in a smooth part would otherwise look like a blade
  // of 0° (one such triangle in elephant drew 24 mirrors and 118 angle repairs).
  const std::vector<EdgeUse> halves = sorted_edge_uses(mesh_.triangles);
  for (std::size_t i = 0; i + 1 < halves.size(); ++i) {
    const EdgeUse& x = halves[i];
    const EdgeUse& y = halves[i + 1];
    if (x.lo != y.lo || x.hi != y.hi) continue;
    if (i + 2 < halves.size() && halves[i + 2].lo == x.lo && halves[i + 2].hi == x.hi) continue;
    const Vec3 ny = x.forward != y.forward ? normals_[y.triangle] : -1.0 * normals_[y.triangle];
    const double cos_turn = dot(normals_[x.triangle], ny);
    if (cos_turn < kFeatureCosTurn) feature_edges_.push_back({x.lo, x.hi});
    if (cos_turn >= 0.0) continue;
    const Vec3& a = mesh_.vertices[x.lo];
    const Vec3& b = mesh_.vertices[x.hi];
    creases_.add(a, b, normals_[x.triangle], ny);
  }
  creases_.build(box_.min, 1e-9 * box_.diagonal(), CreaseIndex::kMirrorMinInputWedgeDeg,
                 CreaseIndex::kMirrorMaxInputWedgeDeg);
}

std::vector<Vec3> MeshOracleBase::feature_samples(double spacing) const {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw InvalidInputError("feature_samples: spacing must be positive and finite");
  std::vector<char> taken(mesh_.vertices.size(), 0);
  std::vector<Vec3> out;
  for (const auto& [lo, hi] : feature_edges_) {
    for (const std::uint32_t v : {lo, hi})
      if (!taken[v]) {
        taken[v] = 1;
        out.push_back(mesh_.vertices[v]);
      }
    const Vec3& a = mesh_.vertices[lo];
    const Vec3& b = mesh_.vertices[hi];
    const double pieces = std::ceil(distance(a, b) / spacing);
    if (pieces > 1e9 || static_cast<double>(out.size()) + pieces > 1e9)
      throw InvalidInputError("feature_samples: spacing too small (over 1e9 samples)");
    const auto n = static_cast<std::size_t>(pieces);
    for (std::size_t k = 1; k < n; ++k)
      out.push_back(a + (static_cast<double>(k) / static_cast<double>(n)) * (b - a));
  }
  return out;
}

std::optional<Vec3> MeshOracleBase::nearest_sharp_crease_point(const Vec3& p,
                                                               double radius) const {
  const auto n = creases_.nearest(p, radius);
  if (!n) return std::nullopt;
  return n->point;
}

std::optional<Vec3> MeshOracleBase::mirror_across_sharp_crease(const Vec3& p,
                                                               double scale) const {
  return creases_.mirror(*this, p, scale);
}

void CreaseIndex::add(const Vec3& a, const Vec3& b, const Vec3& na, const Vec3& nb) {
  segments_.push_back({a, b});
  constexpr double kDegreesPerRadian = 57.295779513082320877;
  wedge_deg_.push_back(180.0 - std::atan2(norm(cross(na, nb)), dot(na, nb)) * kDegreesPerRadian);
  const Vec3 diff = na - nb;
  const double len = norm(diff);
  mirror_normal_.push_back(len > 0.0 ? diff / len : diff);
}

std::array<long, 3> CreaseIndex::cell(const Vec3& p) const {
  return {static_cast<long>(std::floor((p.x - origin_.x) / cell_)),
          static_cast<long>(std::floor((p.y - origin_.y) / cell_)),
          static_cast<long>(std::floor((p.z - origin_.z) / cell_))};
}

std::uint64_t CreaseIndex::key(const std::array<long, 3>& c) {
  // 21 bits per axis (the grid spans the bounding box at the crease-segment scale).
  auto part = [](long v) { return static_cast<std::uint64_t>(v) & 0x1FFFFF; };
  return part(c[0]) | (part(c[1]) << 21) | (part(c[2]) << 42);
}

void CreaseIndex::build(const Vec3& origin, double min_cell, double mirror_min_wedge_deg,
                        double mirror_max_wedge_deg) {
  origin_ = origin;
  grid_.clear();
  mirror_min_wedge_deg_ = mirror_min_wedge_deg;
  mirror_max_wedge_deg_ = mirror_max_wedge_deg;
  mirrorable_.reset();
  if (segments_.empty()) return;
  auto mirrorable = std::make_unique<CreaseIndex>();
  for (std::size_t k = 0; k < segments_.size(); ++k)
    if (wedge_deg_[k] >= mirror_min_wedge_deg && wedge_deg_[k] <= mirror_max_wedge_deg) {
      mirrorable->segments_.push_back(segments_[k]);
      mirrorable->wedge_deg_.push_back(wedge_deg_[k]);
      mirrorable->mirror_normal_.push_back(mirror_normal_[k]);
    }
  if (mirrorable->segments_.size() < segments_.size()) {
    mirrorable->build(origin, min_cell, 0.0, 360.0);  // all in range: no index of its own
    mirrorable_ = std::move(mirrorable);
  }
  // Cells about as long as the average crease segment: each query looks at a few cells.
  double total = 0.0;
  for (const auto& s : segments_) total += distance(s[0], s[1]);
  cell_ = std::max(total / static_cast<double>(segments_.size()), min_cell);
  for (std::uint32_t k = 0; k < segments_.size(); ++k) {
    Box3 b;
    b.extend(segments_[k][0]);
    b.extend(segments_[k][1]);
    const std::array<long, 3> lo = cell(b.min), hi = cell(b.max);
    for (long x = lo[0]; x <= hi[0]; ++x)
      for (long y = lo[1]; y <= hi[1]; ++y)
        for (long z = lo[2]; z <= hi[2]; ++z) grid_[key({x, y, z})].push_back(k);
  }
}

std::vector<std::vector<Vec3>> CreaseIndex::polylines(double narrower_than_deg) const {
  std::vector<std::vector<Vec3>> out;
  if (segments_.empty()) return out;
  // Endpoints are welded when they round to the same point (the crossing of one edge with
  // one triangle, computed for the two triangle pairs it ends).
  const double tol = 1e-9 * cell_;
  std::map<std::array<long long, 3>, std::uint32_t> ids;
  std::vector<Vec3> nodes;
  auto node = [&](const Vec3& p) {
    const std::array<long long, 3> k = {std::llround(p.x / tol), std::llround(p.y / tol),
                                        std::llround(p.z / tol)};
    auto [it, fresh] = ids.emplace(k, static_cast<std::uint32_t>(nodes.size()));
    if (fresh) nodes.push_back(p);
    return it->second;
  };
  std::vector<std::array<std::uint32_t, 2>> edges;
  std::vector<char> narrow;  // per edge: its crease narrower than narrower_than_deg
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const std::uint32_t a = node(segments_[k][0]), b = node(segments_[k][1]);
    if (a == b) continue;
    edges.push_back({a, b});
    narrow.push_back(wedge_deg_[k] < narrower_than_deg);
  }
  std::vector<std::vector<std::uint32_t>> adj(nodes.size());
  for (std::uint32_t e = 0; e < edges.size(); ++e) {
    adj[edges[e][0]].push_back(e);
    adj[edges[e][1]].push_back(e);
  }
  std::vector<char> used(edges.size(), 0);
  auto walk = [&](std::uint32_t start, std::uint32_t e) {
    std::vector<Vec3> line{nodes[start]};
    std::uint32_t at = start;
    bool keep = false;
    for (;;) {
      used[e] = 1;
      keep = keep || narrow[e];
      at = edges[e][0] == at ? edges[e][1] : edges[e][0];
      line.push_back(nodes[at]);
      if (adj[at].size() != 2) break;
      const std::uint32_t next = adj[at][0] == e ? adj[at][1] : adj[at][0];
      if (used[next]) break;
      e = next;
    }
    if (keep) out.push_back(std::move(line));
  };
  for (std::uint32_t v = 0; v < nodes.size(); ++v)
    if (adj[v].size() != 2)
      for (std::uint32_t e : adj[v])
        if (!used[e]) walk(v, e);
  for (std::uint32_t e = 0; e < edges.size(); ++e)
    if (!used[e]) walk(edges[e][0], e);  // closed loops
  return out;
}

std::optional<CreaseIndex::Nearest> CreaseIndex::nearest(const Vec3& p, double radius) const {
  if (segments_.empty() || !(radius > 0.0)) return std::nullopt;
  std::optional<Nearest> best;
  double best2 = radius * radius;
  auto consider = [&](std::uint32_t k) {
    const Vec3 q = closest_point_on_segment(p, segments_[k][0], segments_[k][1]);
    const double d2 = squared_distance(p, q);
    if (d2 < best2 || (d2 == best2 && (!best || k < best->crease))) {
      best2 = d2;
      best = Nearest{k, q};
    }
  };
  const std::array<long, 3> lo = cell({p.x - radius, p.y - radius, p.z - radius});
  const std::array<long, 3> hi = cell({p.x + radius, p.y + radius, p.z + radius});
  const double cells = static_cast<double>(hi[0] - lo[0] + 1) *
                       static_cast<double>(hi[1] - lo[1] + 1) *
                       static_cast<double>(hi[2] - lo[2] + 1);
  if (cells > static_cast<double>(segments_.size())) {  // a large radius: scan every crease
    for (std::uint32_t k = 0; k < segments_.size(); ++k) consider(k);
    return best;
  }
  for (long x = lo[0]; x <= hi[0]; ++x)
    for (long y = lo[1]; y <= hi[1]; ++y)
      for (long z = lo[2]; z <= hi[2]; ++z) {
        const auto it = grid_.find(key({x, y, z}));
        if (it == grid_.end()) continue;
        for (std::uint32_t k : it->second) consider(k);
      }
  return best;
}

std::optional<Vec3> CreaseIndex::mirror(const SurfaceOracle& closest, const Vec3& p,
                                        double scale) const {
  const double radius = 8.0 * scale;
  if (mirrorable_ && !mirrorable_->nearest(p, radius)) return std::nullopt;
  const auto g = nearest(p, radius);
  if (!g) return std::nullopt;
  const double wedge = wedge_deg_[g->crease];
  if (wedge > mirror_max_wedge_deg_ || wedge < mirror_min_wedge_deg_) return std::nullopt;
  constexpr double kRadiansPerDegree = 0.017453292519943295;
  const double reach = kMirrorReach * scale / std::sin(wedge * kRadiansPerDegree);
  const double from_crease = std::sqrt(squared_distance(p, g->point));
  if (from_crease > reach) return std::nullopt;
  const Vec3& m = mirror_normal_[g->crease];
  const ClosestPoint c = closest.closest_point(p - (2.0 * dot(p - g->point, m)) * m);
  if (c.distance > kMirrorOffSurface * from_crease) return std::nullopt;
  return c.point;
}

std::vector<Vec3> MeshOracleBase::initial_points(std::size_t per_component,
                                                 std::uint64_t seed) const {
  return farthest_point_initial_points(mesh_, per_component, seed);
}

std::vector<Vec3> MeshOracleBase::surface_samples(double spacing) const {
  return mesh_surface_samples(mesh_, spacing);
}

std::string MeshOracleBase::size_text() const {
  return std::to_string(mesh_.vertices.size()) + " vertices, " +
         std::to_string(mesh_.triangles.size()) + " triangles";
}

}  // namespace rdmesh::mesh_queries
