// The writers for other tools (each file parsed back), the regions and holes of nested
// components, the TetGen-ready checklist (each item failed by a constructed bad mesh), and the
// TetGen bridge on exact polyhedra (volumes, boundary, its error path).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/export.h"
#include "rdmesh/tetgen_bridge.h"
#include "rdmesh/tetgen_ready.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace rdmesh {
namespace {

// A big tetrahedron holding a small one (a hole), and a third one far away: components 0
// (depth 0), 1 (depth 1) and 2 (depth 0).
TriangleMesh nested_and_apart() {
  const TriangleMesh big = test::tetrahedron({-1, -1, -1}, 6.0);
  const TriangleMesh small = test::tetrahedron({0, 0, 0}, 1.0);
  const TriangleMesh far = test::tetrahedron({10, 10, 10}, 2.0);
  return test::concatenate(test::concatenate(big, small), far);
}

struct Reader {
  std::vector<std::string> t;
  std::size_t i = 0;
  std::string word() { return i < t.size() ? t[i++] : std::string("<end>"); }
  long integer() { return std::stol(word()); }
  double real() { return std::stod(word()); }
  bool done() const { return i == t.size(); }
};

// The numbers between `<DataArray ... Name="name" ...>` and its `</DataArray>`.
std::vector<double> vtk_array(const std::string& xml, const std::string& name) {
  const std::size_t tag = xml.find(name.empty() ? "NumberOfComponents" : "Name=\"" + name + "\"");
  if (tag == std::string::npos) return {};
  const std::size_t begin = xml.find('>', tag) + 1;
  const std::size_t end = xml.find("</DataArray>", begin);
  std::istringstream in(xml.substr(begin, end - begin));
  std::vector<double> values;
  double v;
  while (in >> v) values.push_back(v);
  return values;
}

class Writers : public testing::Test {
 protected:
  TriangleMesh mesh = nested_and_apart();
  SolidRegions regions = find_solid_regions(mesh);
  std::string dir = test::temp_dir();
  std::string path(const std::string& name) const { return (fs::path(dir) / name).string(); }

  void expect_nodes(Reader& r) const {
    ASSERT_EQ(r.integer(), long(mesh.vertices.size()));
    EXPECT_EQ(r.integer(), 3);
    EXPECT_EQ(r.integer(), 0);
    EXPECT_EQ(r.integer(), 0);
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      EXPECT_EQ(r.integer(), long(v + 1));
      for (int k = 0; k < 3; ++k) EXPECT_EQ(r.real(), mesh.vertices[v][k]) << "vertex " << v;
    }
  }
  void expect_holes_and_regions(Reader& r) const {
    ASSERT_EQ(r.integer(), 1);  // one hole: the small tetrahedron's inside
    EXPECT_EQ(r.integer(), 1);
    const Vec3 hole{r.real(), r.real(), r.real()};
    EXPECT_TRUE(is_inside_closed_surface(mesh, {4, 5, 6, 7}, hole));
    ASSERT_EQ(r.integer(), 2);  // regions: between big and small, and the far one
    for (int k = 1; k <= 2; ++k) {
      EXPECT_EQ(r.integer(), k);
      const Vec3 p{r.real(), r.real(), r.real()};
      EXPECT_EQ(r.integer(), k);  // region number
      EXPECT_EQ(r.real(), -1.0);  // no volume bound
      const std::vector<std::uint32_t> around = k == 1 ? std::vector<std::uint32_t>{0, 1, 2, 3}
                                                       : std::vector<std::uint32_t>{8, 9, 10, 11};
      EXPECT_TRUE(is_inside_closed_surface(mesh, around, p)) << "region " << k;
      EXPECT_FALSE(is_inside_closed_surface(mesh, {4, 5, 6, 7}, p)) << "region " << k;
    }
    EXPECT_TRUE(r.done());
  }
};

TEST_F(Writers, RegionsAndHolesFollowNesting) {
  EXPECT_EQ(regions.depth, (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(regions.parent, (std::vector<int>{-1, 0, -1}));
  EXPECT_EQ(regions.region_components, (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ(regions.hole_components, (std::vector<std::uint32_t>{1}));
  // Three levels: a tetrahedron inside the hole is solid again.
  const TriangleMesh three = test::concatenate(mesh, test::tetrahedron({0.1, 0.1, 0.1}, 0.3));
  const SolidRegions r3 = find_solid_regions(three);
  EXPECT_EQ(r3.depth, (std::vector<int>{0, 1, 0, 2}));
  EXPECT_EQ(r3.parent[3], 1);
  EXPECT_EQ(r3.region_components, (std::vector<std::uint32_t>{0, 2, 3}));
}

TEST_F(Writers, PolyParsesBack) {
  write_surface(path("s.poly"), mesh, regions);
  Reader r{test::file_tokens(path("s.poly"))};
  expect_nodes(r);
  ASSERT_EQ(r.integer(), long(mesh.triangles.size()));
  EXPECT_EQ(r.integer(), 1);  // boundary markers present
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    EXPECT_EQ(r.integer(), 1);  // one polygon
    EXPECT_EQ(r.integer(), 0);  // no facet hole
    EXPECT_EQ(r.integer(), long(regions.component_of_triangle[t] + 1));
    EXPECT_EQ(r.integer(), 3);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.integer(), long(mesh.triangles[t][k] + 1));
  }
  expect_holes_and_regions(r);
}

TEST_F(Writers, SmeshParsesBack) {
  write_surface(path("s.smesh"), mesh);
  Reader r{test::file_tokens(path("s.smesh"))};
  expect_nodes(r);
  ASSERT_EQ(r.integer(), long(mesh.triangles.size()));
  EXPECT_EQ(r.integer(), 1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    EXPECT_EQ(r.integer(), 3);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.integer(), long(mesh.triangles[t][k] + 1));
    EXPECT_EQ(r.integer(), long(regions.component_of_triangle[t] + 1));
  }
  expect_holes_and_regions(r);
}

TEST_F(Writers, MeditSurfaceParsesBack) {
  write_surface(path("s.mesh"), mesh);
  Reader r{test::file_tokens(path("s.mesh"))};
  EXPECT_EQ(r.word(), "MeshVersionFormatted");
  EXPECT_EQ(r.integer(), 2);
  EXPECT_EQ(r.word(), "Dimension");
  EXPECT_EQ(r.integer(), 3);
  EXPECT_EQ(r.word(), "Vertices");
  ASSERT_EQ(r.integer(), long(mesh.vertices.size()));
  for (const Vec3& v : mesh.vertices) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.real(), v[k]);
    EXPECT_EQ(r.integer(), 0);
  }
  EXPECT_EQ(r.word(), "Triangles");
  ASSERT_EQ(r.integer(), long(mesh.triangles.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.integer(), long(mesh.triangles[t][k] + 1));
    EXPECT_EQ(r.integer(), long(regions.component_of_triangle[t] + 1));  // reference
  }
  EXPECT_EQ(r.word(), "End");
  EXPECT_TRUE(r.done());
}

TEST_F(Writers, VtpParsesBack) {
  write_surface(path("s.vtp"), mesh);
  const std::string xml = test::read_file(path("s.vtp"));
  EXPECT_NE(xml.find("type=\"PolyData\""), std::string::npos);
  EXPECT_NE(xml.find("NumberOfPoints=\"" + std::to_string(mesh.vertices.size()) + "\""),
            std::string::npos);
  EXPECT_NE(xml.find("NumberOfPolys=\"" + std::to_string(mesh.triangles.size()) + "\""),
            std::string::npos);
  const std::vector<double> points = vtk_array(xml, "");
  ASSERT_EQ(points.size(), 3 * mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(points[3 * v + k], mesh.vertices[v][k]);
  const std::vector<double> connectivity = vtk_array(xml, "connectivity");
  const std::vector<double> offsets = vtk_array(xml, "offsets");
  const std::vector<double> component = vtk_array(xml, "component");
  ASSERT_EQ(connectivity.size(), 3 * mesh.triangles.size());
  ASSERT_EQ(offsets.size(), mesh.triangles.size());
  ASSERT_EQ(component.size(), mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(connectivity[3 * t + k], mesh.triangles[t][k]);
    EXPECT_EQ(offsets[t], 3.0 * (t + 1));
    EXPECT_EQ(component[t], regions.component_of_triangle[t]);
  }
}

TEST_F(Writers, GmshParsesBack) {
  write_surface(path("s.msh"), mesh);
  Reader r{test::file_tokens(path("s.msh"))};
  EXPECT_EQ(r.word(), "$MeshFormat");
  EXPECT_EQ(r.word(), "4.1");
  EXPECT_EQ(r.integer(), 0);  // ASCII
  EXPECT_EQ(r.integer(), 8);  // sizeof(double)
  EXPECT_EQ(r.word(), "$EndMeshFormat");
  EXPECT_EQ(r.word(), "$Entities");
  EXPECT_EQ(r.integer(), 0);
  EXPECT_EQ(r.integer(), 0);
  ASSERT_EQ(r.integer(), 3);  // one surface per component
  EXPECT_EQ(r.integer(), 0);
  for (int c = 1; c <= 3; ++c) {
    EXPECT_EQ(r.integer(), c);
    for (int k = 0; k < 6; ++k) r.real();  // bounding box
    EXPECT_EQ(r.integer(), 0);             // physical tags
    EXPECT_EQ(r.integer(), 0);             // bounding curves
  }
  EXPECT_EQ(r.word(), "$EndEntities");
  EXPECT_EQ(r.word(), "$Nodes");
  const long blocks = r.integer();
  ASSERT_EQ(r.integer(), long(mesh.vertices.size()));
  EXPECT_EQ(r.integer(), 1);
  EXPECT_EQ(r.integer(), long(mesh.vertices.size()));
  std::vector<Vec3> nodes(mesh.vertices.size());
  std::vector<int> seen(mesh.vertices.size(), 0);
  for (long b = 0; b < blocks; ++b) {
    EXPECT_EQ(r.integer(), 2);
    r.integer();
    EXPECT_EQ(r.integer(), 0);  // not parametric
    const long n = r.integer();
    std::vector<long> tags;
    for (long i = 0; i < n; ++i) tags.push_back(r.integer());
    for (long tag : tags) {
      ASSERT_GE(tag, 1);
      ASSERT_LE(tag, long(nodes.size()));
      nodes[tag - 1] = {r.real(), r.real(), r.real()};
      ++seen[tag - 1];
    }
  }
  EXPECT_EQ(r.word(), "$EndNodes");
  for (std::size_t v = 0; v < nodes.size(); ++v) {
    EXPECT_EQ(seen[v], 1);
    EXPECT_EQ(nodes[v], mesh.vertices[v]);
  }
  EXPECT_EQ(r.word(), "$Elements");
  ASSERT_EQ(r.integer(), 3);
  ASSERT_EQ(r.integer(), long(mesh.triangles.size()));
  EXPECT_EQ(r.integer(), 1);
  EXPECT_EQ(r.integer(), long(mesh.triangles.size()));
  for (int b = 0; b < 3; ++b) {
    EXPECT_EQ(r.integer(), 2);
    const long entity = r.integer();
    EXPECT_EQ(r.integer(), 2);  // 3-node triangle
    const long n = r.integer();
    for (long i = 0; i < n; ++i) {
      const long tag = r.integer();
      ASSERT_GE(tag, 1);
      ASSERT_LE(tag, long(mesh.triangles.size()));
      EXPECT_EQ(long(regions.component_of_triangle[tag - 1] + 1), entity);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(r.integer(), long(mesh.triangles[tag - 1][k] + 1));
    }
  }
  EXPECT_EQ(r.word(), "$EndElements");
  EXPECT_TRUE(r.done());
}

// The surface writers' bytes, pinned: tests/unit/golden/nested_tetrahedra.* were written by
// the writers as they were before the labelled overloads (commit 0b7c4d9) from this mesh:
// a tetrahedron of legs 4 holding one of legs 1 (a hole), and a vertex no triangle uses.
TEST(WritersGolden, UnlabelledOutputsKeepTheirBytes) {
  TriangleMesh mesh =
      test::concatenate(test::tetrahedron({0, 0, 0}, 4.0), test::tetrahedron({0.5, 0.5, 0.5}, 1.0));
  mesh.vertices.push_back({9, 9, 9});
  const std::string dir = test::temp_dir();
  for (const char* ext : {".poly", ".smesh", ".mesh", ".vtp", ".msh"}) {
    const std::string golden =
        test::read_file((fs::path(RDMESH_GOLDEN_DIR) / (std::string("nested_tetrahedra") + ext)).string());
    ASSERT_FALSE(golden.empty()) << ext;
    const std::string out = (fs::path(dir) / (std::string("s") + ext)).string();
    write_surface(out, mesh);
    EXPECT_EQ(test::read_file(out), golden) << ext;
    write_surface(out, mesh, find_solid_regions(mesh));
    EXPECT_EQ(test::read_file(out), golden) << ext << " with the regions given";
  }
}

TEST_F(Writers, RefusedWritesLeaveNoFile) {
  EXPECT_THROW(write_surface(path("s.off"), mesh), IoError);  // not a format of export.h
  EXPECT_THROW(write_surface(path("missing/s.poly"), mesh), IoError);
  TriangleMesh bad = mesh;
  bad.triangles[0][0] = 99;
  EXPECT_THROW(write_surface(path("bad.poly"), bad, regions), IoError);
  bad = mesh;
  bad.vertices[0].x = std::nan("");
  EXPECT_THROW(write_surface(path("nan.vtp"), bad, regions), IoError);
  EXPECT_TRUE(fs::is_empty(dir));
}

// Two tetrahedra sharing the face (1, 2, 3), apexes 0 and 4 on either side.
TetMesh two_tetrahedra() {
  TetMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  m.tetrahedra = {{0, 1, 2, 3}, {1, 2, 3, 4}};
  m.tetrahedron_region = {1, 2};
  m.boundary_faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 4}, {2, 3, 4}, {3, 1, 4}};
  m.boundary_face_marker = {1, 1, 1, 2, 2, 2};
  return m;
}

TEST_F(Writers, TetMeshFormatsParseBack) {
  const TetMesh tets = two_tetrahedra();
  write_tet_mesh(path("t.mesh"), tets);
  {
    Reader r{test::file_tokens(path("t.mesh"))};
    while (!r.done() && r.word() != "Tetrahedra") {
    }
    ASSERT_EQ(r.integer(), 2);
    for (std::size_t t = 0; t < 2; ++t) {
      for (int k = 0; k < 4; ++k) EXPECT_EQ(r.integer(), long(tets.tetrahedra[t][k] + 1));
      EXPECT_EQ(r.integer(), tets.tetrahedron_region[t]);
    }
    EXPECT_EQ(r.word(), "End");
  }
  write_tet_mesh(path("t.vtu"), tets);
  {
    const std::string xml = test::read_file(path("t.vtu"));
    EXPECT_NE(xml.find("type=\"UnstructuredGrid\""), std::string::npos);
    EXPECT_EQ(vtk_array(xml, "").size(), 15u);
    const std::vector<double> connectivity = vtk_array(xml, "connectivity");
    ASSERT_EQ(connectivity.size(), 8u);
    EXPECT_EQ(connectivity[4], 1.0);
    EXPECT_EQ(connectivity[7], 4.0);
    EXPECT_EQ(vtk_array(xml, "offsets"), (std::vector<double>{4, 8}));
    EXPECT_EQ(vtk_array(xml, "types"), (std::vector<double>{10, 10}));
    EXPECT_EQ(vtk_array(xml, "region"), (std::vector<double>{1, 2}));
  }
  write_tet_mesh(path("t.ele"), tets);  // .ele or .node: the triple
  EXPECT_EQ(tet_mesh_files(path("t.ele")),
            (std::vector<std::string>{path("t.node"), path("t.ele"), path("t.face")}));
  {
    Reader node{test::file_tokens(path("t.node"))};
    EXPECT_EQ(node.integer(), 5);
    Reader ele{test::file_tokens(path("t.ele"))};
    EXPECT_EQ(ele.integer(), 2);
    EXPECT_EQ(ele.integer(), 4);
    EXPECT_EQ(ele.integer(), 1);  // one attribute: the region
    EXPECT_EQ(ele.integer(), 1);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(ele.integer(), k + 1);
    EXPECT_EQ(ele.integer(), 1);
    Reader face{test::file_tokens(path("t.face"))};
    EXPECT_EQ(face.integer(), 6);
    EXPECT_EQ(face.integer(), 1);
    for (int f = 0; f < 6; ++f) {
      EXPECT_EQ(face.integer(), f + 1);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(face.integer(), long(tets.boundary_faces[f][k] + 1));
      EXPECT_EQ(face.integer(), tets.boundary_face_marker[f]);
    }
  }
  TetMesh bad = tets;
  bad.tetrahedra[1][3] = 7;
  EXPECT_THROW(write_tet_mesh(path("bad.node"), bad), IoError);
  EXPECT_FALSE(fs::exists(path("bad.node")));
  EXPECT_FALSE(fs::exists(path("bad.ele")));
}

TEST(TetMeasure, QualityOfTheRegularTetrahedronAndBoundaryComparison) {
  TetMesh regular;
  regular.vertices = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  regular.tetrahedra = {{0, 1, 2, 3}};
  regular.tetrahedron_region = {1};
  const TetQuality q = measure_tet_mesh(regular);
  EXPECT_EQ(q.tetrahedra, 1u);
  EXPECT_NEAR(q.min_radius_edge_ratio, std::sqrt(6.0) / 4.0, 1e-12);
  EXPECT_NEAR(q.max_radius_edge_ratio, std::sqrt(6.0) / 4.0, 1e-12);
  const double dihedral = std::acos(1.0 / 3.0) * 180.0 / M_PI;  // 70.53°
  EXPECT_NEAR(q.min_dihedral_deg, dihedral, 1e-9);
  EXPECT_NEAR(q.max_dihedral_deg, dihedral, 1e-9);
  EXPECT_EQ(q.dihedral_histogram[7], 6u);
  EXPECT_NEAR(q.volume, 8.0 / 3.0, 1e-12);

  const TetMesh two = two_tetrahedra();
  TriangleMesh surface;
  surface.vertices = two.vertices;
  surface.triangles = two.boundary_faces;
  EXPECT_TRUE(compare_boundary(surface, two).preserved());
  surface.vertices[4].x += 1e-12;  // one place moved: its three facets and itself differ
  const BoundaryComparison moved = compare_boundary(surface, two);
  EXPECT_EQ(moved.surface_vertices_missing, 1u);
  EXPECT_EQ(moved.extra_boundary_vertices, 1u);
  EXPECT_EQ(moved.surface_facets_missing, 3u);
  EXPECT_EQ(moved.extra_boundary_faces, 3u);
}

// --- The checklist -----------------------------------------------------------------------

TEST(TetgenReady, CleanSurfacesPassEveryItem) {
  for (const TriangleMesh& m :
       {test::tetrahedron(), test::grid_torus(24, 12), nested_and_apart()}) {
    const TetgenReadiness r = check_tetgen_ready(m);
    EXPECT_TRUE(r.ready());
    EXPECT_TRUE(r.closed_manifold && r.oriented_positive_volume && r.no_self_intersection &&
                r.no_duplicates && r.no_folded_facets && r.components_disjoint);
  }
}

TEST(TetgenReady, OpenSurfaceIsNotClosed) {
  TriangleMesh m = test::tetrahedron();
  m.triangles.pop_back();
  const TetgenReadiness r = check_tetgen_ready(m);
  EXPECT_FALSE(r.closed_manifold);
  EXPECT_EQ(r.border_edges, 3u);
  EXPECT_FALSE(r.ready());
}

TEST(TetgenReady, InsideOutOrInconsistentOrientationFails) {
  TriangleMesh inverted = test::tetrahedron();
  for (auto& t : inverted.triangles) std::swap(t[1], t[2]);
  const TetgenReadiness r = check_tetgen_ready(inverted);
  EXPECT_FALSE(r.oriented_positive_volume);
  EXPECT_EQ(r.components_with_nonpositive_volume, 1u);
  EXPECT_LT(r.signed_volume, 0.0);
  EXPECT_TRUE(r.closed_manifold);

  TriangleMesh one_flipped = test::tetrahedron();
  std::swap(one_flipped.triangles[0][1], one_flipped.triangles[0][2]);
  const TetgenReadiness f = check_tetgen_ready(one_flipped);
  EXPECT_FALSE(f.oriented_positive_volume);
  EXPECT_EQ(f.inconsistently_oriented_edges, 3u);
}

TEST(TetgenReady, InterpenetratingComponentsSelfIntersectAndAreNotDisjoint) {
  const TriangleMesh m =
      test::concatenate(test::tetrahedron(), test::tetrahedron({0.2, 0.2, 0.2}, 1.0));
  const TetgenReadiness r = check_tetgen_ready(m);
  EXPECT_FALSE(r.no_self_intersection);
  EXPECT_TRUE(r.intersecting_pair.has_value());
  EXPECT_FALSE(r.components_disjoint);
  ASSERT_TRUE(r.intersecting_components_pair.has_value());
  EXPECT_EQ(*r.intersecting_components_pair, (std::pair<std::uint32_t, std::uint32_t>{0, 1}));
  EXPECT_TRUE(r.closed_manifold);
}

TEST(TetgenReady, CoincidentVerticesAndDuplicateFacetsAreFound) {
  TriangleMesh m = test::tetrahedron();
  m.vertices.push_back(m.vertices[2]);  // a second vertex at the place of vertex 2
  const TetgenReadiness coincident = check_tetgen_ready(m);
  EXPECT_FALSE(coincident.no_duplicates);
  EXPECT_EQ(coincident.coincident_vertices, 1u);

  TriangleMesh twice = test::tetrahedron();
  twice.triangles.push_back(twice.triangles[1]);
  const TetgenReadiness duplicate = check_tetgen_ready(twice);
  EXPECT_FALSE(duplicate.no_duplicates);
  EXPECT_EQ(duplicate.duplicate_facets, 1u);
}

TEST(TetgenReady, FoldedFacetsWithinTheTolerance) {
  // A sliver tetrahedron: at edge (a, b) its facets are 0.0057° apart, under 0.1°.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, 1, 1e-4}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const TetgenReadiness r = check_tetgen_ready(m);
  EXPECT_TRUE(r.closed_manifold);
  EXPECT_TRUE(r.oriented_positive_volume);
  EXPECT_TRUE(r.no_self_intersection);
  EXPECT_FALSE(r.no_folded_facets);
  EXPECT_EQ(r.folded_edges, 1u);
  EXPECT_NEAR(r.min_facet_pair_angle_deg, std::atan(1e-4) * 180 / M_PI, 1e-9);
  // At 0.2° the same shape passes.
  m.vertices[3].z = std::tan(0.2 * M_PI / 180);
  EXPECT_TRUE(check_tetgen_ready(m).no_folded_facets);
}

TEST(TetgenReady, ComponentsSharingAVertexOrAPlaceAreNotDisjoint) {
  // Two tetrahedra touching at the origin: the unit one, and its point reflection (outward).
  TriangleMesh other;
  other.vertices = {{0, 0, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  other.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  ASSERT_TRUE(check_tetgen_ready(other).ready());
  // Sharing vertex 0 by index (vertex-connected, two edge components).
  TriangleMesh shared = test::tetrahedron();
  shared.vertices.insert(shared.vertices.end(), other.vertices.begin() + 1, other.vertices.end());
  for (auto t : other.triangles) {
    for (auto& v : t) v = v == 0 ? 0 : v + 3;
    shared.triangles.push_back(t);
  }
  const TetgenReadiness r = check_tetgen_ready(shared);
  EXPECT_EQ(r.components, 2u);
  EXPECT_FALSE(r.components_disjoint);
  EXPECT_EQ(r.vertices_shared_by_components, 1u);

  // The same with the corner duplicated: a place shared, not an index.
  const TetgenReadiness p = check_tetgen_ready(test::concatenate(test::tetrahedron(), other));
  EXPECT_FALSE(p.components_disjoint);
  EXPECT_EQ(p.vertices_shared_by_components, 1u);
  EXPECT_FALSE(p.no_duplicates);
}

TEST(InsideClosedSurface, ParityIsExactOnRaysThroughEdges) {
  // The grid torus has vertices on the x axis, so the first rays from points on it would
  // run through them; the answer must not change.
  const TriangleMesh torus = test::grid_torus(8, 6);
  std::vector<std::uint32_t> all(torus.triangles.size());
  for (std::uint32_t t = 0; t < all.size(); ++t) all[t] = t;
  EXPECT_TRUE(is_inside_closed_surface(torus, all, {2.0, 0.0, 0.0}));   // in the tube
  EXPECT_FALSE(is_inside_closed_surface(torus, all, {0.0, 0.0, 0.0}));  // the hole
  EXPECT_FALSE(is_inside_closed_surface(torus, all, {5.0, 0.0, 0.0}));
  EXPECT_FALSE(is_inside_closed_surface(torus, all, {0.0, 0.0, 3.0}));
  // A cube's diagonal point: rays along the axes pass through its edges.
  TriangleMesh cube;
  cube.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                   {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  cube.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                    {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::vector<std::uint32_t> faces(12);
  for (std::uint32_t t = 0; t < 12; ++t) faces[t] = t;
  EXPECT_TRUE(is_inside_closed_surface(cube, faces, {0.5, 0.5, 0.5}));
  EXPECT_FALSE(is_inside_closed_surface(cube, faces, {1.5, 0.5, 0.5}));
}

// --- The TetGen bridge on exact polyhedra --------------------------------------------------

TEST(TetgenBridge, FillsExactlyTheSolidsWithRegionsAndHoles) {
  const TriangleMesh m = nested_and_apart();
  const SolidRegions regions = find_solid_regions(m);
  for (const std::string switches : {"", "q1.414"}) {
    const TetMesh tets = tetrahedralize(m, regions, {.switches = switches});
    const TetQuality q = measure_tet_mesh(tets);
    ASSERT_GT(q.tetrahedra, 0u);
    // Volumes: big 36 minus small 1/6, plus far 8/6 (a tetrahedron of legs s has s³/6).
    double region_volume[3] = {0, 0, 0};
    for (std::size_t t = 0; t < tets.tetrahedra.size(); ++t) {
      const auto& k = tets.tetrahedra[t];
      const Vec3& a = tets.vertices[k[0]];
      const double v =
          dot(tets.vertices[k[1]] - a, cross(tets.vertices[k[2]] - a, tets.vertices[k[3]] - a)) / 6;
      EXPECT_GT(v, 0.0);
      ASSERT_GE(tets.tetrahedron_region[t], 1);
      ASSERT_LE(tets.tetrahedron_region[t], 2);
      region_volume[tets.tetrahedron_region[t]] += v;
    }
    EXPECT_NEAR(region_volume[1], 36.0 - 1.0 / 6.0, 1e-12 * 36) << switches;
    EXPECT_NEAR(region_volume[2], 8.0 / 6.0, 1e-12) << switches;
    EXPECT_NEAR(q.volume, 36.0 - 1.0 / 6.0 + 8.0 / 6.0, 1e-12 * 36);
    EXPECT_TRUE(compare_boundary(m, tets).preserved()) << switches;
    for (std::size_t f = 0; f < tets.boundary_faces.size(); ++f)
      EXPECT_GE(tets.boundary_face_marker[f], 1);
  }
}

TEST(TetgenBridge, SelfIntersectingSurfaceIsReportedNotACrash) {
  const TriangleMesh m =
      test::concatenate(test::tetrahedron(), test::tetrahedron({0.2, 0.2, 0.2}, 1.0));
  const SolidRegions regions = find_solid_regions(m);
  try {
    tetrahedralize(m, regions, {.switches = ""});
    FAIL() << "TetGen accepted a self-intersecting surface";
  } catch (const TetgenError& e) {
    EXPECT_EQ(e.code(), 3);
    EXPECT_NE(std::string(e.what()).find("self-intersection"), std::string::npos) << e.what();
  }
  // The process survives and TetGen still works.
  EXPECT_GT(tetrahedralize(test::tetrahedron(), find_solid_regions(test::tetrahedron()), {})
                .tetrahedra.size(),
            0u);
}

TEST(TetgenBridge, SwitchesAndErrorMeanings) {
  EXPECT_EQ(tetgen_switches({.switches = "q1.2a0.5", .quiet = true}), "pYAq1.2a0.5Q");
  EXPECT_EQ(tetgen_switches({.switches = "-q", .quiet = false}), "pYAq");
  EXPECT_FALSE(check_tetgen_switches("q1.414a0.01T1e-9O2/7").has_value());
  for (const char* bad : {"r", "d", "z", "q1.4k", "w"})
    EXPECT_TRUE(check_tetgen_switches(bad).has_value()) << bad;
  EXPECT_THROW(tetrahedralize(test::tetrahedron(), find_solid_regions(test::tetrahedron()),
                              {.switches = "r"}),
               InvalidInputError);
  EXPECT_NE(tetgen_error_meaning(1).find("memory"), std::string::npos);
  EXPECT_NE(tetgen_error_meaning(2).find("internal"), std::string::npos);
  EXPECT_NE(tetgen_error_meaning(3).find("self-intersection"), std::string::npos);
  EXPECT_NE(tetgen_error_meaning(4).find("small input feature"), std::string::npos);
  EXPECT_NE(tetgen_error_meaning(5).find("two very close input facets"), std::string::npos);
  EXPECT_NE(tetgen_error_meaning(10).find("input error"), std::string::npos);
  EXPECT_NE(tetgen_error_meaning(42).find("42"), std::string::npos);
}

}  // namespace
}  // namespace rdmesh
