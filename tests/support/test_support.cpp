#include "test_support.h"

#include "rdmesh/verify.h"

#include "rdmesh/certify.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/mesh_oracles.h"

#include <array>
#include <map>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unordered_map>
#include <memory>
#include <numbers>
#include <sstream>

namespace fs = std::filesystem;

namespace rdmesh::test {

std::string meshes_dir() {
  if (const char* env = std::getenv("RDMESH_MESHES_DIR"); env && fs::is_directory(env))
    return env;
  if (fs::is_directory(RDMESH_MESHES_DIR)) return RDMESH_MESHES_DIR;
  if (fs::is_directory("/work/shared/meshes")) return "/work/shared/meshes";
  ADD_FAILURE() << "shared meshes not found: set RDMESH_MESHES_DIR (configured: "
                << RDMESH_MESHES_DIR << ")";
  return RDMESH_MESHES_DIR;
}

std::string mesh_path(const std::string& name) { return (fs::path(meshes_dir()) / name).string(); }

TriangleMesh tetrahedron(Vec3 offset, double size) {
  TriangleMesh m;
  m.vertices = {offset, offset + Vec3{size, 0, 0}, offset + Vec3{0, size, 0},
                offset + Vec3{0, 0, size}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

TriangleMesh grid_torus(int n, int m, double big_r, double small_r) {
  TriangleMesh t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * std::numbers::pi * i / n;
      const double v = 2 * std::numbers::pi * j / m;
      t.vertices.push_back({(big_r + small_r * std::cos(v)) * std::cos(u),
                            (big_r + small_r * std::cos(v)) * std::sin(u), small_r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return std::uint32_t(((i % n) * m) + (j % m)); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      t.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return t;
}

TriangleMesh icosphere(int levels, Vec3 centre, Vec3 axes) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  m.vertices = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> middle;
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = middle.find(key);
      if (it != middle.end()) return it->second;
      m.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
      return middle[key] = static_cast<std::uint32_t>(m.vertices.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> finer;
    for (const auto& t : m.triangles) {
      const std::uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      finer.push_back({t[0], ab, ca});
      finer.push_back({t[1], bc, ab});
      finer.push_back({t[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    m.triangles = std::move(finer);
  }
  for (Vec3& v : m.vertices) {
    const Vec3 u = v / norm(v);
    v = centre + Vec3{axes.x * u.x, axes.y * u.y, axes.z * u.z};
  }
  return m;
}

TriangleMesh blade_prism(double deg) {
  const double a = deg * std::numbers::pi / 180.0;
  TriangleMesh wedge;
  wedge.vertices = {{0, 0, 0}, {1, 0, 0}, {std::cos(a), std::sin(a), 0},
                    {0, 0, 1}, {1, 0, 1}, {std::cos(a), std::sin(a), 1}};
  wedge.triangles = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3},
                     {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}};
  return wedge;
}

std::size_t crack_around_vertex(TriangleMesh& mesh, std::uint32_t v, const Vec3& offset) {
  std::map<std::uint32_t, std::uint32_t> copy;
  for (auto& t : mesh.triangles) {
    if (std::find(t.begin(), t.end(), v) == t.end()) continue;
    for (std::uint32_t& u : t) {
      if (!copy.count(u)) {
        copy[u] = static_cast<std::uint32_t>(mesh.vertices.size());
        mesh.vertices.push_back(mesh.vertices[u] + offset);
      }
      u = copy[u];
    }
  }
  return copy.size();
}

TriangleMesh rotated(TriangleMesh m, Vec3 axis, double angle, Vec3 shift) {
  axis = normalized(axis);
  const double c = std::cos(angle), s = std::sin(angle);
  for (Vec3& v : m.vertices)
    v = c * v + s * cross(axis, v) + (1 - c) * dot(axis, v) * axis + shift;
  return m;
}


// A cylinder of radius 1 around z from z = 0 to `height`: `around` facets round, `rows` rows
// up, with a fan cap at each end when `caps`; outward oriented.
TriangleMesh cylinder(int around, int rows, double height, bool caps) {
  TriangleMesh m;
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * std::numbers::pi * i / around;
      m.vertices.push_back({std::cos(a), std::sin(a), height * j / rows});
    }
  const auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * around + (i % around)); };
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < around; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  if (caps) {
    const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back({0, 0, 0});
    const auto top = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back({0, 0, height});
    for (int i = 0; i < around; ++i) {
      m.triangles.push_back({bottom, id(i + 1, 0), id(i, 0)});
      m.triangles.push_back({top, id(i, rows), id(i + 1, rows)});
    }
  }
  return m;
}


// The upper half of the unit sphere: a pole and `rings` rings of `around` vertices down to
// the equator; outward oriented, open along the equator.
TriangleMesh half_sphere(int around, int rings) {
  TriangleMesh m;
  m.vertices.push_back({0, 0, 1});
  for (int j = 1; j <= rings; ++j) {
    const double polar = 0.5 * std::numbers::pi * j / rings;
    for (int i = 0; i < around; ++i) {
      const double a = 2 * std::numbers::pi * i / around;
      m.vertices.push_back({std::sin(polar) * std::cos(a), std::sin(polar) * std::sin(a), std::cos(polar)});
    }
  }
  const auto id = [&](int i, int j) { return static_cast<std::uint32_t>(1 + (j - 1) * around + (i % around)); };
  for (int i = 0; i < around; ++i) m.triangles.push_back({0, id(i, 1), id(i + 1, 1)});
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < around; ++i) {
      m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return m;
}


TriangleMesh cone(int around, double height) {
  TriangleMesh m;
  m.vertices.push_back({0, 0, height});  // the apex
  m.vertices.push_back({0, 0, 0});       // the base's centre
  for (int i = 0; i < around; ++i) {
    const double a = 2 * std::numbers::pi * i / around;
    m.vertices.push_back({std::cos(a), std::sin(a), 0});
  }
  const auto rim = [&](int i) { return static_cast<std::uint32_t>(2 + i % around); };
  for (int i = 0; i < around; ++i) {
    m.triangles.push_back({0, rim(i), rim(i + 1)});
    m.triangles.push_back({1, rim(i + 1), rim(i)});
  }
  return m;
}

TriangleMesh box(Vec3 lo, Vec3 hi, double turn) {
  TriangleMesh m;
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back({k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z});
  // Two triangles per face, each face's corners counter-clockwise seen from outside.
  const std::array<std::array<std::uint32_t, 4>, 6> faces{{{0, 2, 3, 1}, {4, 5, 7, 6},
                                                           {0, 1, 5, 4}, {2, 6, 7, 3},
                                                           {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (const auto& f : faces) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  if (turn != 0.0)
    for (Vec3& v : m.vertices)
      v = {std::cos(turn) * v.x - std::sin(turn) * v.y, std::sin(turn) * v.x + std::cos(turn) * v.y, v.z};
  return m;
}

TriangleMesh flipped(TriangleMesh mesh) {
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

TriangleMesh concatenate(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m = a;
  const auto shift = std::uint32_t(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) m.triangles.push_back({t[0] + shift, t[1] + shift, t[2] + shift});
  return m;
}

TriangleMesh load_shared_mesh(const std::string& name) {
  return prepare_input(read_polygon_soup(mesh_path(name))).mesh;
}

namespace {
struct TempRoot {
  fs::path path;
  TempRoot() {
    std::string templ = (fs::temp_directory_path() / "rdmesh-test-XXXXXX").string();
    if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
    path = templ;
  }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

std::string temp_dir() {
  static TempRoot root;
  static int counter = 0;
  fs::path p = root.path / ("d" + std::to_string(counter++));
  fs::create_directories(p);
  return p.string();
}

std::string quote(const std::string& arg) {
  std::string q = "'";
  for (char c : arg) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> file_tokens(const std::string& path) {
  std::istringstream in(read_file(path));
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line.substr(0, line.find('#')));
    std::string w;
    while (words >> w) out.push_back(w);
  }
  return out;
}

namespace {
// Uniform grid over points, for "any point within r of q" queries.
class PointGrid {
 public:
  PointGrid(const std::vector<Vec3>& points, double cell) : points_(points), cell_(cell) {
    for (std::uint32_t i = 0; i < points.size(); ++i) cells_[key(points[i])].push_back(i);
  }
  // Calls f(i) for every point within r of q (and some a little farther).
  template <class F>
  void for_near(const Vec3& q, double r, F&& f) const {
    const auto lo = key(q - Vec3{r, r, r});
    const auto hi = key(q + Vec3{r, r, r});
    const double span = static_cast<double>(hi[0] - lo[0] + 1) *
                        static_cast<double>(hi[1] - lo[1] + 1) *
                        static_cast<double>(hi[2] - lo[2] + 1);
    if (span > static_cast<double>(points_.size())) {  // a huge ball: scan everything
      for (std::uint32_t i = 0; i < points_.size(); ++i) f(i);
      return;
    }
    for (long x = lo[0]; x <= hi[0]; ++x)
      for (long y = lo[1]; y <= hi[1]; ++y)
        for (long z = lo[2]; z <= hi[2]; ++z) {
          auto it = cells_.find({x, y, z});
          if (it == cells_.end()) continue;
          for (std::uint32_t i : it->second) f(i);
        }
  }

 private:
  std::array<long, 3> key(const Vec3& p) const {
    return {static_cast<long>(std::floor(p.x / cell_)), static_cast<long>(std::floor(p.y / cell_)),
            static_cast<long>(std::floor(p.z / cell_))};
  }
  const std::vector<Vec3>& points_;
  double cell_;
  struct KeyHash {
    std::size_t operator()(const std::array<long, 3>& k) const {
      return static_cast<std::size_t>(k[0] * 73856093L ^ k[1] * 19349663L ^ k[2] * 83492791L);
    }
  };
  std::unordered_map<std::array<long, 3>, std::vector<std::uint32_t>, KeyHash> cells_;
};
}  // namespace

BallCheck check_surface_delaunay_balls(const TriangleMesh& mesh, const SurfaceOracle& surface) {
  BallCheck result;
  if (mesh.triangles.empty()) return result;
  double mean_edge = 0.0;
  for (const auto& t : mesh.triangles)
    mean_edge += distance(mesh.vertices[t[0]], mesh.vertices[t[1]]);
  mean_edge /= static_cast<double>(mesh.triangles.size());
  const PointGrid grid(mesh.vertices, 2.0 * mean_edge);
  const Box3 box = surface.bounding_box();
  const Box3 clip = box.inflated(0.01 * box.diagonal());
  std::vector<SurfaceHit> hits;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3& b = mesh.vertices[t[1]];
    const Vec3& c = mesh.vertices[t[2]];
    const Vec3 u = b - a, v = c - a, n = cross(u, v);
    const Vec3 cc = a + cross(squared_norm(u) * v - squared_norm(v) * u, n) / (2 * squared_norm(n));
    const Vec3 axis = normalized(n);
    // The axis line, long enough to cross the whole box, clipped to it.
    const double reach = distance(cc, clip.center()) + clip.diagonal();
    const Segment3 line{cc - reach * axis, cc + reach * axis};
    double t0, t1;
    double best = std::numeric_limits<double>::infinity();
    if (clip_segment(line, clip, t0, t1)) {
      surface.all_hits({line.point(t0), line.point(t1)}, hits);
      // Smallest balls first: the first empty one is the answer.
      std::vector<double> radii2;
      for (const SurfaceHit& h : hits)
        radii2.push_back(std::max({squared_distance(h.point, a), squared_distance(h.point, b),
                                   squared_distance(h.point, c)}));
      std::vector<std::size_t> order(hits.size());
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::sort(order.begin(), order.end(),
                [&](std::size_t x, std::size_t y) { return radii2[x] < radii2[y]; });
      for (std::size_t k : order) {
        const SurfaceHit& h = hits[k];
        const double r2 = radii2[k];
        if (std::isfinite(best)) break;
        bool empty = true;
        grid.for_near(h.point, std::sqrt(r2), [&](std::uint32_t i) {
          if (i == t[0] || i == t[1] || i == t[2]) return;
          if (squared_distance(mesh.vertices[i], h.point) < r2 * (1 - 1e-9)) empty = false;
        });
        if (empty) best = std::sqrt(r2);
      }
    }
    if (!std::isfinite(best)) {
      if (result.facets_without_empty_ball++ == 0) result.worst_facet = f;
      continue;
    }
    if (best > result.max_radius) {
      result.max_radius = best;
      if (result.facets_without_empty_ball == 0) result.worst_facet = f;
    }
  }
  return result;
}

void expect_certified(const std::string& what, const TriangleMesh& mesh,
                      const SurfaceOracle& reference, const Expectations& expected) {
  SCOPED_TRACE(what);
  ASSERT_FALSE(mesh.triangles.empty()) << "no facets";
  VerifyOptions o;
  o.size = expected.size;
  o.angle_deg = expected.angle_deg;
  o.self_intersection = expected.check_self_intersection;
  o.solid = expected.solid;
  o.topology = false;  // against the expectation below, which may differ from the oracle's
  o.hausdorff_spacing = 0.1 * expected.size;
  const VerifyReport r = verify_mesh(mesh, reference, o);
  for (const CheckVerdict& c : r.checks)
    EXPECT_TRUE(c.passed) << "FAIL " << c.name << ": " << c.detail;
  EXPECT_EQ(r.mesh_genera, expected.genera) << "components/genus differ from the input";
  const double h = std::max(r.hausdorff_forward, r.hausdorff_backward);
  EXPECT_LE(h, expected.hausdorff_over_size * expected.size)
      << "Hausdorff forward " << r.hausdorff_forward / expected.size << " x size, backward "
      << r.hausdorff_backward / expected.size << " x size";
  testing::Test::RecordProperty("hausdorff_over_size", std::to_string(h / expected.size));
}

CommandResult run_cli(const std::string& args) {
  return run_command(quote(RDMESH_CLI_PATH) + " " + args);
}

CommandResult run_command(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CommandResult result;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return result;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) result.output.append(buf, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

}  // namespace rdmesh::test
