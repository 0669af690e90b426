// The voxel grid that lets the refiner skip the oracle for segments far from S
// (src/surface_grid.h): it may only ever reject segments that meet no triangle.

#include <gtest/gtest.h>

#include <cstddef>
#include <random>
#include <vector>

#include "mesh_queries.h"
#include "surface_grid.h"
#include "test_support.h"

namespace rdmesh {
namespace {

bool meets_a_triangle(const TriangleMesh& mesh, const Segment3& s) {
  for (const auto& t : mesh.triangles)
    if (mesh_queries::segment_triangle_crossing(s.source, s.target, mesh.vertices[t[0]],
                                                mesh.vertices[t[1]], mesh.vertices[t[2]]))
      return true;
  return false;
}

// An ellipsoid and, beside it, one long thin triangle (cut into many pieces by the grid).
TriangleMesh test_mesh() {
  TriangleMesh mesh = test::icosphere(2, {0, 0, 0}, {1.0, 0.6, 0.3});
  const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.push_back({-1.5, -1.0, 0.9});
  mesh.vertices.push_back({1.5, 1.0, 1.1});
  mesh.vertices.push_back({1.52, 0.97, 1.0});
  mesh.triangles.push_back({base, base + 1, base + 2});
  return mesh;
}

TEST(SurfaceGrid, RejectsOnlySegmentsThatMeetNoTriangle) {
  const TriangleMesh mesh = test_mesh();
  for (const double cell : {0.05, 0.2}) {
    const SurfaceGrid grid(mesh, cell);
    ASSERT_FALSE(grid.empty());
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-2.0, 2.0), len(0.0, 0.3);
    std::normal_distribution<double> g;
    std::size_t rejected = 0, meeting = 0;
    std::uniform_int_distribution<std::size_t> vertex(0, mesh.vertices.size() - 1);
    for (int k = 0; k < 4000; ++k) {
      // Half anywhere in and around the mesh, half starting near a vertex.
      const Vec3 a = k % 2 ? Vec3{u(rng), u(rng), u(rng)}
                           : mesh.vertices[vertex(rng)] + 0.1 * Vec3{g(rng), g(rng), g(rng)};
      const Vec3 d = normalized({g(rng), g(rng), g(rng)});
      const Segment3 s{a, a + len(rng) * d};
      const bool meets = meets_a_triangle(mesh, s);
      meeting += meets;
      if (grid.misses(s)) {
        ++rejected;
        EXPECT_FALSE(meets) << "cell " << cell << ", segment " << k;
      }
    }
    // Both kinds are there, and most of the segments that meet nothing are far from S.
    EXPECT_GT(meeting, 300u) << cell;
    EXPECT_GT(rejected, 1500u) << cell;
  }
}

TEST(SurfaceGrid, NeverRejectsASegmentThroughATriangle) {
  const TriangleMesh mesh = test_mesh();
  const SurfaceGrid grid(mesh, 0.1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> w(0.0, 1.0);
  std::size_t checked = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3& p = mesh.vertices[t[0]];
    const Vec3& q = mesh.vertices[t[1]];
    const Vec3& r = mesh.vertices[t[2]];
    const Vec3 n = normalized(cross(q - p, r - p));
    for (int k = 0; k < 10; ++k) {
      double x = w(rng), y = w(rng);
      if (x + y > 1.0) x = 1.0 - x, y = 1.0 - y;
      const Vec3 on = p + x * (q - p) + y * (r - p);
      // Crossing very close to the surface, and ending exactly on it (the hit at an end).
      for (const Segment3& s : {Segment3{on - 1e-9 * n, on + 1e-9 * n}, Segment3{on, on + 0.01 * n},
                                Segment3{on - 0.5 * n, on + 0.5 * n}}) {
        EXPECT_FALSE(grid.misses(s));
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 30 * mesh.triangles.size());
}

TEST(SurfaceGrid, ProvesNothingWithoutTriangles) {
  const SurfaceGrid none;
  EXPECT_TRUE(none.empty());
  EXPECT_FALSE(none.misses({{5, 5, 5}, {6, 6, 6}}));
  const SurfaceGrid no_triangles(TriangleMesh{}, 0.1);
  EXPECT_TRUE(no_triangles.empty());
}

TEST(SurfaceGrid, StaysWithinItsVoxelBudgetForATinyCell) {
  const TriangleMesh mesh = test_mesh();
  const SurfaceGrid grid(mesh, 1e-6);  // (4 / 1e-6)^3 voxels asked: the cell grows instead
  ASSERT_FALSE(grid.empty());
  EXPECT_GT(grid.cell(), 1e-3);
  const Vec3& p = mesh.vertices[mesh.triangles[0][0]];
  EXPECT_FALSE(grid.misses({p - Vec3{1e-3, 0, 0}, p + Vec3{1e-3, 0, 0}}));
  EXPECT_TRUE(grid.misses({{5, 5, 5}, {6, 6, 6}}));  // outside the grid altogether
}

}  // namespace
}  // namespace rdmesh
