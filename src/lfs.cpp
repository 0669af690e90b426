// The local feature size at a mesh's vertices (lfs.h): tangent balls through neighbours and
// normal rays, per sector between sharp edges, then made 1-Lipschitz along the edges.

#include "rdmesh/lfs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "rdmesh/errors.h"
#include "rdmesh/size_field.h"
#include "threads.h"

namespace rdmesh {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A ray hit closer to its vertex than this fraction of the diagonal is the vertex itself
// (its own triangles met at t = 0, or a copy of the vertex a T-junction leaves): rounding.
constexpr double kSelfHit = 1e-9;
// A ray whose direction is within this sine (0.06°) of the plane of the triangle it meets
// grazes it: a normal running along a face, as at a concave edge of 90° the normal of one
// face runs along the other. Such a hit measures no thickness.
constexpr double kGrazingSine = 1e-3;
// The rays reach this many diagonals: any point of the mesh is within one.
constexpr double kRayReach = 2.0;

// Which term gave a vertex its value, before the Lipschitz pass.
enum class Term : unsigned char { None, Curvature, Thickness };

// The mesh with coincident vertices made one (lexicographic order of the coordinates, the
// first index of each group its representative), degenerate triangles left out.
struct Welded {
  std::vector<std::uint32_t> rep;  // per input vertex: its welded id
  TriangleMesh mesh;               // welded vertices, triangles with three distinct ids
  // per input triangle: its welded triangle, or kNone (degenerate once welded)
  std::vector<std::uint32_t> welded_triangle;
};

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

Welded weld(const TriangleMesh& in) {
  Welded w;
  const std::size_t n = in.vertices.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  const auto less = [&](std::uint32_t a, std::uint32_t b) {
    const Vec3 &p = in.vertices[a], &q = in.vertices[b];
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    if (p.z != q.z) return p.z < q.z;
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  w.rep.assign(n, 0);
  // Welded ids in the order of the first input index of each group, so that the welded
  // mesh of a mesh without copies is the mesh itself.
  std::vector<std::uint32_t> first(n);
  for (std::size_t k = 0; k < n;) {
    std::size_t e = k + 1;
    while (e < n && in.vertices[order[e]] == in.vertices[order[k]]) ++e;
    for (std::size_t j = k; j < e; ++j) first[order[j]] = order[k];
    k = e;
  }
  std::vector<std::uint32_t> id(n, kNone);
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::uint32_t f = first[v];
    if (id[f] == kNone) {
      id[f] = static_cast<std::uint32_t>(w.mesh.vertices.size());
      w.mesh.vertices.push_back(in.vertices[f]);
    }
    w.rep[v] = id[f];
  }
  w.welded_triangle.assign(in.triangles.size(), kNone);
  for (std::size_t t = 0; t < in.triangles.size(); ++t) {
    const auto& tri = in.triangles[t];
    const std::array<std::uint32_t, 3> c = {w.rep[tri[0]], w.rep[tri[1]], w.rep[tri[2]]};
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;
    const Vec3 &a = w.mesh.vertices[c[0]], &b = w.mesh.vertices[c[1]], &d = w.mesh.vertices[c[2]];
    if (!(squared_norm(cross(b - a, d - a)) > 0.0)) continue;
    w.welded_triangle[t] = static_cast<std::uint32_t>(w.mesh.triangles.size());
    w.mesh.triangles.push_back(c);
  }
  return w;
}

// The triangles around each welded vertex, by increasing welded triangle id (CSR).
struct Incidence {
  std::vector<std::size_t> start;
  std::vector<std::uint32_t> tri;
};

Incidence incidence(const TriangleMesh& m) {
  Incidence inc;
  inc.start.assign(m.vertices.size() + 1, 0);
  for (const auto& t : m.triangles)
    for (const std::uint32_t v : t) ++inc.start[v + 1];
  for (std::size_t v = 0; v < m.vertices.size(); ++v) inc.start[v + 1] += inc.start[v];
  inc.tri.resize(inc.start.back());
  std::vector<std::size_t> at(inc.start.begin(), inc.start.end() - 1);
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
    for (const std::uint32_t v : m.triangles[t]) inc.tri[at[v]++] = t;
  return inc;
}

// The corner angle of triangle `t` at its vertex `v`.
double corner_angle(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t, std::uint32_t v) {
  int k = 0;
  while (t[k] != v) ++k;
  const Vec3& p = m.vertices[t[k]];
  const Vec3 a = m.vertices[t[(k + 1) % 3]] - p, b = m.vertices[t[(k + 2) % 3]] - p;
  return std::atan2(norm(cross(a, b)), dot(a, b));
}

bool has_vertex(const std::array<std::uint32_t, 3>& t, std::uint32_t v) {
  return t[0] == v || t[1] == v || t[2] == v;
}

struct VertexValue {
  double lfs = std::numeric_limits<double>::infinity();
  Term term = Term::None;
  std::size_t rays = 0;
};

class Estimator {
 public:
  Estimator(const Welded& w, const SurfaceOracle& rays, double crease_angle_deg, double diagonal)
      : w_(w),
        m_(w.mesh),
        rays_(rays),
        inc_(incidence(w.mesh)),
        cos_crease_(std::cos(crease_angle_deg * kPi / 180.0)),
        diagonal_(diagonal) {
    normals_.reserve(m_.triangles.size());
    for (const auto& t : m_.triangles)
      normals_.push_back(normalized(
          cross(m_.vertices[t[1]] - m_.vertices[t[0]], m_.vertices[t[2]] - m_.vertices[t[0]])));
  }

  VertexValue at(std::uint32_t v) const {
    VertexValue out;
    const std::size_t b = inc_.start[v], e = inc_.start[v + 1];
    if (b == e) return out;
    // Sectors: v's triangles joined across the edges (v, u) they share whose normals turn
    // by at most the crease angle (a union-find over at most a few dozen triangles).
    const std::size_t n = e - b;
    std::vector<std::size_t> parent(n);
    std::iota(parent.begin(), parent.end(), std::size_t{0});
    const auto find = [&](std::size_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const auto& ti = m_.triangles[inc_.tri[b + i]];
        const auto& tj = m_.triangles[inc_.tri[b + j]];
        int shared = 0;
        for (const std::uint32_t x : ti) shared += has_vertex(tj, x) ? 1 : 0;
        if (shared < 2) continue;
        if (dot(normals_[inc_.tri[b + i]], normals_[inc_.tri[b + j]]) < cos_crease_) continue;
        const std::size_t ri = find(i), rj = find(j);
        if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
      }
    for (std::size_t root = 0; root < n; ++root) {
      if (find(root) != root) continue;
      // The sector's normal: its triangles' normals weighted by their angles at v.
      Vec3 normal{0, 0, 0};
      for (std::size_t i = 0; i < n; ++i)
        if (find(i) == root) {
          const std::uint32_t t = inc_.tri[b + i];
          normal = normal + corner_angle(m_, m_.triangles[t], v) * normals_[t];
        }
      if (!(squared_norm(normal) > 0.0)) continue;
      normal = normalized(normal);
      const Vec3& p = m_.vertices[v];
      /* Term 1: r(u) = |u − v|² / (2 |(u − v)·n|), the tangent ball at v through u. */
      for (std::size_t i = 0; i < n; ++i) {
        if (find(i) != root) continue;
        for (const std::uint32_t u : m_.triangles[inc_.tri[b + i]]) {
          if (u == v) continue;
          const Vec3 d = m_.vertices[u] - p;
          const double h = std::abs(dot(d, normal));
          if (!(h > 0.0)) continue;
          const double r = squared_norm(d) / (2.0 * h);
          if (r < out.lfs) out.lfs = r, out.term = Term::Curvature;
        }
      }
      /* Term 2: half the distance to the next point of S along ±n. */
      for (const double side : {-1.0, 1.0}) {
        ++out.rays;
        const double d = ray_length(v, p, side * normal);
        if (d / 2.0 < out.lfs) out.lfs = d / 2.0, out.term = Term::Thickness;
      }
    }
    return out;
  }

 private:
  // The distance from p (vertex v) along the unit direction `dir` to the first point of S
  // that is not v itself nor on v's triangles, and not grazed; infinity when none.
  double ray_length(std::uint32_t v, const Vec3& p, const Vec3& dir) const {
    const double reach = kRayReach * diagonal_;
    std::vector<SurfaceHit> hits;
    rays_.all_hits({p, p + reach * dir}, hits);
    for (const SurfaceHit& h : hits) {
      const double d = h.t * reach;
      if (d <= kSelfHit * diagonal_) continue;
      if (touches(v, h.primitive)) continue;
      if (std::abs(dot(dir, h.normal)) < kGrazingSine) continue;
      return d;
    }
    return std::numeric_limits<double>::infinity();
  }

  // Whether input triangle `t` has a corner at welded vertex v.
  bool touches(std::uint32_t v, std::int64_t t) const {
    if (t < 0 || static_cast<std::size_t>(t) >= w_.welded_triangle.size()) return false;
    const std::uint32_t wt = w_.welded_triangle[static_cast<std::size_t>(t)];
    return wt != kNone && has_vertex(m_.triangles[wt], v);
  }

  const Welded& w_;
  const TriangleMesh& m_;
  const SurfaceOracle& rays_;
  Incidence inc_;
  std::vector<Vec3> normals_;
  double cos_crease_;
  double diagonal_;
};

}  // namespace

LfsEstimate estimate_lfs(const TriangleMesh& mesh, const SurfaceOracle& rays,
                         const LfsOptions& options) {
  if (!(options.crease_angle_deg > 0.0 && options.crease_angle_deg < 180.0))
    throw CriteriaError("the crease angle of the local feature size must lie strictly between 0 "
                        "and 180 degrees");
  const Welded w = weld(mesh);
  if (w.mesh.triangles.empty())
    throw InvalidInputError("the local feature size needs a mesh with a triangle of positive area");
  Box3 box;
  for (const auto& t : w.mesh.triangles)
    for (const std::uint32_t v : t) box.extend(w.mesh.vertices[v]);
  LfsEstimate out;
  out.diagonal = box.diagonal();

  Estimator estimator(w, rays, options.crease_angle_deg, out.diagonal);
  const std::size_t n = w.mesh.vertices.size();
  std::vector<VertexValue> values(n);
  // Each vertex on its own: its value does not depend on how the vertices are shared out.
  in_arena(options.threads, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t v = r.begin(); v < r.end(); ++v)
                          values[v] = estimator.at(static_cast<std::uint32_t>(v));
                      });
    return 0;
  });

  std::vector<double> raw(n);
  for (std::size_t v = 0; v < n; ++v) raw[v] = std::min(values[v].lfs, out.diagonal);
  // lfs(v) ≤ lfs(u) + |u − v| ≤ lfs(u) + d_edges(u, v) (Amenta–Bern, Lemma 1).
  SizeFieldLimits lipschitz;
  lipschitz.gradation = 1.0;
  const std::vector<double> lip = limit_sizes(w.mesh, raw, lipschitz);

  std::vector<char> used(n, 0);
  for (const auto& t : w.mesh.triangles)
    for (const std::uint32_t v : t) used[v] = 1;
  out.min = std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < n; ++v) {
    out.rays += values[v].rays;
    if (!used[v]) continue;
    out.min = std::min(out.min, lip[v]);
    out.max = std::max(out.max, lip[v]);
    if (lip[v] < raw[v])
      ++out.counts.lipschitz;
    else if (values[v].term == Term::Curvature && values[v].lfs <= out.diagonal)
      ++out.counts.curvature;
    else if (values[v].term == Term::Thickness && values[v].lfs <= out.diagonal)
      ++out.counts.thickness;
    else
      ++out.counts.unbounded;
  }
  out.lfs.resize(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    out.lfs[v] = used[w.rep[v]] ? lip[w.rep[v]] : out.diagonal;
  return out;
}

}  // namespace rdmesh
