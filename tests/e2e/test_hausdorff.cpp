// `--hausdorff H` (Criteria::facet_hausdorff): the output meets H as `verify` measures it
// afresh, with fewer vertices than a uniform size meeting the same H; the report's bracket
// is a measurement (verify's own figure falls inside it, to verify's tolerance); the same
// bytes on one and two threads; bad targets refused with exit 4 before any work.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

#include "rdmesh/certify.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/verify.h"
#include "test_support.h"

namespace rdmesh {
namespace {

using test::quote;
using test::run_cli;

constexpr int kExitInvalidCriteria = 4;

nlohmann::json report_of(const std::string& path) {
  return nlohmann::json::parse(test::read_file(path));
}

// The elephant (features on, the default) at H = 0.25% of the diagonal: converged, the
// target met by the report's bracket and by `mesh --verify` (which checks H), every
// guarantee holding (angles ≥ 30° among them); `verify --hausdorff` passes afresh, and its
// measurement falls within the report's bracket; a uniform 0.6% mesh, which meets the same
// H (verify --max-hausdorff passes on it), has more than three times the vertices.
TEST(HausdorffCli, ElephantMeetsTheTargetWithFewerVerticesThanAUniformSize) {
  const std::string in = test::mesh_path("elephant.off");
  const std::string dir = test::temp_dir();
  const std::string out = dir + "/h.off";
  const auto r = run_cli("mesh " + quote(in) + " -q --verify --hausdorff 0.0025 --relative -o " +
                         quote(out) + " --report " + quote(dir + "/h.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto h = report_of(dir + "/h.json");
  EXPECT_EQ(h["status"], "converged");
  EXPECT_TRUE(h["verify"]["passed"].get<bool>());
  for (const auto& [name, g] : h["guarantees"].items()) EXPECT_TRUE(g["holds"].get<bool>()) << name;
  ASSERT_TRUE(h["guarantees"].contains("hausdorff"));
  const auto& b = h["hausdorff"];
  const double target = b["target"].get<double>();
  const double diag = h["input"]["bbox_diagonal"].get<double>();
  EXPECT_NEAR(target, 0.0025 * diag, 1e-12 * diag);
  EXPECT_TRUE(b["met"].get<bool>());
  EXPECT_LE(b["lower"].get<double>(), b["upper"].get<double>());
  EXPECT_LE(b["upper"].get<double>(), target);
  EXPECT_GT(b["lower"].get<double>(), 0.5 * target);  // not refined far below the target
  EXPECT_GE(h["quality"]["min_angle_deg_elsewhere"].get<double>(), 30.0 - 1e-9);

  const auto v = run_cli("verify " + quote(in) + " " + quote(out) +
                         " --hausdorff 0.0025 --relative --features 60 --report " +
                         quote(dir + "/v.json"));
  EXPECT_EQ(v.exit_code, 0) << v.output;
  // verify's figure is an upper bound within H/20 of the true distance, which the report's
  // bracket holds.
  const double measured = report_of(dir + "/v.json")["verify"]["hausdorff"].get<double>();
  EXPECT_GE(measured, b["lower"].get<double>() * (1 - 1e-9));
  EXPECT_LE(measured, b["upper"].get<double>() + target / 20);

  const std::string uniform = dir + "/u.off";
  ASSERT_EQ(run_cli("mesh " + quote(in) + " -q --size 0.006 --relative -o " + quote(uniform)).exit_code, 0);
  const auto u = run_cli("verify " + quote(in) + " " + quote(uniform) +
                         " --size 0.006 --max-hausdorff 0.0025 --relative --features 60");
  EXPECT_EQ(u.exit_code, 0) << u.output;
  const std::size_t hv = h["output"]["vertices"].get<std::size_t>();
  const std::size_t uv = read_polygon_soup(uniform).points.size();
  EXPECT_LT(3 * hv, uv) << hv << " against " << uv;
}

// A mesh that misses the target fails `verify --hausdorff` (the check can fail): the
// elephant at a uniform 3%, the size --hausdorff defaults to, is far from 0.25%.
TEST(HausdorffCli, VerifyFailsAMeshThatMissesTheTarget) {
  const std::string in = test::mesh_path("elephant.off");
  const std::string dir = test::temp_dir();
  const std::string coarse = dir + "/c.off";
  ASSERT_EQ(run_cli("mesh " + quote(in) + " -q --size 0.03 --relative -o " + quote(coarse)).exit_code, 0);
  const auto v = run_cli("verify " + quote(in) + " " + quote(coarse) +
                         " --hausdorff 0.0025 --relative --features 60");
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_NE(v.output.find("FAIL hausdorff"), std::string::npos) << v.output;
}

// A budget reached on the way is a status (exit 5) with the bracket of the mesh written,
// measured on it: the target not met, and `verify --hausdorff` agrees.
TEST(HausdorffCli, BudgetReachedGivesTheBracketOfTheMeshSoFar) {
  const std::string in = test::mesh_path("elephant.off");
  const std::string dir = test::temp_dir();
  const std::string out = dir + "/b.off";
  const auto r = run_cli("mesh " + quote(in) + " -q --hausdorff 0.001 --relative --max-vertices 6000 -o " +
                         quote(out) + " --report " + quote(dir + "/b.json"));
  ASSERT_EQ(r.exit_code, 5) << r.output;
  const auto b = report_of(dir + "/b.json");
  EXPECT_EQ(b["status"], "vertex limit reached");
  ASSERT_TRUE(b["hausdorff"].is_object());
  EXPECT_FALSE(b["hausdorff"]["met"].get<bool>());
  EXPECT_GT(b["hausdorff"]["upper"].get<double>(), b["hausdorff"]["target"].get<double>());
  EXPECT_FALSE(b["guarantees"]["hausdorff"]["holds"].get<bool>());
  const auto v = run_cli("verify " + quote(in) + " " + quote(out) +
                         " --hausdorff 0.001 --relative --features 60 --report " + quote(dir + "/v.json"));
  EXPECT_EQ(v.exit_code, 1) << v.output;
  const double measured = report_of(dir + "/v.json")["verify"]["hausdorff"].get<double>();
  EXPECT_GE(measured, b["hausdorff"]["lower"].get<double>() * (1 - 1e-9));
  EXPECT_LE(measured, b["hausdorff"]["upper"].get<double>() + b["hausdorff"]["target"].get<double>() / 20);
}

// The same bytes on one and two threads, through the smooth mode (knot1 without features)
// and the piecewise one (fandisk), loop included.
TEST(HausdorffCli, SameBytesOnOneAndTwoThreads) {
  const std::string dir = test::temp_dir();
  for (const std::string mode : {"knot1.off --no-features", "fandisk.off"}) {
    const std::string name = mode.substr(0, mode.find(' '));
    const std::string args = "mesh " + quote(test::mesh_path(name)) + mode.substr(name.size()) +
                             " -q --hausdorff 0.0025 --relative";
    std::string bytes[2];
    for (int t = 1; t <= 2; ++t) {
      const std::string out = dir + "/" + name + std::to_string(t) + ".off";
      const std::string report = dir + "/" + name + std::to_string(t) + ".json";
      const auto r = run_cli(args + " --threads " + std::to_string(t) + " -o " + quote(out) +
                             " --report " + quote(report));
      ASSERT_EQ(r.exit_code, 0) << mode << ": " << r.output;
      EXPECT_GT(report_of(report)["hausdorff"]["points_inserted"].get<std::size_t>(), 0u)
          << mode << ": the loop did nothing, so the test does not test it";
      bytes[t - 1] = test::read_file(out);
    }
    EXPECT_EQ(bytes[0], bytes[1]) << mode;
  }
}

// Exit 4 naming the target, before any work; verify's two spellings of the bound must agree.
TEST(HausdorffCli, RefusesBadTargets) {
  const std::string in = quote(test::mesh_path("elephant.off"));
  for (const std::string bad : {"0", "-0.001", "nan", "inf"}) {
    const auto r = run_cli("mesh " + in + " -q --relative --hausdorff " + bad);
    EXPECT_EQ(r.exit_code, kExitInvalidCriteria) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("Hausdorff"), std::string::npos) << bad << ": " << r.output;
  }
  const auto whole = run_cli("mesh " + in + " -q --relative --hausdorff 1.5");
  EXPECT_EQ(whole.exit_code, kExitInvalidCriteria) << whole.output;
  const auto solid = run_cli("mesh " + in + " -q --solid --hausdorff 0.001");
  EXPECT_EQ(solid.exit_code, kExitInvalidCriteria) << solid.output;
  EXPECT_NE(solid.output.find("solid"), std::string::npos) << solid.output;
  const auto both = run_cli("verify " + in + " " + in + " --hausdorff 0.001 --max-hausdorff 0.002");
  EXPECT_EQ(both.exit_code, 1) << both.output;
  EXPECT_NE(both.output.find("give one"), std::string::npos) << both.output;
}

// From C++, on an analytic surface (the side from S to the mesh from samples): an ellipsoid
// at H = 1% of its diagonal with a size of 10% is certified by the run and by verify_mesh
// with H as its bound, with fewer vertices than the uniform 3.6% that meets H too (a
// uniform 4.5% misses it).
TEST(HausdorffApi, EllipsoidCertifiedWithFewerVerticesThanAUniformSize) {
  const std::vector<ImplicitShape> shape = {ImplicitShape::ellipsoid(1.0, 0.6, 0.4)};
  const auto oracle = make_implicit_oracle(shape);
  const double diag = oracle->bounding_box().diagonal();
  const double target = 0.01 * diag;
  Criteria c;
  c.facet_size = 0.1 * diag;
  c.facet_hausdorff = target;
  const Result r = mesh_surface(*oracle, c);
  ASSERT_EQ(r.status, Status::Converged) << r.reason;
  ASSERT_TRUE(r.hausdorff.has_value());
  EXPECT_TRUE(r.hausdorff->met);
  EXPECT_TRUE(r.hausdorff->backward_sampled);
  EXPECT_LE(r.hausdorff->upper, target);
  EXPECT_GE(r.quality.min_angle_deg, 30.0 - 1e-9);
  VerifyOptions vo;
  vo.size = c.facet_size;
  vo.max_hausdorff = target;
  const VerifyReport v = verify_mesh(r.mesh, *make_implicit_oracle(shape), vo);
  EXPECT_TRUE(v.passed()) << v.failed_names() << "\n" << format_verdicts(v);
  EXPECT_GE(std::max(v.hausdorff_forward, v.hausdorff_backward), r.hausdorff->lower * (1 - 1e-9));

  const auto uniform = [&](double fraction) {
    Criteria u;
    u.facet_size = fraction * diag;
    const Result m = mesh_surface(*oracle, u);
    VerifyOptions uo;
    uo.size = u.facet_size;
    uo.max_hausdorff = target;
    return std::pair{m.mesh.vertices.size(), verify_mesh(m.mesh, *make_implicit_oracle(shape), uo).passed()};
  };
  const auto [meets_vertices, meets] = uniform(0.036);
  EXPECT_TRUE(meets);
  EXPECT_LT(r.mesh.vertices.size(), meets_vertices);
  EXPECT_FALSE(uniform(0.045).second) << "the target should bind: a coarser uniform size misses it";
}

}  // namespace
}  // namespace rdmesh
