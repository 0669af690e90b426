// The writers for other tools (each file parsed back; their bytes pinned; with a surface's
// patches and curves, closed and open), the regions and holes of nested components, the
// TetGen-ready checklist (each item failed by a constructed bad mesh), and the TetGen bridge
// on exact polyhedra (volumes, boundary, markers, its error path).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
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
    const std::string name = "nested_tetrahedra" + std::string(ext);
    const std::string golden = test::read_file((fs::path(RDMESH_GOLDEN_DIR) / name).string());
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

// --- Labelled surfaces: patches and feature curves ----------------------------------------

struct Labelled {
  TriangleMesh mesh;
  SurfaceLabels labels;
};

// The box [0, 1] × [0, 2] × [0, 3] (test::box: vertex k has x, y, z from bits 0, 1, 2 of k;
// triangles 2f and 2f + 1 make face f): one patch per face, its 12 edges as 12 one-edge
// curves, a third of them run from the higher id to the lower.
Labelled labelled_box() {
  Labelled b{test::box({0, 0, 0}, {1, 2, 3}), {}};
  for (std::uint32_t t = 0; t < 12; ++t) b.labels.facet_patch.push_back(t / 2);
  b.labels.patches = 6;
  for (std::uint32_t bit : {1u, 2u, 4u})
    for (std::uint32_t v = 0; v < 8; ++v)
      if (!(v & bit))
        b.labels.curves.push_back(v % 3 == 0 ? std::vector<std::uint32_t>{v | bit, v}
                                             : std::vector<std::uint32_t>{v, v | bit});
  return b;
}

// The unit square as two triangles, an open surface, one patch, its border one closed curve.
Labelled labelled_square() {
  Labelled s;
  s.mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  s.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  s.labels.facet_patch = {0, 0};
  s.labels.patches = 1;
  s.labels.curves = {{0, 1, 2, 3, 0}};
  return s;
}

// The unit square as four triangles around its centre (vertex 4), open: patch 0 has no
// facet, the four triangles are patch 1; curve 0 is the border, closed from corner 0 back to
// it, curve 1 runs from the centre to corner 0 (a crease with patch 1 on both sides).
Labelled labelled_fan() {
  Labelled s;
  s.mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0}};
  s.mesh.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  s.labels.facet_patch = {1, 1, 1, 1};
  s.labels.patches = 2;
  s.labels.curves = {{0, 1, 2, 3, 0}, {4, 0}};
  return s;
}

// The box and the fan, apart: two components, the fan's ids after the box's.
Labelled labelled_box_and_fan() {
  Labelled a = labelled_box();
  Labelled b = labelled_fan();
  for (Vec3& v : b.mesh.vertices) v = v + Vec3{5, 0, 0};
  const auto shift = std::uint32_t(a.mesh.vertices.size());
  Labelled both{test::concatenate(a.mesh, b.mesh), a.labels};
  for (std::uint32_t p : b.labels.facet_patch)
    both.labels.facet_patch.push_back(p + std::uint32_t(a.labels.patches));
  both.labels.patches += b.labels.patches;
  for (auto curve : b.labels.curves) {
    for (auto& v : curve) v += shift;
    both.labels.curves.push_back(curve);
  }
  return both;
}

// What the files must hold, worked out from the labels by brute force.
struct Expected {
  std::vector<std::array<long, 3>> curve_edges;  // a, b, curve id, in curve order
  std::vector<std::uint32_t> ends;               // every curve's two ends, ascending, once
  std::vector<std::uint32_t> corners;            // the open curves' ends, ascending, once
  std::vector<std::vector<long>> bounding;       // per patch: ±(curve + 1), sorted
  std::vector<std::vector<long>> inside;         // per patch: curve + 1 of the curves in it
  std::vector<int> inner_curve;                  // per vertex: the curve it is inside, or −1

  explicit Expected(const Labelled& l)
      : bounding(l.labels.patches),
        inside(l.labels.patches),
        inner_curve(l.mesh.vertices.size(), -1) {
    const auto& curves = l.labels.curves;
    for (std::size_t c = 0; c < curves.size(); ++c) {
      const bool closed = curves[c].front() == curves[c].back();
      for (std::uint32_t v : {curves[c].front(), curves[c].back()}) {
        ends.push_back(v);
        if (!closed) corners.push_back(v);
      }
      for (std::size_t i = 0; i + 1 < curves[c].size(); ++i) {
        const std::uint32_t a = curves[c][i], b = curves[c][i + 1];
        curve_edges.push_back({a, b, long(c)});
        for (std::size_t t = 0; t < l.mesh.triangles.size(); ++t)
          for (int k = 0; k < 3; ++k) {
            const auto& tri = l.mesh.triangles[t];
            if (tri[k] == a && tri[(k + 1) % 3] == b)
              bounding[l.labels.facet_patch[t]].push_back(long(c + 1));
            if (tri[k] == b && tri[(k + 1) % 3] == a)
              bounding[l.labels.facet_patch[t]].push_back(-long(c + 1));
          }
      }
    }
    for (auto* v : {&ends, &corners}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    // A curve with the patch on both sides is inside it, not on its boundary.
    for (std::size_t p = 0; p < bounding.size(); ++p) {
      auto& b = bounding[p];
      std::vector<long> one_side;
      for (long tag : b)
        if (std::count(b.begin(), b.end(), -tag) == 0)
          one_side.push_back(tag);
        else if (tag > 0)
          inside[p].push_back(tag);
      std::sort(one_side.begin(), one_side.end());
      one_side.erase(std::unique(one_side.begin(), one_side.end()), one_side.end());
      b = one_side;
    }
    for (std::size_t c = 0; c < curves.size(); ++c)
      for (std::uint32_t v : curves[c])
        if (!std::binary_search(ends.begin(), ends.end(), v) && inner_curve[v] < 0)
          inner_curve[v] = int(c);
  }
};

// The text between <tag ...> and </tag>.
std::string xml_section(const std::string& xml, const std::string& tag) {
  const std::size_t open = xml.find("<" + tag);
  const std::size_t close = xml.find("</" + tag + ">");
  if (open == std::string::npos || close == std::string::npos) return {};
  return xml.substr(open, close - open);
}

long xml_attribute(const std::string& xml, const std::string& name) {
  const std::size_t at = xml.find(name + "=\"");
  return at == std::string::npos ? -1 : std::stol(xml.substr(at + name.size() + 2));
}

void expect_medit_labels(const Labelled& l, const std::string& file) {
  const Expected want(l);
  Reader r{test::file_tokens(file)};
  EXPECT_EQ(r.word(), "MeshVersionFormatted");
  EXPECT_EQ(r.integer(), 2);
  EXPECT_EQ(r.word(), "Dimension");
  EXPECT_EQ(r.integer(), 3);
  std::set<std::string> seen;
  while (!r.done()) {
    const std::string keyword = r.word();
    if (keyword == "End") break;
    EXPECT_TRUE(seen.insert(keyword).second) << keyword << " twice";
    const long n = r.integer();
    if (keyword == "Vertices") {
      ASSERT_EQ(n, long(l.mesh.vertices.size()));
      for (const Vec3& v : l.mesh.vertices) {
        for (int k = 0; k < 3; ++k) EXPECT_EQ(r.real(), v[k]);
        EXPECT_EQ(r.integer(), 0);
      }
    } else if (keyword == "Triangles") {
      ASSERT_EQ(n, long(l.mesh.triangles.size()));
      for (std::size_t t = 0; t < l.mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) EXPECT_EQ(r.integer(), long(l.mesh.triangles[t][k] + 1));
        EXPECT_EQ(r.integer(), long(l.labels.facet_patch[t] + 1)) << "triangle " << t;
      }
    } else if (keyword == "Edges") {
      ASSERT_EQ(n, long(want.curve_edges.size()));
      for (const auto& [a, b, c] : want.curve_edges) {
        EXPECT_EQ(r.integer(), a + 1);
        EXPECT_EQ(r.integer(), b + 1);
        EXPECT_EQ(r.integer(), c + 1) << "edge " << a << "-" << b;
      }
    } else if (keyword == "Ridges") {
      ASSERT_EQ(n, long(want.curve_edges.size()));
      for (long e = 1; e <= n; ++e) EXPECT_EQ(r.integer(), e);
    } else if (keyword == "Corners") {
      ASSERT_EQ(n, long(want.corners.size()));
      for (std::uint32_t v : want.corners) EXPECT_EQ(r.integer(), long(v + 1));
    } else {
      ADD_FAILURE() << "unexpected keyword " << keyword;
      return;
    }
  }
  EXPECT_TRUE(r.done());
  EXPECT_EQ(seen.count("Corners"), want.corners.empty() ? 0u : 1u);
  EXPECT_EQ(seen.count("Edges"), 1u);
}

void expect_vtp_labels(const Labelled& l, const std::string& file) {
  const std::string xml = test::read_file(file);
  const std::size_t nl = l.labels.curves.size(), nf = l.mesh.triangles.size();
  EXPECT_EQ(xml_attribute(xml, "NumberOfLines"), long(nl));
  EXPECT_EQ(xml_attribute(xml, "NumberOfPolys"), long(nf));
  EXPECT_EQ(xml_attribute(xml, "NumberOfVerts"), 0);
  EXPECT_EQ(xml_attribute(xml, "NumberOfStrips"), 0);
  const std::string lines = xml_section(xml, "Lines");
  const std::vector<double> connectivity = vtk_array(lines, "connectivity");
  const std::vector<double> offsets = vtk_array(lines, "offsets");
  ASSERT_EQ(offsets.size(), nl);
  ASSERT_EQ(offsets.empty() ? 0.0 : offsets.back(), double(connectivity.size()));
  for (std::size_t c = 0; c < nl; ++c) {
    const std::size_t begin = c == 0 ? 0 : std::size_t(offsets[c - 1]);
    std::vector<std::uint32_t> polyline;
    for (std::size_t i = begin; i < std::size_t(offsets[c]); ++i)
      polyline.push_back(std::uint32_t(connectivity[i]));
    EXPECT_EQ(polyline, l.labels.curves[c]) << "curve " << c;
  }
  const std::string polys = xml_section(xml, "Polys");
  const std::vector<double> triangles = vtk_array(polys, "connectivity");
  ASSERT_EQ(triangles.size(), 3 * nf);
  for (std::size_t t = 0; t < nf; ++t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(triangles[3 * t + k], l.mesh.triangles[t][k]);
  // Cell arrays run over the lines, then the polys.
  const std::string cells = xml_section(xml, "CellData");
  const std::vector<double> patch = vtk_array(cells, "patch");
  const std::vector<double> curve = vtk_array(cells, "curve");
  const std::vector<double> component = vtk_array(cells, "component");
  ASSERT_EQ(patch.size(), nl + nf);
  ASSERT_EQ(curve.size(), nl + nf);
  ASSERT_EQ(component.size(), nl + nf);
  const std::vector<std::uint32_t> of_triangle = component_ids(l.mesh);
  for (std::size_t c = 0; c < nl; ++c) {
    EXPECT_EQ(patch[c], -1.0);
    EXPECT_EQ(curve[c], double(c));
    // The curve's first vertex is on a triangle of its component.
    bool on = false;
    for (std::size_t t = 0; t < nf; ++t)
      for (std::uint32_t v : l.mesh.triangles[t])
        on = on || (v == l.labels.curves[c][0] && of_triangle[t] == component[c]);
    EXPECT_TRUE(on) << "curve " << c << " in component " << component[c];
  }
  for (std::size_t t = 0; t < nf; ++t) {
    EXPECT_EQ(patch[nl + t], double(l.labels.facet_patch[t])) << "triangle " << t;
    EXPECT_EQ(curve[nl + t], -1.0);
    EXPECT_EQ(component[nl + t], double(of_triangle[t]));
  }
}

// A Gmsh 4.1 ASCII file, parsed whole.
struct GmshFile {
  struct Entity {
    std::vector<double> place;  // x y z for a point, the box otherwise
    std::vector<long> physicals, bounding;
  };
  struct Element {
    int dim = 0;
    long entity = 0;
    int type = 0;
    std::vector<long> nodes;
  };
  std::map<std::pair<long, long>, std::string> names;  // (dim, tag)
  std::map<long, Entity> entities[4];
  std::map<long, std::pair<int, long>> node_entity;
  std::map<long, Vec3> node_place;
  std::map<long, Element> elements;

  explicit GmshFile(const std::string& file) {
    Reader r{test::file_tokens(file)};
    EXPECT_EQ(r.word(), "$MeshFormat");
    EXPECT_EQ(r.word(), "4.1");
    EXPECT_EQ(r.integer(), 0);
    EXPECT_EQ(r.integer(), 8);
    EXPECT_EQ(r.word(), "$EndMeshFormat");
    std::string section = r.word();
    if (section == "$PhysicalNames") {
      for (long n = r.integer(); n > 0; --n) {
        const long dim = r.integer(), tag = r.integer();
        EXPECT_TRUE(names.emplace(std::pair(dim, tag), r.word()).second);
      }
      EXPECT_EQ(r.word(), "$EndPhysicalNames");
      section = r.word();
    }
    EXPECT_EQ(section, "$Entities");
    long count[4];
    for (long& n : count) n = r.integer();
    for (int dim = 0; dim < 4; ++dim)
      for (long i = 0; i < count[dim]; ++i) {
        const long tag = r.integer();
        Entity e;
        for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) e.place.push_back(r.real());
        for (long n = r.integer(); n > 0; --n) e.physicals.push_back(r.integer());
        if (dim > 0)
          for (long n = r.integer(); n > 0; --n) e.bounding.push_back(r.integer());
        EXPECT_TRUE(entities[dim].emplace(tag, e).second) << "entity " << dim << " " << tag;
      }
    EXPECT_EQ(r.word(), "$EndEntities");
    EXPECT_EQ(r.word(), "$Nodes");
    const long blocks = r.integer(), nodes = r.integer();
    r.integer();
    r.integer();
    for (long b = 0; b < blocks; ++b) {
      const int dim = int(r.integer());
      const long entity = r.integer();
      EXPECT_TRUE(entities[dim].count(entity)) << "nodes on a missing entity";
      EXPECT_EQ(r.integer(), 0);
      std::vector<long> tags(r.integer());
      for (long& tag : tags) tag = r.integer();
      for (long tag : tags) {
        EXPECT_TRUE(node_entity.emplace(tag, std::pair(dim, entity)).second) << "node " << tag;
        node_place[tag] = {r.real(), r.real(), r.real()};
      }
    }
    EXPECT_EQ(long(node_entity.size()), nodes);
    EXPECT_EQ(r.word(), "$EndNodes");
    EXPECT_EQ(r.word(), "$Elements");
    const long element_blocks = r.integer(), element_count = r.integer();
    r.integer();
    r.integer();
    for (long b = 0; b < element_blocks; ++b) {
      Element e;
      e.dim = int(r.integer());
      e.entity = r.integer();
      EXPECT_TRUE(entities[e.dim].count(e.entity)) << "elements on a missing entity";
      e.type = int(r.integer());
      const int corners = e.type == 1 ? 2 : e.type == 2 ? 3 : 0;
      EXPECT_NE(corners, 0) << "element type " << e.type;
      for (long n = r.integer(); n > 0; --n) {
        const long tag = r.integer();
        e.nodes.resize(corners);
        for (long& node : e.nodes) node = r.integer();
        EXPECT_TRUE(elements.emplace(tag, e).second) << "element " << tag;
      }
    }
    EXPECT_EQ(long(elements.size()), element_count);
    EXPECT_EQ(r.word(), "$EndElements");
    EXPECT_TRUE(r.done());
  }

  // Whether the entity (dim, tag) is `of` or on its boundary, recursively.
  bool in_closure(std::pair<int, long> entity, std::pair<int, long> of) const {
    if (entity == of) return true;
    if (of.first == 0) return false;
    for (long b : entities[of.first].at(of.second).bounding)
      if (in_closure(entity, {of.first - 1, std::abs(b)})) return true;
    return false;
  }
};

void expect_gmsh_labels(const Labelled& l, const std::string& file) {
  const Expected want(l);
  const GmshFile g(file);
  const auto& curves = l.labels.curves;
  const std::size_t np = l.labels.patches, nc = curves.size();
  ASSERT_EQ(g.entities[0].size(), want.ends.size());
  ASSERT_EQ(g.entities[1].size(), nc);
  ASSERT_EQ(g.entities[2].size(), np);
  EXPECT_TRUE(g.entities[3].empty());
  EXPECT_EQ(g.names.size(), np + nc);
  auto point_tag = [&](std::uint32_t v) {
    return long(std::lower_bound(want.ends.begin(), want.ends.end(), v) - want.ends.begin()) + 1;
  };
  for (std::size_t i = 0; i < want.ends.size(); ++i) {
    const auto& point = g.entities[0].at(long(i + 1));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(point.place[k], l.mesh.vertices[want.ends[i]][k]);
    EXPECT_TRUE(point.physicals.empty());
  }
  for (std::size_t c = 0; c < nc; ++c) {
    const auto& curve = g.entities[1].at(long(c + 1));
    EXPECT_EQ(g.names.at({1, long(c + 1)}), "\"curve_" + std::to_string(c + 1) + "\"");
    EXPECT_EQ(curve.physicals, std::vector<long>{long(c + 1)});
    EXPECT_EQ(curve.bounding,
              (std::vector<long>{point_tag(curves[c].front()), -point_tag(curves[c].back())}))
        << "curve " << c;
    for (std::uint32_t v : curves[c])
      for (int k = 0; k < 3; ++k) {
        EXPECT_LE(curve.place[k], l.mesh.vertices[v][k]);
        EXPECT_GE(curve.place[3 + k], l.mesh.vertices[v][k]);
      }
  }
  for (std::size_t p = 0; p < np; ++p) {
    const auto& surface = g.entities[2].at(long(p + 1));
    EXPECT_EQ(g.names.at({2, long(p + 1)}), "\"patch_" + std::to_string(p + 1) + "\"");
    EXPECT_EQ(surface.physicals, std::vector<long>{long(p + 1)});
    std::vector<long> bounding = surface.bounding;
    std::sort(bounding.begin(), bounding.end());
    EXPECT_EQ(bounding, want.bounding[p]) << "patch " << p;
  }
  // Nodes: once each, at their place, on the lowest entity they lie on.
  ASSERT_EQ(g.node_entity.size(), l.mesh.vertices.size());
  for (std::uint32_t v = 0; v < l.mesh.vertices.size(); ++v) {
    ASSERT_TRUE(g.node_entity.count(v + 1)) << "node " << v + 1;
    EXPECT_EQ(g.node_place.at(v + 1), l.mesh.vertices[v]);
    const auto [dim, tag] = g.node_entity.at(v + 1);
    if (std::binary_search(want.ends.begin(), want.ends.end(), v)) {
      EXPECT_EQ(dim, 0) << "vertex " << v;
      EXPECT_EQ(tag, point_tag(v));
    } else if (want.inner_curve[v] >= 0) {
      EXPECT_EQ(dim, 1) << "vertex " << v;
      EXPECT_EQ(tag, want.inner_curve[v] + 1);
    } else {
      EXPECT_EQ(dim, 2) << "vertex " << v;
      bool on_its_triangle = false;
      for (std::size_t t = 0; t < l.mesh.triangles.size(); ++t)
        for (std::uint32_t u : l.mesh.triangles[t])
          on_its_triangle = on_its_triangle || (u == v && l.labels.facet_patch[t] + 1 == tag);
      EXPECT_TRUE(on_its_triangle) << "vertex " << v << " on surface " << tag;
    }
  }
  // Elements: triangle t is element t + 1 in its patch's entity; the lines follow, in curve
  // order, in their curve's entity; every node on the element's entity or its boundary.
  const std::size_t nf = l.mesh.triangles.size();
  ASSERT_EQ(g.elements.size(), nf + want.curve_edges.size());
  for (std::size_t t = 0; t < nf; ++t) {
    const auto& e = g.elements.at(long(t + 1));
    EXPECT_EQ(e.dim, 2);
    EXPECT_EQ(e.type, 2);
    EXPECT_EQ(e.entity, long(l.labels.facet_patch[t] + 1)) << "triangle " << t;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(e.nodes[k], long(l.mesh.triangles[t][k] + 1));
  }
  for (std::size_t i = 0; i < want.curve_edges.size(); ++i) {
    const auto& e = g.elements.at(long(nf + i + 1));
    const auto& [a, b, c] = want.curve_edges[i];
    EXPECT_EQ(e.dim, 1);
    EXPECT_EQ(e.type, 1);
    EXPECT_EQ(e.entity, c + 1);
    EXPECT_EQ(e.nodes, (std::vector<long>{a + 1, b + 1})) << "line " << i;
  }
  // (A curve inside a patch is embedded in it: its nodes are the patch's too.)
  for (const auto& [tag, e] : g.elements)
    for (long node : e.nodes) {
      const auto on = g.node_entity.at(node);
      bool in = g.in_closure(on, {e.dim, e.entity});
      if (e.dim == 2)
        for (long c : want.inside[e.entity - 1]) in = in || g.in_closure(on, {1, c});
      EXPECT_TRUE(in) << "element " << tag << ": node " << node << " off its entity's closure";
    }
}

class LabelledWriters : public testing::Test {
 protected:
  std::string dir = test::temp_dir();
  std::string path(const std::string& name) const { return (fs::path(dir) / name).string(); }
};

TEST_F(LabelledWriters, MeditVtpAndGmshCarryPatchesAndCurves) {
  const std::pair<const char*, Labelled> cases[] = {{"box", labelled_box()},
                                                    {"square", labelled_square()},
                                                    {"fan", labelled_fan()},
                                                    {"box_and_fan", labelled_box_and_fan()}};
  for (const auto& [name, l] : cases) {
    SCOPED_TRACE(name);
    write_surface(path(std::string(name) + ".mesh"), l.mesh, l.labels);
    expect_medit_labels(l, path(std::string(name) + ".mesh"));
    write_surface(path(std::string(name) + ".vtp"), l.mesh, l.labels);
    expect_vtp_labels(l, path(std::string(name) + ".vtp"));
    write_surface(path(std::string(name) + ".msh"), l.mesh, l.labels);
    expect_gmsh_labels(l, path(std::string(name) + ".msh"));
  }
}

TEST_F(LabelledWriters, GmshBoundingCurvesOfTheFan) {
  // Spelled out: the border runs counter-clockwise with the triangles (+1); the crease has
  // patch 1 on both sides, so it is inside it, not on its boundary; patch 0 has no facet and
  // no boundary. Points: vertex 0 (tag 1) and the centre (tag 2).
  const Labelled l = labelled_fan();
  write_surface(path("f.msh"), l.mesh, l.labels);
  const GmshFile g(path("f.msh"));
  EXPECT_TRUE(g.entities[2].at(1).bounding.empty());
  EXPECT_EQ(g.entities[2].at(2).bounding, (std::vector<long>{1}));
  EXPECT_EQ(g.entities[1].at(1).bounding, (std::vector<long>{1, -1}));  // closed
  EXPECT_EQ(g.entities[1].at(2).bounding, (std::vector<long>{2, -1}));  // centre to corner 0
  EXPECT_EQ(g.entities[0].size(), 2u);
  EXPECT_EQ(g.node_entity.at(2), (std::pair<int, long>{1, 1}));  // inside the border curve
}

TEST_F(LabelledWriters, TetgenMarkersArePatches) {
  const Labelled l = labelled_box();
  for (const char* ext : {".poly", ".smesh"}) {
    write_surface(path(std::string("b") + ext), l.mesh, l.labels);
    Reader r{test::file_tokens(path(std::string("b") + ext))};
    ASSERT_EQ(r.integer(), 8);
    for (int i = 0; i < 3 + 8 * 4; ++i) r.word();  // the node list
    ASSERT_EQ(r.integer(), 12);
    EXPECT_EQ(r.integer(), 1);
    for (std::size_t t = 0; t < 12; ++t) {
      long marker = 0;
      if (std::string(ext) == ".poly") {
        EXPECT_EQ(r.integer(), 1);
        EXPECT_EQ(r.integer(), 0);
        marker = r.integer();
        EXPECT_EQ(r.integer(), 3);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(r.integer(), long(l.mesh.triangles[t][k] + 1));
      } else {
        EXPECT_EQ(r.integer(), 3);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(r.integer(), long(l.mesh.triangles[t][k] + 1));
        marker = r.integer();
      }
      EXPECT_EQ(marker, long(l.labels.facet_patch[t] + 1)) << ext << " triangle " << t;
    }
    EXPECT_EQ(r.integer(), 0);  // no hole
    EXPECT_EQ(r.integer(), 1);  // one region
    EXPECT_EQ(r.integer(), 1);
    const Vec3 p{r.real(), r.real(), r.real()};
    EXPECT_TRUE(is_inside_closed_surface(l.mesh, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, p));
  }
  EXPECT_NE(test::read_file(path("b.poly")).find("facet markers = patch + 1"), std::string::npos);
}

TEST_F(LabelledWriters, TetgenFormatsRefuseAnOpenSurface) {
  for (const Labelled& l : {labelled_square(), labelled_fan(), labelled_box_and_fan()})
    for (const char* ext : {".poly", ".smesh"}) {
      try {
        write_surface(path(std::string("open") + ext), l.mesh, l.labels);
        ADD_FAILURE() << ext << ": an open surface was written";
      } catch (const IoError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("the surface is open (4 border edges)"), std::string::npos) << what;
        EXPECT_NE(what.find("TetGen needs a closed surface"), std::string::npos) << what;
      }
    }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST_F(LabelledWriters, LabelsThatDoNotFitAreRefusedAndNothingIsWritten) {
  const Labelled good = labelled_box();
  const std::pair<std::string, std::function<void(SurfaceLabels&)>> defects[] = {
      {"give a patch to 11 facets, but the mesh has 12 triangles",
       [](SurfaceLabels& s) { s.facet_patch.pop_back(); }},
      {"triangle 3 has patch 6, but the labels have 6 patches",
       [](SurfaceLabels& s) { s.facet_patch[3] = 6; }},
      {"curve 2 uses vertex 8, but the mesh has 8 vertices",
       [](SurfaceLabels& s) { s.curves[2].push_back(8); }},
      {"curve 1 goes from vertex 0 to vertex 7, which is not an edge",
       [](SurfaceLabels& s) { s.curves[1] = {0, 7}; }},
      {"curve 1 goes from vertex 0 to vertex 0",
       [](SurfaceLabels& s) { s.curves[1] = {0, 0}; }},
      {"curve 0 has 1 vertices (fewer than two)", [](SurfaceLabels& s) { s.curves[0] = {3}; }},
      // Curves meet at their ends only: 0 → 1 → 3 passes through 1, where curve 0 ends.
      {"curve 12 passes through vertex 1, where a curve ends",
       [](SurfaceLabels& s) { s.curves.push_back({0, 1, 3}); }},
      {"curve 1 passes through vertex 1, which is inside curve 0 too",
       [](SurfaceLabels& s) { s.curves = {{0, 1, 3}, {5, 1, 0}}; }},
      {"curve 0 passes through vertex 1 twice",
       [](SurfaceLabels& s) { s.curves = {{0, 1, 3, 1, 5}}; }},
  };
  for (const auto& [message, defect] : defects) {
    SurfaceLabels bad = good.labels;
    defect(bad);
    ASSERT_TRUE(check_surface_labels(good.mesh, bad).has_value()) << message;
    EXPECT_NE(check_surface_labels(good.mesh, bad)->find(message), std::string::npos)
        << *check_surface_labels(good.mesh, bad);
    for (const char* ext : {".poly", ".smesh", ".mesh", ".vtp", ".msh"}) {
      try {
        write_surface(path(std::string("bad") + ext), good.mesh, bad);
        ADD_FAILURE() << ext << ": written with " << message;
      } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      }
    }
    EXPECT_THROW(tetrahedralize(good.mesh, find_solid_regions(good.mesh), bad, {}),
                 InvalidInputError)
        << message;
  }
  EXPECT_FALSE(check_surface_labels(good.mesh, good.labels).has_value());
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

TEST(TetgenReady, WithTriangulationsOnlyFacetsOfDifferentOnesAreTested) {
  // Two interpenetrating tetrahedra: as faces of two triangulations the crossing is found,
  // the same pair as the full test's; as faces of one (a premise they break) no facets can
  // meet, so neither the crossing nor the components' contact is looked for, and every other
  // item is unchanged.
  const TriangleMesh m =
      test::concatenate(test::tetrahedron(), test::tetrahedron({0.2, 0.2, 0.2}, 1.0));
  const TetgenReadiness full = check_tetgen_ready(m);
  ASSERT_TRUE(full.intersecting_pair.has_value());
  const TetgenReadiness two = check_tetgen_ready(m, {0, 0, 0, 0, 1, 1, 1, 1});
  EXPECT_EQ(two.intersecting_pair, full.intersecting_pair);
  EXPECT_FALSE(two.components_disjoint);
  const TetgenReadiness one = check_tetgen_ready(m, {});
  EXPECT_TRUE(one.no_self_intersection);
  EXPECT_TRUE(one.components_disjoint);
  EXPECT_EQ(one.closed_manifold, full.closed_manifold);
  EXPECT_EQ(one.folded_edges, full.folded_edges);
  // A degenerate facet is reported in every case, as (t, t).
  TriangleMesh flat = test::tetrahedron();
  flat.vertices.push_back({0.5, 0.0, 0.0});
  flat.vertices.push_back({2.0, 0.0, 0.0});
  flat.triangles.push_back({1, 4, 5});
  EXPECT_EQ(check_tetgen_ready(flat, {}).intersecting_pair, (std::pair<std::uint32_t, std::uint32_t>{4, 4}));
  EXPECT_EQ(check_tetgen_ready(flat, {}).intersecting_pair, check_tetgen_ready(flat).intersecting_pair);
  EXPECT_THROW(check_tetgen_ready(m, {0, 1}), InvalidInputError);
}

TEST(TetgenReady, MeshedSurfacesAreReadyWithTheirTriangulations) {
  // A clean surface labelled as two triangulations (its halves) passes as in the full test.
  const TriangleMesh torus = test::grid_torus(24, 12);
  std::vector<std::uint32_t> half(torus.triangles.size());
  for (std::size_t t = 0; t < half.size(); ++t) half[t] = t < half.size() / 2 ? 0 : 1;
  EXPECT_TRUE(check_tetgen_ready(torus, half).ready());
  EXPECT_TRUE(check_tetgen_ready(torus, {}).ready());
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

// The markers of the boundary faces, by the places of their corners (sorted).
std::map<std::array<std::array<double, 3>, 3>, int> markers_by_place(const TetMesh& tets) {
  std::map<std::array<std::array<double, 3>, 3>, int> markers;
  for (std::size_t f = 0; f < tets.boundary_faces.size(); ++f) {
    std::array<std::array<double, 3>, 3> key;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = tets.vertices[tets.boundary_faces[f][k]];
      key[k] = {p.x, p.y, p.z};
    }
    std::sort(key.begin(), key.end());
    EXPECT_TRUE(markers.emplace(key, tets.boundary_face_marker[f]).second) << "face " << f;
  }
  return markers;
}

TEST(TetgenBridge, BoundaryMarkersArePatchesWithLabels) {
  // The box with a patch per triangle (coplanar neighbours with different markers, which
  // TetGen must keep apart), and the nested tetrahedra with patches across components.
  Labelled box = labelled_box();
  box.labels.patches = 12;
  for (std::uint32_t t = 0; t < 12; ++t) box.labels.facet_patch[t] = t;
  Labelled nested{nested_and_apart(), {}};
  nested.labels.patches = 5;
  for (std::uint32_t t = 0; t < nested.mesh.triangles.size(); ++t)
    nested.labels.facet_patch.push_back(t * 7 % 5);
  for (const Labelled& l : {box, nested}) {
    const SolidRegions regions = find_solid_regions(l.mesh);
    const TetMesh labelled = tetrahedralize(l.mesh, regions, l.labels, {});
    const TetMesh plain = tetrahedralize(l.mesh, regions, {});
    ASSERT_TRUE(compare_boundary(l.mesh, labelled).preserved());
    const auto with_labels = markers_by_place(labelled);
    const auto without = markers_by_place(plain);
    ASSERT_EQ(with_labels.size(), l.mesh.triangles.size());
    for (std::size_t t = 0; t < l.mesh.triangles.size(); ++t) {
      std::array<std::array<double, 3>, 3> key;
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = l.mesh.vertices[l.mesh.triangles[t][k]];
        key[k] = {p.x, p.y, p.z};
      }
      std::sort(key.begin(), key.end());
      ASSERT_TRUE(with_labels.count(key)) << "triangle " << t;
      EXPECT_EQ(with_labels.at(key), int(l.labels.facet_patch[t]) + 1) << "triangle " << t;
      EXPECT_EQ(without.at(key), int(regions.component_of_triangle[t]) + 1) << "triangle " << t;
    }
    EXPECT_EQ(labelled.tetrahedra.size(), plain.tetrahedra.size());
  }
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
