// Quality measurements on a mesh. Everything here reads the mesh and asks an oracle; nothing
// trusts how the mesh was made.

#include "rdmesh/certify.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

namespace rdmesh {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// Runs `f` inside an arena of `threads` threads (0 = TBB's default).
template <class F>
auto in_arena(int threads, F&& f) {
  if (threads <= 0) return f();
  tbb::task_arena arena(threads);
  return arena.execute(std::forward<F>(f));
}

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

std::vector<Vec3> sample_mesh(const TriangleMesh& mesh, double spacing) {
  std::vector<Vec3> samples(mesh.vertices.begin(), mesh.vertices.end());
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3& b = mesh.vertices[t[1]];
    const Vec3& c = mesh.vertices[t[2]];
    const double longest =
        std::sqrt(std::max({squared_distance(a, b), squared_distance(b, c), squared_distance(c, a)}));
    // With n subdivisions the grid's cells are copies of the triangle scaled by 1/n: every
    // point is within longest/n of a grid point.
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n - i; ++j) {
        const int k = n - i - j;
        if ((i == n) || (j == n) || (k == n)) continue;  // the corners are vertices already
        samples.push_back((static_cast<double>(i) * a + static_cast<double>(j) * b +
                           static_cast<double>(k) * c) /
                          static_cast<double>(n));
      }
    }
  }
  return samples;
}

HausdorffDistance hausdorff_distance(const TriangleMesh& mesh, const SurfaceOracle& mesh_oracle,
                                     const SurfaceOracle& surface, double spacing, int threads) {
  HausdorffDistance h;
  h.forward = max_distance_to(sample_mesh(mesh, spacing), surface, threads);
  h.backward = max_distance_to(surface.surface_samples(spacing), mesh_oracle, threads);
  return h;
}

}  // namespace rdmesh
