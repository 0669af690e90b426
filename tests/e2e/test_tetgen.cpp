// rdmesh's surfaces handed to TetGen: Debian's `tetgen -pYQ` executable on the .poly and
// .smesh files rdmesh writes for every closed shared mesh, the in-process path against it,
// nested and disjoint spheres (regions, holes, volumes), and `rdmesh tet` end to end.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "rdmesh/export.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/tetgen_bridge.h"
#include "rdmesh/tetgen_ready.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace rdmesh {
namespace {

using test::quote;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The tetrahedra count in the header of a TetGen .ele file, or −1 when it is missing.
long ele_count(const std::string& path) {
  std::istringstream in(test::read_file(path));
  long n = -1;
  in >> n;
  return n;
}

// Runs Debian's tetgen with -pYQ on `file` (alone in its folder: given x.smesh, TetGen would
// read a x.poly next to it first) and returns the tetrahedra count, or −1.
long run_tetgen_executable(const std::string& file) {
  const auto r = test::run_command("tetgen -pYQ " + quote(file));
  EXPECT_EQ(r.exit_code, 0) << file << "\n" << r.output;
  const fs::path p(file);
  return ele_count((p.parent_path() / (p.stem().string() + ".1.ele")).string());
}

// Sum over components of ± its enclosed volume (divergence theorem): + at even depth (the
// outside of a solid), − at odd depth (the outside of a hole).
double enclosed_volume(const TriangleMesh& mesh, const SolidRegions& regions) {
  const MeshTopology topo = analyze_topology(mesh);
  double volume = 0.0;
  for (std::size_t c = 0; c < topo.components.size(); ++c)
    volume += (regions.depth[c] % 2 == 0 ? 1.0 : -1.0) * std::abs(topo.components[c].signed_volume);
  return volume;
}

TriangleMesh mesh_implicit(std::vector<ImplicitShape> shapes, double size) {
  const auto oracle = make_implicit_oracle(std::move(shapes));
  Result r = mesh_surface(*oracle, {.facet_size = size});
  EXPECT_EQ(r.status, Status::Converged) << r.reason;
  return std::move(r.mesh);
}

TEST(TetgenSolids, SphereInsideASphereFillsTheShellExactly) {
  const TriangleMesh outer = mesh_implicit({ImplicitShape::sphere(1.0)}, 0.08);
  const TriangleMesh inner = mesh_implicit({ImplicitShape::sphere(0.5)}, 0.05);
  const TriangleMesh shell = test::concatenate(outer, inner);
  ASSERT_TRUE(check_tetgen_ready(shell).ready());
  const SolidRegions regions = find_solid_regions(shell);
  EXPECT_EQ(regions.depth, (std::vector<int>{0, 1}));
  EXPECT_EQ(regions.region_components, (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(regions.hole_components, (std::vector<std::uint32_t>{1}));

  const TetMesh tets = tetrahedralize(shell, regions);  // default quality switches
  const TetQuality q = measure_tet_mesh(tets);
  ASSERT_GT(q.tetrahedra, 0u);
  const double expected = enclosed_volume(shell, regions);
  EXPECT_NEAR(expected, 4.0 / 3.0 * std::numbers::pi * (1.0 - 0.125), 0.05);  // a polyhedron
  EXPECT_NEAR(q.volume, expected, 1e-9 * expected);
  EXPECT_TRUE(compare_boundary(shell, tets).preserved());
  for (int region : tets.tetrahedron_region) EXPECT_EQ(region, 1);
  // No tetrahedron inside the hole: every tetrahedron's centroid is outside the inner sphere.
  for (const auto& t : tets.tetrahedra) {
    const Vec3 centroid =
        (tets.vertices[t[0]] + tets.vertices[t[1]] + tets.vertices[t[2]] + tets.vertices[t[3]]) /
        4.0;
    EXPECT_GT(norm(centroid), 0.5 * std::cos(0.2)) << "a tetrahedron in the hole";
  }
}

TEST(TetgenSolids, DisjointSpheresAreTwoRegions) {
  const TriangleMesh two = mesh_implicit(
      {ImplicitShape::sphere(1.0, {-1.5, 0, 0}), ImplicitShape::sphere(0.7, {1.5, 0, 0})}, 0.08);
  const SolidRegions regions = find_solid_regions(two);
  ASSERT_EQ(regions.region_components.size(), 2u);
  EXPECT_TRUE(regions.hole_components.empty());
  const TetMesh tets = tetrahedralize(two, regions, {.switches = ""});
  const MeshTopology topo = analyze_topology(two);
  double volume[3] = {0, 0, 0};
  for (std::size_t t = 0; t < tets.tetrahedra.size(); ++t) {
    const auto& k = tets.tetrahedra[t];
    const Vec3& a = tets.vertices[k[0]];
    ASSERT_TRUE(tets.tetrahedron_region[t] == 1 || tets.tetrahedron_region[t] == 2);
    volume[tets.tetrahedron_region[t]] +=
        dot(tets.vertices[k[1]] - a, cross(tets.vertices[k[2]] - a, tets.vertices[k[3]] - a)) / 6;
  }
  for (int r = 1; r <= 2; ++r) {
    const double expected = topo.components[regions.region_components[r - 1]].signed_volume;
    EXPECT_NEAR(volume[r], expected, 1e-9 * expected) << "region " << r;
  }
  EXPECT_TRUE(compare_boundary(two, tets).preserved());
}

// --- Every closed shared mesh at 1% -------------------------------------------------------

class TetgenShared : public testing::TestWithParam<const char*> {};

TEST_P(TetgenShared, TetgenExecutableAcceptsPolyAndSmeshAndAgreesInProcess) {
  const std::string name = GetParam();
  const auto t0 = std::chrono::steady_clock::now();
  const TriangleMesh input = test::load_shared_mesh(name + ".off");
  const auto oracle = make_embree_oracle(input);
  const Result result =
      mesh_surface(*oracle, {.facet_size = 0.01 * oracle->bounding_box().diagonal()});
  ASSERT_EQ(result.status, Status::Converged) << result.reason;
  const double mesh_s = seconds_since(t0);
  const TriangleMesh& surface = result.mesh;
  const TetgenReadiness ready = check_tetgen_ready(surface);
  EXPECT_TRUE(ready.ready()) << "folded " << ready.folded_edges << ", coincident "
                             << ready.coincident_vertices;

  const std::string dir = test::temp_dir();
  fs::create_directories(fs::path(dir) / "poly");
  fs::create_directories(fs::path(dir) / "smesh");
  const std::string poly = (fs::path(dir) / "poly" / (name + ".poly")).string();
  const std::string smesh = (fs::path(dir) / "smesh" / (name + ".smesh")).string();
  const SolidRegions regions = find_solid_regions(surface);
  write_surface(poly, surface, regions);
  write_surface(smesh, surface, regions);
  const auto t1 = std::chrono::steady_clock::now();
  const long from_poly = run_tetgen_executable(poly);
  const long from_smesh = run_tetgen_executable(smesh);
  const double executable_s = seconds_since(t1);
  EXPECT_GT(from_poly, 0);
  EXPECT_EQ(from_smesh, from_poly);

  const auto t2 = std::chrono::steady_clock::now();
  const TetMesh tets = tetrahedralize(surface, regions, {.switches = ""});
  const double in_process_s = seconds_since(t2);
  EXPECT_EQ(long(tets.tetrahedra.size()), from_poly);
  const BoundaryComparison boundary = compare_boundary(surface, tets);
  EXPECT_TRUE(boundary.preserved()) << boundary.surface_facets_missing << " facets missing";
  const double expected = enclosed_volume(surface, regions);
  EXPECT_NEAR(measure_tet_mesh(tets).volume, expected, 1e-9 * std::abs(expected));

  // rdmesh tet's default: quality tetrahedra, the boundary still untouched.
  const auto t3 = std::chrono::steady_clock::now();
  const TetMesh quality = tetrahedralize(surface, regions);
  const double quality_s = seconds_since(t3);
  EXPECT_TRUE(compare_boundary(surface, quality).preserved());
  EXPECT_GE(quality.tetrahedra.size(), tets.tetrahedra.size());
  EXPECT_NEAR(measure_tet_mesh(quality).volume, expected, 1e-9 * std::abs(expected));
  std::cout << "[ info     ] " << name << ": " << surface.vertices.size() << " surface vertices, "
            << tets.tetrahedra.size() << " tetrahedra (pY), " << quality.tetrahedra.size()
            << " (pYq1.414); mesh " << mesh_s << " s, tetgen executable x2 " << executable_s
            << " s, in-process " << in_process_s << " s, with q1.414 " << quality_s << " s\n";
  RecordProperty("tetrahedra", std::to_string(tets.tetrahedra.size()));
}

// All closed shared meshes but bones (self-intersecting) and mesh_with_border (open).
INSTANTIATE_TEST_SUITE_P(Closed, TetgenShared,
                         testing::Values("anchor", "blobby", "cheese", "cube-meshed", "elephant",
                                         "fandisk", "femur", "hand", "handle", "knot1", "pinion",
                                         "sphere966"),
                         [](const testing::TestParamInfo<const char*>& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// --- rdmesh tet ----------------------------------------------------------------------------

TEST(CliTet, WritesATetMeshAndReportsItsQuality) {
  const std::string dir = test::temp_dir();
  const std::string out = (fs::path(dir) / "sphere.mesh").string();
  const std::string report = (fs::path(dir) / "report.json").string();
  const auto r = test::run_cli("tet " + quote(test::mesh_path("sphere966.off")) + " -o " +
                               quote(out) + " --size 0.03 --relative --report " + quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tetrahedra, boundary preserved"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(test::read_file(report));
  const auto& t = j["tetgen"];
  EXPECT_TRUE(t["succeeded"].get<bool>());
  EXPECT_EQ(t["switches"], "pYAq1.414Q");
  EXPECT_TRUE(t["boundary_preserved"].get<bool>());
  EXPECT_EQ(t["boundary_faces"], j["output"]["facets"]);
  const auto tetrahedra = t["tetrahedra"].get<std::size_t>();
  EXPECT_GT(tetrahedra, 0u);
  const auto& ratio = t["radius_edge_ratio"];
  EXPECT_GE(ratio["min"].get<double>(), std::sqrt(6.0) / 4.0 - 1e-9);
  EXPECT_LE(ratio["min"].get<double>(), ratio["mean"].get<double>());
  EXPECT_LE(ratio["mean"].get<double>(), ratio["max"].get<double>());
  std::size_t angles = 0;
  for (const auto& count : t["dihedral_angle_deg"]["histogram"]) angles += count.get<std::size_t>();
  EXPECT_EQ(angles, 6 * tetrahedra);
  EXPECT_LT(t["dihedral_angle_deg"]["min"].get<double>(),
            t["dihedral_angle_deg"]["max"].get<double>());
  EXPECT_TRUE(j["tetgen_ready"]["all"].get<bool>());
  for (const char* item : {"closed_manifold", "oriented_positive_volume", "no_self_intersection",
                           "no_duplicates", "no_folded_facets", "components_disjoint"})
    EXPECT_TRUE(j["tetgen_ready"][item]["holds"].get<bool>()) << item;
  // The Medit file holds what the report says.
  std::istringstream medit(test::read_file(out));
  std::string word;
  std::size_t written = 0;
  while (medit >> word)
    if (word == "Tetrahedra") medit >> written;
  EXPECT_EQ(written, tetrahedra);
}

TEST(CliTet, TetgenTripleAndVtu) {
  const std::string dir = test::temp_dir();
  const std::string base = (fs::path(dir) / "two").string();
  const auto r = test::run_cli("tet --implicit two-spheres -o " + quote(base + ".node") +
                               " --size 0.05 --relative --tetgen '' -q --report -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["tetgen"]["switches"], "pYAQ");
  for (const char* ext : {".node", ".ele", ".face"}) EXPECT_TRUE(fs::exists(base + ext)) << ext;
  EXPECT_EQ(ele_count(base + ".ele"), j["tetgen"]["tetrahedra"].get<long>());
  const auto v = test::run_cli("tet --implicit sphere -o " + quote(base + ".vtu") +
                               " --size 0.05 --relative -q");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(test::read_file(base + ".vtu").find("UnstructuredGrid"), std::string::npos);
}

TEST(CliTet, TetgenFailureIsExit8WithItsMeaningAndNoOutput) {
  // A tolerance of 0.1 makes TetGen see the sphere's facets as intersecting (its code 3).
  const std::string dir = test::temp_dir();
  const std::string out = (fs::path(dir) / "out.mesh").string();
  const auto r = test::run_cli("tet --implicit sphere -o " + quote(out) +
                               " --size 0.05 --relative --tetgen T0.1 -q --report -");
  EXPECT_EQ(r.exit_code, 9) << r.output;
  EXPECT_NE(r.output.find("rdmesh: error: TetGen detected"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir))
    ADD_FAILURE() << "left behind: " << entry.path();
}

TEST(CliTet, BadSwitchesAndExtensionsAreUsageErrors) {
  const std::string dir = test::temp_dir();
  const std::string out = (fs::path(dir) / "out.mesh").string();
  auto r = test::run_cli("tet --implicit sphere -o " + quote(out) + " --tetgen r -q");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--tetgen"), std::string::npos) << r.output;
  r = test::run_cli("tet --implicit sphere -o " + quote((fs::path(dir) / "out.off").string()) +
                    " -q");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  r = test::run_cli("tet --implicit sphere -q");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(CliTet, MeshWritesEveryExportFormatWithTheChecklist) {
  const std::string dir = test::temp_dir();
  for (const char* ext : {".poly", ".smesh", ".mesh", ".vtp", ".msh"}) {
    const std::string out = (fs::path(dir) / (std::string("s") + ext)).string();
    const auto r = test::run_cli("mesh --implicit two-spheres -o " + quote(out) +
                                 " --size 0.05 --relative -q --report -");
    ASSERT_EQ(r.exit_code, 0) << ext << "\n" << r.output;
    EXPECT_TRUE(fs::exists(out)) << ext;
    const auto j = nlohmann::json::parse(r.output);
    EXPECT_TRUE(j["tetgen_ready"]["all"].get<bool>()) << ext;
    EXPECT_EQ(j["tetgen_ready"]["components_disjoint"]["components"], 2) << ext;
  }
}

}  // namespace
}  // namespace rdmesh
