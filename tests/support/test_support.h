#pragma once
// Helpers shared by the test executables: where the shared meshes are, loading them, and
// running the rdmesh CLI.

#include <array>
#include <string>
#include <vector>

#include "rdmesh/io.h"
#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"

namespace rdmesh::test {

/// An oracle that answers every question as `inner` does; tests derive from it and change
/// the one answer they are about.
using ForwardingOracle = rdmesh::ForwardingOracle;

/// Folder of the shared meshes: $RDMESH_MESHES_DIR, else the one configured at build time,
/// else /work/shared/meshes. Fails the calling test (ADD_FAILURE) when none exists.
std::string meshes_dir();

/// Path of a shared mesh by file name ("elephant.off").
std::string mesh_path(const std::string& name);

/// A closed tetrahedron with outward normals, corner at `offset`, legs of length `size`.
TriangleMesh tetrahedron(Vec3 offset = {}, double size = 1.0);

/// A torus of revolution around z (radii big_r > small_r) as an n × m grid of quads cut in
/// two, outward normals.
TriangleMesh grid_torus(int n, int m, double big_r = 2.0, double small_r = 0.5);

/// An ellipsoid with semi-axes `axes` centred at `centre`: the icosahedron subdivided
/// `levels` times (20·4^levels triangles), projected on the unit sphere, then scaled;
/// outward normals.
TriangleMesh icosphere(int levels, Vec3 centre = {}, Vec3 axes = {1, 1, 1});

/// The mesh with every triangle reversed (normals inward).
TriangleMesh flipped(TriangleMesh mesh);

/// A prism of height 1 whose cross-section is the triangle (0,0), (1,0), (cos a, sin a) with
/// a = `deg` degrees: a blade along the z axis, outward oriented.
TriangleMesh blade_prism(double deg);

/// The box [lo, hi] as 12 triangles, outward oriented, turned by `turn` radians about the
/// z axis through the origin (0: axis-aligned, its vertices exactly the corners given).
TriangleMesh box(Vec3 lo, Vec3 hi, double turn = 0.0);

/// Turned by `angle` radians about the axis (Rodrigues), then moved by `shift`.
TriangleMesh rotated(TriangleMesh m, Vec3 axis, double angle, Vec3 shift = {});

/// A cylinder of radius 1 around z from z = 0 to `height`: `around` facets round, `rows` rows
/// up, with a fan cap at each end when `caps`; outward oriented.
TriangleMesh cylinder(int around, int rows, double height, bool caps);

/// The upper half of the unit sphere, open along the equator: a pole and `rings` rings of
/// `around` vertices; outward oriented.
TriangleMesh half_sphere(int around, int rings);

/// A closed cone: apex (0, 0, height), base the unit disk at z = 0 (a fan from its centre),
/// `around` facets round; outward oriented.
TriangleMesh cone(int around, double height);

/// A crack: the triangles around vertex `v` take copies of their corners moved by `offset`
/// (a fan exported as its own patch whose shared points differ by rounding). Returns the
/// number of copies made (the fan's corners: v and its ring).
std::size_t crack_around_vertex(TriangleMesh& mesh, std::uint32_t v, const Vec3& offset);

/// Both meshes in one (b's indices shifted).
TriangleMesh concatenate(const TriangleMesh& a, const TriangleMesh& b);

/// Reads and prepares a shared mesh (throws on failure).
TriangleMesh load_shared_mesh(const std::string& name);

/// A fresh empty directory under the system temp dir, removed at process exit.
std::string temp_dir();

/// Result of running a command.
struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr, interleaved
};

/// Runs a shell command (stderr merged into stdout) and returns its exit code and output.
CommandResult run_command(const std::string& command);

/// Runs the rdmesh CLI with `args` (a shell-quoted string) and returns its exit code and
/// output.
CommandResult run_cli(const std::string& args);

/// The surface-Delaunay-ball property of a mesh, by other means than `verify_mesh` (a
/// point grid instead of a Delaunay triangulation), to cross-check it: for each facet, the line through its circumcentre normal to it is intersected with the
/// surface; a meeting point h whose ball through the facet's vertices contains no other
/// vertex of the mesh (to a relative 1e-9) lies on the facet's dual Voronoi edge. Reports
/// the facets with no such point and, over the others, the largest of the smallest radii.
struct BallCheck {
  std::size_t facets_without_empty_ball = 0;
  double max_radius = 0.0;
  std::size_t worst_facet = 0;  ///< facet of max_radius (or the first failing one)
};
BallCheck check_surface_delaunay_balls(const TriangleMesh& mesh, const SurfaceOracle& surface);

/// What a certified mesh of a surface must satisfy.
struct Expectations {
  double size = 0.0;         ///< ε, absolute
  double angle_deg = 30.0;   ///< α
  std::vector<int> genera;   ///< sorted genus per component
  double hausdorff_over_size = 2.0;
  bool check_self_intersection = true;
  bool solid = false;        ///< the reference bounds a solid (VerifyOptions::solid)
};

/// Checks a mesh against the expectations with `verify_mesh` (every check, against the
/// reference oracle) and reports each failure through gtest. `what` names the case in messages.
void expect_certified(const std::string& what, const TriangleMesh& mesh,
                      const SurfaceOracle& reference, const Expectations& expected);

/// Writes text to a file (for generated inputs).
void write_file(const std::string& path, const std::string& text);

/// Reads a whole file; empty when it does not exist.
std::string read_file(const std::string& path);

/// The whitespace-separated words of a file, '#' comments dropped (TetGen's syntax).
std::vector<std::string> file_tokens(const std::string& path);

/// Shell-quotes a single argument.
std::string quote(const std::string& arg);

}  // namespace rdmesh::test
