// The TetGen call (the only translation unit that includes tetgen.h) and measurements of
// tetrahedral meshes.
//
// Debian's libtet is built with TETLIBRARY: on an error TetGen frees its mesh and throws its
// exit code as an int (terminatetetgen in tetgen.h) instead of exiting. That int cannot be
// caught in the calling process: terminatetetgen has already run tetgenmesh::freememory(),
// which deletes its pools without clearing the pointers, and unwinding out of
// tetrahedralize() runs ~tetgenmesh(), which calls freememory() again (a double delete,
// measured here as a SIGSEGV in memorypool::~memorypool on `-T0.1`). So TetGen runs in a
// forked copy of this process, on a thread of its own whose stack holds no handler: the
// throw then finds no handler, nothing unwinds, and std::terminate runs our handler, which
// reads the int and exits with it. The child sends the mesh back through a pipe; the parent
// maps an exit code, or a signal, to a TetgenError. The library is still called in-process
// in the sense that counts: the same binary, the same memory image, no file and no exec.
//
// The tetgenio objects own their arrays (their destructor delete[]s them), so they are
// filled with new[].

#define TETLIBRARY
#include "rdmesh/tetgen_bridge.h"

#include <pthread.h>
#include <sys/wait.h>
#include <tetgen.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <vector>

#include "rdmesh/errors.h"

namespace rdmesh {
namespace {

// Letters that tune quality and verbosity only; others change the input read, the output
// returned or the algorithm (r, i, d, z, …) and are refused.
constexpr const char* kAllowedSwitchLetters = "qaATOoSMVCYp";

using Place = std::array<double, 3>;
Place place_of(const Vec3& v) { return {v.x, v.y, v.z}; }

std::array<Place, 3> sorted_places(const std::vector<Vec3>& vertices,
                                   const std::array<std::uint32_t, 3>& tri) {
  std::array<Place, 3> f{place_of(vertices[tri[0]]), place_of(vertices[tri[1]]),
                         place_of(vertices[tri[2]])};
  std::sort(f.begin(), f.end());
  return f;
}

// Elements of `a` not in `b` (both sorted, unique).
template <class T>
std::size_t count_missing(const std::vector<T>& a, const std::vector<T>& b) {
  std::vector<T> diff;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(diff));
  return diff.size();
}

template <class T>
void sort_unique(std::vector<T>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return dot(b - a, cross(c - a, d - a)) / 6.0;
}

// The child's exit status for TetGen's code c is kCodeBase + c (codes are 1 to 10 today);
// kCodeBase + kUnknownCode when the child failed otherwise.
constexpr int kCodeBase = 100;
constexpr int kUnknownCode = 99;

// Runs as the terminate handler in the child: TetGen's int is the exception in flight.
[[noreturn]] void exit_with_thrown_code() {
  int code = kUnknownCode;
  try {
    throw;
  } catch (int c) {
    code = c >= 0 && c < kUnknownCode ? c : kUnknownCode;
  } catch (const std::bad_alloc&) {
    code = 1;
  } catch (...) {
  }
  std::fflush(stdout);
  ::_exit(kCodeBase + code);
}

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

template <class T>
bool write_vector(int fd, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  return write_all(fd, &n, sizeof n) && write_all(fd, v.data(), n * sizeof(T));
}

// Reads a vector written by write_vector from `bytes` at `offset`; false when truncated.
template <class T>
bool read_vector(const std::string& bytes, std::size_t& offset, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (bytes.size() - offset < sizeof n) return false;
  std::memcpy(&n, bytes.data() + offset, sizeof n);
  offset += sizeof n;
  if (n > (bytes.size() - offset) / sizeof(T)) return false;
  v.resize(n);
  std::memcpy(v.data(), bytes.data() + offset, n * sizeof(T));
  offset += n * sizeof(T);
  return true;
}

TetMesh to_tet_mesh(const tetgenio& out) {
  TetMesh mesh;
  const int base = out.firstnumber;
  mesh.vertices.resize(static_cast<std::size_t>(out.numberofpoints));
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    mesh.vertices[v] = {out.pointlist[3 * v], out.pointlist[3 * v + 1], out.pointlist[3 * v + 2]};
  auto index = [&](int i) {
    if (i - base < 0 || i - base >= out.numberofpoints)
      throw TetgenError(2,
                        "TetGen returned a vertex index out of range (" + std::to_string(i) + ")");
    return static_cast<std::uint32_t>(i - base);
  };
  const int corners = out.numberofcorners;
  mesh.tetrahedra.resize(static_cast<std::size_t>(out.numberoftetrahedra));
  mesh.tetrahedron_region.assign(mesh.tetrahedra.size(), 1);
  for (std::size_t t = 0; t < mesh.tetrahedra.size(); ++t) {
    auto& tet = mesh.tetrahedra[t];
    for (int k = 0; k < 4; ++k) tet[k] = index(out.tetrahedronlist[corners * t + k]);
    const auto& p = mesh.vertices;
    if (signed_volume(p[tet[0]], p[tet[1]], p[tet[2]], p[tet[3]]) < 0.0) std::swap(tet[2], tet[3]);
    if (out.numberoftetrahedronattributes > 0)
      mesh.tetrahedron_region[t] = static_cast<int>(
          std::lround(out.tetrahedronattributelist[out.numberoftetrahedronattributes * t]));
  }
  mesh.boundary_faces.resize(static_cast<std::size_t>(out.numberoftrifaces));
  mesh.boundary_face_marker.assign(mesh.boundary_faces.size(), 0);
  for (std::size_t f = 0; f < mesh.boundary_faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) mesh.boundary_faces[f][k] = index(out.trifacelist[3 * f + k]);
    if (out.trifacemarkerlist) mesh.boundary_face_marker[f] = out.trifacemarkerlist[f];
  }
  return mesh;
}

struct ChildJob {
  tetgenbehavior* behavior;
  tetgenio* in;
  int fd;
};

// The child's TetGen thread. Its stack has no handler (a C start routine), so TetGen's throw
// goes straight to std::terminate, without unwinding (see the top of this file).
extern "C" void* run_tetgen_thread(void* arg) {
  auto* job = static_cast<ChildJob*>(arg);
  tetgenio out;
  ::tetrahedralize(job->behavior, job->in, &out);
  const TetMesh mesh = to_tet_mesh(out);
  const bool ok = write_vector(job->fd, mesh.vertices) && write_vector(job->fd, mesh.tetrahedra) &&
                  write_vector(job->fd, mesh.tetrahedron_region) &&
                  write_vector(job->fd, mesh.boundary_faces) &&
                  write_vector(job->fd, mesh.boundary_face_marker);
  std::fflush(stdout);
  ::_exit(ok ? 0 : kCodeBase + kUnknownCode);
}

[[noreturn]] void run_child(tetgenbehavior& behavior, tetgenio& in, int fd) {
  std::set_terminate(exit_with_thrown_code);
  ChildJob job{&behavior, &in, fd};
  pthread_t thread;
  if (::pthread_create(&thread, nullptr, run_tetgen_thread, &job) != 0)
    ::_exit(kCodeBase + kUnknownCode);
  ::pthread_join(thread, nullptr);
  ::_exit(kCodeBase + kUnknownCode);  // the thread exits the process itself
}

// Forks, runs TetGen in the child, and returns the mesh it sends back.
TetMesh run_tetgen_in_child(tetgenbehavior& behavior, tetgenio& in) {
  int fds[2];
  if (::pipe(fds) != 0)
    throw TetgenError(1, std::string("cannot start TetGen: pipe failed: ") + std::strerror(errno));
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw TetgenError(1, std::string("cannot start TetGen: fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    run_child(behavior, in, fds[1]);
  }
  ::close(fds[1]);
  std::string bytes;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status))
    throw TetgenError(2, "TetGen crashed (signal " + std::to_string(WTERMSIG(status)) + ", " +
                             strsignal(WTERMSIG(status)) + ")");
  const int exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : kCodeBase + kUnknownCode;
  if (exit_code != 0) {
    const int code = exit_code >= kCodeBase ? exit_code - kCodeBase : kUnknownCode;
    if (code == kUnknownCode) throw TetgenError(2, "TetGen failed without an error code");
    throw TetgenError(code, tetgen_error_meaning(code));
  }
  TetMesh mesh;
  std::size_t offset = 0;
  if (!read_vector(bytes, offset, mesh.vertices) || !read_vector(bytes, offset, mesh.tetrahedra) ||
      !read_vector(bytes, offset, mesh.tetrahedron_region) ||
      !read_vector(bytes, offset, mesh.boundary_faces) ||
      !read_vector(bytes, offset, mesh.boundary_face_marker) || offset != bytes.size())
    throw TetgenError(2, "TetGen's result came back truncated");
  return mesh;
}

}  // namespace

std::string tetgen_error_meaning(int code) {
  switch (code) {
    case 1:
      return "TetGen ran out of memory (code 1)";
    case 2:
      return "TetGen hit an internal error (code 2)";
    case 3:
      return "TetGen detected a self-intersection of the surface (code 3)";
    case 4:
      return "TetGen detected a very small input feature size, below its tolerance -T "
             "(code 4)";
    case 5:
      return "TetGen detected two very close input facets (code 5)";
    case 10:
      return "TetGen detected an input error (code 10)";
    default:
      return "TetGen failed with code " + std::to_string(code);
  }
}

std::optional<std::string> check_tetgen_switches(const std::string& switches) {
  for (char c : switches) {
    const bool number = (c >= '0' && c <= '9') || c == '.' || c == '/' || c == 'e' || c == 'E' ||
                        c == '-' || c == '+';
    const bool allowed = std::string(kAllowedSwitchLetters).find(c) != std::string::npos;
    if (!number && !allowed)
      return "TetGen switch '" + std::string(1, c) + "' is not accepted (allowed: the letters " +
             kAllowedSwitchLetters + " and numbers; -p, -Y and -Q are added by rdmesh)";
  }
  return std::nullopt;
}

std::string tetgen_switches(const TetgenOptions& options) {
  std::string s = options.switches;
  s.erase(0, s.find_first_not_of('-'));
  return "pYA" + s + (options.quiet ? "Q" : "");
}

namespace {

// `marker` is #F (when `regions` is of #F too): the facet markers.
TetMesh tetrahedralize_with_markers(const TriangleMesh& surface, const SolidRegions& regions,
                                    const std::vector<int>& marker, const TetgenOptions& options) {
  if (const auto problem = check_tetgen_switches(options.switches))
    throw InvalidInputError(*problem);
  if (regions.component_of_triangle.size() != surface.triangles.size())
    throw InvalidInputError("tetrahedralize: the regions were found on another surface");
  if (surface.vertices.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 3) ||
      surface.triangles.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InvalidInputError("tetrahedralize: the surface is too large for TetGen's int indices");

  tetgenio in;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(surface.vertices.size());
  in.pointlist = new REAL[3 * surface.vertices.size()];
  for (std::size_t v = 0; v < surface.vertices.size(); ++v) {
    in.pointlist[3 * v] = surface.vertices[v].x;
    in.pointlist[3 * v + 1] = surface.vertices[v].y;
    in.pointlist[3 * v + 2] = surface.vertices[v].z;
  }
  in.numberoffacets = static_cast<int>(surface.triangles.size());
  in.facetlist = new tetgenio::facet[surface.triangles.size()];
  in.facetmarkerlist = new int[surface.triangles.size()];
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    tetgenio::facet& f = in.facetlist[t];
    tetgenio::init(&f);
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&f.polygonlist[0]);
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k)
      f.polygonlist[0].vertexlist[k] = static_cast<int>(surface.triangles[t][k]);
    in.facetmarkerlist[t] = marker[t];
  }
  in.numberofholes = static_cast<int>(regions.hole_components.size());
  if (in.numberofholes > 0) {
    in.holelist = new REAL[3 * regions.hole_components.size()];
    for (std::size_t h = 0; h < regions.hole_components.size(); ++h)
      for (int k = 0; k < 3; ++k)
        in.holelist[3 * h + k] = regions.inner_point[regions.hole_components[h]][k];
  }
  // A region: x, y, z, its attribute (the region number), its volume bound (−1: none).
  in.numberofregions = static_cast<int>(regions.region_components.size());
  if (in.numberofregions > 0) {
    in.regionlist = new REAL[5 * regions.region_components.size()];
    for (std::size_t r = 0; r < regions.region_components.size(); ++r) {
      for (int k = 0; k < 3; ++k)
        in.regionlist[5 * r + k] = regions.inner_point[regions.region_components[r]][k];
      in.regionlist[5 * r + 3] = static_cast<REAL>(r + 1);
      in.regionlist[5 * r + 4] = -1.0;
    }
  }

  const std::string switches = tetgen_switches(options);
  std::vector<char> buffer(switches.begin(), switches.end());
  buffer.push_back('\0');
  tetgenbehavior behavior;
  if (!behavior.parse_commandline(buffer.data()))
    throw TetgenError(10, "TetGen rejected the switches '" + switches + "'");

  return run_tetgen_in_child(behavior, in);
}

}  // namespace

TetMesh tetrahedralize(const TriangleMesh& surface, const SolidRegions& regions,
                       const TetgenOptions& options) {
  // As many markers as regions.component_of_triangle has entries; a mismatch with the
  // triangles is refused before they are used.
  std::vector<int> marker(regions.component_of_triangle.size());
  for (std::size_t t = 0; t < marker.size(); ++t)
    marker[t] = static_cast<int>(regions.component_of_triangle[t]) + 1;
  return tetrahedralize_with_markers(surface, regions, marker, options);
}

TetMesh tetrahedralize(const TriangleMesh& surface, const SolidRegions& regions,
                       const SurfaceLabels& labels, const TetgenOptions& options) {
  for (const auto& tri : surface.triangles)
    for (std::uint32_t v : tri)
      if (v >= surface.vertices.size())
        throw InvalidInputError("tetrahedralize: a triangle uses vertex " + std::to_string(v) +
                                " of " + std::to_string(surface.vertices.size()));
  if (const auto problem = check_surface_labels(surface, labels))
    throw InvalidInputError("tetrahedralize: " + *problem);
  std::vector<int> marker(surface.triangles.size());
  for (std::size_t t = 0; t < marker.size(); ++t)
    marker[t] = static_cast<int>(labels.facet_patch[t]) + 1;
  return tetrahedralize_with_markers(surface, regions, marker, options);
}

TetQuality measure_tet_mesh(const TetMesh& mesh) {
  TetQuality q;
  q.tetrahedra = mesh.tetrahedra.size();
  if (mesh.tetrahedra.empty()) return q;
  q.min_radius_edge_ratio = std::numeric_limits<double>::infinity();
  q.min_dihedral_deg = 180.0;
  double sum_ratio = 0.0;
  constexpr int kEdges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  for (const auto& tet : mesh.tetrahedra) {
    const Vec3& a = mesh.vertices[tet[0]];
    const Vec3 b = mesh.vertices[tet[1]] - a;
    const Vec3 c = mesh.vertices[tet[2]] - a;
    const Vec3 d = mesh.vertices[tet[3]] - a;
    // Circumcentre relative to a:
    //   o = (|b|² (c × d) + |c|² (d × b) + |d|² (b × c)) / (2 b · (c × d)).
    const double det = 2.0 * dot(b, cross(c, d));
    q.volume += std::abs(det) / 12.0;
    const Vec3 o = (squared_norm(b) * cross(c, d) + squared_norm(c) * cross(d, b) +
                    squared_norm(d) * cross(b, c)) /
                   det;
    double shortest = std::numeric_limits<double>::infinity();
    for (const auto& e : kEdges) {
      const Vec3& s = mesh.vertices[tet[e[0]]];
      const Vec3& t = mesh.vertices[tet[e[1]]];
      shortest = std::min(shortest, distance(s, t));
      const double angle =
          dihedral_angle_deg(s, t, mesh.vertices[tet[e[2]]], mesh.vertices[tet[e[3]]]);
      q.min_dihedral_deg = std::min(q.min_dihedral_deg, angle);
      q.max_dihedral_deg = std::max(q.max_dihedral_deg, angle);
      ++q.dihedral_histogram[std::min<std::size_t>(17, static_cast<std::size_t>(angle / 10.0))];
    }
    const double ratio = det != 0.0 ? norm(o) / shortest : std::numeric_limits<double>::infinity();
    q.min_radius_edge_ratio = std::min(q.min_radius_edge_ratio, ratio);
    q.max_radius_edge_ratio = std::max(q.max_radius_edge_ratio, ratio);
    sum_ratio += ratio;
  }
  q.mean_radius_edge_ratio = sum_ratio / static_cast<double>(mesh.tetrahedra.size());
  return q;
}

BoundaryComparison compare_boundary(const TriangleMesh& surface, const TetMesh& mesh) {
  std::vector<Place> surface_vertices;
  std::vector<std::array<Place, 3>> surface_facets;
  for (const auto& tri : surface.triangles) {
    for (std::uint32_t v : tri) surface_vertices.push_back(place_of(surface.vertices[v]));
    surface_facets.push_back(sorted_places(surface.vertices, tri));
  }
  std::vector<Place> boundary_vertices;
  std::vector<std::array<Place, 3>> boundary_faces;
  const std::size_t boundary_face_count = mesh.boundary_faces.size();
  for (const auto& tri : mesh.boundary_faces) {
    for (std::uint32_t v : tri) boundary_vertices.push_back(place_of(mesh.vertices[v]));
    boundary_faces.push_back(sorted_places(mesh.vertices, tri));
  }
  sort_unique(surface_vertices);
  sort_unique(surface_facets);
  sort_unique(boundary_vertices);
  sort_unique(boundary_faces);
  BoundaryComparison c;
  c.surface_vertices_missing = count_missing(surface_vertices, boundary_vertices);
  c.extra_boundary_vertices = count_missing(boundary_vertices, surface_vertices);
  c.surface_facets_missing = count_missing(surface_facets, boundary_faces);
  // A face listed twice is one too many.
  c.extra_boundary_faces =
      count_missing(boundary_faces, surface_facets) + (boundary_face_count - boundary_faces.size());
  return c;
}

}  // namespace rdmesh
