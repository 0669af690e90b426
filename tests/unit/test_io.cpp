// Reading, preparing and writing meshes, and the exact self-intersection check: round trips,
// hand-written binary files, polygon triangulation, repairs, defect-named bad inputs, atomic
// writes, and the shared real meshes.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "io_readers.h"
#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh.h"
#include "test_support.h"

namespace rdmesh {
namespace {

namespace fs = std::filesystem;
using test::concatenate;
using test::grid_torus;
using test::tetrahedron;

// ---------------------------------------------------------------------------------------
// Shapes and helpers.




PolygonSoup soup_of(const TriangleMesh& m) {
  PolygonSoup s;
  s.points = m.vertices;
  for (const auto& t : m.triangles) s.faces.push_back({t[0], t[1], t[2]});
  return s;
}

// The unit cube as six outward quads.
PolygonSoup quad_cube() {
  PolygonSoup s;
  for (int i = 0; i < 8; ++i)
    s.points.push_back({double(i & 1), double((i >> 1) & 1), double(i >> 2)});
  s.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return s;
}

// A prism of height 1 over a counter-clockwise polygon of the plane z = 0: the two caps are
// the polygon itself, the sides are quads.
PolygonSoup prism(const std::vector<std::array<double, 2>>& polygon) {
  PolygonSoup s;
  const std::size_t n = polygon.size();
  for (const auto& p : polygon) s.points.push_back({p[0], p[1], 0});
  for (const auto& p : polygon) s.points.push_back({p[0], p[1], 1});
  std::vector<std::size_t> bottom, top;
  for (std::size_t i = 0; i < n; ++i) {
    bottom.push_back(n - 1 - i);
    top.push_back(n + i);
    const std::size_t j = (i + 1) % n;
    s.faces.push_back({i, j, n + j, n + i});
  }
  s.faces.push_back(bottom);
  s.faces.push_back(top);
  return s;
}

double polygon_area(const std::vector<std::array<double, 2>>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % p.size()];
    a += u[0] * v[1] - v[0] * u[1];
  }
  return a / 2;
}

double polygon_perimeter(const std::vector<std::array<double, 2>>& p) {
  double l = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % p.size()];
    l += std::hypot(v[0] - u[0], v[1] - u[1]);
  }
  return l;
}

Vec3 triangle_normal(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
  const Vec3& a = m.vertices[t[0]];
  return cross(m.vertices[t[1]] - a, m.vertices[t[2]] - a);
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

bool contains(const std::string& text, const std::string& word) {
  return text.find(word) != std::string::npos;
}

// Runs `f` and returns the exception of type E it throws (nullopt, and a failure, otherwise).
template <class E, class F>
std::optional<E> thrown(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception: " << e.what();
    return std::nullopt;
  }
  ADD_FAILURE() << "no exception";
  return std::nullopt;
}

#define EXPECT_MESSAGE_HAS(error, word) \
  EXPECT_TRUE(contains((error).what(), (word))) << "message: " << (error).what()

std::string write_file(const std::string& name, const std::string& bytes) {
  const std::string path = (fs::path(test::temp_dir()) / name).string();
  std::ofstream os(path, std::ios::binary);
  os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

std::string read_file(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

template <class T>
void append_little_endian(std::string& out, T value) {
  const auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(value);
  out.append(bytes.begin(), bytes.end());
}

template <class T>
void append_big_endian(std::string& out, T value) {
  auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(value);
  std::reverse(bytes.begin(), bytes.end());
  out.append(bytes.begin(), bytes.end());
}

// A binary STL of `m`, its count field set to `claimed` (default: the true count).
std::string binary_stl(const TriangleMesh& m, std::string header,
                       std::optional<std::uint32_t> claimed = std::nullopt) {
  header.resize(80, ' ');
  std::string out = header;
  append_little_endian(out, claimed.value_or(std::uint32_t(m.triangles.size())));
  for (const auto& t : m.triangles) {
    const Vec3 n = normalized(triangle_normal(m, t));
    for (double c : {n.x, n.y, n.z}) append_little_endian(out, float(c));
    for (std::uint32_t v : t)
      for (int k = 0; k < 3; ++k) append_little_endian(out, float(m.vertices[v][k]));
    out += std::string(2, '\0');
  }
  return out;
}

// A binary PLY of `m`: float coordinates, little-endian, or double coordinates, big-endian.
std::string binary_ply(const TriangleMesh& m, bool big_endian_doubles) {
  std::string out = "ply\nformat ";
  out += big_endian_doubles ? "binary_big_endian" : "binary_little_endian";
  out +=
      " 1.0\ncomment written by hand\nelement vertex " + std::to_string(m.vertices.size()) + "\n";
  const char* type = big_endian_doubles ? "double" : "float";
  for (const char* c : {"x", "y", "z"}) out += std::string("property ") + type + " " + c + "\n";
  out += "element face " + std::to_string(m.triangles.size()) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : m.vertices)
    for (int k = 0; k < 3; ++k) {
      if (big_endian_doubles)
        append_big_endian(out, p[k]);
      else
        append_little_endian(out, float(p[k]));
    }
  for (const auto& t : m.triangles) {
    out += char(3);
    for (std::uint32_t v : t) {
      if (big_endian_doubles)
        append_big_endian(out, std::int32_t(v));
      else
        append_little_endian(out, std::int32_t(v));
    }
  }
  return out;
}

// A mesh whose coordinates need all 17 digits: a torus and a tetrahedron with awkward values.
TriangleMesh awkward_mesh() {
  TriangleMesh tet;
  tet.vertices = {{0.1, 1.0 / 3.0, -2.0 / 3.0 * 1e-7},
                  {12345.678901234567, 0.2, 1e-300},
                  {-9.87654321e10, std::nextafter(1.0, 2.0), 0.3},
                  {std::numbers::pi, std::numbers::e, std::numbers::sqrt2}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return concatenate(grid_torus(12, 7), tet);
}

// ---------------------------------------------------------------------------------------
// Round trips.

class IoRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(IoRoundTrip, KeepsCoordinatesBitExactAndTriangles) {
  const TriangleMesh mesh = awkward_mesh();
  const std::string path =
      (fs::path(test::temp_dir()) / (std::string("mesh") + GetParam())).string();
  write_mesh(path, mesh);
  const PolygonSoup soup = read_polygon_soup(path);
  ASSERT_EQ(soup.faces.size(), mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    ASSERT_EQ(soup.faces[t].size(), 3u);
    for (int k = 0; k < 3; ++k) {
      const Vec3& read = soup.points.at(soup.faces[t][k]);
      const Vec3& written = mesh.vertices[mesh.triangles[t][k]];
      ASSERT_TRUE(same_bits(read, written)) << "triangle " << t << " corner " << k;
    }
  }
  if (std::string(GetParam()) != ".stl") {
    // Indexed formats keep the vertex numbering too (STL has no shared vertices).
    ASSERT_EQ(soup.points.size(), mesh.vertices.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(soup.faces[t][k], mesh.triangles[t][k]);
  }
  const PreparedInput prepared = prepare_input(soup);
  EXPECT_EQ(prepared.mesh.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(prepared.mesh.triangles.size(), mesh.triangles.size());
}

TEST_P(IoRoundTrip, UpperCaseExtensionWorks) {
  std::string ext = GetParam();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](char c) { return char(std::toupper(c)); });
  const std::string path = (fs::path(test::temp_dir()) / ("mesh" + ext)).string();
  write_mesh(path, tetrahedron());
  EXPECT_EQ(read_polygon_soup(path).faces.size(), 4u);
}

INSTANTIATE_TEST_SUITE_P(IoAllFormats, IoRoundTrip,
                         ::testing::Values(".off", ".obj", ".ply", ".stl"),
                         [](const auto& info) { return std::string(info.param + 1); });

TEST(IoWrite, StlIsAsciiAndPlyStoresDoubles) {
  const std::string dir = test::temp_dir();
  write_mesh(dir + "/m.stl", tetrahedron());
  EXPECT_EQ(read_file(dir + "/m.stl").rfind("solid", 0), 0u);
  write_mesh(dir + "/m.ply", tetrahedron());
  const std::string ply = read_file(dir + "/m.ply");
  EXPECT_TRUE(contains(ply, "property double x"));
  EXPECT_TRUE(contains(ply, "format binary_little_endian"));
}

TEST(IoSharedMeshes, ElephantRoundTripsInEveryFormat) {
  const TriangleMesh elephant = test::load_shared_mesh("elephant.off");
  for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
    const std::string path =
        (fs::path(test::temp_dir()) / (std::string("elephant") + ext)).string();
    write_mesh(path, elephant);
    const TriangleMesh back = prepare_input(read_polygon_soup(path)).mesh;
    ASSERT_EQ(back.triangles.size(), elephant.triangles.size()) << ext;
    ASSERT_EQ(back.vertices.size(), elephant.vertices.size()) << ext;
    for (std::size_t t = 0; t < back.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        ASSERT_TRUE(same_bits(back.vertices[back.triangles[t][k]],
                              elephant.vertices[elephant.triangles[t][k]]))
            << ext << " triangle " << t;
  }
}

// ---------------------------------------------------------------------------------------
// Reading binary files written by hand.

TEST(IoReadBinary, StlWithSharedCornersIsMerged) {
  const std::string path =
      write_file("tet.stl", binary_stl(tetrahedron({0.5, -0.25, 2}), "binary"));
  const PolygonSoup soup = read_polygon_soup(path);
  EXPECT_EQ(soup.faces.size(), 4u);
  const PreparedInput prepared = prepare_input(soup);
  EXPECT_EQ(prepared.mesh.vertices.size(), 4u);
  EXPECT_EQ(prepared.mesh.triangles.size(), 4u);
  const TriangleMesh expected = tetrahedron({0.5, -0.25, 2});
  for (std::size_t t = 0; t < 4; ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(prepared.mesh.vertices[prepared.mesh.triangles[t][k]],
                expected.vertices[expected.triangles[t][k]]);
  EXPECT_GT(analyze_topology(prepared.mesh).components[0].signed_volume, 0);
}

TEST(IoReadBinary, StlWhoseHeaderStartsWithSolidIsStillBinary) {
  // Some exporters write "solid <name>" in the header of binary files.
  const std::string path =
      write_file("solid.stl", binary_stl(tetrahedron(), "solid exported part"));
  const PreparedInput prepared = prepare_input(read_polygon_soup(path));
  EXPECT_EQ(prepared.mesh.vertices.size(), 4u);
  EXPECT_EQ(prepared.mesh.triangles.size(), 4u);
}

TEST(IoReadBinary, PlyLittleEndianFloats) {
  const TriangleMesh tet = tetrahedron({0.5, 0.25, -4});
  const PolygonSoup soup = read_polygon_soup(write_file("tet.ply", binary_ply(tet, false)));
  ASSERT_EQ(soup.points.size(), 4u);
  ASSERT_EQ(soup.faces.size(), 4u);
  for (std::size_t v = 0; v < 4; ++v) EXPECT_EQ(soup.points[v], tet.vertices[v]);
  for (std::size_t t = 0; t < 4; ++t)
    EXPECT_EQ(std::vector<std::size_t>(soup.faces[t].begin(), soup.faces[t].end()),
              (std::vector<std::size_t>{tet.triangles[t][0], tet.triangles[t][1],
                                        tet.triangles[t][2]}));
}

TEST(IoReadBinary, PlyBigEndianDoubles) {
  TriangleMesh tet = tetrahedron();
  tet.vertices[3] = {0.1, 1.0 / 3.0, std::numbers::pi};
  const PolygonSoup soup = read_polygon_soup(write_file("tet_be.ply", binary_ply(tet, true)));
  ASSERT_EQ(soup.points.size(), 4u);
  for (std::size_t v = 0; v < 4; ++v) EXPECT_TRUE(same_bits(soup.points[v], tet.vertices[v]));
  EXPECT_EQ(soup.faces.size(), 4u);
}

TEST(IoReadText, AsciiPlyWithQuads) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
      "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
  const PreparedInput prepared = prepare_input(read_polygon_soup(write_file("cube.ply", ply)));
  EXPECT_EQ(prepared.mesh.triangles.size(), 12u);
  EXPECT_EQ(prepared.repairs.polygons_triangulated, 6u);
}

TEST(IoReadText, OffWithQuadsAndComments) {
  const std::string off =
      "OFF\n# a cube\n8 6 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
      "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
  const PreparedInput prepared = prepare_input(read_polygon_soup(write_file("cube.off", off)));
  EXPECT_EQ(prepared.mesh.triangles.size(), 12u);
  EXPECT_NEAR(analyze_topology(prepared.mesh).components.at(0).signed_volume, 1.0, 1e-12);
}

TEST(IoReadText, ObjWithSlashesAndNegativeIndices) {
  const std::string obj =
      "# tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\n"
      "f 1//1 3//1 2//1\nf 1/1/1 2/1/1 4/1/1\nf -4 -1 -2\nf 2 3 4\n";
  const PreparedInput prepared = prepare_input(read_polygon_soup(write_file("tet.obj", obj)));
  EXPECT_EQ(prepared.mesh.triangles, tetrahedron().triangles);
}

// ---------------------------------------------------------------------------------------
// The fast parsers against CGAL's readers: on every file, the same soup (bit for bit) or the
// same error message. The fast parsers give up on what they do not take, so these also check
// that they give up where they must.

// "ok" and the soup's bits, or "error: " and the message.
std::string outcome(const std::string& path, const detail::ReadOptions& options) {
  try {
    const PolygonSoup soup = detail::read_polygon_soup(path, options);
    std::ostringstream os;
    os << "ok " << soup.points.size() << " points:";
    for (const Vec3& p : soup.points)
      for (int k = 0; k < 3; ++k) os << ' ' << std::bit_cast<std::uint64_t>(p[k]);
    os << " faces:";
    for (auto f : soup.faces) {
      os << " [";
      for (std::size_t v : f) os << ' ' << v;
      os << " ]";
    }
    return os.str();
  } catch (const IoError& e) {
    return std::string("error: ") + e.what();
  }
}

void expect_fast_as_cgal(const std::string& path) {
  const std::string cgal = outcome(path, {.memory_map = true, .fast = false});
  EXPECT_EQ(outcome(path, {.memory_map = true, .fast = true}), cgal) << read_file(path);
  EXPECT_EQ(outcome(path, {.memory_map = false, .fast = true}), cgal);
}

std::string crlf(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out;
}

const char* const kTextCube[] = {
    "OFF\n# a cube\n8 6 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
    "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n",
    "# a cube\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
    "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n",
    "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
    "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
    "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n",
    "solid cube\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 1 0\n"
    "endloop\nendfacet\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\n"
    "vertex 1 0 0\nendloop\nendfacet\nendsolid cube\n"};
const char* const kTextExtensions[] = {".off", ".obj", ".ply", ".stl"};

// The header of an ASCII PLY of three float vertices and one face.
constexpr const char* kAsciiPlyTriangleHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

TEST(IoReadText, CrlfLineEndingsReadAsLf) {
  for (int k = 0; k < 4; ++k) {
    const std::string lf = write_file(std::string("lf") + kTextExtensions[k], kTextCube[k]);
    const std::string cr = write_file(std::string("crlf") + kTextExtensions[k], crlf(kTextCube[k]));
    const std::string a = outcome(lf, {});
    ASSERT_EQ(a.rfind("ok", 0), 0u) << a;
    EXPECT_EQ(outcome(cr, {}), a) << kTextExtensions[k];
    expect_fast_as_cgal(cr);
  }
}

TEST(IoReadText, ObjFaceSyntaxAsCgalReadsIt) {
  // v/vt/vn, v//vn, negative indices counting back from the points so far, comments, groups,
  // and what CGAL makes of oddities: a tab does not separate indices (only ' ' does, after
  // the first), "1.5" reads as 1, a word ends the face.
  const std::string obj =
      "# tetrahedron\r\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvt 0 0\ng part\n"
      "usemtl red\ns off\nf 1//1 3//1 2//1\nf 1/1/1 2/1/1 4/1/1\nf -4 -1 -2\nf 2 3 4\n"
      "f 1\t2\t3\nf 1.5 2 3\nf 1 2 3 word 4\nf +1 2 3\n";
  const std::string path = write_file("syntax.obj", obj);
  const PolygonSoup soup = read_polygon_soup(path);
  ASSERT_EQ(soup.faces.size(), 8u);
  auto face = [&](std::size_t f) {
    return std::vector<std::size_t>(soup.faces[f].begin(), soup.faces[f].end());
  };
  EXPECT_EQ(face(0), (std::vector<std::size_t>{0, 2, 1}));
  EXPECT_EQ(face(2), (std::vector<std::size_t>{0, 3, 2}));
  EXPECT_EQ(face(4), (std::vector<std::size_t>{0}));
  EXPECT_EQ(face(5), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(face(6), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(face(7), (std::vector<std::size_t>{0, 1, 2}));
  expect_fast_as_cgal(path);
}

TEST(IoReadText, NumbersAreReadAsIstreamReadsThem) {
  const std::string head = "OFF\n3 1 0\n";
  const std::string face = "3 0 1 2\n";
  // A leading '+', an underflow to 0 or a subnormal: read, as istream reads them.
  const PolygonSoup soup = read_polygon_soup(write_file(
      "plus.off", head + "+1.5 1e-400 4.9e-324\n.5 -0 1.\n0 0 0\n" + face));
  ASSERT_EQ(soup.points.size(), 3u);
  EXPECT_TRUE(same_bits(soup.points[0], Vec3{1.5, 0.0, 4.9e-324}));
  EXPECT_TRUE(same_bits(soup.points[1], Vec3{0.5, -0.0, 1.0}));
  // Hex after the three coordinates CGAL uses: "0x1p3" is read as 0 then stops the line.
  const PolygonSoup hex =
      read_polygon_soup(write_file("hex.off", head + "0 0 0x1p3\n1 0 0\n0 1 0\n" + face));
  EXPECT_EQ(hex.points[0].z, 0.0);
  // An overflow, "nan", "inf", "+-1" and a hex number that CGAL needs are refused as today
  // (fast_float alone would take the first three).
  for (const char* bad : {"1e400", "nan", "inf", "+-1", "-1e400"}) {
    const std::string path =
        write_file("bad.off", head + "0 0 " + std::string(bad) + "\n1 0 0\n0 1 0\n" + face);
    const auto e = thrown<IoError>([&] { read_polygon_soup(path); });
    ASSERT_TRUE(e) << bad;
    EXPECT_MESSAGE_HAS(*e, "not a valid OFF file");
    expect_fast_as_cgal(path);
  }
  // In ASCII PLY, a float property is read as a float: 1e39 overflows it.
  const std::string ply = kAsciiPlyTriangleHeader;
  EXPECT_THROW(
      read_polygon_soup(write_file("f.ply", ply + "0 0 1e39\n1 0 0\n0 1 0\n3 0 1 2\n")),
      IoError);
  const PolygonSoup rounded =
      read_polygon_soup(write_file("g.ply", ply + "0.1 0 1e38\n1 0 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_EQ(rounded.points[0].x, static_cast<double>(0.1f));
  EXPECT_EQ(rounded.points[0].z, static_cast<double>(1e38f));
}

TEST(IoReadBinary, StlMergesZerosOfBothSignsAndNansAsCgalDoes) {
  TriangleMesh m;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.vertices = {{-0.0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.0, 0, 0}, {nan, 0, 0}, {nan, 0, 0}};
  m.triangles = {{0, 1, 2}, {3, 2, 1}, {4, 5, 1}};
  std::string bytes = binary_stl(m, "binary");
  const std::string path = write_file("zeros.stl", bytes);
  const PolygonSoup soup = read_polygon_soup(path);
  ASSERT_EQ(soup.points.size(), 4u);  // -0 and 0 one point, the NaNs one
  EXPECT_TRUE(same_bits(soup.points[0].x, -0.0));  // the first one seen
  EXPECT_EQ(std::vector<std::size_t>(soup.faces[1].begin(), soup.faces[1].end()),
            (std::vector<std::size_t>{0, 2, 1}));
  EXPECT_EQ(std::vector<std::size_t>(soup.faces[2].begin(), soup.faces[2].end()),
            (std::vector<std::size_t>{3, 3, 1}));
  expect_fast_as_cgal(path);
}

TEST(IoReadBinary, StlOfManyDistinctPointsGrowsTheMergeTable) {
  // 3 × 20000 distinct corners: the table is sized for a closed mesh and must grow.
  TriangleMesh m;
  for (std::uint32_t t = 0; t < 20000; ++t) {
    for (int k = 0; k < 3; ++k) m.vertices.push_back({double(t), double(k), double(t % 7)});
    m.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  const std::string path = write_file("soup.stl", binary_stl(m, "binary"));
  const PolygonSoup soup = read_polygon_soup(path);
  ASSERT_EQ(soup.points.size(), m.vertices.size());
  for (std::size_t t = 0; t < soup.faces.size(); ++t)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(soup.faces[t][k], 3 * t + k);
  expect_fast_as_cgal(path);
}

TEST(IoReadBinary, FileReadIntoABufferWhenNotMapped) {
  const std::string path = write_file("tet.ply", binary_ply(tetrahedron(), true));
  EXPECT_EQ(outcome(path, {.memory_map = false}), outcome(path, {}));
  const std::string empty = write_file("empty.off", "");
  const auto e = thrown<IoError>([&] { detail::read_polygon_soup(empty, {.memory_map = false}); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "the file is empty");
}

// Seeds of every format and dialect, then random edits of them (bytes replaced by ones that
// matter to the parsers, deleted, inserted, the file cut): the fast path must agree.
TEST(IoReadFastAsCgal, SeedsAndTheirMutations) {
  std::vector<std::pair<std::string, std::string>> seeds;  // extension, bytes
  for (int k = 0; k < 4; ++k) {
    seeds.emplace_back(kTextExtensions[k], kTextCube[k]);
    seeds.emplace_back(kTextExtensions[k], crlf(kTextCube[k]));
  }
  const TriangleMesh tet = tetrahedron({0.5, -0.25, 2});
  seeds.emplace_back(".stl", binary_stl(tet, "binary"));
  seeds.emplace_back(".stl", binary_stl(tet, "solid exported"));
  seeds.emplace_back(".ply", binary_ply(tet, false));
  seeds.emplace_back(".ply", binary_ply(tet, true));
  for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
    const std::string path = (fs::path(test::temp_dir()) / (std::string("seed") + ext)).string();
    write_mesh(path, awkward_mesh());
    seeds.emplace_back(ext, read_file(path));
  }
  seeds.emplace_back(".off", "OFF 3 1 0 0 0 0\n1 0 0 # c\n\n0 1 0\n3 0 1 2 255 0 0\n");
  seeds.emplace_back(".off", "COFF\n3 1 0\n0 0 0 1 0 0\n1 0 0 1 0 0\n0 1 0 1 0 0\n3 0 1 2\n");
  seeds.emplace_back(".off", "COFF\n3 2 0\n0 0 0 7\n1 0 0 0.5 0 1 1\n0 1 0 9\n3 0 1 2 3\n3 0 2 1 "
                            "1 0 0\n");
  seeds.emplace_back(".off", "CNOFF\n3 1 0\n0 0 0 0 0 1 2\n1 0 0 0 0 1 2\n0 1 0 0 0 1 2\n3 0 1 2\n");
  seeds.emplace_back(".off", "STCOFF\n3 1 0\n0 0 0 1 1 1 0 0\n1 0 0 1 1 1 1 0\n0 1 0 1 1 1 0 1\n"
                            "3 0 1 2\n");
  seeds.emplace_back(".ply",
                     "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty "
                     "uchar red\nproperty double y\nproperty double z\nelement face 1\nproperty "
                     "list int uint vertex_index\nproperty float q\nend_header\n0 1 0 0\n1 2 0 "
                     "0\n0 3 1 0\n3 0 1 2 0.5\n");
  for (const auto& [ext, bytes] : seeds) expect_fast_as_cgal(write_file("seed" + ext, bytes));

  std::mt19937 rng(20261214);
  const std::string alphabet = " \n\r\t#-+.eE0123456789x/vfacetsolidOFF";
  int mutations = 0;
  for (int round = 0; round < 300; ++round) {
    for (const auto& [ext, seed] : seeds) {
      std::string bytes = seed;
      const int edits = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < edits && !bytes.empty(); ++k) {
        const std::size_t at = rng() % bytes.size();
        switch (rng() % 5) {
          case 0:
            bytes[at] = alphabet[rng() % alphabet.size()];
            break;
          case 1:
            bytes[at] = static_cast<char>(rng());
            break;
          case 2:
            bytes.erase(at, 1 + rng() % 4);
            break;
          case 3:
            bytes.insert(at, 1, alphabet[rng() % alphabet.size()]);
            break;
          default:
            bytes.resize(at);
        }
      }
      const std::string path = write_file("mutant" + ext, bytes);
      SCOPED_TRACE("round " + std::to_string(round) + " " + ext);
      expect_fast_as_cgal(path);
      ++mutations;
      if (HasFailure()) return;
    }
  }
  EXPECT_GT(mutations, 5000);
}

// ---------------------------------------------------------------------------------------
// Files that must be refused with an IoError (and never crash or allocate absurdly).

TEST(IoReadErrors, MissingFile) {
  const auto e = thrown<IoError>([] { read_polygon_soup("/nonexistent/dir/mesh.off"); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "/nonexistent/dir/mesh.off");
  EXPECT_MESSAGE_HAS(*e, "does not exist");
}

TEST(IoReadErrors, UnknownExtensionListsTheSupportedOnes) {
  const std::string path = write_file("mesh.xyz", "0 0 0\n");
  const auto e = thrown<IoError>([&] { read_polygon_soup(path); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "unsupported extension '.xyz'");
  for (const char* ext : {".off", ".obj", ".ply", ".stl"}) EXPECT_MESSAGE_HAS(*e, ext);
  EXPECT_FALSE(is_supported_mesh_extension(path));
  EXPECT_FALSE(is_supported_mesh_extension("mesh"));
  EXPECT_TRUE(is_supported_mesh_extension("a/b.OfF"));
}

TEST(IoReadErrors, DirectoryIsNotAFile) {
  const std::string path = test::temp_dir() + "/folder.off";
  fs::create_directory(path);
  const auto e = thrown<IoError>([&] { read_polygon_soup(path); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "directory");
}

TEST(IoReadErrors, EmptyFile) {
  const std::string path = write_file("empty.stl", "");
  const auto e = thrown<IoError>([&] { read_polygon_soup(path); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "empty");
}

TEST(IoReadErrors, GarbageOff) {
  const std::string path = write_file("garbage.off", "this is not a mesh\n");
  const auto e = thrown<IoError>([&] { read_polygon_soup(path); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "not a valid OFF file");
  EXPECT_MESSAGE_HAS(*e, path);
}

TEST(IoReadErrors, OffHeaderClaimingHugeCountsIsRefusedBeforeAllocating) {
  const std::string path = write_file("huge.off", "OFF\n1000000000 1000000000 0\n0 0 0\n");
  const auto e = thrown<IoError>([&] { read_polygon_soup(path); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "claims 1000000000 vertices");
  const std::string negative = write_file("negative.off", "OFF\n-5 1 0\n0 0 0\n");
  EXPECT_THROW(read_polygon_soup(negative), IoError);
}

TEST(IoReadErrors, OffHeaderClaimingHugeEdgeCountIsRefused) {
  // CGAL's header parser would overflow an int doubling this count (undefined behaviour).
  for (const std::string& off : {std::string("OFF\n3 1 1925967010\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                                 std::string("OFF # comment\n# more\n3 1 1925967010\n")}) {
    const auto e = thrown<IoError>([&] { read_polygon_soup(write_file("edges.off", off)); });
    ASSERT_TRUE(e);
    EXPECT_MESSAGE_HAS(*e, "1925967010 edges");
  }
}

TEST(IoReadErrors, BinaryOffIsRefused) {
  // In Geomview's layout (a color count after each face), which CGAL 5.5 misreads.
  std::string off = "OFF BINARY\n";
  for (std::int32_t n : {4, 4, 0}) append_big_endian(off, n);
  const TriangleMesh tet = tetrahedron();
  for (const Vec3& p : tet.vertices)
    for (int k = 0; k < 3; ++k) append_big_endian(off, float(p[k]));
  for (const auto& t : tet.triangles) {
    append_big_endian(off, std::int32_t(3));
    for (std::uint32_t v : t) append_big_endian(off, std::int32_t(v));
    append_big_endian(off, std::int32_t(0));
  }
  const auto e = thrown<IoError>([&] { read_polygon_soup(write_file("binary.off", off)); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "binary OFF is not supported");
}

// CGAL 5.5's OFF scanner reads a colored line's color at unchecked positions and converts it
// unchecked: each of these crashed rdmesh or read outside the scanner's vector or colormap.
// Each is refused by both paths, naming the line.
TEST(IoReadErrors, ColoredOffLinesTheScannerWouldReadOutOfBoundsAreRefused) {
  const std::string tail = "1 0 0 1 0 0\n0 1 0 1 0 0\n3 0 1 2\n";
  const struct {
    std::string off;
    const char* where;
    const char* problem;
  } cases[] = {
      // The header's last count glued to a letter: vertex 0 is the rest of that line, no
      // number (segfault in File_scanner_OFF::scan_color).
      {"COFF\n3 1 0e 0 0 0 1 0 0\n" + tail, "line 2 (vertex 0)", "has 0 numbers"},
      {"COFF\n3 1 0\n0 0 0 1 0 0\n", "line 4 (vertex 1)", "the file ends early"},
      {"COFF\n3 1 0\n0 0\n" + tail, "line 3 (vertex 0)", "has 2 numbers"},
      {"COFF\n3 1 0\n0 0 0 1 0\n" + tail, "line 3 (vertex 0)", "has 5 numbers"},
      // A color on vertex 0, none on vertex 1: the scanner reads one anyway.
      {"COFF\n3 1 0\n0 0 0 1 0 0\n1 0 0 # no color\n0 1 0 1 0 0\n3 0 1 2\n",
       "line 4 (vertex 1)", "has 3 numbers"},
      {"COFF\n3 1 0\n0 0 0 -5\n1 0 0 2\n0 1 0 2\n3 0 1 2\n", "line 3 (vertex 0)",
       "colormap index -5"},
      {"COFF\n3 1 0\n0 0 0 300 0 0\n" + tail, "line 3 (vertex 0)", "the color 300 0 0"},
      {"COFF\n3 1 0\n0 0 0 0.5 2 0\n" + tail, "line 3 (vertex 0)", "the color 0.5 2 0"},
      {"CNOFF\n3 1 0\n0 0 0 0 0 1 1 0\n" + tail, "line 3 (vertex 0)", "3 normal coordinates"},
      {"STCOFF\n3 1 0\n0 0 0 0.5\n" + tail, "line 3 (vertex 0)", "then 2 texture coordinates"},
      {"STOFF\n3 1 0\n0 0 0 0.5 0.5\n1 0 0 0 1\n0 1 0 1 0\n3 0 1 2\n", "line 3 (vertex 0)",
       "texture coordinates without colors"},
      // Faces: a colormap index whose conversion to int overflows (segfault), a color of 2.
      {"COFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n\n# faces\n3 0 1 2 -1e10\n", "line 8 (face 0)",
       "colormap index -1e+10"},
      {"COFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 0 0 1\n3 0 2 1 5 5\n", "line 7 (face 1)",
       "has 6 numbers"},
      {"COFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 0 0 1\n3 0 2 1\n", "line 7 (face 1)",
       "its corner count, its corners, then a color"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.off);
    const std::string path = write_file("colored.off", c.off);
    for (const bool fast : {true, false}) {
      const auto e = thrown<IoError>([&] { detail::read_polygon_soup(path, {.fast = fast}); });
      ASSERT_TRUE(e);
      EXPECT_MESSAGE_HAS(*e, std::string("corrupt colored OFF file: ") + c.where);
      EXPECT_MESSAGE_HAS(*e, c.problem);
    }
  }
}

// Colors in every form the scanner takes, texture coordinates and normals: read as the plain
// OFF file with the same coordinates and faces, by both paths.
TEST(IoRead, ColoredOffReadsAsPlainOff) {
  const std::string faces = "3 0 1 2\n3 0 2 1\n";
  const PolygonSoup plain =
      read_polygon_soup(write_file("plain.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n" + faces));
  for (const std::string& off : {
           "COFF\n3 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n" + faces,
           "COFF\n3 2 0\n0 0 0 1 0.5 0 0.25\n1 0 0 7\n0 1 0 200 # a colormap index\n" + faces,
           std::string("COFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0.5 0.5 0.5\n3 0 2 1 3\n"),
           "COFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n" + faces,
           "CNOFF\n3 2 0\n0 0 0 0 0 1 9\n1 0 0 0 0 1 9\n0 1 0 0 0 1 9\n" + faces,
           "STCOFF\n3 2 0\n0 0 0 1 1 1 0 0\n1 0 0 1 1 1 1 0\n0 1 0 1 1 1 0 1\n" + faces}) {
    SCOPED_TRACE(off);
    const std::string path = write_file("colored.off", off);
    for (const bool fast : {true, false}) {
      const PolygonSoup soup = detail::read_polygon_soup(path, {.fast = fast});
      EXPECT_EQ(soup.points, plain.points);
      ASSERT_EQ(soup.faces.size(), plain.faces.size());
      for (std::size_t f = 0; f < soup.faces.size(); ++f)
        EXPECT_TRUE(std::equal(soup.faces[f].begin(), soup.faces[f].end(),
                               plain.faces[f].begin(), plain.faces[f].end()));
    }
    expect_fast_as_cgal(path);
  }
}

TEST(IoReadErrors, OffFaceClaimingHugeCornerCountIsRefused) {
  const std::string path =
      write_file("corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n");
  const auto e = thrown<IoError>([&] { read_polygon_soup(path); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "corners in one face");
}

TEST(IoReadErrors, TruncatedBinaryStlClaimingABillionTriangles) {
  std::string bytes = binary_stl(tetrahedron(), "binary", 1000000000u);
  bytes.resize(200);
  const std::string path = write_file("truncated.stl", bytes);
  const auto e = thrown<IoError>([&] { read_polygon_soup(path); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "truncated");
  EXPECT_MESSAGE_HAS(*e, "1000000000 triangles");
}

TEST(IoReadErrors, BinaryStlCutInTheLastTriangle) {
  std::string bytes = binary_stl(tetrahedron(), "binary");
  bytes.resize(bytes.size() - 20);
  const auto e = thrown<IoError>([&] { read_polygon_soup(write_file("cut.stl", bytes)); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "truncated");
}

TEST(IoReadErrors, TooShortForABinaryStl) {
  EXPECT_THROW(read_polygon_soup(write_file("short.stl", "binary junk")), IoError);
}

TEST(IoReadErrors, BrokenAsciiStl) {
  const std::string stl = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
  EXPECT_THROW(read_polygon_soup(write_file("broken.stl", stl)), IoError);
}

TEST(IoReadErrors, TruncatedBinaryPly) {
  for (bool big_endian : {false, true}) {
    std::string bytes = binary_ply(tetrahedron(), big_endian);
    bytes.resize(bytes.size() - 5);
    const auto e = thrown<IoError>([&] { read_polygon_soup(write_file("cut.ply", bytes)); });
    ASSERT_TRUE(e);
    EXPECT_MESSAGE_HAS(*e, "truncated");
  }
  // Cut inside the vertices.
  std::string bytes = binary_ply(tetrahedron(), false);
  bytes.resize(bytes.find("end_header\n") + 11 + 20);
  EXPECT_THROW(read_polygon_soup(write_file("cut2.ply", bytes)), IoError);
}

TEST(IoReadErrors, PlyListLengthBeyondTheFileIsRefusedBeforeAllocating) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list int int vertex_indices\nend_header\n";
  for (int k = 0; k < 9; ++k) append_little_endian(ply, float(k));
  append_little_endian(ply, std::int32_t(2000000000));
  for (int k = 0; k < 3; ++k) append_little_endian(ply, std::int32_t(k));
  const auto e = thrown<IoError>([&] { read_polygon_soup(write_file("list.ply", ply)); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "truncated");
}

TEST(IoReadErrors, PlyWithIntegerCoordinatesIsRefused) {
  // CGAL's reader would dereference a null pointer on this file.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty int x\nproperty int y\n"
      "property int z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const auto e = thrown<IoError>([&] { read_polygon_soup(write_file("int.ply", ply)); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "float or double");
}

TEST(IoReadErrors, PlyHeaderDefects) {
  const std::string start = "ply\nformat ascii 1.0\n";
  for (const std::string& header :
       {std::string("plx\nformat ascii 1.0\nend_header\n"),           // not a PLY file
        start + "property float x\nend_header\n",                     // property first
        start + "element vertex 1\nproperty float3 x\nend_header\n",  // unknown type
        start + "element vertex 1\nproperty float x\n",               // no end_header
        start + "element vertex 2\nend_header\n"}) {                  // no properties
    EXPECT_THROW(read_polygon_soup(write_file("bad.ply", header + "0 0 0\n")), IoError) << header;
  }
}

TEST(IoReadErrors, AsciiPlyWithANanOrAMissingValue) {
  const std::string header = kAsciiPlyTriangleHeader;
  EXPECT_THROW(
      read_polygon_soup(write_file("nan.ply", header + "0 0 nan\n1 0 0\n0 1 0\n3 0 1 2\n")),
      IoError);
  EXPECT_THROW(read_polygon_soup(write_file("short.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n")),
               IoError);
}

// ---------------------------------------------------------------------------------------
// Triangulation of polygons.

TEST(PrepareTriangulation, QuadCubeBecomesTwelveTrianglesClosed) {
  const PreparedInput prepared = prepare_input(quad_cube());
  EXPECT_EQ(prepared.mesh.triangles.size(), 12u);
  EXPECT_EQ(prepared.repairs.polygons_triangulated, 6u);
  EXPECT_EQ(prepared.repairs.zero_area_triangles, 0u);
  const MeshTopology topo = analyze_topology(prepared.mesh);
  EXPECT_TRUE(topo.closed() && topo.manifold() && topo.oriented());
  ASSERT_EQ(topo.components.size(), 1u);
  EXPECT_EQ(topo.components[0].euler_characteristic, 2);
  EXPECT_NEAR(topo.components[0].signed_volume, 1.0, 1e-12);
}

// Checks the prism of `polygon`: closed, the caps' area preserved, no flipped cap triangle.
void expect_good_prism(const std::vector<std::array<double, 2>>& polygon) {
  const std::size_t n = polygon.size();
  const PreparedInput prepared = prepare_input(prism(polygon));
  const TriangleMesh& m = prepared.mesh;
  EXPECT_EQ(m.triangles.size(), 2 * (n - 2) + 2 * n);
  EXPECT_EQ(prepared.repairs.zero_area_triangles, 0u);
  const MeshTopology topo = analyze_topology(m);
  EXPECT_TRUE(topo.closed() && topo.manifold() && topo.oriented());
  const double area = polygon_area(polygon);
  EXPECT_NEAR(topo.components.at(0).signed_volume, area, 1e-12 * area);
  EXPECT_NEAR(surface_area(m), 2 * area + polygon_perimeter(polygon), 1e-12 * area);
  for (double z : {0.0, 1.0}) {
    double cap_area = 0;
    for (const auto& t : m.triangles) {
      if (m.vertices[t[0]].z != z || m.vertices[t[1]].z != z || m.vertices[t[2]].z != z) continue;
      const Vec3 normal = triangle_normal(m, t);
      EXPECT_GT(z == 1.0 ? normal.z : -normal.z, 0.0) << "flipped or flat cap triangle";
      cap_area += 0.5 * std::fabs(normal.z);
    }
    EXPECT_NEAR(cap_area, area, 1e-12 * area) << "cap z = " << z;
  }
}

TEST(PrepareTriangulation, LShapeStartingAtAVertexThatDoesNotSeeTheOthers) {
  // A fan from the first corner (2, 0) would cross the notch at (1, 1).
  expect_good_prism({{2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}, {0, 0}});
}

TEST(PrepareTriangulation, CombAndStar) {
  expect_good_prism({{0, 0},
                     {5, 0},
                     {5, 3},
                     {4, 3},
                     {4, 1},
                     {3, 1},
                     {3, 3},
                     {2, 3},
                     {2, 1},
                     {1, 1},
                     {1, 3},
                     {0, 3}});
  std::vector<std::array<double, 2>> star;
  for (int k = 0; k < 14; ++k) {
    const double r = k % 2 == 0 ? 1.0 : 0.3;
    const double a = 2 * std::numbers::pi * k / 14;
    star.push_back({r * std::cos(a), r * std::sin(a)});
  }
  expect_good_prism(star);
}

TEST(PrepareTriangulation, CollinearCornersAndLargeConvexPolygon) {
  // A square with a corner in the middle of each side.
  expect_good_prism({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}});
  std::vector<std::array<double, 2>> circle;
  for (int k = 0; k < 3000; ++k)
    circle.push_back(
        {std::cos(2 * std::numbers::pi * k / 3000), std::sin(2 * std::numbers::pi * k / 3000)});
  expect_good_prism(circle);
}

TEST(PrepareTriangulation, NonPlanarQuadsAndRepeatedCorners) {
  // Skewed quads: each is triangulated in its best-fit plane.
  PolygonSoup cube = quad_cube();
  cube.points[7] = {1.1, 1.2, 0.9};
  const PreparedInput skewed = prepare_input(cube);
  EXPECT_EQ(skewed.mesh.triangles.size(), 12u);
  EXPECT_TRUE(analyze_topology(skewed.mesh).closed());
  // A triangle written as a quad with a repeated corner.
  PolygonSoup tet = soup_of(tetrahedron());
  ASSERT_EQ(tet.faces.size(), 4u);
  FaceList faces;
  for (std::size_t f = 0; f < 3; ++f) faces.push_back(tet.faces[f]);
  faces.push_back({1, 2, 2, 3});
  tet.faces = std::move(faces);
  const PreparedInput prepared = prepare_input(tet);
  EXPECT_EQ(prepared.mesh.triangles, tetrahedron().triangles);
}

TEST(PrepareErrors, PolygonWithCollinearCornersCannotBeTriangulated) {
  PolygonSoup s;
  s.points = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  s.faces = {{0, 1, 2, 3}};
  const auto e = thrown<InvalidInputError>([&] { prepare_input(s); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "face 0");
  EXPECT_MESSAGE_HAS(*e, "cannot be triangulated");
  EXPECT_EQ(e->face(), 0);
}

TEST(PrepareErrors, SelfOverlappingPolygonsCannotBeTriangulated) {
  // An asymmetric bow tie, and a pentagram (winds twice around its center).
  PolygonSoup bow_tie = soup_of(tetrahedron());
  bow_tie.points.insert(bow_tie.points.end(), {{5, 0, 0}, {6, 1, 0}, {6, 0, 0}, {5, 2, 0}});
  bow_tie.faces.push_back({4, 5, 6, 7});
  const auto e1 = thrown<InvalidInputError>([&] { prepare_input(bow_tie); });
  ASSERT_TRUE(e1);
  EXPECT_MESSAGE_HAS(*e1, "face 4");
  EXPECT_MESSAGE_HAS(*e1, "cannot be triangulated");

  PolygonSoup pentagram;
  for (int k = 0; k < 5; ++k)
    pentagram.points.push_back(
        {std::cos(2 * std::numbers::pi * k / 5), std::sin(2 * std::numbers::pi * k / 5), 0});
  pentagram.faces = {{0, 2, 4, 1, 3}};
  const auto e2 = thrown<InvalidInputError>([&] { prepare_input(pentagram); });
  ASSERT_TRUE(e2);
  EXPECT_MESSAGE_HAS(*e2, "overlaps itself");
}

TEST(PrepareErrors, SelfIntersectingPolygonThatEarClippingAloneWouldAccept) {
  // Found by a random search: without the simplicity check, ear clipping triangulates this
  // heptagon into overlapping triangles.
  PolygonSoup s;
  for (auto [x, y] : {std::pair{1, 4}, {0, 3}, {3, 2}, {0, 5}, {4, 0}, {5, 2}, {4, 3}})
    s.points.push_back({double(x), double(y), 0});
  s.faces = {{0, 1, 2, 3, 4, 5, 6}};
  const auto e = thrown<InvalidInputError>([&] { prepare_input(s); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "cannot be triangulated");
  EXPECT_MESSAGE_HAS(*e, "cross or touch");
}

// ---------------------------------------------------------------------------------------
// Repairs.

TEST(PrepareRepairs, StlLikeSoupOfATetrahedronIsMergedToFourVertices) {
  const TriangleMesh tet = tetrahedron();
  PolygonSoup s;
  for (const auto& t : tet.triangles) {
    s.faces.push_back({s.points.size(), s.points.size() + 1, s.points.size() + 2});
    for (std::uint32_t v : t) s.points.push_back(tet.vertices[v]);
  }
  ASSERT_EQ(s.points.size(), 12u);
  const PreparedInput prepared = prepare_input(s);
  EXPECT_EQ(prepared.mesh.vertices.size(), 4u);
  EXPECT_EQ(prepared.repairs.duplicate_points_merged, 8u);
  EXPECT_EQ(prepared.repairs.unused_points_removed, 0u);
  const MeshTopology topo = analyze_topology(prepared.mesh);
  EXPECT_TRUE(topo.closed() && topo.manifold() && topo.oriented());
  EXPECT_DOUBLE_EQ(topo.components[0].signed_volume, 1.0 / 6.0);
}

TEST(PrepareRepairs, CollapsedDuplicateAndUnusedAreRemovedAndCounted) {
  PolygonSoup s = soup_of(tetrahedron());
  s.points.push_back({7, 7, 7});  // 4: unused
  s.points.push_back({0, 0, 1});  // 5: same as 3
  s.points.push_back({8, 8, 8});  // 6: used only by a collapsed triangle
  s.faces.push_back({1, 3, 2});   // the last triangle, reversed: a duplicate
  s.faces.push_back({0, 1, 3});   // the second triangle again
  s.faces.push_back({3, 5, 6});   // collapses once 5 is merged into 3
  s.faces.push_back({0, 0, 2});   // collapsed as given
  const PreparedInput prepared = prepare_input(s);
  EXPECT_EQ(prepared.mesh.vertices, tetrahedron().vertices);
  EXPECT_EQ(prepared.mesh.triangles, tetrahedron().triangles);
  EXPECT_EQ(prepared.repairs.duplicate_triangles_removed, 2u);
  EXPECT_EQ(prepared.repairs.collapsed_triangles_removed, 2u);
  EXPECT_EQ(prepared.repairs.duplicate_points_merged, 1u);
  EXPECT_EQ(prepared.repairs.unused_points_removed, 2u);
  EXPECT_EQ(prepared.repairs.polygons_triangulated, 0u);
}

TEST(PrepareRepairs, ZeroAreaTrianglesAreKeptAndCounted) {
  // A tetrahedron with a vertex m in the middle of the edge (0, 1), and the flat triangle
  // (0, 1, m) that closes it.
  PolygonSoup s;
  s.points = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 2}, {1, 0, 0}};
  s.faces = {{0, 2, 1}, {0, 4, 3}, {4, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 1, 4}};
  const PreparedInput prepared = prepare_input(s);
  EXPECT_EQ(prepared.repairs.zero_area_triangles, 1u);
  EXPECT_EQ(prepared.mesh.triangles.size(), 6u);
  const MeshTopology topo = analyze_topology(prepared.mesh);
  EXPECT_TRUE(topo.closed() && topo.manifold() && topo.oriented());
}

TEST(PrepareRepairs, ZeroAreaIsDecidedExactly) {
  // (0.5, 0.5 + 2^-53) is off the line through (12, 12) and (24, 24), but the rounded
  // determinant is 0 (Shewchuk's classic example); (0.5, 0.5) is on it.
  for (bool on_line : {false, true}) {
    PolygonSoup s = soup_of(tetrahedron());
    s.points = {
        {0.5, on_line ? 0.5 : 0.5 + std::ldexp(1.0, -53), 0}, {12, 12, 0}, {24, 24, 0}, {0, 0, 1}};
    const PreparedInput prepared = prepare_input(s);
    EXPECT_EQ(prepared.repairs.zero_area_triangles, on_line ? 1u : 0u) << on_line;
  }
}

TEST(PrepareRepairs, OutputIsDeterministic) {
  PolygonSoup s = prism({{2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}, {0, 0}});
  const std::size_t n = s.points.size();
  for (std::size_t v = 0; v < n; ++v) s.points.push_back(s.points[v]);  // duplicates to merge
  for (auto f : s.faces)
    for (std::size_t k = 0; k < f.size(); k += 2) f[k] += n;
  const PreparedInput a = prepare_input(s);
  const PreparedInput b = prepare_input(s);
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(a.repairs.duplicate_points_merged, n);
  EXPECT_EQ(a.mesh.vertices.size(), n);
  EXPECT_TRUE(analyze_topology(a.mesh).closed());
}

// ---------------------------------------------------------------------------------------
// Bad inputs, by defect.

TEST(PrepareErrors, EmptyMesh) {
  const auto e = thrown<InvalidInputError>([] { prepare_input(PolygonSoup{}); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "the mesh is empty");
  PolygonSoup no_faces;
  no_faces.points = {{0, 0, 0}};
  const auto e2 = thrown<InvalidInputError>([&] { prepare_input(no_faces); });
  ASSERT_TRUE(e2);
  EXPECT_MESSAGE_HAS(*e2, "the mesh is empty");
  PolygonSoup all_collapsed;
  all_collapsed.points = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}};
  all_collapsed.faces = {{0, 1, 2}};
  const auto e3 = thrown<InvalidInputError>([&] { prepare_input(all_collapsed); });
  ASSERT_TRUE(e3);
  EXPECT_MESSAGE_HAS(*e3, "the mesh is empty");
}

TEST(PrepareErrors, NanCoordinate) {
  PolygonSoup s = soup_of(tetrahedron());
  s.points[2].y = std::nan("");
  const auto e = thrown<InvalidInputError>([&] { prepare_input(s); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "vertex 2");
  EXPECT_MESSAGE_HAS(*e, "NaN");
  EXPECT_MESSAGE_HAS(*e, "(0, nan, 0)");
  EXPECT_EQ(e->vertex(), 2);
}

TEST(PrepareErrors, InfiniteCoordinate) {
  PolygonSoup s = soup_of(tetrahedron());
  s.points[3].x = -std::numeric_limits<double>::infinity();
  const auto e = thrown<InvalidInputError>([&] { prepare_input(s); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "vertex 3");
  EXPECT_MESSAGE_HAS(*e, "infinite");
  EXPECT_MESSAGE_HAS(*e, "-inf");
  EXPECT_EQ(e->vertex(), 3);
}

TEST(PrepareErrors, NonFiniteCoordinatesFromABinaryStl) {
  // Text readers refuse "1e999" and "nan" as numbers; binary files carry them as they are.
  for (double bad : {std::numeric_limits<double>::infinity(), std::nan("")}) {
    TriangleMesh tet = tetrahedron();
    tet.vertices[2].x = bad;
    const std::string path = write_file("bad.stl", binary_stl(tet, "binary"));
    const auto e = thrown<InvalidInputError>([&] { prepare_input(read_polygon_soup(path)); });
    ASSERT_TRUE(e);
    EXPECT_MESSAGE_HAS(*e, std::isnan(bad) ? "NaN" : "infinite");
  }
}

TEST(PrepareErrors, IndexOutOfRange) {
  PolygonSoup s = soup_of(tetrahedron());
  s.faces[1][2] = 17;
  const auto e = thrown<InvalidInputError>([&] { prepare_input(s); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "face 1");
  EXPECT_MESSAGE_HAS(*e, "vertex 17");
  EXPECT_MESSAGE_HAS(*e, "out of range");
  EXPECT_EQ(e->face(), 1);
  EXPECT_EQ(e->vertex(), 17);
}

TEST(PrepareErrors, FaceWithTwoCorners) {
  PolygonSoup s = soup_of(tetrahedron());
  s.faces.push_back({0, 1});
  const auto e = thrown<InvalidInputError>([&] { prepare_input(s); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "face 4 has 2 corners");
  EXPECT_EQ(e->face(), 4);
}

TEST(PrepareErrors, OpenSurfaceGivesItsBorderEdgeCountInInputNumbers) {
  PolygonSoup s;
  s.points = {{9, 9, 9}, {8, 8, 8}};  // unused, so that input and mesh numbers differ
  const PolygonSoup cube = quad_cube();
  s.points.insert(s.points.end(), cube.points.begin(), cube.points.end());
  for (auto f : cube.faces) {
    std::vector<std::size_t> face(f.begin(), f.end());
    for (auto& v : face) v += 2;
    s.faces.push_back(face);
  }
  s.faces.pop_back();  // a square hole
  const auto e = thrown<InvalidInputError>([&] { prepare_input(s); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "the surface is open: 4 border edges");
  EXPECT_MESSAGE_HAS(*e, "closed surfaces");
  // The hole is the face {1, 3, 7, 5} of the cube, {3, 5, 9, 7} in the input; its first edge
  // is (3, 5), which now borders the face 0 only.
  EXPECT_MESSAGE_HAS(*e, "between vertices 3 and 5");
  EXPECT_EQ(e->vertex(), 3);
  EXPECT_EQ(e->face(), 0);
}

TEST(PrepareErrors, NonManifoldEdge) {
  // Two tetrahedra on one edge: four triangles around it.
  TriangleMesh m = tetrahedron();
  m.vertices.push_back({0, -1, 0});
  m.vertices.push_back({0, 0, -1});
  // The second tetrahedron (0, 1, 4, 5), closed and oriented.
  for (std::array<std::uint32_t, 3> t :
       std::vector<std::array<std::uint32_t, 3>>{{0, 1, 4}, {0, 5, 1}, {0, 4, 5}, {1, 5, 4}})
    m.triangles.push_back(t);
  const auto e = thrown<InvalidInputError>([&] { prepare_input(soup_of(m)); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "1 edge is shared by three or more triangles");
  EXPECT_MESSAGE_HAS(*e, "between vertices 0 and 1");
  EXPECT_MESSAGE_HAS(*e, "shared by 4 triangles");
  // The solid mode takes the edge as part of the soup (issue 30, point 5).
  PrepareOptions solid;
  solid.solid = true;
  const TriangleMesh taken = prepare_input(soup_of(m), solid).mesh;
  EXPECT_EQ(analyze_topology(taken).non_manifold_edges, 1u);
  EXPECT_EQ(taken.triangles.size(), 8u);
}

// ---------------------------------------------------------------------------------------
// Writing: atomic, and never leaving a partial or damaged file.

std::vector<std::string> directory_entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(IoWrite, IntoAMissingDirectoryFailsAndCreatesNothing) {
  const std::string dir = test::temp_dir();
  const std::string path = dir + "/missing/mesh.off";
  const auto e = thrown<IoError>([&] { write_mesh(path, tetrahedron()); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, path);
  EXPECT_MESSAGE_HAS(*e, "does not exist");
  EXPECT_TRUE(directory_entries(dir).empty());
}

TEST(IoWrite, UnsupportedExtensionWritesNothing) {
  const std::string dir = test::temp_dir();
  const auto e = thrown<IoError>([&] { write_mesh(dir + "/mesh.vtk", tetrahedron()); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "unsupported extension");
  EXPECT_TRUE(directory_entries(dir).empty());
}

TEST(IoWrite, OverTheTargetReplacesItAndLeavesNoTemporaryFile) {
  const std::string dir = test::temp_dir();
  const std::string path = dir + "/mesh.off";
  write_text_file_atomically(path, "old content\n");
  EXPECT_EQ(read_file(path), "old content\n");
  write_mesh(path, tetrahedron());
  EXPECT_EQ(read_polygon_soup(path).faces.size(), 4u);
  EXPECT_EQ(directory_entries(dir), std::vector<std::string>{"mesh.off"});
  write_text_file_atomically(path, "new");
  EXPECT_EQ(read_file(path), "new");
  EXPECT_EQ(directory_entries(dir), std::vector<std::string>{"mesh.off"});
}

TEST(IoWrite, ToADirectoryPathFails) {
  const std::string dir = test::temp_dir();
  fs::create_directory(dir + "/taken.off");
  EXPECT_THROW(write_mesh(dir + "/taken.off", tetrahedron()), IoError);
  EXPECT_THROW(write_text_file_atomically(dir + "/", "x"), IoError);
  EXPECT_EQ(directory_entries(dir), std::vector<std::string>{"taken.off"});
}

// Lowers the file size limit of the process for one scope, so that writes fail midway
// (as on a full disk) even when running as root.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);  // else the write kills the process
    rlimit lowered = old_;
    lowered.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &lowered);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

TEST(IoWrite, FailureMidwayLeavesTheExistingTargetUntouched) {
  const std::string dir = test::temp_dir();
  const TriangleMesh big = grid_torus(200, 100);  // several MB in every format
  for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
    const std::string path = dir + "/mesh" + ext;
    write_text_file_atomically(path, "precious");
    {
      FileSizeLimit limit(64 * 1024);
      const auto e = thrown<IoError>([&] { write_mesh(path, big); });
      ASSERT_TRUE(e) << ext;
      EXPECT_MESSAGE_HAS(*e, path);
    }
    EXPECT_EQ(read_file(path), "precious") << ext;
  }
  EXPECT_EQ(directory_entries(dir),
            (std::vector<std::string>{"mesh.obj", "mesh.off", "mesh.ply", "mesh.stl"}));
}

TEST(IoWrite, MeshWithBadIndexOrNanIsRefusedBeforeWriting) {
  const std::string dir = test::temp_dir();
  TriangleMesh bad_index = tetrahedron();
  bad_index.triangles[0][1] = 4;
  EXPECT_THROW(write_mesh(dir + "/a.stl", bad_index), IoError);
  TriangleMesh nan = tetrahedron();
  nan.vertices[1].z = std::nan("");
  EXPECT_THROW(write_mesh(dir + "/b.stl", nan), IoError);
  EXPECT_TRUE(directory_entries(dir).empty());
}

// ---------------------------------------------------------------------------------------
// Exact self-intersection check.

// The smallest intersecting pair by brute force: every pair of triangles on its own.
std::optional<std::pair<std::uint32_t, std::uint32_t>> brute_force(const TriangleMesh& m) {
  for (std::uint32_t i = 0; i < m.triangles.size(); ++i)
    for (std::uint32_t j = i + 1; j < m.triangles.size(); ++j) {
      TriangleMesh two;
      two.vertices = m.vertices;
      two.triangles = {m.triangles[i], m.triangles[j]};
      if (find_self_intersection(two)) return std::pair{i, j};
    }
  return std::nullopt;
}

TEST(ExactCrossing, SheetsThroughEachOtherCrossTouchingDoesNot) {
  // Two tori overlapping: their sheets pass through each other.
  TriangleMesh a = test::grid_torus(32, 16, 1.0, 0.3), b = a;
  for (Vec3& p : b.vertices) p.x += 0.7;
  EXPECT_TRUE(find_crossing(test::concatenate(a, b)).has_value());
  // A vertex on another triangle's edge (a T-junction) touches without crossing: the full
  // self-intersection test reports it, the crossing test does not.
  TriangleMesh t;
  t.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 0, 0}, {1, -1, 1}, {1, -1, -1}};
  t.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_TRUE(find_self_intersection(t).has_value());
  EXPECT_FALSE(find_crossing(t).has_value());
  // The same but pushed through: now it crosses.
  t.vertices[3] = {1, 0.5, 0};
  t.vertices[4] = {1, 0.5, 1};
  t.vertices[5] = {1, 0.5, -1};
  t.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_FALSE(find_crossing(t).has_value());  // (3,4,5) is degenerate: collinear
  t.vertices[3] = {0.5, 0.5, -1};
  t.vertices[4] = {0.6, 0.6, 1};
  t.vertices[5] = {3, 3, 1};
  EXPECT_TRUE(find_crossing(t).has_value());
  // Triangles sharing a corner (by index): the edges at that corner cannot pierce, the edge
  // opposite it can.
  TriangleMesh fan;
  fan.vertices = {{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {1, 1, -1}, {1, 1, 1}};
  fan.triangles = {{0, 1, 2}, {0, 3, 4}};
  EXPECT_TRUE(find_crossing(fan).has_value());
  fan.vertices[3] = {1, 1, 0.5};  // the opposite edge now stays above the first triangle
  EXPECT_FALSE(find_crossing(fan).has_value());
}

// An icosphere and its copy shifted along x meet without any edge piercing a triangle's
// interior: no crossing, but a contact between the two components, which the combined
// query reports; within one component the T-junction touch above is still not reported.
TEST(ExactCrossing, ShiftedCopiesMeetBetweenComponentsWithoutCrossing) {
  const TriangleMesh two = test::concatenate(test::icosphere(2), test::icosphere(2, {0.5, 0, 0}));
  const std::vector<std::uint32_t> component = component_ids(two);
  EXPECT_FALSE(find_crossing(two).has_value());
  const auto pair = find_crossing_or_contact_between_groups(two, component);
  ASSERT_TRUE(pair);
  EXPECT_NE(component[pair->first], component[pair->second]);
  EXPECT_EQ(pair, find_intersection_between_groups(two, component));
  TriangleMesh t;
  t.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 0, 0}, {1, -1, 1}, {1, -1, -1}};
  t.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_FALSE(find_crossing_or_contact_between_groups(t, {0, 0}).has_value());
  EXPECT_TRUE(find_crossing_or_contact_between_groups(t, {0, 1}).has_value());
  EXPECT_THROW(find_crossing_or_contact_between_groups(t, {0}), InvalidInputError);
}

// A crossing within a group counts under a depth tolerance only when it is deeper: here an
// edge from 1e-6 below a triangle to far above it, through its interior (0.3 from its
// edges), crosses it by 1e-6. Across groups a contact counts whatever the tolerance.
TEST(ExactCrossing, AShallowCrossingCountsOnlyBelowItsDepth) {
  constexpr double depth = 1e-6;
  TriangleMesh t;
  t.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, -depth}, {0.3, 0.3, 1}, {2, 2, 1}};
  t.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_TRUE(find_crossing_or_contact_between_groups(t, {0, 0}).has_value());
  EXPECT_TRUE(find_crossing_or_contact_between_groups(t, {0, 0}, 0.1 * depth).has_value());
  EXPECT_FALSE(find_crossing_or_contact_between_groups(t, {0, 0}, 10 * depth).has_value());
  EXPECT_TRUE(find_crossing_or_contact_between_groups(t, {0, 1}, 10 * depth).has_value());
  // Deep below the plane but 1e-6 inside an edge of the triangle: shallow too.
  t.vertices[3] = {0.3, depth, -1};
  t.vertices[4] = {0.3, depth, 1};
  t.vertices[5] = {0.3, -2, 1};
  EXPECT_TRUE(find_crossing_or_contact_between_groups(t, {0, 0}, 0.1 * depth).has_value());
  EXPECT_FALSE(find_crossing_or_contact_between_groups(t, {0, 0}, 10 * depth).has_value());
}

TEST(ExactSelfIntersection, OverlappingTetrahedraCross) {
  const TriangleMesh m = concatenate(tetrahedron(), tetrahedron({0.25, 0.25, 0.25}));
  const auto pair = find_self_intersection(m);
  ASSERT_TRUE(pair);
  EXPECT_LT(pair->first, 4u);
  EXPECT_GE(pair->second, 4u);
  EXPECT_EQ(pair, brute_force(m));  // the smallest pair, whatever the box order
}

TEST(ExactSelfIntersection, AnswerIsTheSmallestPairWhateverTheOrder) {
  // A chain of overlapping tetrahedra: many intersecting pairs, reported by the box
  // intersection in an order unrelated to their numbers.
  TriangleMesh chain;
  for (int k = 0; k < 6; ++k) chain = concatenate(chain, tetrahedron({0.3 * k, 0.2 * k, 0.1 * k}));
  for (bool reversed : {false, true}) {
    TriangleMesh m = chain;
    if (reversed) std::reverse(m.triangles.begin(), m.triangles.end());
    const auto pair = find_self_intersection(m);
    ASSERT_TRUE(pair);
    EXPECT_EQ(pair, brute_force(m)) << "reversed " << reversed;
  }
}

TEST(ExactSelfIntersection, AcrossGroupsFindsWhatTheBoxIntersectionFinds) {
  // Random triangles of sizes from 1e-6 to 2 (a ratio CAD parts have), clustered so that
  // small ones sit next to and inside large ones: with every triangle its own group, the
  // grid's candidates must give find_self_intersection's answer, the brute force's, on one
  // thread and on two; with groups of ten (the smallest pair put in one), the smallest pair
  // across groups.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> at(0.0, 1.0), unit(-1.0, 1.0), exponent(-6.0, 0.3);
  for (int round = 0; round < 6; ++round) {
    TriangleMesh m;
    for (int k = 0; k < 60; ++k) {
      const double size = std::pow(10.0, exponent(rng));
      const Vec3 c{at(rng), at(rng), 0.1 * at(rng)};
      const auto base = static_cast<std::uint32_t>(m.vertices.size());
      for (int i = 0; i < 3; ++i) m.vertices.push_back(c + size * Vec3{unit(rng), unit(rng), unit(rng)});
      m.triangles.push_back({base, base + 1, base + 2});
    }
    std::vector<std::uint32_t> own(m.triangles.size()), tens(m.triangles.size());
    for (std::uint32_t t = 0; t < own.size(); ++t) {
      own[t] = t;
      tens[t] = t / 10;
    }
    const auto expected = brute_force(m);
    ASSERT_TRUE(expected) << "round " << round << ": no intersection, no test";
    tens[expected->second] = tens[expected->first];  // the smallest pair is not across
    // The smallest pair of different groups by brute force.
    std::optional<std::pair<std::uint32_t, std::uint32_t>> across;
    for (std::uint32_t i = 0; i < m.triangles.size() && !across; ++i)
      for (std::uint32_t j = i + 1; j < m.triangles.size() && !across; ++j) {
        TriangleMesh two;
        two.vertices = m.vertices;
        two.triangles = {m.triangles[i], m.triangles[j]};
        if (tens[i] != tens[j] && find_self_intersection(two)) across = std::pair{i, j};
      }
    ASSERT_TRUE(across) << "round " << round << ": nothing across groups, no test";
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      EXPECT_EQ(find_self_intersection_across_groups(m, own), expected) << "round " << round;
      EXPECT_EQ(find_self_intersection(m), expected) << "round " << round;
      EXPECT_EQ(find_self_intersection_across_groups(m, tens), across) << "round " << round;
      EXPECT_EQ(find_intersection_between_groups(m, tens), across) << "round " << round;
    }
  }
}

TEST(ExactSelfIntersection, SameSmallestPairOnOneThreadAndOnTwo) {
  // Randomly placed tetrahedra, many of them overlapping: with two threads the candidate
  // pairs are tested concurrently, and the answer must still be the smallest pair.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> at(0.0, 3.0);
  for (int round = 0; round < 4; ++round) {
    TriangleMesh m;
    for (int k = 0; k < 30; ++k) m = concatenate(m, tetrahedron({at(rng), at(rng), at(rng)}));
    std::vector<std::uint32_t> group(m.triangles.size());
    for (std::size_t t = 0; t < group.size(); ++t) group[t] = static_cast<std::uint32_t>(t / 4);
    std::optional<std::pair<std::uint32_t, std::uint32_t>> one[3], two[3];
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      auto& out = threads == 1 ? one : two;
      out[0] = find_self_intersection(m);
      out[1] = find_crossing(m);
      out[2] = find_crossing_or_contact_between_groups(m, group);
    }
    ASSERT_TRUE(one[0]) << "round " << round;
    EXPECT_EQ(one[0], brute_force(m)) << "round " << round;
    for (int q = 0; q < 3; ++q) EXPECT_EQ(one[q], two[q]) << "round " << round << " query " << q;
  }
}

TEST(ExactSelfIntersection, CleanClosedMeshesHaveNone) {
  EXPECT_FALSE(find_self_intersection(grid_torus(24, 12)));
  EXPECT_FALSE(find_self_intersection(tetrahedron()));
  EXPECT_FALSE(find_self_intersection(prepare_input(quad_cube()).mesh));
  EXPECT_FALSE(find_self_intersection(concatenate(tetrahedron(), tetrahedron({1.5, 0, 0}))));
}

TEST(ExactSelfIntersection, SharedVertexIsNotAnIntersectionButTouchingIs) {
  // Two tetrahedra sharing the vertex 0 (the second reflected through it).
  TriangleMesh m = tetrahedron();
  for (std::uint32_t v = 1; v < 4; ++v) m.vertices.push_back(-m.vertices[v]);
  for (std::size_t t = 0; t < 4; ++t) {
    auto tri = m.triangles[t];
    for (auto& v : tri) v = v == 0 ? 0 : v + 3;
    m.triangles.push_back({tri[0], tri[2], tri[1]});
  }
  EXPECT_FALSE(find_self_intersection(m));
  // The same contact through two distinct vertices at the same place is a touch.
  const TriangleMesh touching = concatenate(tetrahedron(), tetrahedron({1, 0, 0}));
  EXPECT_TRUE(find_self_intersection(touching));
}

TEST(ExactSelfIntersection, TrianglesOnASharedEdgeOverlapOnlyWhenFolded) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, 0.5, 0}, {0.5, -1, 0}, {0.5, 1, 1}};
  m.triangles = {{0, 1, 2}, {1, 0, 4}};  // flat, on both sides of the edge: fine
  EXPECT_FALSE(find_self_intersection(m));
  m.triangles = {{0, 1, 2}, {1, 0, 5}};  // a dihedral angle: fine
  EXPECT_FALSE(find_self_intersection(m));
  m.triangles = {{0, 1, 2}, {1, 0, 3}};  // folded onto each other
  EXPECT_EQ(find_self_intersection(m), (std::pair<std::uint32_t, std::uint32_t>{0, 1}));
}

TEST(ExactSelfIntersection, SharedVertexWithACrossing) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 1, -1}, {1, 1, 1}};
  m.triangles = {{0, 1, 2}, {0, 3, 4}};  // the second pierces the first along (0,0)-(1,1)
  EXPECT_TRUE(find_self_intersection(m));
  m.vertices[3] = {3, 3, -1};
  m.vertices[4] = {3, 3, 1};  // now it passes beyond the hypotenuse... still through it
  EXPECT_TRUE(find_self_intersection(m));
  m.vertices[3] = {-1, -2, 1};
  m.vertices[4] = {-2, -1, 1};  // only the shared vertex
  EXPECT_FALSE(find_self_intersection(m));
}

TEST(ExactSelfIntersection, DegenerateTriangleIsReportedWithItself) {
  TriangleMesh m = tetrahedron();
  m.vertices.push_back({0.5, 0, 0});
  m.triangles.push_back({0, 1, 4});
  EXPECT_EQ(find_self_intersection(m), (std::pair<std::uint32_t, std::uint32_t>{4, 4}));
}

// ---------------------------------------------------------------------------------------
// The shared real meshes (see their README.md).

struct SharedMesh {
  const char* name;
  std::size_t vertices;
  std::size_t facets;
  std::size_t components;
  int euler;
};

constexpr SharedMesh kClosedMeshes[] = {
    {"anchor.off", 519, 1050, 1, -6},     {"pinion.off", 650, 1300, 1, 0},
    {"cube-meshed.off", 866, 1728, 1, 2}, {"sphere966.off", 926, 1848, 1, 2},
    {"handle.off", 1165, 2326, 1, 2},     {"hand.off", 1197, 2390, 1, 2},
    {"blobby.off", 2027, 4050, 1, 2},     {"bones.off", 2154, 4204, 26, 52},
    {"elephant.off", 2775, 5558, 1, -4},  {"knot1.off", 3200, 6400, 1, 0},
    {"femur.off", 3897, 7798, 1, -2},     {"fandisk.off", 6475, 12946, 1, 2},
    {"cheese.off", 8629, 17786, 1, -264},
};

TEST(PrepareSharedMeshes, CountsMatchTheReadme) {
  for (const SharedMesh& expected : kClosedMeshes) {
    SCOPED_TRACE(expected.name);
    const PreparedInput prepared = prepare_input(read_polygon_soup(test::mesh_path(expected.name)));
    const TriangleMesh& m = prepared.mesh;
    EXPECT_EQ(m.vertices.size(), expected.vertices);
    EXPECT_EQ(m.triangles.size(), expected.facets);
    const MeshTopology topo = analyze_topology(m);
    EXPECT_EQ(topo.components.size(), expected.components);
    int chi = 0;
    for (const ComponentTopology& c : topo.components) {
      chi += c.euler_characteristic;
      EXPECT_TRUE(c.closed_manifold());
      EXPECT_GT(c.signed_volume, 0.0);
    }
    EXPECT_EQ(chi, expected.euler);
    EXPECT_TRUE(topo.manifold() && topo.oriented());
    EXPECT_EQ(
        prepared.repairs.duplicate_points_merged + prepared.repairs.duplicate_triangles_removed +
            prepared.repairs.collapsed_triangles_removed + prepared.repairs.unused_points_removed,
        0u);
  }
}

TEST(PrepareSharedMeshes, MeshWithBorderIsRefusedAsOpen) {
  const auto e = thrown<InvalidInputError>([] { test::load_shared_mesh("mesh_with_border.off"); });
  ASSERT_TRUE(e);
  EXPECT_MESSAGE_HAS(*e, "the surface is open: 80 border edges");
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

TEST(ExactSharedMeshes, BonesSelfIntersectsAndTheCleanMeshesDoNot) {
  // The whole table takes about 0.2 s (2 cores, Release), so every mesh is checked.
  const auto start = std::chrono::steady_clock::now();
  const auto bones = find_self_intersection(test::load_shared_mesh("bones.off"));
  EXPECT_TRUE(bones);
  for (const SharedMesh& m : kClosedMeshes) {
    if (std::string(m.name) == "bones.off") continue;
    EXPECT_FALSE(find_self_intersection(test::load_shared_mesh(m.name))) << m.name;
  }
  RecordProperty("milliseconds", std::to_string(milliseconds_since(start)));
}

}  // namespace
}  // namespace rdmesh
