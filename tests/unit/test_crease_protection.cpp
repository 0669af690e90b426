// Crease protection (src/crease_protection.h) and the chaining of crease segments into
// polylines (CreaseIndex::polylines in oracles/common).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "crease_protection.h"
#include "mesh_queries.h"

namespace rdmesh {
namespace {

double nearest_other(const std::vector<Vec3>& points, std::size_t k) {
  double best = INFINITY;
  for (std::size_t j = 0; j < points.size(); ++j)
    if (j != k) best = std::min(best, distance(points[k], points[j]));
  return best;
}

TEST(CreaseProtection, SamplesAnOpenPolylineWithItsEndsAtMostTheSpacingApart) {
  // An L of length 3: the sample has both ends and the corner region covered.
  CreaseProtection p({{Vec3{0, 0, 0}, Vec3{2, 0, 0}, Vec3{2, 1, 0}}}, 0.4, 0.7);
  const std::vector<Vec3> points = p.initial_points();
  ASSERT_EQ(points.size(), 9u);  // 3 / 0.4 → 8 intervals of 0.375
  EXPECT_EQ(points.front(), (Vec3{0, 0, 0}));
  EXPECT_EQ(points.back(), (Vec3{2, 1, 0}));
  EXPECT_EQ(p.size(), points.size());
  for (std::size_t k = 0; k < points.size(); ++k) EXPECT_LE(nearest_other(points, k), 0.4);
}

TEST(CreaseProtection, AClosedLoopShorterThanTheSpacingGetsThreeVertices) {
  const std::vector<Vec3> loop = {{0, 0, 0}, {0.01, 0, 0}, {0.01, 0.01, 0}, {0, 0, 0}};
  CreaseProtection p({loop}, 1.0, 0.7);
  EXPECT_EQ(p.initial_points().size(), 3u);
}

TEST(CreaseProtection, APointIsProtectedWithinTheRatioOfTheNearestCreaseVertex) {
  CreaseProtection p({{Vec3{0, 0, 0}, Vec3{1, 0, 0}}}, 0.5, 0.7);
  ASSERT_EQ(p.initial_points().size(), 3u);  // 0, 0.5, 1: balls of radius 0.35
  EXPECT_GE(p.protecting({0.5, 0.3, 0.0}), 0);
  EXPECT_EQ(p.protecting({0.5, 0.36, 0.0}), -1);
  // Midway between two vertices the balls overlap: the crease itself is covered.
  EXPECT_GE(p.protecting({0.25, 0.0, 0.0}), 0);
  EXPECT_EQ(p.protecting({0.25, 0.3, 0.0}), -1);
}

TEST(CreaseProtection, SplittingInsertsTheProjectionOrTheMidpointsAndShrinksTheBalls) {
  CreaseProtection p({{Vec3{0, 0, 0}, Vec3{1, 0, 0}}}, 0.5, 0.7);
  p.initial_points();
  // Its projection (0.3) lies well inside the interval (0, 0.5): it becomes the vertex.
  const Vec3 a{0.3, 0.1, 0.0};
  const std::int64_t k = p.protecting(a);
  ASSERT_GE(k, 0);
  std::vector<Vec3> added = p.split_around(a, k, 1e-6);
  ASSERT_EQ(added.size(), 1u);
  EXPECT_NEAR(added[0].x, 0.3, 1e-12);
  EXPECT_EQ(added[0].y, 0.0);
  // Next to a vertex (0.5) the intervals on both sides are halved instead.
  const Vec3 b{0.52, 0.05, 0.0};
  added = p.split_around(b, p.protecting(b), 1e-6);
  ASSERT_EQ(added.size(), 2u);
  EXPECT_NEAR(added[0].x, 0.4, 1e-12);
  EXPECT_NEAR(added[1].x, 0.75, 1e-12);
  // A point off the crease is unprotected after a few splits, however near it is.
  const Vec3 c{0.52, 0.01, 0.0};
  int splits = 0;
  while (p.protecting(c) >= 0 && splits < 64) {
    ASSERT_FALSE(p.split_around(c, p.protecting(c), 1e-9).empty());
    ++splits;
  }
  EXPECT_EQ(p.protecting(c), -1);
  EXPECT_LT(splits, 16);
  // Down at the floor nothing is split.
  const Vec3 d{0.52, 1e-7, 0.0};
  std::vector<Vec3> last;
  for (int n = 0; n < 64 && p.protecting(d) >= 0; ++n) {
    last = p.split_around(d, p.protecting(d), 1e-3);
    if (last.empty()) break;
  }
  EXPECT_TRUE(last.empty());
  EXPECT_GE(p.protecting(d), 0);
}

TEST(CreaseProtection, SplitsAroundTheStartOfAClosedLoop) {
  // A square loop of perimeter 4, sampled every 0.5: the vertex at the start has
  // neighbours on both sides, the last one before the loop closes among them.
  const std::vector<Vec3> square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}};
  CreaseProtection p({square}, 0.5, 0.7);
  ASSERT_EQ(p.initial_points().size(), 8u);
  const Vec3 near_start{0.02, -0.01, 0.0};
  const std::vector<Vec3> added = p.split_around(near_start, p.protecting(near_start), 1e-6);
  ASSERT_EQ(added.size(), 2u);
  EXPECT_NEAR(added[0].x, 0.0, 1e-12);  // (0, 0.25): before the start, across the loop's end
  EXPECT_NEAR(added[0].y, 0.25, 1e-12);
  EXPECT_NEAR(added[1].x, 0.25, 1e-12);
  EXPECT_NEAR(added[1].y, 0.0, 1e-12);
}

TEST(CreaseIndex, ChainsShuffledSegmentsIntoLoopsAndLines) {
  mesh_queries::CreaseIndex index;
  const Vec3 n1{0, 0, 1}, n2{0, 1, 0};
  // A square loop, its sides in no order and some turned, and a separate open line of two
  // segments whose shared end is computed twice (equal after rounding).
  index.add({1, 1, 0}, {1, 0, 0}, n1, n2);
  index.add({0, 0, 0}, {1, 0, 0}, n1, n2);
  index.add({5, 0, 0}, {6, 0, 0}, n1, n2);
  index.add({0, 1, 0}, {0, 0, 0}, n1, n2);
  index.add({6 + 1e-13, 0, 0}, {7, 0.5, 0}, n1, n2);
  index.add({1, 1, 0}, {0, 1, 0}, n1, n2);
  index.build({0, 0, 0}, 0.1);
  std::vector<std::vector<Vec3>> lines = index.polylines();
  ASSERT_EQ(lines.size(), 2u);
  std::sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
  ASSERT_EQ(lines[0].size(), 3u);  // the open line, from one end to the other
  EXPECT_EQ(lines[0][1], (Vec3{6, 0, 0}));
  EXPECT_NE(lines[0].front(), lines[0].back());
  ASSERT_EQ(lines[1].size(), 5u);  // the loop, closed
  EXPECT_EQ(lines[1].front(), lines[1].back());
  for (std::size_t k = 1; k < lines[1].size(); ++k)
    EXPECT_DOUBLE_EQ(distance(lines[1][k - 1], lines[1][k]), 1.0);
  // Every segment here is a 90-degree wedge: none is narrower than 90.
  EXPECT_TRUE(index.polylines(90.0).empty());
}

TEST(CreaseIndex, KeepsTheChainsWithANarrowSegmentWhole) {
  mesh_queries::CreaseIndex index;
  const Vec3 up{0, 0, 1}, side{0, 1, 0};
  const Vec3 almost_down = normalized(Vec3{0, 0.2, -1});  // an 11-degree wedge with `up`
  index.add({0, 0, 0}, {1, 0, 0}, up, side);  // a line of three, one of them narrow
  index.add({1, 0, 0}, {2, 0, 0}, up, almost_down);
  index.add({2, 0, 0}, {3, 0, 0}, up, side);
  index.add({5, 0, 0}, {6, 0, 0}, up, side);  // a separate wide one
  index.build({0, 0, 0}, 0.1);
  const std::vector<std::vector<Vec3>> lines = index.polylines(90.0);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].size(), 4u);
  EXPECT_EQ(index.polylines().size(), 2u);
}

}  // namespace
}  // namespace rdmesh
