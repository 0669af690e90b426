// The local feature size estimate (lfs.h) on shapes whose lfs is known: a sphere (its
// radius), a torus (its minor radius), a slab (half its thickness), a cube (half its side,
// not 0 at its edges unless the crease angle lets the edges in); copies of a vertex welded;
// the same bits on any thread count; the refusals.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "rdmesh/errors.h"
#include "rdmesh/lfs.h"
#include "rdmesh/mesh_oracles.h"
#include "test_support.h"

namespace rdmesh {
namespace {

LfsEstimate lfs_of(const TriangleMesh& m, const LfsOptions& o = {}) {
  const auto rays = make_aabb_oracle(m);
  return estimate_lfs(m, *rays, o);
}

// Each triangle cut into four at its edges' midpoints (shared edges share their midpoint):
// flat faces stay flat, a box's faces get interior vertices.
TriangleMesh subdivided(TriangleMesh m, int times) {
  for (int k = 0; k < times; ++k) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto [it, added] = mid.try_emplace({key.first, key.second}, 0u);
      if (added) {
        it->second = static_cast<std::uint32_t>(m.vertices.size());
        m.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
      }
      return it->second;
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (const auto& t : m.triangles) {
      const std::uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]),
                          ca = midpoint(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({ab, t[1], bc});
      next.push_back({ca, bc, t[2]});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  return m;
}

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

// A sphere of radius 2, 642 vertices: its medial axis is its centre, lfs = 2; the tangent
// balls through the neighbours see it within the vertex normals' error.
TEST(Lfs, SphereIsItsRadius) {
  const TriangleMesh m = test::icosphere(3, {1, -2, 3}, {2, 2, 2});
  const LfsEstimate e = lfs_of(m);
  EXPECT_GE(min_of(e.lfs), 0.9 * 2.0);
  EXPECT_LE(max_of(e.lfs), 2.0 * (1 + 1e-9));
  EXPECT_EQ(e.min, min_of(e.lfs));
  EXPECT_EQ(e.max, max_of(e.lfs));
  EXPECT_EQ(e.counts.unbounded, 0u);
  EXPECT_GT(e.counts.curvature, m.vertices.size() / 2);
  EXPECT_EQ(e.rays, 2 * m.vertices.size());
}

// An ellipsoid of semi-axes 2, 1, 1: at the tips of its long axis the medial axis (a
// segment along it) ends at the centre of curvature, b²/a = 0.5 inside; the normal ray there
// is 4 long, so it is the tangent balls that see it.
TEST(Lfs, EllipsoidTipIsItsCurvatureRadius) {
  const TriangleMesh m = test::icosphere(4, {}, {2, 1, 1});
  const LfsEstimate e = lfs_of(m);
  std::size_t tip = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    if (m.vertices[v].x > m.vertices[tip].x) tip = v;
  EXPECT_GT(m.vertices[tip].x, 1.99);
  EXPECT_GT(e.lfs[tip], 0.4);
  EXPECT_LT(e.lfs[tip], 0.55);
  EXPECT_GT(e.max, 0.9);  // on the waist, the radius 1
}

// A torus of radii 2 and 0.5: the medial axis is the core circle (and the z axis, 1.5 from
// the inner equator), lfs = 0.5 everywhere.
TEST(Lfs, TorusIsItsMinorRadius) {
  const TriangleMesh m = test::grid_torus(96, 32, 2.0, 0.5);
  const LfsEstimate e = lfs_of(m);
  EXPECT_GE(min_of(e.lfs), 0.45);
  EXPECT_LE(max_of(e.lfs), 0.5 * (1 + 1e-6));
}

// A plate 4 × 4 × 0.1: on its faces lfs = t/2 exactly (the normal rays cross it), whatever
// the plate's extent; on its thin sides at most t (from the faces' edges, 1-Lipschitz).
TEST(Lfs, SlabIsHalfItsThicknessNearIt) {
  const double t = 0.1;
  const TriangleMesh m = subdivided(test::box({0, 0, 0}, {4, 4, t}), 3);
  const LfsEstimate e = lfs_of(m);
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const Vec3& p = m.vertices[v];
    if (p.z == 0.0 || p.z == t) {
      EXPECT_NEAR(e.lfs[v], t / 2, 1e-9) << "vertex " << v;
    } else {
      EXPECT_LE(e.lfs[v], t * (1 + 1e-9)) << "vertex " << v;
    }
  }
  EXPECT_GT(e.counts.thickness, 0u);
}

// A unit cube: its edges (90°) are sharper than the default crease angle, so they are not
// features of the size: lfs = 1/2 everywhere, its thickness. With a crease angle above 90°
// the edges are curvature and lfs there falls to the order of the input's edges (1/8 along
// the cube's edges: a tangent ball through the next vertex across a 90° edge, (1/8)/√2).
TEST(Lfs, SharpEdgesAreNotFeaturesOfTheSize) {
  const TriangleMesh m = subdivided(test::box({0, 0, 0}, {1, 1, 1}), 3);
  const LfsEstimate sides = lfs_of(m);
  EXPECT_NEAR(min_of(sides.lfs), 0.5, 1e-9);
  EXPECT_NEAR(max_of(sides.lfs), 0.5, 1e-9);
  const LfsEstimate edges = lfs_of(m, {.crease_angle_deg = 100.0});
  EXPECT_NEAR(edges.min, (1.0 / 8) / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(edges.max, 0.5, 1e-9);
}

// A soup (each triangle its own three corners, as an STL reads) gives every copy of a
// vertex the value of the indexed mesh's vertex.
TEST(Lfs, CopiesOfAVertexAreOnePoint) {
  const TriangleMesh indexed = test::icosphere(2, {}, {1, 0.7, 0.5});
  TriangleMesh soup;
  std::vector<std::uint32_t> original;
  for (const auto& t : indexed.triangles) {
    std::array<std::uint32_t, 3> s{};
    for (int k = 0; k < 3; ++k) {
      s[k] = static_cast<std::uint32_t>(soup.vertices.size());
      soup.vertices.push_back(indexed.vertices[t[k]]);
      original.push_back(t[k]);
    }
    soup.triangles.push_back(s);
  }
  const LfsEstimate a = lfs_of(indexed), b = lfs_of(soup);
  for (std::size_t v = 0; v < soup.vertices.size(); ++v)
    EXPECT_NEAR(b.lfs[v], a.lfs[original[v]], 1e-12) << "copy " << v;
  EXPECT_EQ(a.min, b.min);
}

TEST(Lfs, SameBitsOnAnyThreadCount) {
  const TriangleMesh m = test::load_shared_mesh("elephant.off");
  const LfsEstimate one = lfs_of(m, {.threads = 1});
  for (const int threads : {2, 3}) {
    const LfsEstimate more = lfs_of(m, {.threads = threads});
    EXPECT_EQ(more.lfs, one.lfs) << threads << " threads";
    EXPECT_EQ(more.counts.thickness, one.counts.thickness);
  }
}

TEST(Lfs, Refusals) {
  const TriangleMesh m = test::tetrahedron();
  const auto rays = make_aabb_oracle(m);
  EXPECT_THROW(estimate_lfs(m, *rays, {.crease_angle_deg = 0.0}), CriteriaError);
  EXPECT_THROW(estimate_lfs(m, *rays, {.crease_angle_deg = 180.0}), CriteriaError);
  TriangleMesh flat = m;
  flat.triangles.push_back({0, 0, 1});  // collapsed: ignored
  EXPECT_NO_THROW(estimate_lfs(flat, *rays));
  TriangleMesh collapsed;
  collapsed.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  collapsed.triangles = {{0, 1, 2}};
  EXPECT_THROW(estimate_lfs(collapsed, *rays), InvalidInputError);
}

}  // namespace
}  // namespace rdmesh
