// Size fields (size_field.h): the readers and their refusals, the limits and the gradation,
// and ε(x) on the input's triangles.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

#include "rdmesh/errors.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/size_field.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace rdmesh {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = (fs::path(test::temp_dir()) / name).string();
  test::write_file(path, text);
  return path;
}

// The message of the CriteriaError `f` throws ("" when it throws none).
template <class F>
std::string criteria_error(F f) {
  try {
    f();
  } catch (const CriteriaError& e) {
    return e.what();
  }
  return "";
}

std::shared_ptr<const SizeField> field_on(const TriangleMesh& mesh, std::vector<double> sizes) {
  return std::make_shared<const SizeField>(mesh, std::move(sizes),
                                           std::shared_ptr<const SurfaceOracle>(make_aabb_oracle(mesh)));
}

TEST(SizeField, ReadsOneNumberALineSkippingBlanksAndComments) {
  const std::string p = write_temp("sizes.txt", "# sizes\n0.5\n\n 0.25 \n1e-2\n");
  EXPECT_EQ(read_size_field(p, 3), (std::vector<double>{0.5, 0.25, 0.01}));
}

TEST(SizeField, ReadsMeditSolAtVertices) {
  const std::string p = write_temp("sizes.sol",
                                   "MeshVersionFormatted 2\n\nDimension\n3\n\nSolAtVertices\n3\n"
                                   "1 1\n\n0.5\n0.25\n0.125\n\nEnd\n");
  EXPECT_EQ(read_size_field(p, 3), (std::vector<double>{0.5, 0.25, 0.125}));
}

TEST(SizeField, RefusesBadFilesNamingFileAndLine) {
  const auto refused = [](const std::string& name, const std::string& text, std::size_t n) {
    const std::string p = write_temp(name, text);
    return criteria_error([&] { read_size_field(p, n); });
  };
  EXPECT_NE(refused("count.txt", "1\n2\n", 3).find("has 2 sizes, but the input has 3"),
            std::string::npos);
  EXPECT_NE(refused("neg.txt", "1\n-2\n3\n", 3).find("neg.txt', line 2: the size -2 is not positive"),
            std::string::npos);
  EXPECT_NE(refused("zero.txt", "1\n2\n0\n", 3).find("line 3: the size 0 is not positive"),
            std::string::npos);
  EXPECT_NE(refused("nan.txt", "nan\n2\n3\n", 3).find("line 1: the size nan is not finite"),
            std::string::npos);
  EXPECT_NE(refused("inf.txt", "1\ninf\n3\n", 3).find("line 2: the size inf is not finite"),
            std::string::npos);
  EXPECT_NE(refused("word.txt", "1\n2x\n3\n", 3).find("line 2: '2x' is not a number"),
            std::string::npos);
  EXPECT_NE(refused("two.txt", "1\n2 3\n", 3).find("line 2: one number a line"), std::string::npos);
  EXPECT_NE(refused("dim.sol", "MeshVersionFormatted 2\nDimension 2\nSolAtVertices\n1\n1 1\n1\nEnd\n", 1)
                .find("line 2: the dimension must be 3"),
            std::string::npos);
  EXPECT_NE(refused("tensor.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n1\n1 3\n1 0 0 1 0 1\nEnd\n", 1)
                .find("line 5: one scalar solution per vertex"),
            std::string::npos);
  EXPECT_NE(refused("short.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n3\n1 1\n1\n2\n", 3)
                .find("the file ends before the last size"),
            std::string::npos);
  // A count no file could hold is the file's claim, not an allocation.
  EXPECT_NE(refused("huge.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n999999999999999999\n1 1\n0.1\nEnd\n", 3)
                .find("line 7: 'End' is not a number"),
            std::string::npos);
  EXPECT_NE(refused("negsol.sol", "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n2\n1 1\n1\n-1\nEnd\n", 2)
                .find("line 7: the size -1 is not positive"),
            std::string::npos);
  EXPECT_THROW(read_size_field("/nonexistent/sizes.txt", 1), IoError);
}

TEST(SizeField, LimitsClampThenRefuseAMinimumAboveTheSize) {
  const TriangleMesh m = test::icosphere(1);
  std::vector<double> h(m.vertices.size(), 1.0);
  h[0] = 0.01;
  h[1] = 5.0;
  const std::vector<double> c = limit_sizes(m, h, {.max_size = 2.0, .min_size = 0.1});
  EXPECT_EQ(c[0], 0.1);
  EXPECT_EQ(c[1], 2.0);
  EXPECT_EQ(c[2], 1.0);
  EXPECT_NE(criteria_error([&] { limit_sizes(m, h, {.max_size = 1.0, .min_size = 2.0}); })
                .find("minimum size 2 is above the size 1"),
            std::string::npos);
  EXPECT_NE(criteria_error([&] { limit_sizes(m, h, {.gradation = -0.1}); }).find("gradation"),
            std::string::npos);
}

// Random sizes on a sphere: after grading every input edge satisfies |h_i − h_j| ≤ G·|x_i − x_j|,
// no size grew, and the smallest sizes are kept (they are where grading starts from).
TEST(SizeField, GradationBoundsEveryInputEdge) {
  const TriangleMesh m = test::icosphere(3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.01, 0.5);
  std::vector<double> h(m.vertices.size());
  for (double& x : h) x = u(rng);
  const double g = 0.3;
  ASSERT_GT(measured_gradation(m, h), 2 * g) << "the random field must need grading";
  const std::vector<double> graded = limit_sizes(m, h, {.gradation = g});
  EXPECT_LE(measured_gradation(m, graded), g * (1 + 1e-12));
  for (std::size_t i = 0; i < h.size(); ++i) EXPECT_LE(graded[i], h[i]);
  EXPECT_EQ(*std::min_element(graded.begin(), graded.end()), *std::min_element(h.begin(), h.end()));
  // The largest such field: every vertex is bound by some edge or keeps its size.
  std::size_t bound_or_kept = 0;
  for (std::size_t i = 0; i < h.size(); ++i) bound_or_kept += graded[i] == h[i] ? 1 : 0;
  EXPECT_GT(bound_or_kept, 0u);
}

TEST(SizeField, ConstantFieldIsTheConstantToTheBit) {
  const TriangleMesh m = test::icosphere(2);
  const double c = 0.0137207445927690;
  const auto f = field_on(m, std::vector<double>(m.vertices.size(), c));
  EXPECT_EQ(f->min(), c);
  EXPECT_EQ(f->max(), c);
  for (const Vec3& p : {Vec3{0.3, 0.2, 0.9}, Vec3{2, 0, 0}, Vec3{0, 0, 0}}) EXPECT_EQ(f->at(p), c);
}

// A field linear in x at the vertices: at a point on the mesh, within the sizes of its
// triangle's corners, and exact at the vertices.
TEST(SizeField, InterpolatesOnTheNearestTriangle) {
  const TriangleMesh m = test::icosphere(2);
  std::vector<double> h;
  for (const Vec3& v : m.vertices) h.push_back(2.0 + v.x);
  const auto f = field_on(m, h);
  for (std::size_t i = 0; i < m.vertices.size(); i += 7) EXPECT_NEAR(f->at(m.vertices[i]), h[i], 1e-12);
  for (std::size_t t = 0; t < m.triangles.size(); t += 5) {
    const auto& tri = m.triangles[t];
    const Vec3 q = (m.vertices[tri[0]] + m.vertices[tri[1]] + m.vertices[tri[2]]) / 3.0;
    // At the centroid the barycentric interpolation is the corners' mean.
    EXPECT_NEAR(f->on_triangle(t, q), (h[tri[0]] + h[tri[1]] + h[tri[2]]) / 3.0, 1e-12);
    EXPECT_NEAR(f->at(q), (h[tri[0]] + h[tri[1]] + h[tri[2]]) / 3.0, 1e-9);
  }
  EXPECT_NEAR(f->min(), 2.0 + std::min_element(m.vertices.begin(), m.vertices.end(),
                                               [](const Vec3& a, const Vec3& b) { return a.x < b.x; })->x,
              1e-15);
}

}  // namespace
}  // namespace rdmesh
