// Feature curves, corners and patches (rdmesh/features.h): analytic truth on generated
// shapes, the shared CAD and open meshes against a brute-force count written here with
// ordered maps, and the user's polylines (reading, checking, laying them into the mesh).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "feature_curves.h"
#include "rdmesh/errors.h"
#include "rdmesh/features.h"
#include "rdmesh/io.h"
#include "test_support.h"

namespace rdmesh {
using test::cylinder;
using test::half_sphere;
using test::rotated;

namespace {

using Kind = FeatureCurve::Kind;

// ---------------------------------------------------------------------------------------
// Shapes.

// Every triangle cut into four at its edges' midpoints (shared between neighbours).
TriangleMesh subdivided(const TriangleMesh& m) {
  TriangleMesh out;
  out.vertices = m.vertices;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> middle;
  const auto mid = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    if (const auto it = middle.find(key); it != middle.end()) return it->second;
    out.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
    return middle[key] = static_cast<std::uint32_t>(out.vertices.size() - 1);
  };
  for (const auto& t : m.triangles) {
    const std::uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({t[1], bc, ab});
    out.triangles.push_back({t[2], ca, bc});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

// Three unit squares hinged on the segment (0,0,0)-(0,0,1), 120° apart.
TriangleMesh three_quads_on_one_edge() {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {0, 0, 1}};
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * std::numbers::pi * k / 3;
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back({std::cos(a), std::sin(a), 0});
    m.vertices.push_back({std::cos(a), std::sin(a), 1});
    m.triangles.push_back({0, base, base + 1});
    m.triangles.push_back({0, base + 1, 1});
  }
  return m;
}

// A shared mesh as its file has it (the open ones, which prepare_input refuses): its
// triangles and points, nothing merged.
TriangleMesh load_as_is(const std::string& name) {
  const PolygonSoup soup = read_polygon_soup(test::mesh_path(name));
  TriangleMesh m;
  m.vertices = soup.points;
  for (const auto& f : soup.faces) {
    EXPECT_EQ(f.size(), 3u) << name;
    if (f.size() == 3)
      m.triangles.push_back({static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[1]),
                             static_cast<std::uint32_t>(f[2])});
  }
  return m;
}

std::size_t count_kind(const FeatureSet& fs, Kind kind) {
  return static_cast<std::size_t>(std::count_if(fs.curves.begin(), fs.curves.end(),
                                                [&](const FeatureCurve& c) { return c.kind == kind; }));
}

// What every feature set must satisfy whatever the shape: curves are chains of feature
// edges of one kind between corners, every corner ends a curve, the patches partition the
// triangles, and each curve's patches are those of its edges.
void expect_consistent(const FeatureSet& fs) {
  const TriangleMesh& m = fs.mesh;
  ASSERT_EQ(fs.triangle_patch.size(), m.triangles.size());
  ASSERT_EQ(fs.triangle_origin.size(), m.triangles.size());
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edge_patches;
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      edge_patches[std::minmax(m.triangles[t][k], m.triangles[t][(k + 1) % 3])].push_back(
          fs.triangle_patch[t]);
  std::size_t triangles = 0;
  for (const auto& p : fs.patches) triangles += p.triangles;
  EXPECT_EQ(triangles, m.triangles.size());
  const std::set<std::uint32_t> corners(fs.corners.begin(), fs.corners.end());
  EXPECT_TRUE(std::is_sorted(fs.corners.begin(), fs.corners.end()));
  std::set<std::pair<std::uint32_t, std::uint32_t>> on_curves;
  std::size_t counted[4] = {0, 0, 0, 0};
  for (const auto& c : fs.curves) {
    ASSERT_GE(c.vertices.size(), 2u);
    EXPECT_EQ(c.closed, c.vertices.front() == c.vertices.back());
    if (!c.closed) {
      EXPECT_TRUE(corners.count(c.vertices.front()));
      EXPECT_TRUE(corners.count(c.vertices.back()));
    }
    for (std::size_t k = 1; k + 1 < c.vertices.size(); ++k)
      EXPECT_FALSE(corners.count(c.vertices[k])) << "a corner inside a curve";
    std::set<std::uint32_t> patches;
    for (std::size_t k = 0; k + 1 < c.vertices.size(); ++k) {
      const auto e = std::minmax(c.vertices[k], c.vertices[k + 1]);
      ASSERT_TRUE(edge_patches.count(e)) << "a curve step that is no edge";
      EXPECT_TRUE(on_curves.insert(e).second) << "an edge on two curves";
      patches.insert(edge_patches[e].begin(), edge_patches[e].end());
      ++counted[static_cast<int>(c.kind)];
    }
    EXPECT_EQ(std::vector<std::uint32_t>(patches.begin(), patches.end()), c.patches);
  }
  EXPECT_EQ(counted[static_cast<int>(Kind::Sharp)], fs.sharp_edges);
  EXPECT_EQ(counted[static_cast<int>(Kind::Border)], fs.border_edges);
  EXPECT_EQ(counted[static_cast<int>(Kind::NonManifold)], fs.non_manifold_edges);
  EXPECT_EQ(counted[static_cast<int>(Kind::User)], fs.user_edges);
  // An edge off every curve joins one patch (or is no edge of two triangles).
  for (const auto& [e, patches] : edge_patches)
    if (!on_curves.count(e)) {
      EXPECT_EQ(patches.size(), 2u);
      if (patches.size() == 2) EXPECT_EQ(patches[0], patches[1]);
    }
}

// ---------------------------------------------------------------------------------------
// Analytic shapes.

void expect_box(const FeatureSet& fs, const std::string& what) {
  SCOPED_TRACE(what);
  expect_consistent(fs);
  ASSERT_EQ(fs.patches.size(), 6u);
  for (const auto& p : fs.patches) {
    EXPECT_EQ(p.euler_characteristic, 1);
    EXPECT_EQ(p.border_loops, 1u);
    EXPECT_EQ(p.genus, 0);
  }
  EXPECT_EQ(fs.curves.size(), 12u);
  EXPECT_EQ(count_kind(fs, Kind::Sharp), 12u);
  EXPECT_EQ(fs.corners.size(), 8u);
  for (const auto& c : fs.curves) {
    EXPECT_FALSE(c.closed);
    EXPECT_EQ(c.patches.size(), 2u);
  }
  EXPECT_EQ(fs.border_edges + fs.non_manifold_edges + fs.user_edges, 0u);
}

TEST(Features, ABoxHasSixDiskPatchesTwelveSharpCurvesAndEightCorners) {
  const TriangleMesh b = test::box({0, 0, 0}, {1, 2, 3});
  const FeatureSet fs = detect_features(b, {});
  expect_box(fs, "box");
  EXPECT_EQ(fs.sharp_edges, 12u);
  for (const auto& p : fs.patches) EXPECT_EQ(p.triangles, 2u);
  double area = 0.0;
  for (const auto& p : fs.patches) area += p.area;
  EXPECT_NEAR(area, 2 * (1 * 2 + 2 * 3 + 1 * 3), 1e-12);
  // The corners are the box's corners.
  EXPECT_EQ(fs.corners, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(fs.mesh.vertices, b.vertices);
  EXPECT_EQ(fs.mesh.triangles, b.triangles);
}

TEST(Features, ASubdividedBoxHasTheSameCurvesOfTwiceTheEdges) {
  const TriangleMesh b = subdivided(subdivided(test::box({0, 0, 0}, {1, 1, 1})));
  const FeatureSet fs = detect_features(b, {});
  expect_box(fs, "box subdivided twice");
  EXPECT_EQ(fs.sharp_edges, 48u);  // each box edge cut in four
  for (const auto& p : fs.patches) EXPECT_EQ(p.triangles, 32u);
}

TEST(Features, ATurnedAndMovedBoxIsStillABox) {
  const TriangleMesh b = rotated(subdivided(test::box({-1, -2, -3}, {4, 5, 6})), {0.3, -0.7, 0.2},
                                 1.234, {1e3, -2e3, 5e2});
  expect_box(detect_features(b, {}), "box turned by 1.234 rad");
}

TEST(Features, ATriangleTurnedAgainstItsNeighboursMakesNoCrease) {
  TriangleMesh b = subdivided(test::box({0, 0, 0}, {1, 1, 1}));
  for (const std::size_t t : {0u, 17u, 40u}) std::swap(b.triangles[t][1], b.triangles[t][2]);
  expect_box(detect_features(b, {}), "box with three triangles turned");
}

TEST(Features, AZeroAreaSeamTriangleNeitherMakesNorHidesACrease) {
  // The box's top-front edge 4-5 is whole on the top face; the front face uses its halves
  // 4-m and m-5, and the zero-area triangle (5, 4, m) closes the T-junction at m.
  TriangleMesh b = test::box({0, 0, 0}, {1, 1, 1});
  const auto m = static_cast<std::uint32_t>(b.vertices.size());
  b.vertices.push_back({0.5, 0, 1});
  // The front face (y = 0) was {0, 1, 5, 4}: a fan from 0 over 0-1-5-m-4.
  b.triangles[4] = {0, 1, 5};
  b.triangles[5] = {0, 5, m};
  b.triangles.push_back({0, m, 4});
  b.triangles.push_back({5, 4, m});
  ASSERT_TRUE(analyze_topology(b).closed());
  const FeatureSet fs = detect_features(b, {});
  expect_box(fs, "box with a seam triangle");
  EXPECT_EQ(fs.sharp_edges, 13u);
  // The seam lies on the top face's side (it lends the normal of its longest edge's
  // neighbour), and m is on the crease, no corner.
  EXPECT_EQ(fs.triangle_patch[b.triangles.size() - 1], fs.triangle_patch[2]);  // top: 2, 3
  EXPECT_FALSE(std::binary_search(fs.corners.begin(), fs.corners.end(), m));
}

TEST(Features, ACappedCylinderHasThreePatchesAndTwoClosedCurvesWithoutCorners) {
  // 32 facets round: neighbours turn by 11.25°.
  const FeatureSet fs = detect_features(cylinder(32, 5, 2.0, true), {});
  expect_consistent(fs);
  ASSERT_EQ(fs.patches.size(), 3u);
  std::multiset<int> chi;
  for (const auto& p : fs.patches) {
    chi.insert(p.euler_characteristic);
    EXPECT_EQ(p.genus, 0);
    EXPECT_EQ(p.border_loops, p.euler_characteristic == 0 ? 2u : 1u);
  }
  EXPECT_EQ(chi, (std::multiset<int>{0, 1, 1}));  // the side is an annulus, the caps disks
  ASSERT_EQ(fs.curves.size(), 2u);
  for (const auto& c : fs.curves) {
    EXPECT_TRUE(c.closed);
    EXPECT_EQ(c.kind, Kind::Sharp);
    EXPECT_EQ(c.vertices.size(), 33u);
    EXPECT_EQ(c.patches.size(), 2u);
  }
  EXPECT_TRUE(fs.corners.empty());
  EXPECT_EQ(fs.sharp_edges, 64u);
}

TEST(Features, AnOpenCylinderIsOneAnnulusBetweenTwoClosedBorders) {
  const FeatureSet fs = detect_features(cylinder(24, 4, 1.5, false), {});
  expect_consistent(fs);
  ASSERT_EQ(fs.patches.size(), 1u);
  EXPECT_EQ(fs.patches[0].euler_characteristic, 0);
  EXPECT_EQ(fs.patches[0].border_loops, 2u);
  EXPECT_EQ(fs.patches[0].genus, 0);
  ASSERT_EQ(fs.curves.size(), 2u);
  for (const auto& c : fs.curves) {
    EXPECT_TRUE(c.closed);
    EXPECT_EQ(c.kind, Kind::Border);
    EXPECT_EQ(c.patches, (std::vector<std::uint32_t>{0}));
  }
  EXPECT_EQ(fs.border_edges, 48u);
  EXPECT_EQ(fs.sharp_edges, 0u);
  EXPECT_TRUE(fs.corners.empty());
}

TEST(Features, AHalfSphereIsADiskWithOneBorderLoop) {
  const FeatureSet fs = detect_features(half_sphere(24, 8), {});
  expect_consistent(fs);
  ASSERT_EQ(fs.patches.size(), 1u);
  EXPECT_EQ(fs.patches[0].euler_characteristic, 1);
  EXPECT_EQ(fs.patches[0].border_loops, 1u);
  EXPECT_EQ(fs.patches[0].genus, 0);
  EXPECT_NEAR(fs.patches[0].area, 2 * std::numbers::pi, 0.15);  // facets: a little less
  ASSERT_EQ(fs.curves.size(), 1u);
  EXPECT_TRUE(fs.curves[0].closed);
  EXPECT_EQ(fs.curves[0].kind, Kind::Border);
  EXPECT_TRUE(fs.corners.empty());
}

TEST(Features, ATorusIsOnePatchOfGenusOne) {
  // 12 facets round the tube: neighbours turn by 30°.
  const FeatureSet fs = detect_features(test::grid_torus(24, 12), {});
  ASSERT_EQ(fs.patches.size(), 1u);
  EXPECT_EQ(fs.patches[0].euler_characteristic, 0);
  EXPECT_EQ(fs.patches[0].border_loops, 0u);
  EXPECT_EQ(fs.patches[0].genus, 1);
  EXPECT_TRUE(fs.empty());
}

TEST(Features, ATenDegreeBladeIsFivePatchesAndItsSharpnessIsMeasuredToTheDegree) {
  const TriangleMesh blade = test::blade_prism(10.0);
  const FeatureSet fs = detect_features(blade, {});
  expect_consistent(fs);
  EXPECT_EQ(fs.patches.size(), 5u);
  EXPECT_EQ(fs.curves.size(), 9u);
  EXPECT_EQ(fs.corners.size(), 6u);
  // The other edges turn by 90° and 95°, the blade's own by 170°: above 95° it is the only
  // sharp edge, a slit in the one patch (on both of its sides: no border), and above 170°
  // there is none.
  for (const double angle : {95.1, 169.9}) {
    const FeatureSet only_blade = detect_features(blade, {.angle_deg = angle});
    expect_consistent(only_blade);
    EXPECT_EQ(only_blade.sharp_edges, 1u);
    ASSERT_EQ(only_blade.curves.size(), 1u);
    EXPECT_EQ(only_blade.curves[0].patches, (std::vector<std::uint32_t>{0}));
    EXPECT_EQ(only_blade.corners.size(), 2u);
    ASSERT_EQ(only_blade.patches.size(), 1u);
    EXPECT_EQ(only_blade.patches[0].euler_characteristic, 2);
    EXPECT_EQ(only_blade.patches[0].border_loops, 0u);
  }
  EXPECT_EQ(detect_features(blade, {.angle_deg = 94.9}).sharp_edges, 3u);  // the z edges
  EXPECT_EQ(detect_features(blade, {.angle_deg = 89.9}).sharp_edges, 9u);
  EXPECT_TRUE(detect_features(blade, {.angle_deg = 170.1}).empty());
}

TEST(Features, ThreeQuadsOnOneEdgeMakeANonManifoldCurveOfThreePatches) {
  const FeatureSet fs = detect_features(three_quads_on_one_edge(), {});
  expect_consistent(fs);
  ASSERT_EQ(fs.patches.size(), 3u);
  for (const auto& p : fs.patches) {
    EXPECT_EQ(p.euler_characteristic, 1);
    EXPECT_EQ(p.border_loops, 1u);
  }
  ASSERT_EQ(count_kind(fs, Kind::NonManifold), 1u);
  const auto nm = std::find_if(fs.curves.begin(), fs.curves.end(),
                               [](const FeatureCurve& c) { return c.kind == Kind::NonManifold; });
  EXPECT_EQ(nm->patches, (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(nm->vertices, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(fs.non_manifold_edges, 1u);
  EXPECT_EQ(fs.border_edges, 9u);
  // The hinge's ends meet borders (a change of kind) and the squares' far corners turn by
  // 90°: each square's border is three curves.
  EXPECT_EQ(count_kind(fs, Kind::Border), 9u);
  EXPECT_EQ(fs.corners.size(), 8u);
}

TEST(Features, SharpEdgesOffLeavesBordersOnly) {
  const FeatureSet fs = detect_features(cylinder(8, 2, 1.0, false), {.sharp_edges = false});
  EXPECT_EQ(fs.curves.size(), 2u);
  const FeatureSet box = detect_features(test::box({0, 0, 0}, {1, 1, 1}), {.sharp_edges = false});
  EXPECT_TRUE(box.empty());
  ASSERT_EQ(box.patches.size(), 1u);
  EXPECT_EQ(box.patches[0].genus, 0);
  EXPECT_EQ(box.patches[0].border_loops, 0u);
}

TEST(Features, ACornerIsWhereACurveTurnsByMoreThanTheCornerAngle) {
  // An open half-cylinder of 6 facets: its two long borders and the two arcs (turning
  // 30° at each vertex) meet at 90° at the four ends.
  TriangleMesh m;
  for (int j = 0; j <= 1; ++j)
    for (int i = 0; i <= 6; ++i) {
      const double a = std::numbers::pi * i / 6;
      m.vertices.push_back({std::cos(a), std::sin(a), double(j)});
    }
  for (std::uint32_t i = 0; i < 6; ++i) {
    m.triangles.push_back({i, i + 1, i + 8});
    m.triangles.push_back({i, i + 8, i + 7});
  }
  const FeatureSet fs = detect_features(m, {});
  expect_consistent(fs);
  EXPECT_EQ(fs.corners.size(), 4u);
  EXPECT_EQ(fs.curves.size(), 4u);
  const FeatureSet sharper = detect_features(m, {.corner_turn_deg = 29.0});
  EXPECT_EQ(sharper.corners.size(), 14u);
  EXPECT_EQ(sharper.curves.size(), 14u);
}

// An open strip along x folded along y = 0: its sides rise to height heights[i] at x = i,
// and the fold along [i, i + 1] makes 2·atan(heights[i]) between its triangles' normals
// (each quad cut by the diagonal that does not start on the fold's far end).
TriangleMesh folded_strip(const std::vector<double>& heights) {
  TriangleMesh m;
  const auto id = [](std::size_t i, int row) { return static_cast<std::uint32_t>(3 * i + row); };
  for (std::size_t i = 0; i < heights.size(); ++i)
    for (const int y : {-1, 0, 1}) m.vertices.push_back({double(i), double(y), y == 0 ? 0.0 : heights[i]});
  for (std::size_t i = 0; i + 1 < heights.size(); ++i) {
    m.triangles.push_back({id(i, 1), id(i + 1, 1), id(i, 2)});  // y >= 0
    m.triangles.push_back({id(i + 1, 1), id(i + 1, 2), id(i, 2)});
    m.triangles.push_back({id(i, 1), id(i, 0), id(i + 1, 1)});  // y <= 0
    m.triangles.push_back({id(i + 1, 1), id(i, 0), id(i + 1, 0)});
  }
  return m;
}

TEST(Features, ACreaseGoingOnAsAGentlerFoldIsContinuedUntilItReachesAnotherCurve) {
  // 100° along [0, 1] (sharp), 33° along [1, 2]: continued from 15° on, the fold reaches the
  // border at x = 2 and cuts the strip in two.
  const TriangleMesh strip = folded_strip({1.2, 0.3, 0.3});
  const FeatureSet plain = detect_features(strip, {});
  expect_consistent(plain);
  EXPECT_EQ(plain.sharp_edges, 1u);
  EXPECT_EQ(plain.continued_edges, 0u);
  EXPECT_EQ(plain.patches.size(), 1u);  // the crease ends inside the strip
  const FeatureSet continued = detect_features(strip, {.continuation_deg = 15.0});
  expect_consistent(continued);
  EXPECT_EQ(continued.sharp_edges, 2u);
  EXPECT_EQ(continued.continued_edges, 1u);
  EXPECT_EQ(continued.patches.size(), 2u);
  // A fold gentler than the continuation angle is not followed.
  EXPECT_EQ(detect_features(strip, {.continuation_deg = 40.0}).continued_edges, 0u);
  EXPECT_EQ(detect_features(folded_strip({1.2, 0.1, 0.1}), {.continuation_deg = 15.0}).continued_edges, 0u);
  // A fold that runs out (6° along [2, 3]) before reaching a curve is left.
  const FeatureSet runs_out = detect_features(folded_strip({1.2, 0.3, 0.05, 0.05}), {.continuation_deg = 15.0});
  EXPECT_EQ(runs_out.continued_edges, 0u);
  EXPECT_EQ(runs_out.patches.size(), 1u);
  // A fold longer than 1024 edges is a tessellation's, not a crease going on: left.
  std::vector<double> long_fold(1001, 0.3), too_long(1027, 0.3);
  long_fold[0] = too_long[0] = 1.2;
  EXPECT_EQ(detect_features(folded_strip(long_fold), {.continuation_deg = 15.0}).continued_edges, 999u);
  EXPECT_EQ(detect_features(folded_strip(too_long), {.continuation_deg = 15.0}).continued_edges, 0u);
}

TEST(Features, ASmallCornersAngleBelongsToThePatchAlongTheTwoCurvesThatMakeIt) {
  // A prism whose cross-section has a 10° tip: at each end of the blade, the end face makes
  // 10° between its two edges there, each side face 90° (its end edge and the blade).
  const FeatureSet fs = detect_features(test::blade_prism(10), {});
  const std::vector<CornerShape> shapes = corner_shapes(fs, 0.05);
  ASSERT_EQ(shapes.size(), fs.corners.size());
  std::size_t tips = 0;
  for (const CornerShape& k : shapes) {
    if (!(k.min_angle_deg < 30.0)) continue;
    ++tips;
    EXPECT_NEAR(k.min_angle_deg, 10.0, 0.5);
    std::size_t small = 0, right = 0;
    for (const auto& [patch, angle] : k.patch_angle_deg) {
      EXPECT_EQ(k.angle_at(patch), angle);
      small += angle < 30.0;
      right += std::abs(angle - 90.0) < 0.5;
    }
    EXPECT_EQ(small, 1u);  // the end face
    EXPECT_EQ(right, 2u);  // the two sides
    EXPECT_EQ(k.angle_at(static_cast<std::uint32_t>(fs.patches.size())), 180.0);  // along no curve here
  }
  EXPECT_EQ(tips, 2u);
}

TEST(Features, ResultsDependOnTheInputOnly) {
  const TriangleMesh b = rotated(subdivided(cylinder(20, 3, 1.0, true)), {1, 2, 3}, 0.5);
  const FeatureSet x = detect_features(b, {});
  const FeatureSet y = detect_features(b, {});
  EXPECT_EQ(x.triangle_patch, y.triangle_patch);
  EXPECT_EQ(x.corners, y.corners);
  ASSERT_EQ(x.curves.size(), y.curves.size());
  for (std::size_t k = 0; k < x.curves.size(); ++k) EXPECT_EQ(x.curves[k].vertices, y.curves[k].vertices);
  // Patch ids in order of first triangle.
  std::uint32_t next = 0;
  for (const std::uint32_t p : x.triangle_patch) {
    EXPECT_LE(p, next);
    if (p == next) ++next;
  }
}

TEST(Features, BadOptionsAndMeshesAreRefused) {
  const TriangleMesh b = test::box({0, 0, 0}, {1, 1, 1});
  EXPECT_THROW(detect_features(b, {.angle_deg = 0.0}), InvalidInputError);
  EXPECT_THROW(detect_features(b, {.angle_deg = 180.0}), InvalidInputError);
  EXPECT_THROW(detect_features(b, {.angle_deg = NAN}), InvalidInputError);
  EXPECT_THROW(detect_features(b, {.corner_turn_deg = -1.0}), InvalidInputError);
  EXPECT_THROW(detect_features(b, {.continuation_deg = -1.0}), InvalidInputError);
  EXPECT_THROW(detect_features(b, {.continuation_deg = 180.0}), InvalidInputError);
  TriangleMesh out_of_range = b;
  out_of_range.triangles[3][1] = 8;
  EXPECT_THROW(detect_features(out_of_range, {}), InvalidInputError);
  TriangleMesh collapsed = b;
  collapsed.triangles[3][1] = collapsed.triangles[3][0];
  EXPECT_THROW(detect_features(collapsed, {}), InvalidInputError);
  TriangleMesh nan = b;
  nan.vertices[2].y = NAN;
  EXPECT_THROW(detect_features(nan, {}), InvalidInputError);
}

// ---------------------------------------------------------------------------------------
// The shared meshes against a brute-force count (ordered maps, its own normals).

struct Brute {
  std::size_t edges = 0, sharp = 0, border = 0, non_manifold = 0;
  std::size_t patches = 0, corners = 0, curves = 0;
  std::size_t degenerate = 0;  // triangles of no normal (the count is not comparable then)
  std::vector<int> chi;        // per patch, sorted
};

Brute brute_force(const TriangleMesh& m, double angle_deg, double corner_deg) {
  Brute b;
  std::vector<Vec3> normal;
  for (const auto& t : m.triangles) {
    const Vec3 n = cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]);
    double longest = 0.0;
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, distance(m.vertices[t[k]], m.vertices[t[(k + 1) % 3]]));
    if (norm(n) <= 1e-12 * longest * longest) ++b.degenerate;
    normal.push_back(normalized(n));
  }
  // Each edge's triangles, with the direction each runs along it.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::uint32_t, bool>>> at;
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = m.triangles[t][k], v = m.triangles[t][(k + 1) % 3];
      at[std::minmax(u, v)].push_back({t, u < v});
    }
  b.edges = at.size();
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> kind;  // 1 sharp, 2 border, 3 nm
  for (const auto& [e, uses] : at) {
    if (uses.size() == 1) kind[e] = 2;
    if (uses.size() >= 3) kind[e] = 3;
    if (uses.size() != 2) continue;
    Vec3 n1 = normal[uses[0].first], n2 = normal[uses[1].first];
    if (uses[0].second == uses[1].second) n2 = -n2;
    const double turn = std::acos(std::clamp(dot(n1, n2), -1.0, 1.0)) * 180 / std::numbers::pi;
    if (turn > angle_deg) kind[e] = 1;
  }
  for (const auto& [e, k] : kind) {
    b.sharp += k == 1;
    b.border += k == 2;
    b.non_manifold += k == 3;
  }
  // Patches by flooding across the edges of two triangles that are no feature.
  std::vector<int> patch(m.triangles.size(), -1);
  for (std::uint32_t seed = 0; seed < m.triangles.size(); ++seed) {
    if (patch[seed] >= 0) continue;
    const int id = static_cast<int>(b.patches++);
    std::vector<std::uint32_t> stack{seed};
    patch[seed] = id;
    std::set<std::uint32_t> vertices;
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    std::size_t faces = 0;
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      ++faces;
      for (int k = 0; k < 3; ++k) {
        const auto e = std::minmax(m.triangles[t][k], m.triangles[t][(k + 1) % 3]);
        vertices.insert(m.triangles[t][k]);
        edges.insert(e);
        if (kind.count(e)) continue;
        for (const auto& [u, forward] : at[e])
          if (patch[u] < 0) {
            patch[u] = id;
            stack.push_back(u);
          }
      }
    }
    b.chi.push_back(static_cast<int>(vertices.size()) - static_cast<int>(edges.size()) +
                    static_cast<int>(faces));
  }
  std::sort(b.chi.begin(), b.chi.end());
  // Corners, and curves: an open curve has two corner ends, so there are half as many as
  // the corners' feature edges, plus one per group of connected feature edges with no
  // corner (a closed loop).
  std::map<std::uint32_t, std::vector<std::pair<std::uint32_t, int>>> around;  // (other end, kind)
  for (const auto& [e, k] : kind) {
    around[e.first].push_back({e.second, k});
    around[e.second].push_back({e.first, k});
  }
  std::set<std::uint32_t> corner;
  std::size_t corner_ends = 0;
  for (const auto& [v, list] : around) {
    bool c = list.size() != 2;
    for (const auto& [w, k] : list) c = c || k != list[0].second;
    if (!c) {
      const Vec3 in = m.vertices[v] - m.vertices[list[0].first];
      const Vec3 out = m.vertices[list[1].first] - m.vertices[v];
      const double turn =
          std::acos(std::clamp(dot(normalized(in), normalized(out)), -1.0, 1.0)) * 180 / std::numbers::pi;
      c = turn > corner_deg;
    }
    if (c) {
      corner.insert(v);
      corner_ends += list.size();
    }
  }
  b.corners = corner.size();
  std::set<std::uint32_t> seen;
  std::size_t loops = 0;
  for (const auto& [v, list] : around) {
    if (seen.count(v)) continue;
    bool has_corner = false;
    std::vector<std::uint32_t> stack{v};
    seen.insert(v);
    while (!stack.empty()) {
      const std::uint32_t u = stack.back();
      stack.pop_back();
      has_corner = has_corner || corner.count(u);
      for (const auto& [w, k] : around[u])
        if (seen.insert(w).second) stack.push_back(w);
    }
    loops += !has_corner;
  }
  b.curves = corner_ends / 2 + loops;
  return b;
}

struct SharedCase {
  const char* name;
  bool closed;
  long readme_sharp;   // edges turning by more than 60° in meshes/README.md (-1: not given)
  long readme_edges;   // edges in all (-1: not given)
  long readme_border;  // border edges (0 for the closed ones)
};

// meshes/README.md: "part.off: 160 of 519 edges turn by more than 60°", the border counts
// of the open ones, and so on.
constexpr SharedCase kSharedCases[] = {
    {"part.off", true, 160, 519, 0},        {"joint.off", true, 225, 669, 0},
    {"dragknob.off", true, 97, 477, 0},     {"spool.off", true, 369, 1941, 0},
    {"u.off", true, 90, 252, 0},            {"itemb.off", true, 0, -1, 0},
    {"fandisk.off", true, -1, -1, 0},       {"pinion.off", true, -1, -1, 0},
    {"cube-meshed.off", true, -1, -1, 0},   {"mushroom.off", false, 0, -1, 64},
    {"mask_cone.off", false, -1, -1, 124},  {"mech-holes-shark.off", false, 10, -1, 304},
    {"blade.off", false, 137, -1, 240},     {"mesh_with_border.off", false, -1, -1, 80},
};

TEST(FeaturesSharedMeshes, CountsMatchABruteForceCountAndTheMeshesReadme) {
  for (const SharedCase& c : kSharedCases) {
    SCOPED_TRACE(c.name);
    const TriangleMesh m = c.closed ? test::load_shared_mesh(c.name) : load_as_is(c.name);
    const auto start = std::chrono::steady_clock::now();
    const FeatureSet fs = detect_features(m, {});
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    expect_consistent(fs);
    const Brute b = brute_force(m, 60.0, 60.0);
    EXPECT_EQ(b.degenerate, 0u) << "the brute force gives zero-area triangles no normal";
    EXPECT_EQ(fs.sharp_edges, b.sharp);
    EXPECT_EQ(fs.border_edges, b.border);
    EXPECT_EQ(fs.non_manifold_edges, b.non_manifold);
    EXPECT_EQ(fs.patches.size(), b.patches);
    EXPECT_EQ(fs.corners.size(), b.corners);
    EXPECT_EQ(fs.curves.size(), b.curves);
    std::vector<int> chi;
    for (const auto& p : fs.patches) chi.push_back(p.euler_characteristic);
    std::sort(chi.begin(), chi.end());
    EXPECT_EQ(chi, b.chi);
    if (c.readme_sharp >= 0) EXPECT_EQ(static_cast<long>(b.sharp), c.readme_sharp);
    if (c.readme_edges >= 0) EXPECT_EQ(static_cast<long>(b.edges), c.readme_edges);
    EXPECT_EQ(static_cast<long>(b.border), c.readme_border);
    std::size_t closed = 0;
    for (const auto& curve : fs.curves) closed += curve.closed;
    std::printf("%-22s %6zu triangles: %4zu patches, %4zu curves (%zu closed), %4zu corners, "
                "edges sharp %zu border %zu non-manifold %zu; %.2f ms\n",
                c.name, m.triangles.size(), fs.patches.size(), fs.curves.size(), closed,
                fs.corners.size(), fs.sharp_edges, fs.border_edges, fs.non_manifold_edges, ms);
  }
}

TEST(FeaturesSharedMeshes, CreaseFreeAndOpenMeshesHaveTheirBorderLoopsOnly) {
  // itemb's creases all turn by less than 60°: one patch, a sphere.
  const FeatureSet itemb = detect_features(test::load_shared_mesh("itemb.off"), {});
  EXPECT_TRUE(itemb.empty());
  ASSERT_EQ(itemb.patches.size(), 1u);
  EXPECT_EQ(itemb.patches[0].genus, 0);
  EXPECT_EQ(itemb.patches[0].euler_characteristic, 2);
  // mushroom is smooth and open: one patch whose border loops are the border curves.
  const FeatureSet mushroom = detect_features(load_as_is("mushroom.off"), {});
  ASSERT_EQ(mushroom.patches.size(), 1u);
  std::size_t closed_borders = 0;
  for (const auto& c : mushroom.curves) closed_borders += c.closed && c.kind == Kind::Border;
  EXPECT_EQ(closed_borders, mushroom.curves.size());
  EXPECT_EQ(mushroom.patches[0].border_loops, closed_borders);
  EXPECT_EQ(mushroom.patches[0].genus, 0);
}

TEST(FeaturesSharedMeshes, AMillionTrianglesInAFewSeconds) {
  // fandisk subdivided three times: 828,544 triangles, the same creases in 8 times the edges.
  const TriangleMesh small = test::load_shared_mesh("fandisk.off");
  const TriangleMesh big = subdivided(subdivided(subdivided(small)));
  const auto start = std::chrono::steady_clock::now();
  const FeatureSet fs = detect_features(big, {});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const FeatureSet ref = detect_features(small, {});
  EXPECT_EQ(fs.patches.size(), ref.patches.size());
  EXPECT_EQ(fs.curves.size(), ref.curves.size());
  EXPECT_EQ(fs.corners.size(), ref.corners.size());
  EXPECT_EQ(fs.sharp_edges, 8 * ref.sharp_edges);
  std::printf("fandisk x64: %zu triangles in %.2f s\n", big.triangles.size(), s);
  EXPECT_LT(s, 20.0);  // linear: about 1 s here; quadratic would be hours
  // Its longest sharp curve given back as a polyline of its vertices: along edges, so the
  // mesh is unchanged and the curve becomes the user's.
  const FeatureCurve& longest = *std::max_element(
      fs.curves.begin(), fs.curves.end(),
      [](const FeatureCurve& a, const FeatureCurve& b) { return a.vertices.size() < b.vertices.size(); });
  Polyline line;
  for (const std::uint32_t v : longest.vertices) line.push_back(big.vertices[v]);
  const auto again = std::chrono::steady_clock::now();
  const FeatureSet with_line = detect_features(big, {.polylines = {line}});
  const double s2 = std::chrono::duration<double>(std::chrono::steady_clock::now() - again).count();
  EXPECT_EQ(with_line.mesh.vertices.size(), big.vertices.size());
  EXPECT_EQ(with_line.user_edges, longest.vertices.size() - 1);
  EXPECT_EQ(with_line.sharp_edges + with_line.user_edges, fs.sharp_edges);
  std::printf("  with a polyline of %zu points along a crease: %.2f s\n", line.size(), s2);
  EXPECT_LT(s2, 30.0);
}

// ---------------------------------------------------------------------------------------
// Polylines: reading.

std::string polylines_file(const std::string& text) {
  const std::string path = test::temp_dir() + "/lines.polylines.txt";
  test::write_file(path, text);
  return path;
}

// The message of the InvalidInputError that f throws ("" and a failure when none).
template <class F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InvalidInputError";
  return "";
}

TEST(FeaturesPolylines, ReadsOnePolylineALineSkippingBlanksAndComments) {
  const std::string path = polylines_file(
      "# two polylines\n"
      "\n"
      "2 0 0 0 1 2 3\r\n"
      "   # indented comment\n"
      "3 +1.5 -2e-3 4E2   7 8 9 0.25 .5 -0\n");
  std::vector<std::size_t> lines;
  const std::vector<Polyline> p = read_polylines(path, &lines);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], (Polyline{{0, 0, 0}, {1, 2, 3}}));
  EXPECT_EQ(p[1], (Polyline{{1.5, -2e-3, 4e2}, {7, 8, 9}, {0.25, 0.5, -0.0}}));
  EXPECT_EQ(lines, (std::vector<std::size_t>{3, 5}));
  EXPECT_TRUE(read_polylines(polylines_file("")).empty());
}

TEST(FeaturesPolylines, ParseErrorsNameTheFileAndTheLine) {
  struct Case {
    const char* second_line;
    const char* says;
  };
  const Case cases[] = {
      {"x 1 2 3", "'x' is not a positive integer"},
      {"0", "'0' is not a positive integer"},
      {"-1 1 2 3", "'-1' is not a positive integer"},
      {"1.0 1 2 3", "'1.0' is not a positive integer"},
      {"2 1 2 3 4 5", "too few"},
      {"99999999999999999999 1 2 3", "is not a positive integer"},  // over 64 bits
      {"1000000 1 2 3", "too few"},
      {"1 1 2 3 4", "too many"},
      {"1 1 nan 3", "'nan' is not a finite number"},
      {"1 1 2 inf", "'inf' is not a finite number"},
      {"1 1 2 1e999", "'1e999' is not a finite number"},
      {"1 1 two 3", "'two' is not a number"},
      {"1 1 2x 3", "'2x' is not a number"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.second_line);
    const std::string path = polylines_file(std::string("1 0 0 0\n") + c.second_line + "\n");
    const std::string what = refusal([&] { read_polylines(path); });
    EXPECT_NE(what.find(path + ":2:"), std::string::npos) << what;
    EXPECT_NE(what.find(c.says), std::string::npos) << what;
  }
  EXPECT_THROW(read_polylines(test::temp_dir() + "/missing.txt"), IoError);
}

// ---------------------------------------------------------------------------------------
// Polylines: laid into the mesh.

// The edited mesh is the input cut up: each triangle lies in its input triangle, which the
// pieces cover (same area), and the result is as closed and manifold as the input.
void expect_same_surface(const TriangleMesh& input, const FeatureSet& fs) {
  std::vector<double> area(input.triangles.size(), 0.0);
  const double tol = 1e-12 * bounding_box(input).diagonal();
  for (std::size_t t = 0; t < fs.mesh.triangles.size(); ++t) {
    const auto& o = input.triangles[fs.triangle_origin[t]];
    const auto& tri = fs.mesh.triangles[t];
    for (const std::uint32_t v : tri) {
      const Vec3 q = closest_point_on_triangle(fs.mesh.vertices[v], input.vertices[o[0]],
                                               input.vertices[o[1]], input.vertices[o[2]]);
      EXPECT_LE(distance(q, fs.mesh.vertices[v]), tol);
    }
    area[fs.triangle_origin[t]] +=
        0.5 * norm(cross(fs.mesh.vertices[tri[1]] - fs.mesh.vertices[tri[0]],
                         fs.mesh.vertices[tri[2]] - fs.mesh.vertices[tri[0]]));
  }
  for (std::size_t t = 0; t < input.triangles.size(); ++t) {
    const auto& o = input.triangles[t];
    EXPECT_NEAR(area[t], 0.5 * norm(cross(input.vertices[o[1]] - input.vertices[o[0]],
                                          input.vertices[o[2]] - input.vertices[o[0]])),
                1e-12);
  }
  const MeshTopology before = analyze_topology(input), after = analyze_topology(fs.mesh);
  EXPECT_EQ(after.border_edges > 0, before.border_edges > 0);
  EXPECT_EQ(after.manifold(), before.manifold());
  EXPECT_EQ(after.oriented(), before.oriented());
  EXPECT_EQ(after.components.size(), before.components.size());
  for (std::size_t v = 0; v < input.vertices.size(); ++v) EXPECT_EQ(fs.mesh.vertices[v], input.vertices[v]);
}

std::vector<const FeatureCurve*> user_curves(const FeatureSet& fs) {
  std::vector<const FeatureCurve*> out;
  for (const auto& c : fs.curves)
    if (c.kind == Kind::User) out.push_back(&c);
  return out;
}

std::multiset<long> patch_areas_in_millionths(const FeatureSet& fs) {
  std::multiset<long> out;
  for (const auto& p : fs.patches) out.insert(std::lround(p.area * 1e6));
  return out;
}

const TriangleMesh kUnitBox = test::box({0, 0, 0}, {1, 1, 1});

TEST(FeaturesPolylines, APolylineAcrossAFlatFaceSplitsItAlongTheSegment) {
  const Vec3 a{0, 0.2, 1}, b{1, 0.4, 1};  // ends on the top face's edges, not at vertices
  const FeatureSet fs = detect_features(kUnitBox, {.polylines = {{a, b}}});
  expect_consistent(fs);
  expect_same_surface(kUnitBox, fs);
  // Below the segment 0.2 + 0.2 x / 2 = 0.3 of the top face, above 0.7.
  EXPECT_EQ(patch_areas_in_millionths(fs), (std::multiset<long>{300000, 700000, 1000000, 1000000,
                                                                1000000, 1000000, 1000000}));
  const auto users = user_curves(fs);
  ASSERT_EQ(users.size(), 1u);
  const FeatureCurve& c = *users[0];
  EXPECT_EQ(fs.mesh.vertices[c.vertices.front()], a);  // given on the edges: kept as given
  EXPECT_EQ(fs.mesh.vertices[c.vertices.back()], b);
  EXPECT_GE(c.vertices.size(), 3u);  // it crosses the top face's diagonal
  for (const std::uint32_t v : c.vertices) {
    const Vec3& p = fs.mesh.vertices[v];
    EXPECT_LE(distance(p, closest_point_on_segment(p, a, b)), 1e-15) << "off the segment";
  }
  EXPECT_EQ(c.patches.size(), 2u);
  // The ends split the box's edges there and end the user curve: corners, 14 sharp curves.
  EXPECT_EQ(fs.corners.size(), 10u);
  EXPECT_EQ(count_kind(fs, Kind::Sharp), 14u);
  EXPECT_EQ(fs.sharp_edges, 14u);
}

TEST(FeaturesPolylines, ATriangleTurnedAgainstItsNeighboursDoesNotTurnTheTrace) {
  // The same segment with the top face's first triangle (4, 5, 7) turned: the normals at
  // the segment's ends then point either way, and count as one.
  TriangleMesh turned = kUnitBox;
  std::swap(turned.triangles[2][1], turned.triangles[2][2]);
  const Vec3 a{0, 0.2, 1}, b{1, 0.4, 1};
  const Vec3 inside{0.9, 0.3, 1};  // in the turned triangle: its fan is of one triangle
  // Along the diagonal between the turned triangle and the other: both ends' fans are of
  // triangles turned both ways.
  const Polyline diagonal{{0.2, 0.2, 1}, {0.8, 0.8, 1}};
  for (const Polyline& line : {Polyline{a, b}, Polyline{a, inside, b}, diagonal}) {
    const FeatureSet fs = detect_features(turned, {.polylines = {line}});
    expect_consistent(fs);
    EXPECT_EQ(fs.patches.size(), line == diagonal ? 6u : 7u);  // the diagonal: a slit
    for (const FeatureCurve* c : user_curves(fs))
      for (const std::uint32_t v : c->vertices) {
        const Vec3& x = fs.mesh.vertices[v];
        double off = INFINITY;
        for (std::size_t k = 0; k + 1 < line.size(); ++k)
          off = std::min(off, distance(x, closest_point_on_segment(x, line[k], line[k + 1])));
        EXPECT_LE(off, 1e-15);
      }
  }
}

TEST(FeaturesPolylines, CrossingPolylinesAreSplitAtTheirCrossing) {
  // Both cross the top face's triangle (4, 5, 7) and each other at (0.6, 0.3), on no edge.
  const Polyline along_x{{0, 0.3, 1}, {1, 0.3, 1}};
  const Polyline along_y{{0.6, 0, 1}, {0.6, 1, 1}};
  const FeatureSet fs = detect_features(kUnitBox, {.polylines = {along_x, along_y}});
  expect_consistent(fs);
  expect_same_surface(kUnitBox, fs);
  const auto users = user_curves(fs);
  EXPECT_EQ(users.size(), 4u);
  std::uint32_t crossing = UINT32_MAX;
  for (std::uint32_t v = 0; v < fs.mesh.vertices.size(); ++v)
    if (distance(fs.mesh.vertices[v], {0.6, 0.3, 1}) < 1e-15) crossing = v;
  ASSERT_NE(crossing, UINT32_MAX) << "no vertex at the crossing";
  EXPECT_TRUE(std::binary_search(fs.corners.begin(), fs.corners.end(), crossing));
  for (const FeatureCurve* c : users)
    EXPECT_TRUE(c->vertices.front() == crossing || c->vertices.back() == crossing);
  // The ends split the face's triangles, the new edges fanning out from them, and the
  // traces cross those too: along_x the diagonal (0.3, 0.3) and along_y (3 edges);
  // along_y the edge from (1, 0.3) to (0, 0, 1) at (0.6, 0.18), along_x, the diagonal and
  // the edge from (0, 0.3) to (1, 1) at (0.6, 0.72) (5 edges).
  EXPECT_EQ(fs.user_edges, 8u);
  EXPECT_EQ(patch_areas_in_millionths(fs),
            (std::multiset<long>{180000, 120000, 420000, 280000, 1000000, 1000000, 1000000,
                                 1000000, 1000000}));
  EXPECT_EQ(fs.corners.size(), 8u + 4u + 1u);
}

TEST(FeaturesPolylines, APolylineAlongEdgesInsertsNothingAndTakesThemOver) {
  // Along the top face's diagonal (4 to 7) and the box edge 4-5: no new vertex.
  const Polyline diagonal{{0, 0, 1}, {1, 1, 1}};
  const Polyline box_edge{{0, 0, 1}, {1, 0, 1}};
  const FeatureSet fs = detect_features(kUnitBox, {.polylines = {diagonal, box_edge}});
  expect_consistent(fs);
  EXPECT_EQ(fs.mesh.vertices.size(), 8u);
  EXPECT_EQ(fs.mesh.triangles, kUnitBox.triangles);
  EXPECT_EQ(fs.patches.size(), 7u);
  EXPECT_EQ(fs.user_edges, 2u);
  EXPECT_EQ(fs.sharp_edges, 11u);  // a user edge along a crease is the user's
  EXPECT_EQ(count_kind(fs, Kind::User), 2u);
}

TEST(FeaturesPolylines, HalfABoxEdgeGivenAsAPolylineIsAUserCurveEndingAtAChangeOfKind) {
  const FeatureSet fs = detect_features(kUnitBox, {.polylines = {{{0, 0, 1}, {0.5, 0, 1}}}});
  expect_consistent(fs);
  ASSERT_EQ(fs.mesh.vertices.size(), 9u);
  EXPECT_EQ(fs.mesh.vertices[8], (Vec3{0.5, 0, 1}));
  // The middle of edge 4-5 has a user edge and a sharp one, in line: a corner by kind only.
  EXPECT_TRUE(std::binary_search(fs.corners.begin(), fs.corners.end(), 8u));
  EXPECT_EQ(fs.corners.size(), 9u);
  EXPECT_EQ(fs.curves.size(), 13u);
  EXPECT_EQ(count_kind(fs, Kind::User), 1u);
  EXPECT_EQ(fs.user_edges, 1u);
  EXPECT_EQ(fs.sharp_edges, 12u);
}

TEST(FeaturesPolylines, ATracePassingWithinTheToleranceOfAVertexGoesThroughIt) {
  // The subdivided top face has a vertex at (0.5, 0.5, 1); the segment, of slope 1/2 (along
  // no edge), passes 1e-11 from it.
  const TriangleMesh b = subdivided(kUnitBox);
  const FeatureSet fs = detect_features(b, {.polylines = {{{0.1, 0.3, 1}, {0.9, 0.7 + 2e-11, 1}}}});
  expect_consistent(fs);
  double shortest = INFINITY;
  for (const auto& t : fs.mesh.triangles)
    for (int k = 0; k < 3; ++k)
      shortest = std::min(shortest, distance(fs.mesh.vertices[t[k]], fs.mesh.vertices[t[(k + 1) % 3]]));
  EXPECT_GT(shortest, 1e-9 * std::sqrt(3.0));  // the tolerance: no edge shorter is made
  const auto users = user_curves(fs);
  ASSERT_EQ(users.size(), 1u);
  bool through = false;
  for (const std::uint32_t v : users[0]->vertices) through = through || fs.mesh.vertices[v] == Vec3{0.5, 0.5, 1};
  EXPECT_TRUE(through);
}

TEST(FeaturesPolylines, ATraceAcrossANonManifoldEdgeGoesOnInTheSquareOfItsEnd) {
  // From square 0 to square 1 of three hinged on the z axis: at the hinge the walk may go
  // on into square 1 or square 2.
  const TriangleMesh hinge = three_quads_on_one_edge();
  for (const double z : {0.2, 0.5, 0.8})
    for (const int square : {1, 2}) {
    SCOPED_TRACE(std::to_string(z) + " " + std::to_string(square));
    const double a = 2 * std::numbers::pi * square / 3;
    const Vec3 p{0.6, 0, 0.3};
    const Vec3 q = 0.5 * Vec3{std::cos(a), std::sin(a), 0} + Vec3{0, 0, z};
    const FeatureSet fs = detect_features(hinge, {.polylines = {{p, q}}});
    expect_consistent(fs);
    const auto users = user_curves(fs);
    ASSERT_EQ(users.size(), 2u);  // split where it crosses the hinge (a corner of 4 edges)
    for (const FeatureCurve* c : users) EXPECT_EQ(c->patches.size(), 1u);
  }
}

TEST(FeaturesPolylines, APointOnAnEdgeSplitsItAndAPointWithinRoundingIsProjected) {
  const FeatureSet fs = detect_features(kUnitBox, {.polylines = {{{0.5, 0, 1}}}});
  expect_consistent(fs);
  expect_same_surface(kUnitBox, fs);
  EXPECT_EQ(fs.mesh.vertices.size(), 9u);
  EXPECT_EQ(fs.mesh.triangles.size(), 14u);
  EXPECT_EQ(fs.sharp_edges, 13u);
  EXPECT_EQ(fs.curves.size(), 12u);
  EXPECT_EQ(fs.corners.size(), 8u);
  // Points on the faces of a turned box, their triangles' centroids: kept as given, not
  // moved by their projections' rounding.
  const TriangleMesh box = rotated(kUnitBox, {1, 2, 3}, 0.7);
  FeatureOptions centroids;
  for (const auto& t : box.triangles)
    centroids.polylines.push_back({(box.vertices[t[0]] + box.vertices[t[1]] + box.vertices[t[2]]) / 3.0});
  const FeatureSet on_faces = detect_features(box, centroids);
  ASSERT_EQ(on_faces.mesh.vertices.size(), 8u + 12u);
  for (std::size_t k = 0; k < 12; ++k) EXPECT_EQ(on_faces.mesh.vertices[8 + k], centroids.polylines[k][0]);
  // 1e-10 above the top face (the tolerance is 1e-9 of the diagonal, 1.7e-9): on it.
  const FeatureSet near = detect_features(kUnitBox, {.polylines = {{{0.25, 0.5, 1 + 1e-10}}}});
  EXPECT_EQ(near.mesh.vertices.size(), 9u);
  EXPECT_EQ(near.mesh.triangles.size(), 14u);  // inside a triangle: three for one
  EXPECT_NEAR(near.mesh.vertices[8].z, 1.0, 1e-15);
}

TEST(FeaturesPolylines, APointOffTheSurfaceIsRefusedNamingThePolylineItsLineAndThePoint) {
  const std::string path = polylines_file("# header\n2 0 0 1 1 0 1\n2 0.5 0.5 1 0.5 0.5 1.001\n");
  FeatureOptions options;
  options.polylines = read_polylines(path, &options.polyline_lines);
  options.polylines_path = path;
  const std::string what = refusal([&] { detect_features(kUnitBox, options); });
  EXPECT_NE(what.find("polyline 1 (line 3 of " + path + ")"), std::string::npos) << what;
  EXPECT_NE(what.find("point 1 (0.5, 0.5, 1.0009999999999999)"), std::string::npos) << what;
  EXPECT_NE(what.find("off the surface: 0.001 from it"), std::string::npos) << what;
  // Without a file: the index alone.
  const std::string bare = refusal(
      [&] { detect_features(kUnitBox, {.polylines = {{{2, 2, 2}}}}); });
  EXPECT_NE(bare.find("polyline 0, point 0 (2, 2, 2)"), std::string::npos) << bare;
}

TEST(FeaturesPolylines, ARingAroundACylinderStaysInItsPlaneAndCutsTheSide) {
  // Points at z = 0.37 in the middle of each of the 32 facets, closed: each segment's
  // plane is z = 0.37 (the mean normal at its ends is horizontal).
  const TriangleMesh cyl = cylinder(32, 5, 2.0, true);
  Polyline ring;
  for (int i = 0; i <= 32; ++i) {
    const double a0 = 2 * std::numbers::pi * (i % 32) / 32, a1 = 2 * std::numbers::pi * ((i + 1) % 32) / 32;
    ring.push_back({0.5 * (std::cos(a0) + std::cos(a1)), 0.5 * (std::sin(a0) + std::sin(a1)), 0.37});
  }
  const FeatureSet fs = detect_features(cyl, {.polylines = {ring}});
  expect_consistent(fs);
  expect_same_surface(cyl, fs);
  const auto users = user_curves(fs);
  ASSERT_EQ(users.size(), 1u);
  EXPECT_TRUE(users[0]->closed);
  // 32 points, 32 vertical edges and 32 diagonals crossed.
  EXPECT_EQ(users[0]->vertices.size(), 3u * 32u + 1u);
  for (const std::uint32_t v : users[0]->vertices) EXPECT_NEAR(fs.mesh.vertices[v].z, 0.37, 1e-14);
  EXPECT_TRUE(fs.corners.empty());
  ASSERT_EQ(fs.patches.size(), 4u);
  std::size_t annuli = 0;
  for (const auto& p : fs.patches) annuli += p.euler_characteristic == 0 && p.border_loops == 2;
  EXPECT_EQ(annuli, 2u);
}

TEST(FeaturesPolylines, ALoopOfPointsOnASphereTracesItsCurvedSectionsAndCutsItInTwo) {
  // Points at the centres of the triangles nearest to 12 points round a tilted great
  // circle of an icosphere; consecutive ones are several triangles apart.
  const TriangleMesh sphere = test::icosphere(3);
  std::vector<Vec3> centres;
  for (const auto& t : sphere.triangles)
    centres.push_back((sphere.vertices[t[0]] + sphere.vertices[t[1]] + sphere.vertices[t[2]]) / 3.0);
  Polyline loop;
  for (int k = 0; k <= 12; ++k) {
    const double a = 2 * std::numbers::pi * (k % 12) / 12;
    const Vec3 target = normalized(Vec3{std::cos(a), std::sin(a), 0.3 * std::sin(a)});
    std::size_t best = 0;
    for (std::size_t t = 1; t < centres.size(); ++t)
      if (distance(centres[t], target) < distance(centres[best], target)) best = t;
    loop.push_back(centres[best]);
  }
  const FeatureSet fs = detect_features(sphere, {.polylines = {loop}});
  expect_consistent(fs);
  expect_same_surface(sphere, fs);
  const auto users = user_curves(fs);
  ASSERT_EQ(users.size(), 1u);
  EXPECT_TRUE(users[0]->closed);
  EXPECT_GT(users[0]->vertices.size(), 40u);
  ASSERT_EQ(fs.patches.size(), 2u);
  for (const auto& p : fs.patches) {
    EXPECT_EQ(p.euler_characteristic, 1);
    EXPECT_EQ(p.border_loops, 1u);
    EXPECT_NEAR(p.area, 2 * std::numbers::pi, 1.0);
  }
  // Each trace is no longer than a little more than its segment.
  double traced = 0.0, chords = 0.0;
  const auto& c = users[0]->vertices;
  for (std::size_t k = 0; k + 1 < c.size(); ++k)
    traced += distance(fs.mesh.vertices[c[k]], fs.mesh.vertices[c[k + 1]]);
  for (std::size_t k = 0; k + 1 < loop.size(); ++k) chords += distance(loop[k], loop[k + 1]);
  EXPECT_GT(traced, chords);
  EXPECT_LT(traced, 1.1 * chords);
}

TEST(FeaturesPolylines, ATraceThatCannotReachItsEndIsRefusedNamingTheSegment) {
  // From the top face to the bottom one: the segment runs along the normal.
  const std::string through = refusal([&] {
    detect_features(kUnitBox, {.polylines = {{{0.5, 0.5, 1}, {0.3, 0.3, 1}, {0.3, 0.3, 0}}}});
  });
  EXPECT_NE(through.find("polyline 0, segment 1 from point 1 (0.29999999999999999, "
                         "0.29999999999999999, 1) to point 2"),
            std::string::npos)
      << through;
  EXPECT_NE(through.find("normal"), std::string::npos) << through;
  // From one box to another: the section of the first comes back round to its start.
  const TriangleMesh two = test::concatenate(kUnitBox, test::box({3, 0, 0}, {4, 1, 1}));
  const std::string apart =
      refusal([&] { detect_features(two, {.polylines = {{{0.5, 0.5, 1}, {3.5, 0.5, 1}}}}); });
  EXPECT_NE(apart.find("polyline 0, segment 0"), std::string::npos) << apart;
  EXPECT_NE(apart.find("came back on itself"), std::string::npos) << apart;
  // Two boxes 0.2 apart: the walk round the first is over 4 times the segment before it
  // comes back.
  const TriangleMesh near = test::concatenate(kUnitBox, test::box({1.2, 0, 0}, {2.2, 1, 1}));
  const std::string gap =
      refusal([&] { detect_features(near, {.polylines = {{{0.9, 0.5, 1}, {1.3, 0.5, 1}}}}); });
  EXPECT_NE(gap.find("ran 4 times the segment's length"), std::string::npos) << gap;
  // Across the notch of a flat L, [0, 2]² less [1, 2]²: the trace meets its border.
  TriangleMesh l_shape;
  for (int y = 0; y <= 2; ++y)
    for (int x = 0; x <= 2; ++x) l_shape.vertices.push_back({double(x), double(y), 0});
  for (const auto& [x, y] : {std::pair{0, 0}, {1, 0}, {0, 1}}) {
    const auto v = static_cast<std::uint32_t>(3 * y + x);
    l_shape.triangles.push_back({v, v + 1, v + 4});
    l_shape.triangles.push_back({v, v + 4, v + 3});
  }
  const std::string border = refusal(
      [&] { detect_features(l_shape, {.polylines = {{{1.8, 0.5, 0}, {0.5, 1.5, 0}}}}); });
  EXPECT_NE(border.find("reached a border"), std::string::npos) << border;
  EXPECT_NE(border.find("(at (1.149999"), std::string::npos) << border;  // at y = 1
  // Across a cylinder, between opposite vertices of its middle ring: their normals cancel.
  const TriangleMesh open = cylinder(16, 2, 1.0, false);
  const std::string across = refusal([&] {
    detect_features(open, {.polylines = {{open.vertices[16], open.vertices[16 + 8]}}});
  });
  EXPECT_NE(across.find("cancel"), std::string::npos) << across;
}

// Random segments a few triangles long, each alone, on shared meshes. Every one traces on
// the smooth meshes; a few are refused next to femur's and hand's creases and folds (the
// chord cuts over a convex corner, its halves' too: 1 of 200 each with this seed); on the
// CAD parts the other refusals are segments between faces whose normals are more than 170°
// apart (through a plate, from one side to the other).
TEST(FeaturesPolylines, RandomShortSegmentsOnSharedMeshesTraceOrAreRefusedForCause) {
  const std::map<std::string, std::size_t> least_traced = {
      {"sphere966.off", 200}, {"elephant.off", 200}, {"knot1.off", 200}, {"femur.off", 196},
      {"hand.off", 196},      {"joint.off", 150},    {"pinion.off", 150}};
  for (const auto& [name, least] : least_traced) {
    SCOPED_TRACE(name);
    const TriangleMesh m = test::load_shared_mesh(name);
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> at;
    for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) at[std::minmax(m.triangles[t][k], m.triangles[t][(k + 1) % 3])].push_back(t);
    const auto normal = [&](std::uint32_t t) {
      const auto& tri = m.triangles[t];
      return normalized(cross(m.vertices[tri[1]] - m.vertices[tri[0]], m.vertices[tri[2]] - m.vertices[tri[0]]));
    };
    std::uint64_t state = 20261224;
    const auto random = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(state >> 11) / static_cast<double>(1ull << 53);
    };
    const auto point_in = [&](std::uint32_t t) {
      double u = random(), v = random();
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const auto& tri = m.triangles[t];
      return m.vertices[tri[0]] + u * (m.vertices[tri[1]] - m.vertices[tri[0]]) +
             v * (m.vertices[tri[2]] - m.vertices[tri[0]]);
    };
    std::size_t traced = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const auto t0 = static_cast<std::uint32_t>(random() * static_cast<double>(m.triangles.size()));
      std::uint32_t t = t0;
      const Vec3 p = point_in(t);
      for (int steps = 1 + static_cast<int>(random() * 12); steps > 0; --steps) {
        const int k = static_cast<int>(random() * 3);
        for (const std::uint32_t u : at[std::minmax(m.triangles[t][k], m.triangles[t][(k + 1) % 3])])
          if (u != t) t = u;
      }
      const Vec3 q = point_in(t);
      FeatureSet fs;
      try {
        fs = detect_features(m, {.polylines = {{p, q}}});
      } catch (const InvalidInputError& e) {
        const std::string what = e.what();
        const double apart =
            std::acos(std::clamp(dot(normal(t0), normal(t)), -1.0, 1.0)) * 180 / std::numbers::pi;
        EXPECT_TRUE(apart > 170.0 || what.find("halved 4 times") != std::string::npos) << what;
        continue;
      }
      ++traced;
      // The user's edges are one simple path from p to q, and the mesh is still closed.
      std::map<std::uint32_t, int> degree;
      for (const FeatureCurve* c : user_curves(fs))
        for (std::size_t k = 0; k + 1 < c->vertices.size(); ++k) {
          ++degree[c->vertices[k]];
          ++degree[c->vertices[k + 1]];
        }
      std::vector<Vec3> ends;
      for (const auto& [v, n] : degree) {
        EXPECT_TRUE(n == 1 || n == 2);
        if (n == 1) ends.push_back(fs.mesh.vertices[v]);
      }
      ASSERT_EQ(ends.size(), 2u);
      EXPECT_LE(std::min(distance(ends[0], p), distance(ends[1], p)), 1e-12);
      EXPECT_LE(std::min(distance(ends[0], q), distance(ends[1], q)), 1e-12);
      const MeshTopology topology = analyze_topology(fs.mesh);
      EXPECT_TRUE(topology.closed() && topology.manifold());
    }
    EXPECT_GE(traced, least);
    std::printf("%-14s %zu of 200 traced\n", name.c_str(), traced);
  }
}

}  // namespace
}  // namespace rdmesh
