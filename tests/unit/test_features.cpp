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

#include "rdmesh/errors.h"
#include "rdmesh/features.h"
#include "rdmesh/io.h"
#include "test_support.h"

namespace rdmesh {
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

// Turned by `angle` radians about the unit axis (Rodrigues), then moved by `shift`.
TriangleMesh rotated(TriangleMesh m, Vec3 axis, double angle, Vec3 shift = {}) {
  axis = normalized(axis);
  const double c = std::cos(angle), s = std::sin(angle);
  for (Vec3& v : m.vertices)
    v = c * v + s * cross(axis, v) + (1 - c) * dot(axis, v) * axis + shift;
  return m;
}

// A cylinder of radius 1 around z from z = 0 to `height`: `around` facets round, `rows` rows
// up, with a fan cap at each end when `caps`; outward oriented.
TriangleMesh cylinder(int around, int rows, double height, bool caps) {
  TriangleMesh m;
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * std::numbers::pi * i / around;
      m.vertices.push_back({std::cos(a), std::sin(a), height * j / rows});
    }
  const auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * around + (i % around)); };
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < around; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  if (caps) {
    const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back({0, 0, 0});
    const auto top = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back({0, 0, height});
    for (int i = 0; i < around; ++i) {
      m.triangles.push_back({bottom, id(i + 1, 0), id(i, 0)});
      m.triangles.push_back({top, id(i, rows), id(i + 1, rows)});
    }
  }
  return m;
}

// The upper half of the unit sphere: a pole and `rings` rings of `around` vertices down to
// the equator; outward oriented, open along the equator.
TriangleMesh half_sphere(int around, int rings) {
  TriangleMesh m;
  m.vertices.push_back({0, 0, 1});
  for (int j = 1; j <= rings; ++j) {
    const double polar = 0.5 * std::numbers::pi * j / rings;
    for (int i = 0; i < around; ++i) {
      const double a = 2 * std::numbers::pi * i / around;
      m.vertices.push_back({std::sin(polar) * std::cos(a), std::sin(polar) * std::sin(a), std::cos(polar)});
    }
  }
  const auto id = [&](int i, int j) { return static_cast<std::uint32_t>(1 + (j - 1) * around + (i % around)); };
  for (int i = 0; i < around; ++i) m.triangles.push_back({0, id(i, 1), id(i + 1, 1)});
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < around; ++i) {
      m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return m;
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
}

}  // namespace
}  // namespace rdmesh
