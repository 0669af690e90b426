// The rdmesh executable: options, exit codes, messages, outputs; and every bad input of
// the mesher's contract refused cleanly, with no output file left behind.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>

#include "rdmesh/exact_checks.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace rdmesh {
namespace {

using test::quote;
using test::run_cli;

// A cube of side 2 as six quads (outward), the simplest closed polygon mesh.
const char* const kQuadCube =
    "OFF\n8 6 0\n"
    "-1 -1 -1\n1 -1 -1\n1 1 -1\n-1 1 -1\n-1 -1 1\n1 -1 1\n1 1 1\n-1 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";

// A tetrahedron as OFF, with optional extra lines of faces appended.
std::string tetrahedron(const std::string& p0 = "0 0 0", const std::string& extra_faces = "",
                        int extra = 0) {
  return "OFF\n4 " + std::to_string(4 + extra) + " 0\n" + p0 +
         "\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n" + extra_faces;
}

struct Files {
  std::string dir = test::temp_dir();
  std::string path(const std::string& name) const { return (fs::path(dir) / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    test::write_file(path(name), text);
    return path(name);
  }
};

// Runs `rdmesh mesh <input> -o <dir>/out.off <args>` and checks the exit code, a message
// fragment, and that no output was written.
void expect_refused(const std::string& input, const std::string& args, int code,
                    const std::string& fragment) {
  Files f;
  const std::string out = f.path("out.off");
  const auto r = run_cli("mesh " + quote(input) + " -o " + quote(out) + " " + args);
  EXPECT_EQ(r.exit_code, code) << r.output;
  EXPECT_NE(r.output.find(fragment), std::string::npos) << "expected '" << fragment << "' in:\n"
                                                        << r.output;
  EXPECT_NE(r.output.find("rdmesh: error:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "an output was left behind";
  for (const auto& entry : fs::directory_iterator(f.dir))
    EXPECT_EQ(entry.path().filename().string().find("rdmesh-tmp"), std::string::npos)
        << "temporary file left: " << entry.path();
}

TEST(Cli, HelpExplainsEveryOption) {
  const auto top = run_cli("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.output.find("mesh"), std::string::npos);
  EXPECT_NE(top.output.find("Exit codes"), std::string::npos);
  const auto sub = run_cli("mesh --help");
  EXPECT_EQ(sub.exit_code, 0);
  for (const char* option : {"--output", "--size", "--relative", "--angle", "--distance",
                             "--force", "--max-vertices", "--threads", "--seed", "--quiet",
                             "--report", "--implicit", "degrees", "diagonal", "Default"})
    EXPECT_NE(sub.output.find(option), std::string::npos) << option << " missing from help";
}

TEST(Cli, UnknownOptionIsAUsageError) {
  const auto r = run_cli("mesh --no-such-option");
  EXPECT_EQ(r.exit_code, 1) << r.output;
}

TEST(Cli, MeshesAFileAndWritesOutputAndReport) {
  Files f;
  const std::string out = f.path("sphere.off");
  const std::string report = f.path("report.json");
  const auto r = run_cli("mesh " + quote(test::mesh_path("sphere966.off")) + " -o " + quote(out) +
                         " --size 0.03 --relative --angle 30 --report " + quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rdmesh: converged"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("all guarantees hold"), std::string::npos) << r.output;
  const TriangleMesh written = prepare_input(read_polygon_soup(out)).mesh;
  const auto j = nlohmann::json::parse(test::read_file(report));
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["output"]["vertices"].get<std::size_t>(), written.vertices.size());
  EXPECT_EQ(j["output"]["facets"].get<std::size_t>(), written.triangles.size());
  EXPECT_EQ(j["input"]["vertices"], 926);
  EXPECT_EQ(j["input"]["facets"], 1848);
  EXPECT_EQ(j["input"]["components"], 1);
  EXPECT_EQ(j["input"]["genus"], 0);
  EXPECT_GT(j["input"]["bbox_diagonal"].get<double>(), 0.0);
  EXPECT_NEAR(j["criteria"]["facet_size_relative"].get<double>(), 0.03, 1e-12);
  const auto& q = j["quality"];
  EXPECT_GE(q["min_angle_deg"].get<double>(), 30.0 - 1e-9);
  EXPECT_LE(q["max_ball_radius_over_size"].get<double>(), 1.0 + 1e-9);
  EXPECT_TRUE(q["closed"].get<bool>());
  EXPECT_TRUE(q["manifold"].get<bool>());
  EXPECT_TRUE(q["topology_matches_input"].get<bool>());
  EXPECT_LT(q["max_vertex_surface_distance"].get<double>(), 1e-9);
  for (const char* phase : {"load", "oracle_build", "refinement", "extraction", "write"})
    EXPECT_TRUE(j["timings_s"].contains(phase)) << phase;
  // The load's parts add up to it.
  const auto& ts = j["timings_s"];
  EXPECT_NEAR(ts["read"].get<double>() + ts["prepare"].get<double>() +
                  ts["input_check"].get<double>(),
              ts["load"].get<double>(), 1e-9);
  EXPECT_GT(ts["read"].get<double>(), 0.0);
  for (const auto& [name, g] : j["guarantees"].items()) EXPECT_TRUE(g["holds"].get<bool>()) << name;
}

TEST(Cli, DefaultInputIsTheTorusAndReportGoesToStdout) {
  const auto r = run_cli("mesh --size 0.05 --relative --quiet --report -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["input"]["source"], "implicit:torus");
  EXPECT_EQ(j["quality"]["genus"], 1);
  EXPECT_TRUE(j["quality"]["topology_matches_input"].get<bool>());
}

TEST(Cli, AllFormatsRoundTrip) {
  Files f;
  const std::string cube = f.write("input.off", kQuadCube);
  for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
    const std::string out = f.path(std::string("cube") + ext);
    const auto r = run_cli("mesh " + quote(cube) + " -o " + quote(out) + " --size 0.3 --quiet");
    ASSERT_EQ(r.exit_code, 0) << ext << "\n" << r.output;
    // The written file is itself a valid input.
    const std::string again = f.path(std::string("again") + ext);
    const auto r2 = run_cli("mesh " + quote(out) + " -o " + quote(again) + " --size 0.3 --quiet");
    EXPECT_EQ(r2.exit_code, 0) << ext << "\n" << r2.output;
  }
}

TEST(Cli, QuadFacesAreTriangulated) {
  Files f;
  const std::string cube = f.write("cube.off", kQuadCube);
  const auto r = run_cli("mesh " + quote(cube) + " --size 0.3 --quiet --report -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["input"]["repairs"]["polygons_triangulated"], 6);
  EXPECT_EQ(j["input"]["facets"], 12);
}

TEST(Cli, DuplicateTrianglesAreTolerated) {
  Files f;
  const std::string in = f.write("dup.off", tetrahedron("0 0 0", "3 0 2 1\n", 1));
  const auto r = run_cli("mesh " + quote(in) + " --size 0.05 --quiet --report -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["input"]["repairs"]["duplicate_triangles_removed"], 1);
  EXPECT_TRUE(j["quality"]["topology_matches_input"].get<bool>());
}

TEST(Cli, ZeroAreaTrianglesAreTolerated) {
  Files f;
  // The cube with its bottom edge 0-1 split at vertex 8: the bottom is a pentagon through
  // 8, the front keeps the edge 0-1, and a zero-area triangle (1, 0, 8) closes the seam.
  const std::string text =
      "OFF\n9 7 0\n"
      "-1 -1 -1\n1 -1 -1\n1 1 -1\n-1 1 -1\n-1 -1 1\n1 -1 1\n1 1 1\n-1 1 1\n0 -1 -1\n"
      "5 0 3 2 1 8\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n3 1 0 8\n";
  const std::string in = f.write("seam.off", text);
  const auto r = run_cli("mesh " + quote(in) + " --size 0.3 --quiet --report -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_GE(j["input"]["repairs"]["zero_area_triangles"].get<int>(), 1);
  EXPECT_TRUE(j["quality"]["topology_matches_input"].get<bool>());
}

TEST(Cli, RefusesMissingFile) {
  expect_refused("/nonexistent/dir/missing.off", "", 2, "missing.off");
}

TEST(Cli, RefusesADirectory) {
  Files f;
  fs::create_directories(f.path("d.off"));
  expect_refused(f.path("d.off"), "", 2, "d.off");
}

TEST(Cli, RefusesUnknownExtension) {
  Files f;
  expect_refused(f.write("mesh.xyz", kQuadCube), "", 2, ".xyz");
}

TEST(Cli, RefusesUnknownOutputExtension) {
  Files f;
  const std::string in = f.write("cube.off", kQuadCube);
  const std::string out = f.path("out.abc");
  const auto r = run_cli("mesh " + quote(in) + " -o " + quote(out));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("unsupported extension"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, RefusesEmptyMesh) {
  Files f;
  expect_refused(f.write("empty.off", "OFF\n0 0 0\n"), "", 3, "empty");
}

// A binary STL of a tetrahedron whose first corner is `x0, 0, 0` (text formats cannot
// spell NaN for CGAL's readers; binary ones can carry it).
std::string binary_stl_tetrahedron(float x0) {
  const float p[4][3] = {{x0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int tris[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::string bytes(80, ' ');
  const std::uint32_t n = 4;
  bytes.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 0};
    bytes.append(reinterpret_cast<const char*>(normal), 12);
    for (int k : t) bytes.append(reinterpret_cast<const char*>(p[k]), 12);
    bytes.append(2, '\0');
  }
  return bytes;
}

TEST(Cli, RefusesNaNCoordinates) {
  Files f;
  expect_refused(f.write("nan.stl", binary_stl_tetrahedron(std::nanf(""))), "", 3, "vertex");
}

TEST(Cli, RefusesInfiniteCoordinates) {
  Files f;
  expect_refused(f.write("inf.stl", binary_stl_tetrahedron(INFINITY)), "", 3, "vertex");
}

TEST(Cli, NaNInATextFileIsAParseError) {
  Files f;
  expect_refused(f.write("nan.off", tetrahedron("nan 0 0")), "", 2, "nan.off");
}

// Without features an open surface is refused (with them, the default, it is meshed with its
// border kept: test_features.cpp).
TEST(Cli, RefusesOpenSurfaceWithBorderCountWithoutFeatures) {
  expect_refused(test::mesh_path("mesh_with_border.off"), "--no-features", 3, "80 border edges");
  // The solid mode closes small holes only: this one's cone would double the area.
  expect_refused(test::mesh_path("mesh_with_border.off"), "--solid", 3,
                 "the solid mode closes small holes only");
}

// Without features an edge of three or more triangles is refused; with them it is a feature
// curve where the patches meet, and the output keeps it: not a manifold, which the run says
// (exit 5, the mesh written).
TEST(Cli, NonManifoldEdgesAreRefusedWithoutFeaturesAndKeptWithThem) {
  Files f;
  // Two closed tetrahedra sharing the edge (0,1): it is in four triangles.
  const std::string text =
      "OFF\n6 8 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 -1 0\n0 0 -1\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"
      "3 0 4 1\n3 0 1 5\n3 0 5 4\n3 1 4 5\n";
  const std::string in = f.write("nm.off", text);
  expect_refused(in, "--no-features", 3, "three or more");
  const std::string report = f.path("nm.json");
  const auto r = run_cli("mesh " + quote(in) + " --size 0.05 --relative -q --report " + quote(report) +
                         " -o " + quote(f.path("nm-out.off")));
  EXPECT_EQ(r.exit_code, 5) << r.output;
  const auto j = nlohmann::json::parse(test::read_file(report));
  EXPECT_EQ(j["status"].get<std::string>(), "not a closed manifold") << j["reason"];
  EXPECT_NE(j["reason"].get<std::string>().find("non-manifold"), std::string::npos) << j["reason"];
  EXPECT_EQ(j["features"]["input_edges"]["non_manifold"].get<std::size_t>(), 1u);
  EXPECT_GT(test::read_file(f.path("nm-out.off")).size(), 0u);
}

TEST(Cli, RefusesNonPositiveSize) {
  Files f;
  const std::string in = f.write("cube.off", kQuadCube);
  expect_refused(in, "--size 0", 4, "positive");
  expect_refused(in, "--size -1", 4, "positive");
}

TEST(Cli, RefusesAngleAboveThirtyWithoutForce) {
  Files f;
  const std::string in = f.write("cube.off", kQuadCube);
  expect_refused(in, "--angle 35", 4, "--force");
}

TEST(Cli, RefusesASizeOverTheBudgetBeforeStarting) {
  Files f;
  const std::string in = f.write("cube.off", kQuadCube);
  expect_refused(in, "--size 1e-7 --relative", 4, "vertices");
  expect_refused(in, "--size 0.05 --max-vertices 100", 4, "budget of 100");
}

TEST(Cli, RefusesOutputEqualToInput) {
  Files f;
  const std::string in = f.write("cube.off", kQuadCube);
  const std::string before = test::read_file(in);
  const auto r = run_cli("mesh " + quote(in) + " -o " + quote(in));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(test::read_file(in), before) << "the input was touched";
}

TEST(Cli, BudgetReachedWritesMeshSoFarAndSaysWhy) {
  Files f;
  const std::string out = f.path("partial.off");
  const auto r = run_cli("mesh --implicit sphere --size 0.005 --relative --max-vertices 20000 "
                         "--quiet --report - -o " +
                         quote(out));
  EXPECT_EQ(r.exit_code, 5) << r.output.substr(0, 2000);
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["status"], "vertex limit reached");
  EXPECT_FALSE(j["converged"].get<bool>());
  EXPECT_NE(j["reason"].get<std::string>().find("budget"), std::string::npos);
  // Most of the insertions met the size criterion: a larger size is a way out.
  EXPECT_NE(j["reason"].get<std::string>().find("raise --max-vertices or the size"),
            std::string::npos)
      << j["reason"];
  EXPECT_TRUE(fs::exists(out));
}

// A unit cube whose edge between triangles (a, b, c) and (b, a, d) is zipped by a zero-area
// seam triangle (a, m, b), with (b, a, d) split at m — as an exporter mends a T-junction —
// but m moved off the edge by `off`: outward across the plane of (a, b, c) and inward along
// it, so that the edge from m to d of (b, m, d) passes through (a, b, c) within about
// `off` of the edge.
TriangleMesh cube_with_seam_off_by(double off) {
  TriangleMesh cube = test::box({0, 0, 0}, {1, 1, 1});
  const std::size_t n = cube.triangles.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < n; ++k)
      for (int e = 0; e < 3; ++e)
        for (int f = 0; f < 3; ++f) {
          const auto& ti = cube.triangles[i];
          const auto& tk = cube.triangles[k];
          const std::uint32_t a = ti[e], b = ti[(e + 1) % 3], c = ti[(e + 2) % 3];
          if (tk[f] != b || tk[(f + 1) % 3] != a) continue;
          const std::uint32_t d = tk[(f + 2) % 3];
          const Vec3 pa = cube.vertices[a], pb = cube.vertices[b], pc = cube.vertices[c];
          const Vec3 pd = cube.vertices[d];
          if (std::abs(dot(normalized(cross(pb - pa, pc - pa)),
                           normalized(cross(pa - pb, pd - pb)))) > 0.5)
            continue;  // the diagonal of a face: look for a cube edge
          const Vec3 normal = normalized(cross(pb - pa, pc - pa));
          const Vec3 mid = 0.5 * (pa + pb);
          const Vec3 into = normalized(pc - (mid + dot(pc - mid, normalized(pb - pa)) * normalized(pb - pa)));
          const Vec3 m = mid + off * (normal + into);
          const auto mi = static_cast<std::uint32_t>(cube.vertices.size());
          cube.vertices.push_back(m);
          cube.triangles[k] = {b, mi, d};
          cube.triangles.push_back({mi, a, d});
          cube.triangles.push_back({a, mi, b});
          return cube;
        }
  ADD_FAILURE() << "no cube edge found";
  return cube;
}

// A crossing that shallow is below anything the mesh resolves: the plain mode meshes it
// (and the mesh passes --verify) with a warning; a deeper one is refused with the usual
// advice to use --solid.
TEST(Cli, MeshesThroughAShallowSelfCrossingAndRefusesADeepOne) {
  Files f;
  const TriangleMesh shallow = cube_with_seam_off_by(1e-9);
  ASSERT_TRUE(find_crossing(shallow).has_value()) << "the seam does not cross: no test";
  const std::string in = f.path("seam.off");
  write_mesh(in, shallow);
  const auto r = run_cli("mesh " + quote(in) + " --size 0.05 --relative --verify -o " +
                         quote(f.path("seam-out.off")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("crosses itself"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("meshed as a surface"), std::string::npos) << r.output;
  // 1e-3 of the diagonal: deeper than a thousandth of a size of 5% of it.
  const TriangleMesh deep = cube_with_seam_off_by(1e-3);
  ASSERT_TRUE(find_crossing(deep).has_value());
  const std::string in_deep = f.path("deep.off");
  write_mesh(in_deep, deep);
  expect_refused(in_deep, "--size 0.05 --relative", 3, "intersects itself");
}

// A crack: the fan of one vertex written as its own patch, with copies of its points that
// differ from the rest by rounding (2e-8). The plain mode welds them (border points within
// 1e-6 of the diagonal), says so, and meshes the closed sphere; the mesh passes --verify.
TEST(Cli, WeldsACrackOfUnweldedCopiesAndMeshesIt) {
  TriangleMesh sphere = test::icosphere(3);
  const std::size_t copies = test::crack_around_vertex(sphere, 0, Vec3{2e-8, 1e-8, -1.5e-8});
  ASSERT_GT(analyze_topology(sphere).border_edges, 0u) << "no crack: no test";
  Files f;
  const std::string in = f.path("cracked.off");
  write_mesh(in, sphere);
  const std::string report = f.path("cracked.json");
  const auto r = run_cli("mesh " + quote(in) + " --size 0.05 --relative --verify --report " +
                         quote(report) + " -o " + quote(f.path("cracked-out.off")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("welded"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(test::read_file(report));
  EXPECT_EQ(j["input"]["repairs"]["border_points_welded"].get<std::size_t>(), copies - 1);
  EXPECT_EQ(j["quality"]["genus"].get<int>(), 0);
}

// A plate thinner than the size: the budget goes to manifold repairs between its two faces,
// and the message, on standard error as in the report, says that a larger size does not
// help there.
TEST(Cli, BudgetSpentOnAThinWallSaysTheSizeIsNotTheWayOut) {
  Files f;
  const std::string in = f.path("plate.off");
  rdmesh::write_mesh(in, test::box({0, 0, 0}, {1, 1, 0.003}));
  const std::string report = f.path("plate.json");
  const auto r = run_cli("mesh " + quote(in) + " --size 0.01 --relative --max-vertices 20000 "
                         "--no-features --report " + quote(report) + " -o " + quote(f.path("plate-out.off")));
  EXPECT_EQ(r.exit_code, 5) << r.output;
  const auto j = nlohmann::json::parse(test::read_file(report));
  const std::string reason = j["reason"].get<std::string>();
  EXPECT_NE(reason.find("thin wall"), std::string::npos) << reason;
  EXPECT_NE(reason.find("does not help"), std::string::npos) << reason;
  EXPECT_EQ(reason.find("or the size"), std::string::npos) << reason;
  EXPECT_NE(r.output.find("rdmesh: " + reason), std::string::npos) << r.output;
  const auto& by = j["refinement"];
  EXPECT_GT(by["by_manifold"].get<std::size_t>() + by["by_topology"].get<std::size_t>(),
            by["by_size"].get<std::size_t>());
  // With features (the default) each face of the plate is a patch of its own, which no other
  // face's samples reach: the same budget is plenty.
  const auto kept = run_cli("mesh " + quote(in) + " --size 0.01 --relative --max-vertices 20000 -q "
                            "--report " + quote(report) + " -o " + quote(f.path("plate-out.off")));
  EXPECT_EQ(kept.exit_code, 0) << kept.output;
  const auto k = nlohmann::json::parse(test::read_file(report));
  EXPECT_EQ(k["features"]["patches"].get<std::size_t>(), 6u);
  EXPECT_TRUE(k["features"]["kept"].get<bool>());
}

// Separate processes (so different heap layouts under address randomisation) and both
// thread counts write the same bytes. Cheese at 1% is the case where the cell vertex order,
// which depends on the layout, once leaked into the rounding of circumcentres.
TEST(Cli, SameBytesAcrossProcessesAndThreadCounts) {
  Files f;
  const std::string in = test::mesh_path("cheese.off");
  std::string first;
  for (int run = 0; run < 4; ++run) {
    const std::string out = f.path("run" + std::to_string(run) + ".off");
    const auto r = run_cli("mesh " + quote(in) + " -o " + quote(out) +
                           " --size 0.01 --relative --quiet --threads " +
                           std::to_string(1 + run % 2));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string bytes = test::read_file(out);
    ASSERT_FALSE(bytes.empty());
    if (run == 0)
      first = bytes;
    else
      EXPECT_TRUE(bytes == first) << "run " << run << " differs from run 0";
  }
}

// More threads than the machine has: the same bytes, and nothing but rdmesh's own words on
// the terminal (TBB warns when asked for more workers than it has, unless rdmesh asks for
// no more than the machine's).
TEST(Cli, MoreThreadsThanCoresAreQuietAndGiveTheSameBytes) {
  Files f;
  const std::string in = test::mesh_path("blobby.off");
  const auto one = run_cli("mesh " + quote(in) + " -o " + quote(f.path("one.off")) +
                           " --size 0.02 --relative --quiet --threads 1");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const auto many = run_cli("mesh " + quote(in) + " -o " + quote(f.path("many.off")) +
                            " --size 0.02 --relative --quiet --verify --threads 64");
  ASSERT_EQ(many.exit_code, 0) << many.output;
  EXPECT_EQ(many.output.find("TBB"), std::string::npos) << many.output;
  EXPECT_TRUE(test::read_file(f.path("one.off")) == test::read_file(f.path("many.off")));
}

// Runs rdmesh in the background, sends it `signal` after `delay_s`, and returns what it
// printed and its exit status.
test::CommandResult run_and_signal(const std::string& args, const char* signal, double delay_s) {
  const std::string cmd = "sh -c " + quote(quote(RDMESH_CLI_PATH) + " " + args + " & pid=$!; sleep " +
                                           std::to_string(delay_s) + "; kill -" + signal +
                                           " $pid; wait $pid; echo exit=$?") +
                          " 2>&1";
  test::CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  pclose(pipe);
  const std::size_t at = r.output.rfind("exit=");
  if (at != std::string::npos) r.exit_code = std::atoi(r.output.c_str() + at + 5);
  return r;
}

TEST(Cli, InterruptedRunsWriteNothingAndSayWhy) {
  for (const char* sig : {"INT", "TERM"}) {
    Files f;
    const std::string out = f.path("big.off"), report = f.path("big.json");
    const auto r = run_and_signal("mesh --implicit torus --size 0.0007 --relative -q -o " +
                                      quote(out) + " --report " + quote(report),
                                  sig, 1.5);
    EXPECT_EQ(r.exit_code, std::string(sig) == "INT" ? 130 : 143) << r.output;
    EXPECT_NE(r.output.find(std::string("interrupted by SIG") + sig), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("no output written"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(report));
    for (const auto& entry : fs::directory_iterator(f.dir)) ADD_FAILURE() << "left: " << entry.path();
  }
}

TEST(Cli, OverTheMemoryBudgetWritesNothing) {
  Files f;
  const std::string out = f.path("big.off");
  const auto r = run_cli("mesh --implicit torus --size 0.0007 --relative -q --max-memory 120 -o " +
                         quote(out));
  EXPECT_EQ(r.exit_code, 5) << r.output;
  EXPECT_NE(r.output.find("over --max-memory 120 MiB"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, SampleWritesACertifiedMeshWithItsKnownProperties) {
  Files f;
  const std::string out = f.path("sample.off");
  const auto r = run_cli("sample --genus 1 --components 2 --seed 3 --quiet --report - -o " + quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_TRUE(j["verify"]["passed"].get<bool>());
  EXPECT_EQ(j["known"]["component_genus"], (std::vector<int>{0, 1}));
  const TriangleMesh m = prepare_input(read_polygon_soup(out)).mesh;
  const MeshTopology t = analyze_topology(m);
  EXPECT_EQ(t.sorted_genera(), (std::vector<int>{0, 1}));
  double volume = 0.0;
  for (const ComponentTopology& c : t.components) volume += c.signed_volume;
  EXPECT_NEAR(volume, j["known"]["volume"].get<double>(), j["known"]["volume_tolerance"].get<double>());
  // Same seed, same bytes; a genus above the component count is refused.
  const std::string again = f.path("again.off");
  ASSERT_EQ(run_cli("sample --genus 1 --components 2 --seed 3 -q -o " + quote(again)).exit_code, 0);
  EXPECT_TRUE(test::read_file(again) == test::read_file(out));
  const std::string never = f.path("never.off");
  const auto bad = run_cli("sample --genus 3 --components 2 -o " + quote(never));
  EXPECT_EQ(bad.exit_code, 3) << bad.output;
  EXPECT_NE(bad.output.find("genus"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(never));
}

// --- hostile inputs (issue: survive them) ---------------------------------------------------

// A torus mesh (from the grid generator) scaled by `scale`, written as OFF.
std::string scaled_torus(const Files& f, double scale, const std::string& name) {
  TriangleMesh m = test::grid_torus(48, 24, 1.0, 0.45);
  for (Vec3& p : m.vertices) p = scale * p;
  const std::string path = f.path(name);
  write_mesh(path, m);
  return path;
}

TEST(CliHostile, HugeAndTinyCoordinatesMeshTheSameAsUnitOnes) {
  Files f;
  std::vector<long> vertices;
  for (double scale : {1.0, 1e30, 1e-30}) {
    const std::string in = scaled_torus(f, scale, "t" + std::to_string(vertices.size()) + ".off");
    const auto r = run_cli("mesh " + quote(in) + " --size 0.02 --relative --verify --quiet --report -");
    ASSERT_EQ(r.exit_code, 0) << "scale " << scale << ": " << r.output.substr(0, 2000);
    const auto j = nlohmann::json::parse(r.output);
    EXPECT_TRUE(j["verify"]["passed"].get<bool>()) << "scale " << scale;
    vertices.push_back(j["output"]["vertices"].get<long>());
  }
  // The scaling is by powers of ten, not two, so the inputs differ in rounding: the same
  // size within 1%.
  for (long v : vertices) EXPECT_NEAR(v, vertices[0], 0.01 * vertices[0]);
}

TEST(CliHostile, AllCoplanarInputIsRefusedWithoutFeatures) {
  // A flat square, both sides: every triangle is duplicated by its reverse, so what is left
  // after removing duplicates has a border (with features, an open square to mesh).
  Files f;
  const std::string in =
      f.write("flat.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n3 0 2 1\n3 0 3 2\n");
  expect_refused(in, "--no-features", 3, "border");
}

TEST(CliHostile, SingleTriangleIsRefusedAsOpenWithoutFeaturesAndMeshedWithThem) {
  Files f;
  const std::string in = f.write("one.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expect_refused(in, "--no-features", 3, "3 border edges");
  // With features: one flat patch, three border curves and three corners (the 45° ones
  // below the angle bound, their facets counted).
  const std::string report = f.path("one.json");
  const auto r = run_cli("mesh " + quote(in) + " --size 0.05 --relative -q --report " + quote(report) +
                         " -o " + quote(f.path("one-out.off")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::read_file(report));
  EXPECT_EQ(j["features"]["corners"].get<std::size_t>(), 3u);
  EXPECT_TRUE(j["guarantees"]["oriented_manifold_with_border"]["holds"].get<bool>());
}

TEST(CliHostile, SelfIntersectingInputIsRefusedNamingAPair) {
  // Two tori overlapping.
  Files f;
  TriangleMesh a = test::grid_torus(32, 16, 1.0, 0.3);
  TriangleMesh b = a;
  for (Vec3& p : b.vertices) p.x += 0.7;
  const std::string in = f.path("linked.off");
  write_mesh(in, test::concatenate(a, b));
  expect_refused(in, "", 3, "intersects itself: triangles");
}

TEST(CliHostile, InwardComponentIsMeshedAsOrientedWithAWarning) {
  Files f;
  TriangleMesh a = test::grid_torus(48, 24, 1.0, 0.45);
  TriangleMesh b = a;
  for (Vec3& p : b.vertices) p.x += 4.0;
  for (auto& t : b.triangles) std::swap(t[1], t[2]);  // inside out
  const std::string in = f.path("two.off");
  write_mesh(in, test::concatenate(a, b));
  const std::string out = f.path("out.off");
  const auto r = run_cli("mesh " + quote(in) + " -o " + quote(out) + " --size 0.02 --relative --verify");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: input component 1 encloses a negative volume"), std::string::npos)
      << r.output;
  // The output follows the input: one component outward, one inward.
  const MeshTopology t = analyze_topology(prepare_input(read_polygon_soup(out)).mesh);
  ASSERT_EQ(t.components.size(), 2u);
  EXPECT_LT(t.components[0].signed_volume * t.components[1].signed_volume, 0.0);
}

}  // namespace
}  // namespace rdmesh
