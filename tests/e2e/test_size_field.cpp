// `--size-field`, `--min-size` and `--gradation` from the command line: a constant field is
// `--size` to the byte, a graded field saves vertices and is certified by `verify` with the
// field, and a bad field is refused with exit 4 before any work.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "rdmesh/io.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace rdmesh {
namespace {

using test::quote;
using test::run_cli;

constexpr int kExitInvalidCriteria = 4;

struct Input {
  std::string path;
  PolygonSoup soup;
  Box3 box;
};

Input shared(const std::string& name) {
  Input in;
  in.path = test::mesh_path(name);
  in.soup = read_polygon_soup(in.path);
  for (const Vec3& p : in.soup.points) in.box.extend(p);
  return in;
}

// One size a line, `h(p)` at each input vertex, at 17 digits.
std::string field_file(const Input& in, const std::string& dir, const std::string& name,
                       const std::function<double(const Vec3&)>& h) {
  std::ostringstream s;
  s.precision(17);
  for (const Vec3& p : in.soup.points) s << h(p) << "\n";
  const std::string path = (fs::path(dir) / name).string();
  test::write_file(path, s.str());
  return path;
}

nlohmann::json report_of(const std::string& path) {
  return nlohmann::json::parse(test::read_file(path));
}

TEST(SizeFieldCli, ConstantFieldGivesTheBytesOfSize) {
  const Input in = shared("elephant.off");
  const std::string dir = test::temp_dir();
  const double size = 0.01 * in.box.diagonal();
  const std::string field = field_file(in, dir, "constant.txt", [&](const Vec3&) { return size; });
  std::ostringstream size_text;
  size_text.precision(17);
  size_text << size;
  const std::string a = dir + "/size.off", b = dir + "/field.off";
  ASSERT_EQ(run_cli("mesh " + quote(in.path) + " -q -o " + quote(a) + " --size " + size_text.str())
                .exit_code,
            0);
  const auto r = run_cli("mesh " + quote(in.path) + " -q -o " + quote(b) + " --size-field " +
                         quote(field) + " --report " + quote(dir + "/r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::read_file(a), test::read_file(b));
  const auto j = report_of(dir + "/r.json");
  EXPECT_EQ(j["criteria"]["size_field"]["min"].get<double>(), size);
  EXPECT_EQ(j["criteria"]["size_field"]["max"].get<double>(), size);
}

// Sizes linear in x from 0.5% to 2.5% of the diagonal on the elephant (its features on, the
// default): converged, certified by `mesh --verify` and by `verify --size-field` afresh,
// every ball within the field at its centre, and fewer vertices than a uniform 0.5%. A
// uniform 1% mesh fails the field's check (the check can fail).
TEST(SizeFieldCli, LinearFieldIsCertifiedAndSavesVertices) {
  const Input in = shared("elephant.off");
  const std::string dir = test::temp_dir();
  const double d = in.box.diagonal(), x0 = in.box.min.x, dx = in.box.max.x - in.box.min.x;
  const std::string field = field_file(in, dir, "linear.txt", [&](const Vec3& p) {
    return d * (0.005 + 0.02 * (p.x - x0) / dx);
  });
  const std::string graded = dir + "/graded.off", uniform = dir + "/uniform.off";
  const auto r = run_cli("mesh " + quote(in.path) + " -q --verify -o " + quote(graded) +
                         " --size-field " + quote(field) + " --report " + quote(dir + "/g.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto g = report_of(dir + "/g.json");
  EXPECT_EQ(g["status"], "converged");
  EXPECT_TRUE(g["verify"]["passed"].get<bool>());
  EXPECT_LE(g["quality"]["max_ball_radius_over_local_size"].get<double>(), 1.0 + 1e-9);
  EXPECT_TRUE(g["guarantees"]["facet_size"]["holds"].get<bool>());
  const auto& hist = g["quality"]["ball_radius_over_local_size_histogram"];
  ASSERT_EQ(hist.size(), 11u);
  EXPECT_EQ(hist[10].get<std::size_t>(), 0u);
  EXPECT_NEAR(g["criteria"]["size_field"]["min"].get<double>(), 0.005 * d, 1e-3 * d);
  EXPECT_NEAR(g["criteria"]["size_field"]["max"].get<double>(), 0.025 * d, 1e-3 * d);

  const auto v = run_cli("verify " + quote(in.path) + " " + quote(graded) + " --features 60 "
                         "--size-field " + quote(field));
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("over the size field at its centre"), std::string::npos) << v.output;

  ASSERT_EQ(run_cli("mesh " + quote(in.path) + " -q -o " + quote(uniform) +
                    " --size 0.005 --relative --report " + quote(dir + "/u.json"))
                .exit_code,
            0);
  const auto u = report_of(dir + "/u.json");
  const auto graded_vertices = g["output"]["vertices"].get<std::size_t>();
  const auto uniform_vertices = u["output"]["vertices"].get<std::size_t>();
  EXPECT_LT(graded_vertices, uniform_vertices / 2) << graded_vertices << " vs " << uniform_vertices;

  const std::string coarse = dir + "/coarse.off";
  ASSERT_EQ(run_cli("mesh " + quote(in.path) + " -q -o " + quote(coarse) + " --size 0.01 --relative")
                .exit_code,
            0);
  const auto bad = run_cli("verify " + quote(in.path) + " " + quote(coarse) + " --features 60 "
                           "--no-hausdorff --size-field " + quote(field));
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("FAIL ball_radius"), std::string::npos) << bad.output;
}

// With --gradation the field meshed is the graded one: the report measures its gradation
// within the bound, and `verify` with the same gradation passes.
TEST(SizeFieldCli, GradationIsMeasuredAndCertified) {
  const Input in = shared("sphere966.off");
  const std::string dir = test::temp_dir();
  const double d = in.box.diagonal();
  // A step: 2% of the diagonal on one side of x = 0, 8% on the other.
  const std::string field = field_file(in, dir, "step.txt", [&](const Vec3& p) {
    return d * (p.x < 0 ? 0.02 : 0.08);
  });
  const std::string out = dir + "/out.off";
  const auto r = run_cli("mesh " + quote(in.path) + " -q --verify -o " + quote(out) +
                         " --size-field " + quote(field) + " --gradation 0.2 --report " +
                         quote(dir + "/r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = report_of(dir + "/r.json");
  // Dijkstra stops each lowered size at the bound: the step's edges are graded exactly.
  EXPECT_LE(j["criteria"]["size_field"]["measured_gradation"].get<double>(), 0.2 * (1 + 1e-9));
  EXPECT_GT(j["criteria"]["size_field"]["measured_gradation"].get<double>(), 0.2 * (1 - 1e-9));
  EXPECT_TRUE(j["verify"]["passed"].get<bool>());
  const auto v = run_cli("verify " + quote(in.path) + " " + quote(out) + " --no-hausdorff "
                         "--size-field " + quote(field) + " --gradation 0.2");
  EXPECT_EQ(v.exit_code, 0) << v.output;
}

void expect_refused(const std::string& args, const std::string& fragment) {
  const std::string dir = test::temp_dir();
  const std::string out = dir + "/out.off";
  const auto r = run_cli("mesh " + quote(test::mesh_path("sphere966.off")) + " -q -o " +
                         quote(out) + " " + args);
  EXPECT_EQ(r.exit_code, kExitInvalidCriteria) << r.output;
  EXPECT_NE(r.output.find(fragment), std::string::npos) << "expected '" << fragment << "' in:\n"
                                                        << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(SizeFieldCli, RefusesBadFieldsWithExitFour) {
  const Input in = shared("sphere966.off");
  const std::string dir = test::temp_dir();
  const std::size_t n = in.soup.points.size();
  const auto write = [&](const std::string& name, const std::function<std::string(std::size_t)>& line,
                         std::size_t count) {
    std::string text;
    for (std::size_t k = 0; k < count; ++k) text += line(k) + "\n";
    const std::string path = dir + "/" + name;
    test::write_file(path, text);
    return path;
  };
  const auto ok = [](std::size_t) { return std::string("0.05"); };
  expect_refused("--size-field " + quote(write("short.txt", ok, n - 1)),
                 "has " + std::to_string(n - 1) + " sizes, but the input has " + std::to_string(n));
  expect_refused("--size-field " + quote(write("neg.txt", [](std::size_t k) {
                   return std::string(k == 9 ? "-0.05" : "0.05");
                 }, n)),
                 "neg.txt', line 10: the size -0.05 is not positive");
  expect_refused("--size-field " + quote(write("nan.txt", [](std::size_t k) {
                   return std::string(k == 3 ? "nan" : "0.05");
                 }, n)),
                 "nan.txt', line 4: the size nan is not finite");
  expect_refused("--size-field " + quote(write("word.txt", [](std::size_t k) {
                   return std::string(k == 0 ? "small" : "0.05");
                 }, n)),
                 "word.txt', line 1: 'small' is not a number");
  const std::string good = write("good.txt", ok, n);
  expect_refused("--size-field " + quote(good) + " --size 0.01 --min-size 0.02 --relative",
                 "the minimum size 0.02 is above the size 0.01");
  expect_refused("--size-field " + quote(good) + " --gradation -1", "gradation");
  expect_refused("--min-size 0.01", "needs a size field");
}

}  // namespace
}  // namespace rdmesh
