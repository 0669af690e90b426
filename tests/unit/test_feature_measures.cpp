// The distance from an input's creases (or any polylines) to an output's edges
// (rdmesh/feature_measures.h), and the count of facets below an angle (certify.h): shapes
// whose answer is known, and a brute-force count on random meshes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "rdmesh/certify.h"
#include "rdmesh/errors.h"
#include "rdmesh/feature_measures.h"
#include "test_support.h"

namespace rdmesh {
namespace {

// Builds a mesh from triangles given by their corners, points equal to the last bit shared.
class MeshBuilder {
 public:
  std::uint32_t vertex(const Vec3& p) {
    const auto [it, fresh] = ids_.try_emplace({p.x, p.y, p.z}, static_cast<std::uint32_t>(mesh_.vertices.size()));
    if (fresh) mesh_.vertices.push_back(p);
    return it->second;
  }
  void triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
    mesh_.triangles.push_back({vertex(a), vertex(b), vertex(c)});
  }
  const TriangleMesh& mesh() const { return mesh_; }

 private:
  TriangleMesh mesh_;
  std::map<std::array<double, 3>, std::uint32_t> ids_;
};

// The point whose coordinate along axis k is `along` and along the two other axes (in
// order k+1, k+2) `a` and `b`.
Vec3 on_axes(int k, double along, double a, double b) {
  Vec3 p;
  p[k] = along;
  p[(k + 1) % 3] = a;
  p[(k + 2) % 3] = b;
  return p;
}

// The unit cube, each face an n × n grid of squares cut in two: its 12 edges are creases
// made of n input edges each, every other edge is flat.
TriangleMesh refined_cube(int n) {
  MeshBuilder m;
  for (int k = 0; k < 3; ++k)
    for (const double side : {0.0, 1.0})
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const double u0 = double(i) / n, u1 = double(i + 1) / n;
          const double v0 = double(j) / n, v1 = double(j + 1) / n;
          m.triangle(on_axes(k, side, u0, v0), on_axes(k, side, u1, v0), on_axes(k, side, u1, v1));
          m.triangle(on_axes(k, side, u0, v0), on_axes(k, side, u1, v1), on_axes(k, side, u0, v1));
        }
  return m.mesh();
}

// The unit cube with every edge cut off by a chamfer of depth c (the cube cut by the 12
// planes x + y = c, …): 6 squares of side 1 − 2c and 12 hexagons, each edge's hexagon
// with corners A (where the three hexagons of a cube corner meet, c/2 from each face), B, C
// on one face, D (A's twin at the other end), E, F on the other face. Each hexagon is a fan
// from A, so its diagonal AD runs along its middle, c/√2 from the cube's edge.
TriangleMesh chamfered_cube(double c) {
  MeshBuilder m;
  const auto f = [&](int s) { return s ? 1.0 - c / 2 : c / 2; };  // corner vertices
  const auto g = [&](int s) { return s ? 1.0 - c : c; };          // the squares' corners
  for (int k = 0; k < 3; ++k)
    for (int s = 0; s < 2; ++s) {  // the face across axis k at side s: a square
      const Vec3 p0 = on_axes(k, s, g(0), g(0)), p1 = on_axes(k, s, g(1), g(0));
      const Vec3 p2 = on_axes(k, s, g(1), g(1)), p3 = on_axes(k, s, g(0), g(1));
      m.triangle(p0, p1, p2);
      m.triangle(p0, p2, p3);
    }
  for (int k = 0; k < 3; ++k)  // the edges along axis k, at sides (si, sj) of the others
    for (int si = 0; si < 2; ++si)
      for (int sj = 0; sj < 2; ++sj) {
        const Vec3 a = on_axes(k, f(0), f(si), f(sj));
        const Vec3 b = on_axes(k, g(0), g(si), sj);
        const Vec3 cc = on_axes(k, g(1), g(si), sj);
        const Vec3 d = on_axes(k, f(1), f(si), f(sj));
        const Vec3 e = on_axes(k, g(1), si, g(sj));
        const Vec3 ff = on_axes(k, g(0), si, g(sj));
        m.triangle(a, b, cc);
        m.triangle(a, cc, d);
        m.triangle(a, d, e);
        m.triangle(a, e, ff);
      }
  return m.mesh();
}

// --- brute force --------------------------------------------------------------------------

struct Brute {
  double mean = 0.0, max = 0.0;
  std::size_t samples = 0, segments = 0;
};

double brute_nearest(const Vec3& p, const TriangleMesh& out) {
  double best = INFINITY;
  for (const auto& t : out.triangles)
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = out.vertices[t[k]];
      const Vec3& b = out.vertices[t[(k + 1) % 3]];
      best = std::min(best, distance(p, closest_point_on_segment(p, a, b)));
    }
  return best;
}

// Creases found by pairing triangles at each edge in a map, samples listed one by one, and
// each measured against every output edge.
Brute brute_crease_distance(const TriangleMesh& in, double angle_deg, const TriangleMesh& out,
                            double spacing) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::size_t, bool>>> at;
  for (std::size_t t = 0; t < in.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = in.triangles[t][k], b = in.triangles[t][(k + 1) % 3];
      at[{std::min(a, b), std::max(a, b)}].push_back({t, a < b});
    }
  const auto unit_normal = [&](std::size_t t) {
    const auto& tri = in.triangles[t];
    return normalized(cross(in.vertices[tri[1]] - in.vertices[tri[0]],
                            in.vertices[tri[2]] - in.vertices[tri[0]]));
  };
  std::vector<Vec3> samples;
  std::set<std::uint32_t> ends;
  Brute r;
  for (const auto& [edge, uses] : at) {
    if (uses.size() != 2) continue;
    Vec3 n0 = unit_normal(uses[0].first), n1 = unit_normal(uses[1].first);
    if (uses[0].second == uses[1].second) n1 = -n1;
    if (std::acos(std::clamp(dot(n0, n1), -1.0, 1.0)) * 180.0 / M_PI <= angle_deg) continue;
    ++r.segments;
    const Vec3 &a = in.vertices[edge.first], &b = in.vertices[edge.second];
    const int pieces = std::max(1, int(std::ceil(distance(a, b) / spacing)));
    for (int k = 1; k < pieces; ++k) samples.push_back(a + (double(k) / pieces) * (b - a));
    ends.insert(edge.first);
    ends.insert(edge.second);
  }
  for (std::uint32_t v : ends) samples.push_back(in.vertices[v]);
  for (const Vec3& p : samples) {
    const double d = brute_nearest(p, out);
    r.mean += d;
    r.max = std::max(r.max, d);
  }
  r.samples = samples.size();
  if (r.samples) r.mean /= double(r.samples);
  return r;
}

// A closed, crumpled sphere: an icosphere whose vertices are moved radially at random, so
// that many of its edges turn sharply; `turned` of its triangles reversed at random.
TriangleMesh crumpled_sphere(int levels, unsigned seed, double amplitude, int turned = 0) {
  TriangleMesh m = test::icosphere(levels);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(1.0 - amplitude, 1.0 + amplitude);
  for (Vec3& v : m.vertices) v = u(rng) * v;
  std::uniform_int_distribution<std::size_t> pick(0, m.triangles.size() - 1);
  for (int k = 0; k < turned; ++k) {
    auto& t = m.triangles[pick(rng)];
    std::swap(t[1], t[2]);
  }
  return m;
}

// --- tests --------------------------------------------------------------------------------

TEST(CreaseDistance, CubeAgainstItselfIsZeroOnItsTwelveEdges) {
  const TriangleMesh cube = test::box({0, 0, 0}, {1, 1, 1});
  const CurveDistance d = crease_distance(cube, 60.0, cube, 0.1);
  EXPECT_EQ(d.segments, 12u);
  EXPECT_DOUBLE_EQ(d.length, 12.0);
  // 8 corners once each, and 9 samples inside each edge (10 pieces of 0.1).
  EXPECT_EQ(d.samples, 8u + 12u * 9u);
  EXPECT_EQ(d.max, 0.0);
  EXPECT_EQ(d.mean, 0.0);
  // The face diagonals turn by 0°, the edges by 90°: at 89° all 12, at 91° none.
  EXPECT_EQ(crease_distance(cube, 89.0, cube, 0.1).segments, 12u);
  EXPECT_EQ(crease_distance(cube, 91.0, cube, 0.1).segments, 0u);
  EXPECT_EQ(crease_distance(cube, 91.0, cube, 0.1).samples, 0u);
}

TEST(CreaseDistance, TurnedTrianglesMakeNoCrease) {
  // Normals made consistent across each edge first: the cube inside out, or with one face's
  // triangles reversed against their neighbours, has the same twelve creases and no other.
  const TriangleMesh cube = test::box({0, 0, 0}, {1, 1, 1});
  TriangleMesh one_turned = cube;
  std::swap(one_turned.triangles[0][1], one_turned.triangles[0][2]);
  for (const TriangleMesh& m : {test::flipped(cube), one_turned}) {
    const CurveDistance d = crease_distance(m, 60.0, cube, 0.1);
    EXPECT_EQ(d.segments, 12u);
    EXPECT_EQ(d.samples, 116u);
  }
}

TEST(CreaseDistance, ZeroAreaTrianglesMakeNoCrease) {
  // A flat square whose diagonal has a T-junction at its middle m, closed by the seam
  // triangle (a, b, m) as prepare_input keeps it; m 1e-14 off the plane, so that the seam's
  // own cross product, rounding, points along the plane, 90° from its neighbours. It has no
  // normal of its own (detect_features lends it its neighbour's): no crease.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1e-14}};
  m.triangles = {{0, 1, 2}, {0, 4, 3}, {4, 2, 3}, {0, 2, 4}};
  const CurveDistance d = crease_distance(m, 60.0, m, 0.1);
  EXPECT_EQ(d.segments, 0u);
  EXPECT_EQ(d.samples, 0u);
}

TEST(CreaseDistance, RefinedCopyIsAtZero) {
  const TriangleMesh cube = test::box({0, 0, 0}, {1, 1, 1});
  const TriangleMesh fine = refined_cube(5);
  // 0.0101: the grid's edges are 0.2 long to rounding, 20 pieces each.
  const CurveDistance d = crease_distance(fine, 60.0, cube, 0.0101);
  EXPECT_EQ(d.segments, 12u * 5u);  // the flat edges of the grid are no creases
  EXPECT_NEAR(d.length, 12.0, 1e-12);
  EXPECT_EQ(d.samples, 8u + 12u * 99u);
  EXPECT_LE(d.max, 1e-15);
  // And the other way round: the coarse cube's creases are chains of the fine one's edges.
  const CurveDistance back = crease_distance(cube, 60.0, fine, 0.0101);
  EXPECT_EQ(back.segments, 12u);
  EXPECT_LE(back.max, 1e-15);
}

TEST(CreaseDistance, ChamferedCubeIsAsFarAsItsChamfer) {
  // Along the middle of each edge the nearest output edge is the hexagon's middle diagonal,
  // at c/√2; within c/2 of a corner it is the hexagons' common corner A = (c/2, c/2, c/2),
  // at √((c/2 − x)² + c²/2) from the sample at x, so √3·c/2 at the cube's corner itself.
  const double c = 0.1, spacing = 0.01;
  const TriangleMesh cube = test::box({0, 0, 0}, {1, 1, 1});
  const TriangleMesh cut = chamfered_cube(c);
  ASSERT_EQ(cut.vertices.size(), 8u + 24u);
  ASSERT_EQ(cut.triangles.size(), 12u + 48u);
  const auto expected_at = [&](double x) {  // x: the sample's distance to the nearer end
    return x < c / 2 ? std::sqrt((c / 2 - x) * (c / 2 - x) + c * c / 2) : c / std::sqrt(2.0);
  };
  double sum = 8 * expected_at(0.0);
  for (int k = 1; k < 100; ++k) sum += 12 * expected_at(std::min(k, 100 - k) * spacing);
  const CurveDistance d = crease_distance(cube, 60.0, cut, spacing);
  ASSERT_EQ(d.samples, 8u + 12u * 99u);
  EXPECT_NEAR(d.mean, sum / double(d.samples), 1e-14);
  EXPECT_NEAR(d.max, std::sqrt(3.0) / 2 * c, 1e-15);
  // The farthest sample is a cube corner, its nearest point the chamfers' corner there.
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(d.max_at[k] == 0.0 || d.max_at[k] == 1.0) << k;
    EXPECT_NEAR(d.max_nearest[k], d.max_at[k] == 0.0 ? c / 2 : 1 - c / 2, 1e-15) << k;
  }
  // The middle sample of an edge is exactly c/√2 away.
  const CurveDistance mid = curve_distance({{{0.5, 0, 0}}}, cut, spacing);
  EXPECT_NEAR(mid.max, c / std::sqrt(2.0), 1e-15);
}

TEST(CreaseDistance, EqualsBruteForceOnRandomMeshes) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    const TriangleMesh in = crumpled_sphere(2, seed, 0.15, 10);
    // The output: another crumpled sphere, a little larger, a tetrahedron away from it,
    // and a large triangle through it (edges 40 times as long as the sphere's: each passes
    // through many cells of the grid).
    TriangleMesh out = crumpled_sphere(3, 100 + seed, 0.05);
    for (Vec3& v : out.vertices) v = 1.1 * v;
    out = test::concatenate(out, test::tetrahedron({3, 0, 0}, 0.5));
    const auto base = static_cast<std::uint32_t>(out.vertices.size());
    out.vertices.push_back({-3.0, 0.1 * seed, -0.2});
    out.vertices.push_back({3.0, 0.1 * seed, 0.3});
    out.vertices.push_back({0.1, -0.2, 3.0});
    out.triangles.push_back({base, base + 1, base + 2});
    const double angle = 25.0, spacing = 0.013 * seed;
    const Brute b = brute_crease_distance(in, angle, out, spacing);
    ASSERT_GT(b.segments, 20u);
    const CurveDistance d = crease_distance(in, angle, out, spacing);
    EXPECT_EQ(d.segments, b.segments);
    EXPECT_EQ(d.samples, b.samples);
    EXPECT_NEAR(d.mean, b.mean, 1e-12 * b.mean);
    EXPECT_NEAR(d.max, b.max, 1e-12 * b.max);
    EXPECT_NEAR(distance(d.max_at, d.max_nearest), d.max, 1e-12);
  }
}

TEST(CreaseDistance, DoesNotDependOnThreads) {
  const TriangleMesh in = crumpled_sphere(3, 7, 0.2);
  const TriangleMesh out = crumpled_sphere(3, 8, 0.05);
  const CurveDistance one = crease_distance(in, 30.0, out, 0.002, 1);
  const CurveDistance two = crease_distance(in, 30.0, out, 0.002, 2);
  ASSERT_GT(one.samples, 4096u * 3);  // several blocks
  EXPECT_EQ(one.mean, two.mean);
  EXPECT_EQ(one.max, two.max);
  EXPECT_EQ(one.max_at, two.max_at);
}

TEST(CurveDistance, PolylinesEqualBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const TriangleMesh out = crumpled_sphere(2, 9, 0.1);
  std::vector<Polyline> curves;
  std::vector<Vec3> samples;
  const double spacing = 0.05;
  for (int c = 0; c < 8; ++c) {
    Polyline line;
    for (int k = 0; k < 4; ++k) line.push_back({u(rng), u(rng), u(rng)});
    if (c % 2) line.push_back(line.front());  // closed: its first point once
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
      const Vec3 &a = line[k], &b = line[k + 1];
      const int pieces = std::max(1, int(std::ceil(distance(a, b) / spacing)));
      for (int i = 1; i < pieces; ++i) samples.push_back(a + (double(i) / pieces) * (b - a));
    }
    for (std::size_t k = 0; k < 4; ++k) samples.push_back(line[k]);
    curves.push_back(line);
  }
  double sum = 0.0, max = 0.0;
  for (const Vec3& p : samples) {
    const double d = brute_nearest(p, out);
    sum += d;
    max = std::max(max, d);
  }
  const CurveDistance d = curve_distance(curves, out, spacing);
  EXPECT_EQ(d.samples, samples.size());
  EXPECT_EQ(d.segments, 4u * 3u + 4u * 4u);
  EXPECT_NEAR(d.mean, sum / double(samples.size()), 1e-12);
  EXPECT_NEAR(d.max, max, 1e-12);
}

TEST(CurveDistance, BorderCurvesCountTheirSharedEndsOnce) {
  // An open box (its top's two triangles removed): a border of 4 edges around the top, cut
  // into 4 curves at the corners where the box's vertical creases meet it.
  TriangleMesh open = test::box({0, 0, 0}, {1, 1, 1});
  open.triangles.erase(open.triangles.begin() + 2, open.triangles.begin() + 4);
  const FeatureSet features = detect_features(open, {});
  const std::vector<Polyline> border = curve_polylines(features, FeatureCurve::Kind::Border);
  double border_length = 0.0;
  for (const Polyline& p : border)
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      EXPECT_EQ(p[k].z, 1.0);
      border_length += distance(p[k], p[k + 1]);
    }
  EXPECT_DOUBLE_EQ(border_length, 4.0);
  const CurveDistance d = curve_distance(border, open, 0.25);
  EXPECT_EQ(d.segments, 4u);
  EXPECT_EQ(d.samples, 4u + 4u * 3u);
  EXPECT_EQ(d.max, 0.0);
  // The other eight edges are creases; all twelve are curves.
  EXPECT_EQ(curve_distance(curve_polylines(features, FeatureCurve::Kind::Sharp), open, 0.25).segments, 8u);
  EXPECT_EQ(crease_distance(open, 60.0, open, 0.25).segments, 8u);
  EXPECT_EQ(curve_distance(curve_polylines(features), open, 0.25).segments, 12u);
  // Against the box's bottom alone, the top's border is 1 away everywhere.
  TriangleMesh bottom;
  bottom.vertices = open.vertices;
  bottom.triangles = {open.triangles[0], open.triangles[1]};
  const CurveDistance far = curve_distance(border, bottom, 0.25);
  EXPECT_DOUBLE_EQ(far.mean, 1.0);
  EXPECT_DOUBLE_EQ(far.max, 1.0);
}

TEST(CreaseDistance, SharedCadMeshesHaveTheCreasesTheirReadmeCounts) {
  // meshes/README.md: edges that turn by more than 60°.
  const std::vector<std::pair<const char*, std::size_t>> counts = {
      {"joint.off", 225}, {"part.off", 160}, {"dragknob.off", 97}, {"spool.off", 369}, {"u.off", 90}};
  for (const auto& [name, sharp] : counts) {
    SCOPED_TRACE(name);
    const TriangleMesh m = test::load_shared_mesh(name);
    const double spacing = bounding_box(m).diagonal() / 5000;
    const CurveDistance d = crease_distance(m, 60.0, m, spacing);
    EXPECT_EQ(d.segments, sharp);
    EXPECT_LE(d.max, 1e-12 * spacing);  // rounding of the samples along the edges
  }
}

TEST(CreaseDistance, NoOutputTriangleIsInfinitelyFar) {
  const TriangleMesh cube = test::box({0, 0, 0}, {1, 1, 1});
  const CurveDistance d = crease_distance(cube, 60.0, TriangleMesh{}, 0.5);
  EXPECT_EQ(d.samples, 8u + 12u);
  EXPECT_TRUE(std::isinf(d.max));
  EXPECT_TRUE(std::isinf(d.mean));
  // No crease: nothing to measure, whatever the output.
  EXPECT_EQ(crease_distance(TriangleMesh{}, 60.0, cube, 0.5).samples, 0u);
}

TEST(CreaseDistance, RefusesBadArguments) {
  const TriangleMesh cube = test::box({0, 0, 0}, {1, 1, 1});
  EXPECT_THROW(crease_distance(cube, 0.0, cube, 0.1), InvalidInputError);
  EXPECT_THROW(crease_distance(cube, 180.0, cube, 0.1), InvalidInputError);
  EXPECT_THROW(crease_distance(cube, 60.0, cube, 0.0), InvalidInputError);
  EXPECT_THROW(crease_distance(cube, 60.0, cube, NAN), InvalidInputError);
  EXPECT_THROW(crease_distance(cube, 60.0, cube, 1e-9), InvalidInputError);  // 1.2e10 samples
  TriangleMesh broken = cube;
  broken.triangles[3][1] = 99;
  EXPECT_THROW(crease_distance(broken, 60.0, cube, 0.1), InvalidInputError);
  EXPECT_THROW(crease_distance(cube, 60.0, broken, 0.1), InvalidInputError);
  EXPECT_THROW(curve_distance({{{0, 0, 0}, {INFINITY, 0, 0}}}, cube, 0.1), InvalidInputError);
}

TEST(FacetsBelowAngle, CountsTrianglesWithASmallerAngle) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0},  // equilateral
                {0, 0, 1}, {1, 0, 1}, {0, 0.5, 1},                    // 26.6° at (1, 0, 1)
                {0, 0, 2}, {1, 0, 2}, {2, 0, 2}};                     // degenerate: 0°
  m.triangles = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
  EXPECT_EQ(facets_below_angle(m, 30.0), 2u);
  EXPECT_EQ(facets_below_angle(m, 26.0), 1u);
  EXPECT_EQ(facets_below_angle(m, 59.0), 2u);
  EXPECT_EQ(facets_below_angle(m, 61.0), 3u);
  EXPECT_EQ(facets_below_angle(m, 0.0), 0u);
}

}  // namespace
}  // namespace rdmesh
