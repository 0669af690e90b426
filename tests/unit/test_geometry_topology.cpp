// Geometry value types (Box3, clip_segment) and the combinatorial analysis of meshes
// (analyze_topology, component_ids, the patches of local_topology.h) on generated shapes
// whose topology is known.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

#include "edge_uses.h"
#include "local_topology.h"
#include "rdmesh/errors.h"
#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"
#include "test_support.h"

namespace rdmesh {
namespace {

using test::concatenate;
using test::grid_torus;
using test::icosphere;
using test::tetrahedron;

// ---------------------------------------------------------------------------------------
// Shapes. All closed ones are oriented with outward normals.


TriangleMesh unit_cube(Vec3 offset = {}) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(offset + Vec3{double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  m.triangles = {{0, 2, 3}, {0, 3, 1},   // z = 0, normal −z
                 {4, 5, 7}, {4, 7, 6},   // z = 1
                 {0, 1, 5}, {0, 5, 4},   // y = 0
                 {2, 6, 7}, {2, 7, 3},   // y = 1
                 {0, 4, 6}, {0, 6, 2},   // x = 0
                 {1, 3, 7}, {1, 7, 5}};  // x = 1
  return m;
}

// A torus of revolution around z (radii R > r) as an n × m grid of quads cut in two.


int total_euler(const MeshTopology& topo) {
  int chi = 0;
  for (const ComponentTopology& c : topo.components) chi += c.euler_characteristic;
  return chi;
}

// ---------------------------------------------------------------------------------------
// Box3 and clip_segment.

TEST(GeometryBox, DefaultIsEmptyAndExtendGrowsIt) {
  Box3 box;
  EXPECT_TRUE(box.empty());
  EXPECT_EQ(box.diagonal(), 0.0);
  EXPECT_FALSE(box.contains({0, 0, 0}));
  box.extend(Vec3{1, 2, 3});
  EXPECT_FALSE(box.empty());
  EXPECT_EQ(box.diagonal(), 0.0);
  EXPECT_TRUE(box.contains({1, 2, 3}));
  box.extend(Vec3{-1, 0, 3});
  EXPECT_EQ(box.min, (Vec3{-1, 0, 3}));
  EXPECT_EQ(box.max, (Vec3{1, 2, 3}));
  EXPECT_EQ(box.center(), (Vec3{0, 1, 3}));
  EXPECT_DOUBLE_EQ(box.diagonal(), std::sqrt(8.0));
  EXPECT_TRUE(box.contains({0, 1, 3}));
  EXPECT_FALSE(box.contains({0, 1, 3.0000001}));
}

TEST(GeometryBox, InvertedOnAnyAxisIsEmpty) {
  for (int axis = 0; axis < 3; ++axis) {
    Box3 box;
    box.min = {0, 0, 0};
    box.max = {1, 1, 1};
    EXPECT_FALSE(box.empty());
    box.min[axis] = 2;
    EXPECT_TRUE(box.empty()) << "axis " << axis;
    EXPECT_EQ(box.diagonal(), 0.0);
  }
}

TEST(GeometryBox, ExtendByBoxIgnoresEmptyBoxes) {
  Box3 a;
  a.extend(Vec3{0, 0, 0});
  a.extend(Box3{});
  EXPECT_EQ(a.min, (Vec3{0, 0, 0}));
  EXPECT_EQ(a.max, (Vec3{0, 0, 0}));
  Box3 b;
  b.extend(Vec3{2, 2, 2});
  a.extend(b);
  EXPECT_EQ(a.max, (Vec3{2, 2, 2}));
  EXPECT_EQ(a.min, (Vec3{0, 0, 0}));
}

TEST(GeometryBox, InflatedGrowsEverySideAndKeepsEmptyBoxesEmpty) {
  Box3 box;
  EXPECT_TRUE(box.inflated(1.0).empty());
  box.extend(Vec3{0, 0, 0});
  box.extend(Vec3{1, 1, 1});
  const Box3 big = box.inflated(0.5);
  EXPECT_EQ(big.min, (Vec3{-0.5, -0.5, -0.5}));
  EXPECT_EQ(big.max, (Vec3{1.5, 1.5, 1.5}));
}

Box3 unit_box() {
  Box3 box;
  box.extend(Vec3{0, 0, 0});
  box.extend(Vec3{1, 1, 1});
  return box;
}

TEST(GeometryClip, SegmentThroughTheBoxGivesItsEntryAndExit) {
  double t0 = -1, t1 = -1;
  ASSERT_TRUE(clip_segment({{-1, 0.5, 0.5}, {3, 0.5, 0.5}}, unit_box(), t0, t1));
  EXPECT_DOUBLE_EQ(t0, 0.25);
  EXPECT_DOUBLE_EQ(t1, 0.5);
  // The same segment reversed.
  ASSERT_TRUE(clip_segment({{3, 0.5, 0.5}, {-1, 0.5, 0.5}}, unit_box(), t0, t1));
  EXPECT_DOUBLE_EQ(t0, 0.5);
  EXPECT_DOUBLE_EQ(t1, 0.75);
}

TEST(GeometryClip, DiagonalSegmentIsClippedOnEveryAxis) {
  double t0 = -1, t1 = -1;
  ASSERT_TRUE(clip_segment({{-1, -1, -1}, {2, 2, 2}}, unit_box(), t0, t1));
  EXPECT_DOUBLE_EQ(t0, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(t1, 2.0 / 3.0);
}

TEST(GeometryClip, SegmentInsideIsKeptWhole) {
  double t0 = -1, t1 = -1;
  ASSERT_TRUE(clip_segment({{0.1, 0.2, 0.3}, {0.9, 0.8, 0.7}}, unit_box(), t0, t1));
  EXPECT_EQ(t0, 0.0);
  EXPECT_EQ(t1, 1.0);
}

TEST(GeometryClip, SegmentMissingTheBoxIsRejected) {
  double t0, t1;
  EXPECT_FALSE(clip_segment({{2, 0, 0}, {3, 1, 1}}, unit_box(), t0, t1));           // beyond x
  EXPECT_FALSE(clip_segment({{-1, 1.5, 0}, {1.5, -1, 0.5}}, {}, t0, t1));           // empty box
  EXPECT_FALSE(clip_segment({{-1, 1.6, 0.5}, {0.6, 3, 0.5}}, unit_box(), t0, t1));  // past a corner
  // Stops short of the box.
  EXPECT_FALSE(clip_segment({{-2, 0.5, 0.5}, {-0.5, 0.5, 0.5}}, unit_box(), t0, t1));
}

TEST(GeometryClip, SegmentParallelToAFaceIsKeptOnlyInsideTheSlab) {
  double t0, t1;
  EXPECT_FALSE(clip_segment({{-1, 2, 0.5}, {2, 2, 0.5}}, unit_box(), t0, t1));
  ASSERT_TRUE(clip_segment({{-1, 1, 0.5}, {2, 1, 0.5}}, unit_box(), t0, t1));  // on the face y = 1
  EXPECT_DOUBLE_EQ(t0, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(t1, 2.0 / 3.0);
}

TEST(GeometryClip, DegenerateSegmentIsAPoint) {
  double t0, t1;
  EXPECT_TRUE(clip_segment({{0.5, 0.5, 0.5}, {0.5, 0.5, 0.5}}, unit_box(), t0, t1));
  EXPECT_FALSE(clip_segment({{1.5, 0.5, 0.5}, {1.5, 0.5, 0.5}}, unit_box(), t0, t1));
}

TEST(GeometryClip, TouchingACornerGivesASingleParameter) {
  double t0, t1;
  ASSERT_TRUE(clip_segment({{2, 0, 0}, {0, 2, 0}}, unit_box(), t0, t1));  // through (1, 1, 0)
  EXPECT_DOUBLE_EQ(t0, 0.5);
  EXPECT_DOUBLE_EQ(t1, 0.5);
}

// ---------------------------------------------------------------------------------------
// analyze_topology and component_ids.

TEST(TopologyClosed, TetrahedronIsASphere) {
  const MeshTopology topo = analyze_topology(tetrahedron());
  EXPECT_EQ(topo.vertices, 4u);
  EXPECT_EQ(topo.edges, 6u);
  EXPECT_EQ(topo.triangles, 4u);
  EXPECT_TRUE(topo.closed());
  EXPECT_TRUE(topo.manifold());
  EXPECT_TRUE(topo.oriented());
  ASSERT_EQ(topo.components.size(), 1u);
  EXPECT_EQ(topo.components[0].euler_characteristic, 2);
  EXPECT_EQ(topo.components[0].genus(), 0);
  EXPECT_TRUE(topo.components[0].closed_manifold());
  EXPECT_DOUBLE_EQ(topo.components[0].signed_volume, 1.0 / 6.0);
}

TEST(TopologyClosed, CubeIsASphereOfVolumeOne) {
  const TriangleMesh cube = unit_cube({3, -2, 5});  // off the origin: volume must not change
  const MeshTopology topo = analyze_topology(cube);
  EXPECT_EQ(topo.vertices, 8u);
  EXPECT_EQ(topo.edges, 18u);
  EXPECT_EQ(topo.triangles, 12u);
  EXPECT_TRUE(topo.closed() && topo.manifold() && topo.oriented());
  ASSERT_EQ(topo.components.size(), 1u);
  EXPECT_EQ(topo.components[0].euler_characteristic, 2);
  EXPECT_EQ(topo.total_genus(), 0);
  EXPECT_NEAR(topo.components[0].signed_volume, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(surface_area(cube), 6.0);
  const Box3 box = bounding_box(cube);
  EXPECT_EQ(box.min, (Vec3{3, -2, 5}));
  EXPECT_EQ(box.max, (Vec3{4, -1, 6}));
}

TEST(TopologyClosed, TorusHasGenusOne) {
  const TriangleMesh t = grid_torus(24, 12);
  const MeshTopology topo = analyze_topology(t);
  EXPECT_EQ(topo.vertices, 24u * 12u);
  EXPECT_EQ(topo.triangles, 2u * 24u * 12u);
  EXPECT_EQ(topo.edges, 3u * 24u * 12u);
  EXPECT_TRUE(topo.closed() && topo.manifold() && topo.oriented());
  ASSERT_EQ(topo.components.size(), 1u);
  EXPECT_EQ(topo.components[0].euler_characteristic, 0);
  EXPECT_EQ(topo.components[0].genus(), 1);
  EXPECT_EQ(topo.sorted_genera(), std::vector<int>{1});
  // The inscribed polyhedron's volume is a little below 2π²Rr² = π²/2.
  const double exact = 2 * std::numbers::pi * std::numbers::pi * 2.0 * 0.25;
  EXPECT_GT(topo.components[0].signed_volume, 0.9 * exact);
  EXPECT_LT(topo.components[0].signed_volume, exact);
}

TEST(TopologyClosed, ReversedOrientationGivesNegativeVolume) {
  TriangleMesh m = unit_cube();
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  const MeshTopology topo = analyze_topology(m);
  EXPECT_TRUE(topo.oriented());  // consistently inward is still consistent
  EXPECT_NEAR(topo.components[0].signed_volume, -1.0, 1e-12);
}

TEST(TopologyComponents, TwoDisjointCubesAreTwoSpheres) {
  const TriangleMesh m = concatenate(unit_cube(), unit_cube({5, 0, 0}));
  const MeshTopology topo = analyze_topology(m);
  ASSERT_EQ(topo.components.size(), 2u);
  for (const ComponentTopology& c : topo.components) {
    EXPECT_EQ(c.vertices, 8u);
    EXPECT_EQ(c.edges, 18u);
    EXPECT_EQ(c.triangles, 12u);
    EXPECT_EQ(c.euler_characteristic, 2);
    EXPECT_NEAR(c.signed_volume, 1.0, 1e-12);
  }
  EXPECT_EQ(total_euler(topo), 4);
  EXPECT_EQ(topo.sorted_genera(), (std::vector<int>{0, 0}));
  const std::vector<std::uint32_t> ids = component_ids(m);
  ASSERT_EQ(ids.size(), 24u);
  for (std::size_t t = 0; t < 24; ++t) EXPECT_EQ(ids[t], t < 12 ? 0u : 1u) << "triangle " << t;
}

// A box [0, x] × [0, y] × [0, z] from the unit cube, its normals outward.
TriangleMesh box_of(double x, double y, double z, const Vec3& at = {}) {
  TriangleMesh m = unit_cube();
  for (Vec3& v : m.vertices) v = at + Vec3{v.x * x, v.y * y, v.z * z};
  return m;
}

TriangleMesh reversed(TriangleMesh m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

TEST(SurfaceTopologyMatch, OrientationOfAComponentIsTheSideItsVolumeLiesOn) {
  const auto of = [](const TriangleMesh& m) {
    const MeshTopology topo = analyze_topology(m);
    EXPECT_EQ(topo.components.size(), 1u);
    return SurfaceTopology::orientation_of(topo.components.at(0));
  };
  EXPECT_EQ(of(unit_cube({3, -2, 5})), 1);
  EXPECT_EQ(of(reversed(unit_cube({3, -2, 5}))), -1);
  EXPECT_NEAR(analyze_topology(unit_cube()).components[0].area, 6.0, 1e-12);
  // A plate's volume over area^1.5 is about 0.35 × thickness / side: a hundredth is a
  // side, a ten-thousandth is flat (either way out).
  EXPECT_EQ(of(box_of(1, 1, 1e-2)), 1);
  EXPECT_EQ(of(box_of(1, 1, 1e-4)), 0);
  EXPECT_EQ(of(reversed(box_of(1, 1, 1e-4))), 0);
  EXPECT_EQ(of(reversed(box_of(1, 1, 1e-2))), -1);
}

TEST(SurfaceTopologyMatch, GeneraAndTheSideEachComponentFaces) {
  const TriangleMesh out = unit_cube(), far = unit_cube({5, 0, 0});
  const TriangleMesh torus = grid_torus(24, 12);
  SurfaceTopology s;
  s.component_genus = {0, 0};
  s.component_orientation = {1, -1};  // a solid and the wall of a cavity
  const MeshTopology both_out = analyze_topology(concatenate(out, far));
  const MeshTopology one_in = analyze_topology(concatenate(out, reversed(far)));
  ASSERT_EQ(both_out.sorted_genera(), one_in.sorted_genera());
  const SurfaceTopology of = SurfaceTopology::of(one_in);
  EXPECT_EQ(of.component_genus, (std::vector<int>{0, 0}));
  EXPECT_EQ(of.component_orientation, (std::vector<int>{1, -1}));
  EXPECT_TRUE(of.matched_by(one_in));
  EXPECT_FALSE(of.matched_by(both_out));
  EXPECT_TRUE(s.matched_by(one_in));
  EXPECT_FALSE(s.matched_by(both_out));  // genera equal, one component faces the wrong way
  EXPECT_FALSE(s.matched_by(analyze_topology(out)));  // a component short
  EXPECT_FALSE(s.matched_by(analyze_topology(concatenate(out, torus))));
  // Orientations unknown: the genera decide, as before.
  s.component_orientation.clear();
  EXPECT_TRUE(s.matched_by(both_out));
  EXPECT_TRUE(s.matched_by(one_in));
  // A flat component of S matches either side.
  s.component_orientation = {1, 0};
  EXPECT_TRUE(s.matched_by(both_out));
  EXPECT_TRUE(s.matched_by(one_in));
  EXPECT_FALSE(s.matched_by(analyze_topology(concatenate(reversed(out), reversed(far)))));
}

TEST(SurfaceTopologyMatch, AMergeMadeUpForByASpuriousComponentIsCaught) {
  // S: two spheres and a torus, all facing out. The mesh: one sphere merged into the torus
  // (still genus 1) and a tiny inside-out tetrahedron making the count up: the genera agree.
  SurfaceTopology s;
  s.component_genus = {0, 0, 1};
  s.component_orientation = {1, 1, 1};
  TriangleMesh tiny = reversed(tetrahedron());
  for (Vec3& v : tiny.vertices) v = 1e-3 * v + Vec3{9, 9, 9};
  const MeshTopology merged =
      analyze_topology(concatenate(concatenate(unit_cube(), grid_torus(24, 12)), tiny));
  ASSERT_EQ(merged.sorted_genera(), (std::vector<int>{0, 0, 1}));
  EXPECT_FALSE(s.matched_by(merged));
  s.component_orientation.clear();
  EXPECT_TRUE(s.matched_by(merged));  // what comparing the genera alone accepted
}

TEST(TopologyComponents, IdsAreNumberedInOrderOfFirstTriangle) {
  // Triangles of a torus and a tetrahedron, interleaved, the tetrahedron first.
  const TriangleMesh both = concatenate(tetrahedron({10, 0, 0}), grid_torus(8, 6));
  TriangleMesh m;
  m.vertices = both.vertices;
  std::vector<bool> is_tet;
  auto take = [&](std::size_t t) {
    m.triangles.push_back(both.triangles[t]);
    is_tet.push_back(t < 4);
  };
  std::size_t next_torus = 4;
  for (std::size_t t = 0; t < 4; ++t) {
    take(t);
    for (int k = 0; k < 3; ++k) take(next_torus++);
  }
  while (next_torus < both.triangles.size()) take(next_torus++);
  const std::vector<std::uint32_t> ids = component_ids(m);
  for (std::size_t t = 0; t < ids.size(); ++t) EXPECT_EQ(ids[t], is_tet[t] ? 0u : 1u);
  const MeshTopology topo = analyze_topology(m);
  ASSERT_EQ(topo.components.size(), 2u);
  EXPECT_EQ(topo.components[0].triangles, 4u);
  EXPECT_EQ(topo.components[1].genus(), 1);
  EXPECT_EQ(topo.sorted_genera(), (std::vector<int>{0, 1}));
  EXPECT_EQ(topo.total_genus(), 1);
}

TEST(TopologyDefects, OpenMeshCountsItsBorderEdges) {
  TriangleMesh m = unit_cube();
  m.triangles.pop_back();  // a triangular hole
  const MeshTopology topo = analyze_topology(m);
  EXPECT_EQ(topo.border_edges, 3u);
  EXPECT_FALSE(topo.closed());
  ASSERT_EQ(topo.components.size(), 1u);
  EXPECT_EQ(topo.components[0].border_edges, 3u);
  EXPECT_FALSE(topo.components[0].closed_manifold());
  EXPECT_EQ(topo.components[0].euler_characteristic, 1);  // a disk
  EXPECT_TRUE(topo.manifold());
}

TEST(TopologyDefects, EdgeInThreeTrianglesIsNonManifold) {
  TriangleMesh m = tetrahedron();
  m.vertices.push_back({1, 1, -1});
  m.triangles.push_back({0, 1, 4});  // a fin on the edge (0, 1)
  const MeshTopology topo = analyze_topology(m);
  EXPECT_EQ(topo.non_manifold_edges, 1u);
  EXPECT_FALSE(topo.manifold());
  EXPECT_EQ(topo.border_edges, 2u);  // the fin's free edges
  EXPECT_EQ(topo.components.size(), 1u);
  EXPECT_EQ(topo.components[0].non_manifold_edges, 1u);
}

TEST(TopologyDefects, TwoTetrahedraOnOneVertexMakeANonManifoldVertex) {
  // The second tetrahedron is the first reflected through their common vertex, the origin
  // (a reflection reverses orientation, so its triangles are flipped back).
  TriangleMesh m = tetrahedron();
  for (std::uint32_t v = 1; v < 4; ++v) m.vertices.push_back(-m.vertices[v]);
  auto mirrored = [](std::uint32_t v) { return v == 0 ? 0u : v + 3; };
  for (std::size_t t = 0; t < 4; ++t) {
    const auto tri = m.triangles[t];
    m.triangles.push_back({mirrored(tri[0]), mirrored(tri[2]), mirrored(tri[1])});
  }
  const MeshTopology topo = analyze_topology(m);
  EXPECT_EQ(topo.vertices, 7u);
  EXPECT_EQ(topo.non_manifold_vertices, 1u);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  EXPECT_FALSE(topo.manifold());
  EXPECT_TRUE(topo.closed());
  EXPECT_TRUE(topo.oriented());
  ASSERT_EQ(topo.components.size(), 2u);  // components are edge-connected
  for (const ComponentTopology& c : topo.components) {
    EXPECT_EQ(c.vertices, 4u);  // the shared vertex counts in both
    EXPECT_EQ(c.euler_characteristic, 2);
    EXPECT_DOUBLE_EQ(c.signed_volume, 1.0 / 6.0);
  }
}

TEST(TopologyDefects, FlippedTriangleMakesInconsistentEdges) {
  TriangleMesh m = tetrahedron();
  std::swap(m.triangles[3][1], m.triangles[3][2]);
  const MeshTopology topo = analyze_topology(m);
  EXPECT_EQ(topo.inconsistently_oriented_edges, 3u);
  EXPECT_FALSE(topo.oriented());
  EXPECT_TRUE(topo.closed());
  EXPECT_TRUE(topo.manifold());
}

TEST(TopologyDefects, IsolatedVerticesAreCountedApart) {
  TriangleMesh m = tetrahedron();
  m.vertices.push_back({5, 5, 5});
  m.vertices.push_back({6, 5, 5});
  const MeshTopology topo = analyze_topology(m);
  EXPECT_EQ(topo.vertices, 4u);
  EXPECT_EQ(topo.isolated_vertices, 2u);
  EXPECT_EQ(topo.components.size(), 1u);
  EXPECT_EQ(topo.components[0].euler_characteristic, 2);
}

TEST(TopologyDefects, IndexOutOfRangeThrowsInvalidInput) {
  TriangleMesh m = tetrahedron();
  m.triangles.push_back({0, 1, 9});
  try {
    analyze_topology(m);
    FAIL() << "no exception";
  } catch (const InvalidInputError& e) {
    EXPECT_EQ(e.face(), 4);
    EXPECT_EQ(e.vertex(), 9);
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(component_ids(m), InvalidInputError);
}

TEST(TopologyDefects, EmptyMeshHasNoComponents) {
  const MeshTopology topo = analyze_topology(TriangleMesh{});
  EXPECT_EQ(topo.components.size(), 0u);
  EXPECT_EQ(topo.total_genus(), 0);
  EXPECT_TRUE(component_ids(TriangleMesh{}).empty());
}

// ---------------------------------------------------------------------------------------
// sorted_edge_uses: the counting sort against a comparison sort of the same uses.

TEST(EdgeUses, OrderAndFieldsMatchAComparisonSort) {
  std::mt19937 rng(7);
  for (int round = 0; round < 20; ++round) {
    // Few vertices and many triangles: high valences (buckets over the insertion-sort
    // size), repeated edges, and collapsed edges (a == b), which are not edges.
    const std::uint32_t nv = 3 + rng() % (round < 10 ? 8 : 200);
    std::vector<std::array<std::uint32_t, 3>> tris(50 + rng() % 400);
    for (auto& t : tris)
      for (auto& v : t) v = rng() % nv;
    std::vector<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t>> want;
    for (std::uint32_t t = 0; t < tris.size(); ++t)
      for (std::uint32_t k = 0; k < 3; ++k) {
        const std::uint32_t a = tris[t][k], b = tris[t][(k + 1) % 3];
        if (a != b) want.emplace_back(std::min(a, b), std::max(a, b), t, k);
      }
    std::sort(want.begin(), want.end());
    const std::vector<EdgeUse> got = sorted_edge_uses(tris);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      const EdgeUse& e = got[i];
      ASSERT_EQ(std::make_tuple(e.lo, e.hi, e.triangle, e.corner), want[i]) << "use " << i;
      EXPECT_EQ(e.forward, tris[e.triangle][e.corner] == e.lo);
      EXPECT_EQ(tris[e.triangle][(e.corner + 1) % 3], e.forward ? e.hi : e.lo);
    }
    // The engine's copy on huge pages: the same uses in the same order.
    const HugeVector<EdgeUse> huge = sorted_edge_uses_on_huge_pages(tris);
    ASSERT_EQ(huge.size(), got.size());
    for (std::size_t i = 0; i < got.size(); ++i)
      ASSERT_EQ(std::make_tuple(huge[i].lo, huge[i].hi, huge[i].triangle, huge[i].corner, huge[i].forward),
                std::make_tuple(got[i].lo, got[i].hi, got[i].triangle, got[i].corner, got[i].forward))
          << "use " << i;
  }
  EXPECT_TRUE(sorted_edge_uses({}).empty());
  EXPECT_TRUE(sorted_edge_uses_on_huge_pages({}).empty());
}

TEST(TopologyDefects, TwoWideFansOnOneVertexMakeOneNonManifoldVertex) {
  // Two discs of 40 triangles each around vertex 0 (open fans, so each alone is a border
  // vertex, which is manifold), joined only at vertex 0.
  TriangleMesh m;
  m.vertices.push_back({0, 0, 0});
  for (int disc = 0; disc < 2; ++disc) {
    const auto first = static_cast<std::uint32_t>(m.vertices.size());
    for (int i = 0; i <= 40; ++i) {
      const double a = 0.9 * std::numbers::pi * i / 40.0 + disc * std::numbers::pi;
      m.vertices.push_back({std::cos(a), std::sin(a), 0.0});
    }
    for (std::uint32_t i = 0; i < 40; ++i) m.triangles.push_back({0, first + i, first + i + 1});
  }
  MeshTopology topo = analyze_topology(m);
  EXPECT_EQ(topo.non_manifold_vertices, 1u);
  EXPECT_EQ(topo.components.size(), 2u);
  EXPECT_EQ(topo.border_edges, 84u);
  m.triangles.resize(40);  // one disc: its centre is a border vertex of one fan
  topo = analyze_topology(m);
  EXPECT_EQ(topo.non_manifold_vertices, 0u);
  EXPECT_EQ(topo.components[0].vertices, 42u);
}

// ---------------------------------------------------------------------------------------
// Patches (local_topology.h).

// A jittered planar grid of (n + 1)^2 vertices in [0, n]^2, each square cut along a random
// diagonal.
TriangleMesh jittered_plane(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::bernoulli_distribution flip(0.5);
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.push_back({i + jitter(rng), j + jitter(rng), 0.0});
  const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (flip(rng)) {
        m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
        m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      } else {
        m.triangles.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
        m.triangles.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    }
  return m;
}

TEST(MeshPatches, PatchesOfAPlaneAreDisks) {
  std::mt19937 rng(7);
  const TriangleMesh plane = jittered_plane(40, rng);
  MeshPatches patches(plane);
  const auto last = static_cast<std::uint32_t>(plane.vertices.size() - 1);
  std::uniform_int_distribution<std::uint32_t> vertex(0, last);
  std::uniform_real_distribution<double> radius(0.2, 6.0), offset(-1.0, 1.0);
  std::size_t large = 0;
  for (int k = 0; k < 2000; ++k) {
    const std::uint32_t v = vertex(rng);
    const Vec3 centre = plane.vertices[v] + Vec3{offset(rng), offset(rng), 0.0};
    std::vector<std::uint32_t> triangles;
    const LocalTopology t = patches.topology(v, centre, radius(rng), &triangles);
    ASSERT_EQ(t.euler_characteristic, 1)
        << "vertex " << v << ", " << triangles.size() << " triangles";
    EXPECT_EQ(t.handles, 0);
    large += triangles.size() > 50 ? 1 : 0;
  }
  EXPECT_GT(large, 500u);
}

TEST(MeshPatches, HandlesOfATorus) {
  // Tube radius 0.2 around a circle of radius 2; vertex 0 is on the tube's outer equator.
  const TriangleMesh torus = grid_torus(96, 24, 2.0, 0.2);
  MeshPatches patches(torus);
  const Vec3& p = torus.vertices[0];
  LocalTopology t = patches.topology(0, p, 0.1);  // a piece of the tube's wall
  EXPECT_EQ(t.euler_characteristic, 1);
  EXPECT_EQ(t.handles, 0);
  t = patches.topology(0, p, 0.6);  // the ball cuts the tube: the ring passes through it
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.border_loops, 2);
  EXPECT_EQ(t.handles, 1);
  t = patches.topology(0, p, 10.0);  // the whole torus
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.border_loops, 0);
  EXPECT_EQ(t.handles, 1);
  // A long ring of 196k triangles: the two floods from a small patch would meet on the far
  // side, past their budget; the parts still growing are then taken to meet.
  const TriangleMesh ring = grid_torus(16384, 6, 2.0, 0.01);
  MeshPatches long_ring(ring);
  std::vector<std::uint32_t> triangles;
  t = long_ring.topology(0, ring.vertices[0], 0.03, &triangles);
  EXPECT_LT(triangles.size() * 64 * 2, ring.triangles.size());
  EXPECT_EQ(t.border_loops, 2);
  EXPECT_EQ(t.handles, 1);
}

TEST(MeshPatches, BallAcrossAThinEllipsoidHoldsNoHandle) {
  // A spindle along x: a ball across its middle cuts it in an annulus whose two border
  // loops bound the two ends, apart.
  const TriangleMesh spindle = icosphere(5, {}, {2.0, 0.15, 0.15});
  MeshPatches patches(spindle);
  const std::uint32_t v = patches.nearest_vertex({0.0, 0.15, 0.0}, 0.1);
  ASSERT_NE(v, UINT32_MAX);
  const LocalTopology t = patches.topology(v, spindle.vertices[v], 0.5);
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.border_loops, 2);
  EXPECT_EQ(t.handles, 0);
}

TEST(MeshPatches, NearestVertexAgreesWithAScan) {
  const TriangleMesh sphere = icosphere(3);
  MeshPatches patches(sphere);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-1.5, 1.5);
  for (int k = 0; k < 500; ++k) {
    const Vec3 p{coordinate(rng), coordinate(rng), coordinate(rng)};
    std::uint32_t best = 0;
    for (std::uint32_t v = 1; v < sphere.vertices.size(); ++v)
      if (squared_distance(sphere.vertices[v], p) < squared_distance(sphere.vertices[best], p))
        best = v;
    ASSERT_EQ(patches.nearest_vertex(p, 0.05), best) << k;
  }
  EXPECT_EQ(MeshPatches(TriangleMesh{}).nearest_vertex({0, 0, 0}, 1.0), UINT32_MAX);
}

TEST(MeshPatches, NarrowPlacesAreWhereAHandleIsSmallerThanTheScale) {
  // A thin torus (tube radius 0.05) at scale 0.3: every ball cuts the tube.
  const TriangleMesh thin = grid_torus(128, 12, 2.0, 0.05);
  const std::vector<NarrowPlace> places = narrow_places(thin, 0.3);
  EXPECT_EQ(places.size(), MeshPatches(thin).spread_vertices(0.075).size());
  for (const NarrowPlace& place : places) {
    EXPECT_EQ(place.handles, 1);
    EXPECT_TRUE(std::binary_search(place.vertices.begin(), place.vertices.end(), place.seed));
  }
  // A fat torus and a sphere at that scale have none.
  EXPECT_TRUE(narrow_places(grid_torus(96, 48, 2.0, 0.8), 0.3).empty());
  EXPECT_TRUE(narrow_places(icosphere(4), 0.3).empty());
  EXPECT_TRUE(narrow_places(icosphere(4), 0.0).empty());
}

TEST(MeshPatches, FemursSmallTunnelIsANarrowPlace) {
  // femur has genus 2; one handle is a tunnel about 0.004 wide (0.4% of the diagonal)
  // near (-0.1, -0.012, -0.335), which a mesh at 1% of the diagonal closes over.
  const TriangleMesh femur = test::load_shared_mesh("femur.off");
  const double size = 0.01 * bounding_box(femur).diagonal();
  const std::vector<NarrowPlace> places = narrow_places(femur, size);
  const Vec3 tunnel{-0.1, -0.012, -0.335};
  bool found = false;
  for (const NarrowPlace& place : places)
    found = found || distance(femur.vertices[place.seed], tunnel) < size;
  EXPECT_TRUE(found) << places.size() << " narrow places";
  // Few: the femur's wrinkles and spikes at that scale (annuli too) hold no handle.
  EXPECT_LT(places.size() * 20, MeshPatches(femur).spread_vertices(size / 4).size());
}

}  // namespace
}  // namespace rdmesh
