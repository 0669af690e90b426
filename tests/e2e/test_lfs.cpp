// `--lfs F` from the command line and the C++ API: a thin horn on a sphere keeps its
// topology with far fewer vertices than the uniform size the horn needs, certified by
// `verify --lfs`, which fails a mesh made coarser; the same bytes on any thread count; bad
// factors refused with exit 4 before any work.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "rdmesh/errors.h"
#include "rdmesh/io.h"
#include "rdmesh/pipeline.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace rdmesh {
namespace {

using test::quote;
using test::run_cli;

constexpr int kExitInvalidInput = 3;
constexpr int kExitInvalidCriteria = 4;
constexpr double kPi = 3.14159265358979323846;

/* A unit sphere with a horn: a cylinder of radius `a` along +z from the sphere to z = 2,
   capped by a half sphere of radius a, as a surface of revolution (`around` vertices a ring,
   a pole at each end). The horn meets the sphere at a crease of nearly 90° (a feature
   curve). lfs is 1 on the sphere away from the horn and a on the horn. */
TriangleMesh sphere_with_horn(double a, int around = 48) {
  std::vector<std::pair<double, double>> profile;  // (ρ, z), south pole to tip, poles apart
  const double z0 = std::sqrt(1 - a * a), phi0 = std::asin(z0);
  for (int i = 1; i <= 40; ++i) {
    const double phi = -kPi / 2 + (phi0 + kPi / 2) * i / 40;
    profile.emplace_back(std::cos(phi), std::sin(phi));
  }
  for (int i = 1; i <= 50; ++i) profile.emplace_back(a, z0 + (2.0 - z0) * i / 50);
  for (int i = 1; i < 8; ++i)
    profile.emplace_back(a * std::cos(kPi / 2 * i / 8), 2.0 + a * std::sin(kPi / 2 * i / 8));
  TriangleMesh m;
  m.vertices.push_back({0, 0, -1});
  for (const auto& [r, z] : profile)
    for (int k = 0; k < around; ++k)
      m.vertices.push_back({r * std::cos(2 * kPi * k / around), r * std::sin(2 * kPi * k / around), z});
  m.vertices.push_back({0, 0, 2.0 + a});
  const auto ring = [&](std::size_t i, int k) {
    return static_cast<std::uint32_t>(1 + i * around + (k % around));
  };
  for (int k = 0; k < around; ++k) m.triangles.push_back({0, ring(0, k + 1), ring(0, k)});
  for (std::size_t i = 0; i + 1 < profile.size(); ++i)
    for (int k = 0; k < around; ++k) {
      m.triangles.push_back({ring(i, k), ring(i, k + 1), ring(i + 1, k + 1)});
      m.triangles.push_back({ring(i, k), ring(i + 1, k + 1), ring(i + 1, k)});
    }
  const auto tip = static_cast<std::uint32_t>(m.vertices.size() - 1);
  for (int k = 0; k < around; ++k)
    m.triangles.push_back({tip, ring(profile.size() - 1, k), ring(profile.size() - 1, k + 1)});
  return m;
}

std::string horn_file(const std::string& dir, double a) {
  const std::string path = dir + "/horn.off";
  write_mesh(path, sphere_with_horn(a));
  return path;
}

nlohmann::json report_of(const std::string& path) {
  return nlohmann::json::parse(test::read_file(path));
}

std::string exact(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The horn (radius 0.05, 1.2% of the diagonal) at F = 0.4 under a 5% cap: its balls within
// 0.4 × lfs, one component of genus 0, certified by `mesh --verify` and by `verify --lfs`
// afresh, with fewer than a fifth of the vertices of the uniform size the horn needs (the
// field's least). The uniform mesh at the cap keeps the topology too (through repairs), but
// fails `verify --lfs`: the check can fail.
TEST(LfsCli, ThinHornKeepsItsTopologyWithFarFewerVertices) {
  const std::string dir = test::temp_dir();
  const std::string input = horn_file(dir, 0.05);
  const std::string graded = dir + "/graded.off";
  const std::string lfs_args = " --lfs 0.4 --size 0.05 --relative";
  const auto r = run_cli("mesh " + quote(input) + " -q --verify -o " + quote(graded) + lfs_args +
                         " --report " + quote(dir + "/g.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto g = report_of(dir + "/g.json");
  EXPECT_EQ(g["status"], "converged");
  EXPECT_TRUE(g["verify"]["passed"].get<bool>());
  EXPECT_EQ(g["quality"]["components"].get<int>(), 1);
  EXPECT_EQ(g["quality"]["genus"].get<int>(), 0);
  EXPECT_TRUE(g["quality"]["topology_matches_input"].get<bool>());
  EXPECT_TRUE(g["guarantees"]["facet_size"]["holds"].get<bool>());
  EXPECT_EQ(g["quality"]["ball_radius_over_local_size_histogram"][10].get<std::size_t>(), 0u);
  const auto& field = g["criteria"]["size_field"];
  const auto& lfs = field["lfs"];
  EXPECT_TRUE(field["file"].is_null());
  EXPECT_EQ(lfs["factor"].get<double>(), 0.4);
  EXPECT_GT(lfs["lfs_min"].get<double>(), 0.04);    // the horn's radius, within the normals' error
  EXPECT_LE(lfs["lfs_min"].get<double>(), 0.0501);
  EXPECT_GT(lfs["lfs_max"].get<double>(), 0.9);     // the sphere's
  EXPECT_LE(lfs["lfs_max"].get<double>(), 1.0 + 1e-6);
  const double d = g["input"]["bbox_diagonal"].get<double>();
  EXPECT_NEAR(field["max"].get<double>(), 0.05 * d, 1e-9 * d);
  EXPECT_NEAR(field["min"].get<double>(), 0.4 * lfs["lfs_min"].get<double>(), 1e-12);

  const auto v = run_cli("verify " + quote(input) + " " + quote(graded) + " --features 60" + lfs_args +
                         " --report " + quote(dir + "/v.json"));
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("over the size field at its centre"), std::string::npos) << v.output;
  EXPECT_EQ(report_of(dir + "/v.json")["lfs"]["lfs_min"], lfs["lfs_min"]);

  // The uniform size the horn needs: the field's least.
  const std::string uniform = dir + "/uniform.off";
  ASSERT_EQ(run_cli("mesh " + quote(input) + " -q -o " + quote(uniform) + " --size " +
                    exact(field["min"].get<double>()) + " --report " + quote(dir + "/u.json"))
                .exit_code,
            0);
  const auto graded_vertices = g["output"]["vertices"].get<std::size_t>();
  const auto uniform_vertices = report_of(dir + "/u.json")["output"]["vertices"].get<std::size_t>();
  EXPECT_LT(graded_vertices, uniform_vertices / 5) << graded_vertices << " vs " << uniform_vertices;

  const std::string coarse = dir + "/coarse.off";
  ASSERT_EQ(run_cli("mesh " + quote(input) + " -q -o " + quote(coarse) + " --size 0.05 --relative")
                .exit_code,
            0);
  const auto bad = run_cli("verify " + quote(input) + " " + quote(coarse) + " --features 60 "
                           "--no-hausdorff" + lfs_args);
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("FAIL ball_radius"), std::string::npos) << bad.output;
}

// From C++: the same run through run_mesh_job, its summary in MeshJobResult::lfs, and the
// field job_size_field builds afresh is the run's, to the bit.
TEST(LfsApi, RunMeshJobAndJobSizeFieldAgree) {
  MeshJob job;
  job.input_mesh = sphere_with_horn(0.05);
  job.lfs = 0.4;
  job.size = 0.05;
  job.relative = true;
  const MeshJobResult run = run_mesh_job(job);
  EXPECT_EQ(run.result.status, Status::Converged) << run.result.reason;
  ASSERT_TRUE(run.lfs.has_value());
  EXPECT_EQ(run.lfs->factor, 0.4);
  EXPECT_EQ(run.lfs->crease_angle_deg, 60.0);
  ASSERT_TRUE(run.result.criteria.facet_size_field);
  LfsFieldSummary again;
  const auto field = job_size_field(job, run.input.bbox_diagonal, &again);
  ASSERT_TRUE(field);
  EXPECT_EQ(field->vertex_sizes(), run.result.criteria.facet_size_field->vertex_sizes());
  EXPECT_EQ(again.estimate.lfs, run.lfs->estimate.lfs);
  EXPECT_NEAR(again.min_size, 0.05 * run.lfs->max_size, 1e-12);
}

// The estimate runs on the job's threads: the bytes must not depend on them. The summary
// line gives the estimate's range (the horn's radius, 1.2% of the diagonal).
TEST(LfsCli, SameBytesOnOneAndTwoThreads) {
  const std::string dir = test::temp_dir();
  const std::string input = horn_file(dir, 0.05);
  std::string first;
  for (const int threads : {1, 2}) {
    const std::string out = dir + "/t" + std::to_string(threads) + ".off";
    const auto r = run_cli("mesh " + quote(input) + " -o " + quote(out) +
                           " --lfs 0.4 --size 0.05 --relative --threads " + std::to_string(threads));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // The summary line says what the estimate found.
    EXPECT_NE(r.output.find("; lfs 1.1"), std::string::npos) << r.output;
    if (first.empty())
      first = test::read_file(out);
    else
      EXPECT_EQ(test::read_file(out), first) << threads << " threads";
  }
}

void expect_refused(const std::string& args, int code, const std::string& fragment) {
  const std::string dir = test::temp_dir();
  const std::string out = dir + "/out.off";
  const auto r = run_cli("mesh " + args + " -q -o " + quote(out));
  EXPECT_EQ(r.exit_code, code) << r.output;
  EXPECT_NE(r.output.find(fragment), std::string::npos) << "expected '" << fragment << "' in:\n"
                                                        << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(LfsCli, RefusesBadFactorsWithExitFour) {
  const std::string sphere = quote(test::mesh_path("sphere966.off"));
  for (const std::string f : {"0", "-0.3", "nan", "inf"})
    expect_refused(sphere + " --lfs " + f, kExitInvalidCriteria, "--lfs");
  const std::string dir = test::temp_dir();
  test::write_file(dir + "/sizes.txt", "1\n");
  expect_refused(sphere + " --lfs 0.3 --size-field " + quote(dir + "/sizes.txt"),
                 kExitInvalidCriteria, "not both");
  expect_refused(sphere + " --lfs 0.3 --min-size 0.02 --relative", kExitInvalidCriteria,
                 "above the default size");
  expect_refused("--implicit sphere --lfs 0.3", kExitInvalidInput, "needs a mesh input");
}

}  // namespace
}  // namespace rdmesh
