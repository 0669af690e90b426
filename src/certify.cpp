// Quality measurements on a mesh. Everything here reads the mesh and asks an oracle; nothing
// trusts how the mesh was made.

#include "rdmesh/certify.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>

#include "threads.h"

namespace rdmesh {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

}  // namespace

std::array<double, 3> triangle_angles_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
  // atan2(|u × v|, u · v) is accurate for all angles, unlike acos near 0 and 180 degrees.
  auto angle = [](const Vec3& u, const Vec3& v) {
    const double s = norm(cross(u, v));
    const double d = dot(u, v);
    if (s == 0.0 && d == 0.0) return 0.0;  // a zero-length edge
    return std::atan2(s, d) * kRadToDeg;
  };
  return {angle(b - a, c - a), angle(c - b, a - b), angle(a - c, b - c)};
}

AngleRange angle_range(const TriangleMesh& mesh) {
  AngleRange r{180.0, 0.0};
  if (mesh.triangles.empty()) return {0.0, 0.0};
  for (const auto& t : mesh.triangles) {
    const auto angles =
        triangle_angles_deg(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    for (double a : angles) {
      r.min_deg = std::min(r.min_deg, a);
      r.max_deg = std::max(r.max_deg, a);
    }
  }
  return r;
}

std::size_t facets_below_angle(const TriangleMesh& mesh, double angle_deg) {
  std::size_t below = 0;
  for (const auto& t : mesh.triangles) {
    const auto angles =
        triangle_angles_deg(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    below += std::min({angles[0], angles[1], angles[2]}) < angle_deg;
  }
  return below;
}

double max_distance_to(const std::vector<Vec3>& points, const SurfaceOracle& surface,
                       int threads) {
  return in_arena(threads, [&] {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, points.size(), 256), 0.0,
        [&](const tbb::blocked_range<std::size_t>& r, double m) {
          for (std::size_t i = r.begin(); i != r.end(); ++i)
            m = std::max(m, surface.closest_point(points[i]).distance);
          return m;
        },
        [](double a, double b) { return std::max(a, b); });
  });
}

double max_vertex_distance(const TriangleMesh& mesh, const SurfaceOracle& surface, int threads) {
  return max_distance_to(mesh.vertices, surface, threads);
}

namespace {

// A triangle of the branch and bound: its corners (indices into the evaluated points) and
// the bound on the distance over it.
struct BoundedTriangle {
  std::array<std::uint32_t, 3> corner;
  double upper;
  std::uint64_t order;  // creation order: breaks ties, so the run is deterministic
  bool operator<(const BoundedTriangle& o) const {
    return upper != o.upper ? upper < o.upper : order > o.order;
  }
};

// How far a point of triangle (a, b, c) can be from its nearest corner: the circumradius
// when the triangle is acute or right (the circumcentre is the farthest point), otherwise
// the longest edge / sqrt(2) (the triangle lies in the ball on its longest edge, where
// |pa|² + |pb|² <= |ab|²).
double farthest_from_corners(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, bc = c - b;
  const double lab = squared_norm(ab), lac = squared_norm(ac), lbc = squared_norm(bc);
  const bool acute = dot(ab, ac) >= 0.0 && dot(bc, a - b) >= 0.0 && dot(a - c, b - c) >= 0.0;
  const double longest = std::max({lab, lac, lbc});
  if (acute) {
    const double twice_area = norm(cross(ab, ac));
    if (twice_area > 0.0) {
      const double r = std::sqrt(lab * lac * lbc) / (2.0 * twice_area);
      if (std::isfinite(r)) return std::min(r, std::sqrt(0.5 * longest));
    }
  }
  return std::sqrt(0.5 * longest);
}

// The bound on the distance over triangle k of `points` (see max_distance_from_mesh): the
// Lipschitz one, and, when the surface is made of `triangles`, the largest distance from a
// corner to the surface triangle nearest to one of the corners.
double distance_bound(const std::vector<Vec3>& points, const std::vector<double>& dist,
                      const std::vector<std::int64_t>& nearest, const TriangleMesh* triangles,
                      const std::array<std::uint32_t, 3>& k) {
  const double reach = farthest_from_corners(points[k[0]], points[k[1]], points[k[2]]);
  double upper = std::max({dist[k[0]], dist[k[1]], dist[k[2]]}) + reach;
  if (triangles) {
    for (int j = 0; j < 3; ++j) {
      const std::int64_t t = nearest[k[j]];
      if (t < 0 || static_cast<std::size_t>(t) >= triangles->triangles.size()) continue;
      if ((j > 0 && t == nearest[k[0]]) || (j > 1 && t == nearest[k[1]])) continue;
      const auto& tri = triangles->triangles[static_cast<std::size_t>(t)];
      const Vec3& a = triangles->vertices[tri[0]];
      const Vec3& b = triangles->vertices[tri[1]];
      const Vec3& c = triangles->vertices[tri[2]];
      double far = 0.0;
      for (std::uint32_t v : k)
        far = std::max(far, distance(points[v], closest_point_on_triangle(points[v], a, b, c)));
      upper = std::min(upper, far);
    }
  }
  return upper;
}

// Distance to `surface` and nearest surface triangle of each point of `at`, in parallel;
// the queries counted in `queries`.
void measure_points(const SurfaceOracle& surface, int threads, const std::vector<Vec3>& at,
                    std::vector<double>& d, std::vector<std::int64_t>& nearest_triangle,
                    std::size_t& queries) {
  d.assign(at.size(), 0.0);
  nearest_triangle.assign(at.size(), -1);
  in_arena(threads, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, at.size(), 16),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) {
                          const ClosestPoint c = surface.closest_point(at[i]);
                          d[i] = c.distance;
                          nearest_triangle[i] = c.primitive;
                        }
                      });
    return 0;
  });
  queries += at.size();
}

// The query budget of a branch and bound over `mesh` (see max_distance_from_mesh).
constexpr std::size_t kQueryBudget = 20'000'000;
std::size_t query_budget(const TriangleMesh& mesh, std::size_t max_queries, std::size_t points) {
  return std::min<std::size_t>(
      max_queries > 0 ? max_queries : kQueryBudget + 64 * mesh.triangles.size(),
      (std::size_t{1} << 31) - points);
}

}  // namespace

DistanceBound max_distance_from_mesh(const TriangleMesh& mesh, const SurfaceOracle& surface,
                                     double tolerance, int threads, std::size_t max_queries) {
  DistanceBound result;
  if (mesh.triangles.empty()) return result;
  // Distance to the surface and nearest surface triangle of each point of `at`, in parallel.
  auto measure = [&](const std::vector<Vec3>& at, std::vector<double>& d,
                     std::vector<std::int64_t>& nearest_triangle) {
    measure_points(surface, threads, at, d, nearest_triangle, result.queries);
  };
  std::vector<Vec3> points(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<double> dist;
  std::vector<std::int64_t> nearest;  // the surface triangle nearest to each point
  measure(points, dist, nearest);
  const TriangleMesh* triangles = surface.triangle_mesh();
  double lower = 0.0;
  for (const auto& t : mesh.triangles)
    for (std::uint32_t v : t) lower = std::max(lower, dist[v]);
  std::uint64_t order = 0;
  // Two bounds, the smaller kept: the Lipschitz one, and, when the surface is made of
  // triangles, the distance to the surface triangle nearest to one of the corners, which is
  // convex, so at most its largest value at the corners (tight where the triangle lies
  // over one surface triangle).
  auto bound = [&](const std::array<std::uint32_t, 3>& k) {
    return BoundedTriangle{k, distance_bound(points, dist, nearest, triangles, k), order++};
  };
  // Triangles that may still hold a larger distance than found, and the largest bound of
  // those set aside (their bound was within tolerance of the largest distance found then).
  std::priority_queue<BoundedTriangle> queue;
  double set_aside = 0.0;
  auto keep = [&](const BoundedTriangle& b) {
    if (b.upper > lower + tolerance)
      queue.push(b);
    else
      set_aside = std::max(set_aside, b.upper);
  };
  for (const auto& t : mesh.triangles) keep(bound(t));
  // Rounds: up to kBatch triangles whose bound is the highest are split together, the new
  // corners measured in parallel, then the largest distance and the queue are updated in
  // order (so the result does not depend on the thread count). A triangle whose shortest
  // edge is at least half its longest is split in four at its edges' midpoints (its
  // children's bound shrinks by half); a thinner one in two at its longest edge's midpoint
  // (so that slivers become fat instead of staying slivers).
  constexpr std::size_t kBatch = 2048;
  struct Split {
    BoundedTriangle triangle;
    int edge;       // the longest edge: corners edge, edge + 1; edge + 2 opposite
    bool in_four;   // else in two at the longest edge
    std::size_t first;  // index of its first new corner in `fresh`
  };
  std::vector<Split> batch;
  std::vector<Vec3> fresh;
  std::vector<double> fresh_distance;
  std::vector<std::int64_t> fresh_nearest;
  // A tolerance far below the triangles' size (or a tiny one from a user) could split for
  // ever: past this many queries the bracket is returned as it stands (still an upper
  // bound, only wider than asked).
  // (Also below 2^31 points, which are indexed by 32 bits.)
  const std::size_t budget = query_budget(mesh, max_queries, points.size());
  while (!queue.empty() && queue.top().upper > lower + tolerance && result.queries < budget) {
    batch.clear();
    fresh.clear();
    while (!queue.empty() && queue.top().upper > lower + tolerance && batch.size() < kBatch) {
      const BoundedTriangle t = queue.top();
      queue.pop();
      std::array<double, 3> l{};
      for (int e = 0; e < 3; ++e)
        l[e] = squared_distance(points[t.corner[e]], points[t.corner[(e + 1) % 3]]);
      const int edge = static_cast<int>(std::max_element(l.begin(), l.end()) - l.begin());
      const bool in_four = 4.0 * *std::min_element(l.begin(), l.end()) >= l[edge];
      batch.push_back({t, edge, in_four, fresh.size()});
      for (int e = 0; e < (in_four ? 3 : 1); ++e) {
        const int k = (edge + e) % 3;
        fresh.push_back(0.5 * (points[t.corner[k]] + points[t.corner[(k + 1) % 3]]));
      }
    }
    measure(fresh, fresh_distance, fresh_nearest);
    for (const Split& s : batch) {
      std::array<std::uint32_t, 3> k{};  // corners from the longest edge on
      for (int e = 0; e < 3; ++e) k[e] = s.triangle.corner[(s.edge + e) % 3];
      std::array<std::uint32_t, 3> mid{};  // midpoints of edges k0k1, k1k2, k2k0
      bool degenerate = false;
      for (int e = 0; e < (s.in_four ? 3 : 1); ++e) {
        const Vec3& m = fresh[s.first + e];
        degenerate |= m == points[k[e]] || m == points[k[(e + 1) % 3]];
        mid[e] = static_cast<std::uint32_t>(points.size());
        points.push_back(m);
        dist.push_back(fresh_distance[s.first + e]);
        nearest.push_back(fresh_nearest[s.first + e]);
        lower = std::max(lower, fresh_distance[s.first + e]);
      }
      if (degenerate) {  // nothing left to split (rounding)
        set_aside = std::max(set_aside, s.triangle.upper);
        continue;
      }
      if (s.in_four) {
        keep(bound({k[0], mid[0], mid[2]}));
        keep(bound({mid[0], k[1], mid[1]}));
        keep(bound({mid[2], mid[1], k[2]}));
        keep(bound({mid[0], mid[1], mid[2]}));
      } else {
        keep(bound({k[0], mid[0], k[2]}));
        keep(bound({mid[0], k[1], k[2]}));
      }
    }
  }
  result.lower = lower;
  result.upper = std::max({lower, set_aside, queue.empty() ? 0.0 : queue.top().upper});
  result.within_tolerance = !(result.upper > lower + tolerance);
  return result;
}

FarTriangles far_triangles(const TriangleMesh& mesh, const SurfaceOracle& surface,
                           double threshold, double tolerance, int threads,
                           std::size_t max_queries) {
  FarTriangles result;
  if (mesh.triangles.empty()) return result;
  std::vector<Vec3> points(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<double> dist;
  std::vector<std::int64_t> nearest;
  measure_points(surface, threads, points, dist, nearest, result.queries);
  const TriangleMesh* triangles = surface.triangle_mesh();
  // A part of a triangle, with the triangle it is part of (its root).
  struct Part {
    std::array<std::uint32_t, 3> corner;
    double upper;
    std::uint32_t root;
    std::uint64_t order;
    bool operator<(const Part& o) const { return upper != o.upper ? upper < o.upper : order > o.order; }
  };
  std::uint64_t order = 0;
  const auto part = [&](const std::array<std::uint32_t, 3>& k, std::uint32_t root) {
    return Part{k, distance_bound(points, dist, nearest, triangles, k), root, order++};
  };
  // Per triangle: its bound unsplit, and the farthest point found on it when it is far.
  std::vector<double> root_bound(mesh.triangles.size(), 0.0);
  std::vector<std::int64_t> far_point(mesh.triangles.size(), -1);
  const auto farthest_corner = [&](const std::array<std::uint32_t, 3>& k) {
    std::uint32_t best = k[0];
    for (std::uint32_t v : k) if (dist[v] > dist[best]) best = v;
    return best;
  };
  const auto mark_far = [&](std::uint32_t root, std::uint32_t point) {
    const std::int64_t& p = far_point[root];
    if (p < 0 || dist[point] > dist[static_cast<std::size_t>(p)]) far_point[root] = point;
  };
  std::priority_queue<Part> queue;
  double certified = 0.0;  // the largest bound of the parts certified
  // A part is certified, marks its triangle far, or waits to be split.
  const auto decide = [&](const Part& p) {
    if (far_point[p.root] >= 0) return;  // its triangle is far already
    const std::uint32_t top = farthest_corner(p.corner);
    if (dist[top] > threshold) mark_far(p.root, top);
    else if (p.upper <= threshold) certified = std::max(certified, p.upper);
    else if (p.upper <= dist[top] + tolerance) mark_far(p.root, top);
    else queue.push(p);
  };
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const Part p = part(mesh.triangles[t], t);
    root_bound[t] = p.upper;
    decide(p);
  }
  // Rounds as in max_distance_from_mesh: the highest bounds first, split in four (or in two
  // at the longest edge, a sliver), the new corners measured in parallel, decided in order.
  constexpr std::size_t kBatch = 2048;
  const std::size_t budget = query_budget(mesh, max_queries, points.size());
  std::vector<Part> batch;
  std::vector<std::array<int, 2>> how;  // longest edge, in four
  std::vector<Vec3> fresh;
  std::vector<double> fresh_distance;
  std::vector<std::int64_t> fresh_nearest;
  while (!queue.empty() && result.queries < budget) {
    batch.clear();
    how.clear();
    fresh.clear();
    while (!queue.empty() && batch.size() < kBatch) {
      const Part p = queue.top();
      queue.pop();
      if (far_point[p.root] >= 0) continue;
      std::array<double, 3> l{};
      for (int e = 0; e < 3; ++e)
        l[e] = squared_distance(points[p.corner[e]], points[p.corner[(e + 1) % 3]]);
      const int edge = static_cast<int>(std::max_element(l.begin(), l.end()) - l.begin());
      const bool in_four = 4.0 * *std::min_element(l.begin(), l.end()) >= l[edge];
      batch.push_back(p);
      how.push_back({edge, in_four ? 1 : 0});
      for (int e = 0; e < (in_four ? 3 : 1); ++e) {
        const int k = (edge + e) % 3;
        fresh.push_back(0.5 * (points[p.corner[k]] + points[p.corner[(k + 1) % 3]]));
      }
    }
    measure_points(surface, threads, fresh, fresh_distance, fresh_nearest, result.queries);
    std::size_t next = 0;
    for (std::size_t b = 0; b < batch.size(); ++b) {
      const Part& p = batch[b];
      const bool in_four = how[b][1] != 0;
      std::array<std::uint32_t, 3> k{};
      for (int e = 0; e < 3; ++e) k[e] = p.corner[(how[b][0] + e) % 3];
      std::array<std::uint32_t, 3> mid{};
      bool degenerate = false;
      for (int e = 0; e < (in_four ? 3 : 1); ++e, ++next) {
        degenerate |= fresh[next] == points[k[e]] || fresh[next] == points[k[(e + 1) % 3]];
        mid[e] = static_cast<std::uint32_t>(points.size());
        points.push_back(fresh[next]);
        dist.push_back(fresh_distance[next]);
        nearest.push_back(fresh_nearest[next]);
      }
      if (degenerate) {  // nothing left to split (rounding): not certified
        mark_far(p.root, farthest_corner(p.corner));
        continue;
      }
      if (in_four) {
        decide(part({k[0], mid[0], mid[2]}, p.root));
        decide(part({mid[0], k[1], mid[1]}, p.root));
        decide(part({mid[2], mid[1], k[2]}, p.root));
        decide(part({mid[0], mid[1], mid[2]}, p.root));
      } else {
        decide(part({k[0], mid[0], k[2]}, p.root));
        decide(part({mid[0], k[1], k[2]}, p.root));
      }
    }
  }
  // Parts left when the budget ran out are not certified.
  for (; !queue.empty(); queue.pop()) mark_far(queue.top().root, farthest_corner(queue.top().corner));
  result.upper = certified;
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    if (far_point[t] < 0) continue;
    const auto p = static_cast<std::size_t>(far_point[t]);
    result.far.push_back({t, points[p], dist[p]});
    result.upper = std::max(result.upper, root_bound[t]);
  }
  for (const double d : dist) result.lower = std::max(result.lower, d);
  return result;
}

HausdorffDistance hausdorff_distance(const TriangleMesh& mesh, const SurfaceOracle& mesh_oracle,
                                     const SurfaceOracle& surface, double tolerance, int threads,
                                     double sample_spacing) {
  HausdorffDistance h;
  const DistanceBound forward = max_distance_from_mesh(mesh, surface, tolerance, threads);
  h.forward = forward.upper;
  h.lower = forward.lower;
  h.within_tolerance = forward.within_tolerance;
  if (const TriangleMesh* triangles = surface.triangle_mesh()) {
    const DistanceBound backward =
        max_distance_from_mesh(*triangles, mesh_oracle, tolerance, threads);
    h.backward = backward.upper;
    h.lower = std::max(h.lower, backward.lower);
    h.within_tolerance = h.within_tolerance && backward.within_tolerance;
  } else {
    const double spacing = sample_spacing > 0.0 ? sample_spacing : tolerance;
    h.backward = max_distance_to(surface.surface_samples(spacing), mesh_oracle, threads);
    h.lower = std::max(h.lower, h.backward);
  }
  return h;
}

}  // namespace rdmesh
