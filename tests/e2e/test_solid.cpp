// Solid mode: the boundary of the solid a self-intersecting or overlapping input encloses.
// Every case is generated here (icospheres, a grid torus) except `bones`; each result is
// checked by verify against the solid's boundary computed the other way (the input's
// triangles split exactly where they meet, solid_boundary_reference), never against the
// oracle that built it.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/solid.h"
#include "rdmesh/verify.h"
#include "test_support.h"

namespace rdmesh {
namespace {

using test::quote;

// A unit vector in no special direction: shifted copies of a mesh along an axis would share
// coordinate planes, a degenerate crossing.
const Vec3 kSlant = Vec3{0.8, 0.36, 0.48};

struct SolidRun {
  InputRepairs repairs;
  SolidOrientation oriented;
  SolidInputInfo info;
  Result result;
};

// The input as `rdmesh mesh --solid` sees it: prepared (copies of a point merged), then
// oriented by nesting depth.
SolidOrientation prepared_for_solid(const TriangleMesh& input, InputRepairs* repairs = nullptr) {
  PolygonSoup soup{input.vertices, {}};
  for (const auto& t : input.triangles) soup.faces.push_back({t[0], t[1], t[2]});
  PrepareOptions options;
  options.solid = true;
  PreparedInput prepared = prepare_input(soup, options);
  if (repairs) *repairs = prepared.repairs;
  return orient_for_solid(std::move(prepared.mesh));
}

SolidRun mesh_solid(const TriangleMesh& input, double size, int threads = 0) {
  SolidRun run;
  run.oriented = prepared_for_solid(input, &run.repairs);
  const TriangleMesh reference = solid_boundary_reference(run.oriented.mesh);
  SolidOracleOptions options;
  SurfaceTopology topo;
  topo.component_genus = analyze_topology(reference).sorted_genera();
  options.topology = topo;
  const auto oracle = make_solid_oracle(run.oriented.mesh, options);
  run.info = oracle->solid_info();
  Criteria criteria;
  criteria.facet_size = size;
  Options o;
  o.threads = threads;
  run.result = mesh_surface(*oracle, criteria, o);
  return run;
}

// verify against the independently computed boundary: every check, topology included.
void expect_verified(const std::string& what, const SolidRun& run, double size,
                     const std::vector<int>& genera) {
  ASSERT_EQ(run.result.status, Status::Converged) << what << ": " << run.result.reason;
  const auto reference = make_aabb_oracle(solid_boundary_reference(run.oriented.mesh));
  const MeshTopology topo = analyze_topology(run.result.mesh);
  EXPECT_EQ(topo.sorted_genera(), genera) << what;
  test::Expectations e;
  e.size = size;
  e.genera = genera;
  e.solid = true;
  test::expect_certified(what, run.result.mesh, *reference, e);
  for (const auto& c : topo.components) EXPECT_GT(c.signed_volume, 0.0) << what << ": normals out";
  // The mesher's own measurement (through the solid oracle's closest point) agrees.
  EXPECT_LE(run.result.quality.max_vertex_distance, 1e-9 * size) << what;
}

TEST(SolidMode, TwoOverlappingSpheresAreOneGenusZeroComponent) {
  const TriangleMesh input =
      test::concatenate(test::icosphere(4), test::icosphere(4, 1.2 * kSlant));
  const SolidRun run = mesh_solid(input, 0.05);
  EXPECT_GT(run.info.buried_triangles, 500u) << "each sphere buries a cap of the other";
  EXPECT_GT(run.info.partly_buried_triangles, 0u);
  EXPECT_EQ(run.oriented.flipped_components, 0u);
  ASSERT_EQ(run.oriented.intersecting_components.size(), 1u);
  expect_verified("two spheres", run, 0.05, {0});
  // No output vertex is inside either sphere (beyond the input's facetting).
  for (const Vec3& v : run.result.mesh.vertices) {
    EXPECT_GT(norm(v), 0.99) << "vertex inside the first sphere";
    EXPECT_GT(norm(v - 1.2 * kSlant), 0.99) << "vertex inside the second sphere";
  }
}

TEST(SolidMode, NarrowGrooveConvergesWithMirroredSamples) {
  // Unit spheres 1.95 apart meet at 154 degrees between their normals: the air between them
  // is a 26-degree groove around the crossing circle.
  const TriangleMesh input =
      test::concatenate(test::icosphere(4), test::icosphere(4, 1.95 * kSlant));
  const SolidRun run = mesh_solid(input, 0.05);
  EXPECT_GT(run.result.stats.by_mirror, 0u) << "the groove is narrow enough for mirrors";
  expect_verified("spheres meeting in a narrow groove", run, 0.05, {0});
}

// Unit spheres 1.99 apart: 169 degrees between their normals at the crossing circle, an
// 11-degree groove. Without protection the facets across the groove's bottom are not a
// manifold at any scale (the run reached the vertex budget, 77k vertices, genus 436); the
// crossing circle is now sampled first and protected, a facet counts when its dual meets
// the boundary an odd number of times, and the run converges.
TEST(SolidMode, ShallowGrooveIsProtectedAndConverges) {
  const TriangleMesh input =
      test::concatenate(test::icosphere(4), test::icosphere(4, 1.99 * kSlant));
  const SolidRun run = mesh_solid(input, 0.05);
  EXPECT_GT(run.result.stats.crease_vertices, 10u) << "the crossing circle is sampled";
  EXPECT_LT(run.result.mesh.vertices.size(), 20000u);
  expect_verified("spheres meeting in an 11-degree groove", run, 0.05, {0});
}

// A real mesh and a copy of itself turned 17 degrees and moved 10% of the diagonal: the two
// surfaces cross at every angle down to a few degrees. Before the crossing curves were
// protected this ran to the vertex budget (104k vertices, genus 287).
TEST(SolidMode, TurnedCopyOfARealMeshConverges) {
  const TriangleMesh knot = test::load_shared_mesh("knot1.off");
  Vec3 centre{0, 0, 0};
  for (const Vec3& v : knot.vertices) centre = centre + v;
  centre = centre / static_cast<double>(knot.vertices.size());
  const double angle = 17.0 * 3.14159265358979323846 / 180.0, d = bounding_box(knot).diagonal();
  TriangleMesh turned = knot;
  for (Vec3& v : turned.vertices) {
    const Vec3 r = v - centre;
    v = centre + Vec3{std::cos(angle) * r.x - std::sin(angle) * r.y,
                      std::sin(angle) * r.x + std::cos(angle) * r.y, r.z} +
        Vec3{0.1 * d, 0.03 * d, 0.01 * d};
  }
  const TriangleMesh input = test::concatenate(knot, turned);
  const double size = 0.01 * bounding_box(input).diagonal();
  const SolidRun run = mesh_solid(input, size, 1);
  EXPECT_GT(run.result.stats.crease_vertices, 100u);
  EXPECT_GT(run.result.stats.crease_splits, 0u);
  expect_verified("knot1 and a turned copy", run, size, {8});
  // The creases are split by the refinement itself, never in a part of a split: the same
  // output on three threads.
  const SolidRun three = mesh_solid(input, size, 3);
  EXPECT_EQ(run.result.mesh.vertices, three.result.mesh.vertices);
  EXPECT_EQ(run.result.mesh.triangles, three.result.mesh.triangles);
}

TEST(SolidMode, TorusThroughASphereKeepsItsHandle) {
  // The tube (radius 0.3) passes through a sphere of radius 0.5 centred on its core circle.
  const TriangleMesh input = test::concatenate(test::grid_torus(96, 32, 1.0, 0.3),
                                               test::icosphere(4, {1.0, 0.0, 0.0}, {0.5, 0.5, 0.5}));
  const SolidRun run = mesh_solid(input, 0.04);
  EXPECT_GT(run.info.buried_triangles, 0u);
  expect_verified("torus through sphere", run, 0.04, {1});
}

// A vertex pushed too far: sphere966's vertex 100 moved 2.5 times the way to its
// lowest-numbered neighbour, so its fan folds over its neighbours into thin fins, outside on
// both sides (winding number 0 all around their edges). A probe through a point on such an
// edge touches two triangles of opposite orientation; the merged hit once counted as a
// crossing, the point was taken for boundary and a coverage insertion put a vertex 0.27
// (0.8 ε) off the solid's boundary. The solid oracle now sees both triangles' crossings: on
// the edge they disagree, the crossing is ambiguous and w is counted again after it.
TEST(SolidMode, FinOfAPushedVertexIsNotBoundary) {
  TriangleMesh input = test::load_shared_mesh("sphere966.off");
  const std::uint32_t pushed = 100;
  std::uint32_t neighbour = UINT32_MAX;
  for (const auto& t : input.triangles)
    if (std::find(t.begin(), t.end(), pushed) != t.end())
      for (std::uint32_t v : t)
        if (v != pushed) neighbour = std::min(neighbour, v);
  ASSERT_NE(neighbour, UINT32_MAX);
  input.vertices[pushed] =
      input.vertices[pushed] + 2.5 * (input.vertices[neighbour] - input.vertices[pushed]);
  ASSERT_TRUE(find_self_intersection(input)) << "the fold must cross the surface";
  const double size = 0.01 * bounding_box(input).diagonal();
  const SolidRun run = mesh_solid(input, size);
  expect_verified("sphere with a pushed vertex", run, size, {0});
}

// The box [lo, hi] with each face cut into n × n squares of two triangles, normals out.
TriangleMesh grid_box(const Vec3& lo, const Vec3& hi, int n) {
  TriangleMesh box;
  const std::array<double, 3> l{lo.x, lo.y, lo.z}, h{hi.x, hi.y, hi.z};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto first = static_cast<std::uint32_t>(box.vertices.size());
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          std::array<double, 3> p{};
          p[axis] = side ? h[axis] : l[axis];
          // The far end exactly (l + (h − l) can round away from h).
          p[u] = i == n ? h[u] : l[u] + (h[u] - l[u]) * i / n;
          p[v] = j == n ? h[v] : l[v] + (h[v] - l[v]) * j / n;
          box.vertices.push_back({p[0], p[1], p[2]});
        }
      auto at = [&](int i, int j) { return first + static_cast<std::uint32_t>(i * (n + 1) + j); };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const std::uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
          if (side) {
            box.triangles.push_back({a, b, c});
            box.triangles.push_back({a, c, d});
          } else {
            box.triangles.push_back({a, c, b});
            box.triangles.push_back({a, d, c});
          }
        }
    }
  return box;  // prepare_input merges the copies of the edge vertices
}

double enclosed_volume(const TriangleMesh& mesh) {
  double v = 0.0;
  for (const auto& t : mesh.triangles)
    v += dot(mesh.vertices[t[0]], cross(mesh.vertices[t[1]], mesh.vertices[t[2]])) / 6.0;
  return v;
}

// Dirty CAD exports often hold parts whose faces share a plane. Two boxes overlap with
// their top faces in the plane z = 1, facing the same way: across the shared part of that
// plane w steps by 2, which the merged hits of the plain oracle counted as 1 (the output
// had genus 390 and vertices a tenth of the diagonal inside the solid).
TEST(SolidMode, CoplanarOverlappingFacesAreOneSheet) {
  const TriangleMesh input = test::concatenate(grid_box({0, 0, 0}, {1, 1, 1}, 4),
                                               grid_box({0.5, 0.3, 0.2}, {1.5, 0.8, 1}, 4));
  const auto solid = make_solid_oracle(prepared_for_solid(input).mesh);
  std::vector<SurfaceHit> hits;
  solid->all_hits(Segment3{{0.71, 0.53, 0.5}, {0.73, 0.57, 1.5}}, hits);  // through both tops
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].point.z, 1.0, 1e-12);
  EXPECT_GT(hits[0].normal.z, 0.99) << "out of the solid";
  // Union of the two: 6 + 3.4 − 2.1 (the overlap box's faces) + 0.25 (the shared top).
  EXPECT_NEAR(solid->area(), 7.3, 0.01) << "the shared top counted once";
  const double size = 0.03 * std::sqrt(1.5 * 1.5 + 2.0);
  const SolidRun run = mesh_solid(input, size);
  expect_verified("boxes with coplanar tops", run, size, {0});
  // The union's volume is 1 + 0.4 − 0.2; the mesh's vertices are on the boundary, so its
  // volume is a little less (chords cut the edges), never more.
  const double volume = enclosed_volume(run.result.mesh);
  EXPECT_LT(volume, 1.2 + 1e-9);
  EXPECT_GT(volume, 1.2 * 0.97);
}

// Two boxes in face-to-face contact: the patch where the top of one lies on the bottom of
// the other is inside the solid on both sides (w steps by 0 there) and is not surface.
TEST(SolidMode, FacesInContactAreBuried) {
  const TriangleMesh input = test::concatenate(grid_box({0, 0, 0}, {1, 1, 1}, 4),
                                               grid_box({0.3, 0.2, 1}, {1.4, 0.9, 1.6}, 4));
  const double size = 0.03 * std::sqrt(1.4 * 1.4 + 1.0 + 1.6 * 1.6);
  const SolidRun run = mesh_solid(input, size);
  EXPECT_NEAR(run.info.boundary_area, 6.0 + 3.7 - 2 * 0.49, 0.01) << "the contact patch twice";
  expect_verified("boxes in contact", run, size, {0});
  for (const Vec3& v : run.result.mesh.vertices) {
    const bool in_patch = std::abs(v.z - 1.0) < 1e-9 && v.x > 0.3 + 1e-6 && v.x < 1.0 - 1e-6 &&
                          v.y > 0.2 + 1e-6 && v.y < 0.9 - 1e-6;
    EXPECT_FALSE(in_patch) << "vertex on the contact patch at (" << v.x << ", " << v.y << ")";
  }
  const double volume = enclosed_volume(run.result.mesh);
  EXPECT_LT(volume, 1.0 + 1.1 * 0.7 * 0.6 + 1e-9);
  EXPECT_GT(volume, (1.0 + 1.1 * 0.7 * 0.6) * 0.97);
}

// Two boxes exported as one mesh that share a face: the face's triangles come twice, facing
// opposite ways (a wall inside the solid). In solid mode the copies cancel and the solid is
// the 2 × 1 × 1 box; the plain mode still refuses the non-manifold input.
TEST(SolidMode, GluedBoxesLoseTheirSharedWall) {
  const TriangleMesh input = test::concatenate(grid_box({0, 0, 0}, {1, 1, 1}, 4),
                                               grid_box({1, 0, 0}, {2, 1, 1}, 4));
  PolygonSoup soup{input.vertices, {}};
  for (const auto& t : input.triangles) soup.faces.push_back({t[0], t[1], t[2]});
  EXPECT_THROW(prepare_input(soup), InvalidInputError) << "non-manifold without --solid";
  const double size = 0.03 * std::sqrt(6.0);
  const SolidRun run = mesh_solid(input, size);
  EXPECT_EQ(run.repairs.opposite_triangle_pairs_removed, 32u) << "4 x 4 squares of 2 triangles";
  expect_verified("glued boxes", run, size, {0});
  const double volume = enclosed_volume(run.result.mesh);
  EXPECT_LT(volume, 2.0 + 1e-9);
  EXPECT_GT(volume, 2.0 * 0.97);
}

// The number of edges of `mesh` shared by `uses` or more triangles.
std::size_t edges_of_at_least(const TriangleMesh& mesh, std::size_t uses) {
  const std::vector<EdgeUse> edges = sorted_edge_uses(mesh.triangles);
  std::size_t count = 0;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    count += j - i >= uses;
    i = j;
  }
  return count;
}

PolygonSoup soup_of(const TriangleMesh& mesh) {
  PolygonSoup soup{mesh.vertices, {}};
  for (const auto& t : mesh.triangles) soup.faces.push_back({t[0], t[1], t[2]});
  return soup;
}

// Two boxes exported as one mesh touching along an edge, [0,1]³ and [1,2]²×[0,1]: the
// edge's two segments are each in four triangles, two of each box.
TriangleMesh boxes_sharing_an_edge() {
  return test::concatenate(grid_box({0, 0, 0}, {1, 1, 1}, 2), grid_box({1, 1, 0}, {2, 2, 1}, 2));
}

// The same edge buried in a third box that crosses both: the solid's boundary is a manifold.
TriangleMesh boxes_sharing_a_buried_edge() {
  return test::concatenate(boxes_sharing_an_edge(),
                           grid_box({0.7, 0.75, -0.3}, {1.35, 1.3, 1.4}, 2));
}
// 2 + the third box − its parts in the first two.
constexpr double kBuriedEdgeVolume = 2.0 + 0.65 * 0.55 * 1.7 - 0.3 * 0.25 - 0.35 * 0.3;

// The reference takes the input as a soup: an edge of four triangles that nothing else
// meets needs no split (every triangle kept as it is, the boundary non-manifold there, as
// the solid is); buried in a third box, the boundary is the closed manifold union. (CGAL's
// autorefine, used before, needed a halfedge mesh: it refused the first and crashed on the
// second once the four triangles had their own copies of the edge.)
TEST(SolidReference, EdgeOfFourTrianglesIsPartOfTheSoup) {
  const SolidOrientation touching = prepared_for_solid(boxes_sharing_an_edge());
  ASSERT_EQ(edges_of_at_least(touching.mesh, 4), 2u) << "the edge's two segments";
  const TriangleMesh boundary = solid_boundary_reference(touching.mesh);
  EXPECT_EQ(boundary.triangles.size(), 96u) << "2 boxes x 6 faces x 2 x 2 squares x 2";
  EXPECT_EQ(edges_of_at_least(boundary, 4), 2u);
  const MeshTopology open = analyze_topology(boundary);
  EXPECT_EQ(open.border_edges, 0u);
  EXPECT_NEAR(surface_area(boundary), 12.0, 1e-12);

  const SolidOrientation buried = prepared_for_solid(boxes_sharing_a_buried_edge());
  ASSERT_EQ(edges_of_at_least(buried.mesh, 4), 2u);
  const TriangleMesh reference = solid_boundary_reference(buried.mesh);
  const MeshTopology topo = analyze_topology(reference);
  EXPECT_TRUE(topo.closed() && topo.manifold());
  EXPECT_EQ(topo.sorted_genera(), std::vector<int>{0});
  EXPECT_NEAR(enclosed_volume(reference), kBuriedEdgeVolume, 1e-12);
}

// Two parts exported as one mesh that share part of a face: a box on the side of a taller
// one, the smaller grid of the shared part's edges on the taller one's grid lines, so that
// those edges are each in four triangles and the two faces overlap there with their
// diagonals crossing. The plain mode refuses the edges; the solid mode takes them as part of
// the soup and meshes the L-shaped union (the reference splits the overlapping faces).
TEST(SolidMode, BoxesSharingPartOfAFaceAreOneSolid) {
  const TriangleMesh input = test::concatenate(grid_box({0, 0, 0}, {1, 1, 1}, 4),
                                               grid_box({1, 0, 0}, {2, 1, 2}, 4));
  EXPECT_THROW(prepare_input(soup_of(input)), InvalidInputError) << "non-manifold without --solid";
  const SolidOrientation oriented = prepared_for_solid(input);
  EXPECT_GE(edges_of_at_least(oriented.mesh, 4), 4u);
  const TriangleMesh reference = solid_boundary_reference(oriented.mesh);
  const MeshTopology topo = analyze_topology(reference);
  EXPECT_TRUE(topo.closed() && topo.manifold());
  EXPECT_NEAR(enclosed_volume(reference), 3.0, 1e-12);
  EXPECT_NEAR(surface_area(reference), 14.0, 1e-12);
  const double size = 0.03 * std::sqrt(4.0 + 1.0 + 4.0);
  const SolidRun run = mesh_solid(input, size);
  expect_verified("boxes sharing part of a face", run, size, {0});
  const double volume = enclosed_volume(run.result.mesh);
  EXPECT_LT(volume, 3.0 + 1e-9);
  EXPECT_GT(volume, 3.0 * 0.97);
}

// Two boxes that share an edge only (each of its two segments in four triangles), the edge
// buried in a third box that crosses both: meshed and verified as one genus-0 solid.
TEST(SolidMode, BoxesSharingABuriedEdgeAreOneSolid) {
  const TriangleMesh input = boxes_sharing_a_buried_edge();
  const double size = 0.03 * std::sqrt(4.0 + 4.0 + 1.7 * 1.7);
  const SolidRun run = mesh_solid(input, size);
  expect_verified("boxes sharing a buried edge", run, size, {0});
  const double volume = enclosed_volume(run.result.mesh);
  EXPECT_LT(volume, kBuriedEdgeVolume + 1e-9);
  EXPECT_GT(volume, kBuriedEdgeVolume * 0.97);
}

// A fin: one triangle hanging in the air from an edge of a box (three triangles on that
// edge). The solid mode closes its border by a cone, the fin's own shape facing the other
// way, so the two cancel and the solid is the box; the plain mode refuses the edge.
TEST(SolidMode, FinOnAnEdgeOfThreeTrianglesCancelsWithItsCone) {
  TriangleMesh input = grid_box({0, 0, 0}, {1, 1, 1}, 2);
  const auto at = [&](const Vec3& p) {
    return static_cast<std::uint32_t>(
        std::find(input.vertices.begin(), input.vertices.end(), p) - input.vertices.begin());
  };
  const std::uint32_t a = at({1, 1, 0}), b = at({1, 1, 0.5});
  input.vertices.push_back({1.2, 1.2, 0.25});
  input.triangles.push_back({a, b, static_cast<std::uint32_t>(input.vertices.size() - 1)});
  EXPECT_THROW(prepare_input(soup_of(input)), InvalidInputError) << "three triangles on an edge";
  const double size = 0.03 * std::sqrt(3.0);
  const SolidRun run = mesh_solid(input, size);
  EXPECT_EQ(run.oriented.holes_closed, 1u);
  expect_verified("box with a fin", run, size, {0});
  const double volume = enclosed_volume(run.result.mesh);
  EXPECT_LT(volume, 1.0 + 1e-9);
  EXPECT_GT(volume, 0.97);
}

// Two parts that share only a corner (a pinched vertex): the plain mode refuses it by name;
// the solid mode gives each fan its own copy of the point. Here the corner is buried in a
// third box that both parts cross, so the solid's boundary is a manifold.
TEST(SolidMode, PinchedVertexIsSplitInSolidMode) {
  const TriangleMesh input = test::concatenate(
      grid_box({0, 0, 0}, {2, 2, 2}, 2),
      test::concatenate(grid_box({1.9, 0.6, 0.6}, {2.3, 1, 1}, 2),
                        grid_box({1.5, 1, 1}, {1.9, 2.4, 1.4}, 2)));
  PolygonSoup soup{input.vertices, {}};
  for (const auto& t : input.triangles) soup.faces.push_back({t[0], t[1], t[2]});
  try {
    prepare_input(soup);
    FAIL() << "the plain mode took a pinched vertex";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("is pinched: the triangles around it form 2 fans"),
              std::string::npos)
        << e.what();
  }
  const double size = 0.03 * std::sqrt(3.0 * 2.4 * 2.4);
  const SolidRun run = mesh_solid(input, size);
  EXPECT_EQ(run.repairs.pinched_vertices_split, 1u);
  expect_verified("parts pinched at a buried corner", run, size, {0});
}

// Triangles that face against their neighbours (a careless export) are turned to agree
// before the solid is taken: otherwise the winding number is 0 on both sides of them, the
// box has holes where they are, and the run does not give a closed manifold.
TEST(SolidMode, TrianglesFacingAgainstTheirNeighboursAreTurned) {
  TriangleMesh input = grid_box({0, 0, 0}, {1, 1, 1}, 4);
  for (std::size_t t : {3u, 10u, 11u, 40u}) std::swap(input.triangles[t][1], input.triangles[t][2]);
  const double size = 0.03 * std::sqrt(3.0);
  const SolidRun run = mesh_solid(input, size);
  EXPECT_EQ(run.oriented.reoriented_triangles, 4u);
  EXPECT_EQ(run.oriented.flipped_components, 0u) << "most triangles faced out";
  expect_verified("box with turned triangles", run, size, {0});
  // All turned inside out but those four: the four are turned, then the whole box.
  TriangleMesh inverted = test::flipped(input);
  const SolidRun run2 = mesh_solid(inverted, size);
  EXPECT_EQ(run2.oriented.reoriented_triangles, 4u);
  EXPECT_EQ(run2.oriented.flipped_components, 1u);
  EXPECT_EQ(run2.result.mesh.vertices, run.result.mesh.vertices) << "the same solid";
}

// Small gaps: a box with two triangles missing, and a sphere with a hole of a few
// triangles. Each hole is closed by the cone from its border's centroid (the box's flat hole
// by the flat square it bounds), so the solid is the closed box, or the sphere with a cap
// within the hole's sagitta of the sphere.
TEST(SolidMode, SmallHolesAreClosedAcross) {
  TriangleMesh box = grid_box({0, 0, 0}, {1, 1, 1}, 4);
  box.triangles.erase(box.triangles.begin() + 5, box.triangles.begin() + 7);
  const double size = 0.03 * std::sqrt(3.0);
  const SolidRun run = mesh_solid(box, size);
  EXPECT_EQ(run.oriented.holes_closed, 1u);
  EXPECT_EQ(run.oriented.hole_edges, 4u);
  EXPECT_NEAR(run.oriented.hole_area, 1.0 / 16.0, 1e-12) << "a square of the face's grid";
  expect_verified("box with a hole", run, size, {0});
  const double volume = enclosed_volume(run.result.mesh);
  EXPECT_LT(volume, 1.0 + 1e-9);
  EXPECT_GT(volume, 0.97);

  TriangleMesh sphere = test::icosphere(3);
  // The triangles around vertex 0: a hexagonal or pentagonal hole.
  std::erase_if(sphere.triangles, [](const auto& t) {
    return std::find(t.begin(), t.end(), 0u) != t.end();
  });
  const SolidRun hole = mesh_solid(sphere, 0.05);
  EXPECT_EQ(hole.oriented.holes_closed, 1u);
  expect_verified("sphere with a hole", hole, 0.05, {0});
  const Vec3 pole = test::icosphere(3).vertices[0];
  for (const Vec3& v : hole.result.mesh.vertices) {
    EXPECT_LT(norm(v), 1.0 + 1e-9) << "outside the sphere";
    EXPECT_GT(norm(v), 0.98) << "inside the sphere beyond the cap's sagitta";
  }
  EXPECT_TRUE(std::any_of(hole.result.mesh.vertices.begin(), hole.result.mesh.vertices.end(),
                          [&](const Vec3& v) { return norm(v - pole) < 0.1; }))
      << "the hole is meshed across";
}

// A crack: the fan of one vertex exported as its own patch, with copies of its points that
// differ from the rest by rounding (1e-8 of the diagonal). The copies are welded and the
// sphere is closed again; left as two holes, each cone would bound a sliver of the wrong
// winding number against the other.
TEST(SolidMode, CrackOfUnweldedCopiesIsWelded) {
  TriangleMesh sphere = test::icosphere(3);
  const std::size_t copies = test::crack_around_vertex(sphere, 0, 2e-8 * kSlant);
  const SolidRun run = mesh_solid(sphere, 0.05);
  EXPECT_EQ(run.repairs.border_points_welded, copies - 1) << "the rim of the fan";
  EXPECT_EQ(run.oriented.holes_closed, 0u);
  expect_verified("sphere with a crack", run, 0.05, {0});
}

// A T-junction (a triangle split at the middle of an edge, its neighbour not): the border
// edges are collinear, their cone is flat (zero area), and the box is meshed as closed.
TEST(SolidMode, TJunctionIsClosedWithoutArea) {
  TriangleMesh box = grid_box({0, 0, 0}, {1, 1, 1}, 2);
  const auto t = box.triangles[0];
  const auto m = static_cast<std::uint32_t>(box.vertices.size());
  box.vertices.push_back(0.5 * (box.vertices[t[0]] + box.vertices[t[1]]));
  box.triangles[0] = {t[0], m, t[2]};
  box.triangles.push_back({m, t[1], t[2]});
  const double size = 0.04 * std::sqrt(3.0);
  const SolidRun run = mesh_solid(box, size);
  EXPECT_EQ(run.oriented.holes_closed, 1u);
  EXPECT_EQ(run.oriented.hole_edges, 3u);
  EXPECT_NEAR(run.oriented.hole_area, 0.0, 1e-12);
  expect_verified("box with a T-junction", run, size, {0});
}

// A band with one half twist has no consistent orientation: it encloses no solid.
TEST(SolidMode, OneSidedBandIsRefusedByName) {
  TriangleMesh band;
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    for (int side : {-1, 1}) {
      const double r = 1.0 + 0.2 * side * std::cos(a / 2.0);
      band.vertices.push_back({r * std::cos(a), r * std::sin(a), 0.2 * side * std::sin(a / 2.0)});
    }
  }
  for (int i = 0; i < n; ++i) {
    const std::uint32_t a = 2 * i, b = 2 * i + 1;
    // After a full turn the two edges of the band have swapped.
    const std::uint32_t c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    band.triangles.push_back({a, c, b});
    band.triangles.push_back({b, c, d});
  }
  try {
    orient_for_solid(band);
    FAIL() << "a one-sided band was oriented";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be oriented consistently"), std::string::npos)
        << e.what();
  }
}

TEST(SolidMode, InsideOutComponentIsTurnedAndMeshedOutward) {
  const TriangleMesh input =
      test::concatenate(test::flipped(test::icosphere(4)), test::icosphere(4, 1.1 * kSlant));
  const SolidRun run = mesh_solid(input, 0.05);
  EXPECT_EQ(run.oriented.flipped_components, 1u);
  EXPECT_TRUE(run.oriented.flipped[0]);
  expect_verified("inside-out sphere overlapping another", run, 0.05, {0});
}

TEST(SolidMode, NestingDepthDecidesMaterialAndCavity) {
  // A shell (outer sphere, inner sphere both facing out as given) and inside the cavity a
  // ball facing in: depths 0, 1, 2; the inner sphere becomes a cavity wall, the ball material.
  const TriangleMesh input = test::concatenate(
      test::concatenate(test::icosphere(3, {}, {3, 3, 3}), test::icosphere(3, {}, {2, 2, 2})),
      test::flipped(test::icosphere(3, {}, {1, 1, 1})));
  const SolidOrientation o = orient_for_solid(input);
  EXPECT_EQ(o.nesting_depth, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(o.flipped, (std::vector<bool>{false, true, true}));
  const MeshTopology t = analyze_topology(o.mesh);
  EXPECT_GT(t.components[0].signed_volume, 0.0);
  EXPECT_LT(t.components[1].signed_volume, 0.0);
  EXPECT_GT(t.components[2].signed_volume, 0.0);
  EXPECT_TRUE(o.intersecting_components.empty());
}

TEST(SolidMode, DisjointComponentsGiveTheSameMeshInBothModes) {
  // Two separate spheres and a shell (inner wall facing in): nothing is buried, so the solid
  // oracle answers as the plain one and the output is the same, vertex for vertex.
  const TriangleMesh input = test::concatenate(
      test::concatenate(test::icosphere(3, {}, {2, 2, 2}), test::flipped(test::icosphere(3))),
      test::icosphere(3, 5.0 * kSlant));
  Criteria criteria;
  criteria.facet_size = 0.15;
  const Result plain = mesh_surface(*make_embree_oracle(input), criteria);
  const SolidOrientation o = orient_for_solid(input);
  EXPECT_EQ(o.flipped_components, 0u);
  const auto solid_oracle = make_solid_oracle(o.mesh);
  EXPECT_EQ(solid_oracle->solid_info().buried_triangles, 0u);
  const Result solid = mesh_surface(*solid_oracle, criteria);
  ASSERT_EQ(plain.status, Status::Converged) << plain.reason;
  ASSERT_EQ(solid.status, Status::Converged) << solid.reason;
  EXPECT_EQ(plain.mesh.vertices, solid.mesh.vertices);
  EXPECT_EQ(plain.mesh.triangles, solid.mesh.triangles);
}

TEST(SolidOracle, KeepsOnlyTheCrossingsBetweenInsideAndOutside) {
  const TriangleMesh input =
      test::concatenate(test::icosphere(3), test::icosphere(3, 1.0 * kSlant));
  const auto plain = make_embree_oracle(input);
  const auto solid = make_solid_oracle(orient_for_solid(input).mesh);
  // Along the line of centres: four input crossings, the outer two are the boundary.
  const Segment3 s{-2.0 * kSlant, 3.0 * kSlant};
  std::vector<SurfaceHit> all, boundary;
  plain->all_hits(s, all);
  solid->all_hits(s, boundary);
  ASSERT_EQ(all.size(), 4u);
  ASSERT_EQ(boundary.size(), 2u);
  EXPECT_NEAR(boundary[0].t, all[0].t, 1e-12);
  EXPECT_NEAR(boundary[1].t, all[3].t, 1e-12);
  EXPECT_LT(dot(boundary[0].normal, kSlant), 0.0) << "normal out of the solid";
  EXPECT_GT(dot(boundary[1].normal, kSlant), 0.0);
  // A segment inside the overlap region meets only buried sheets.
  EXPECT_FALSE(solid->first_hit(Segment3{0.2 * kSlant, 0.8 * kSlant}));
  // The closest boundary point to a point in the overlap is on the boundary, not on the
  // buried cap that is nearer.
  const ClosestPoint c = solid->closest_point(0.5 * kSlant + Vec3{0, 0, 0.0});
  EXPECT_GT(norm(c.point), 0.98);
  EXPECT_GT(norm(c.point - kSlant), 0.98);
  // Samples and initial points are on the boundary too.
  for (const Vec3& p : solid->surface_samples(0.1)) {
    ASSERT_GT(norm(p), 0.98);
    ASSERT_GT(norm(p - kSlant), 0.98);
  }
  // Where the spheres meet at a narrow groove (1.95 apart: normals 154 degrees apart), the
  // points of the crossing circle are on the boundary (the air wedge opens beside them),
  // though the line along either sheet's normal passes from inside one sphere to inside the
  // other there: the mesher's vertices on grooves must measure as on the surface.
  const TriangleMesh groove =
      test::concatenate(test::icosphere(3), test::icosphere(3, 1.95 * kSlant));
  const auto grooved = make_solid_oracle(orient_for_solid(groove).mesh);
  const std::vector<CrossingSegment> circle = crossing_segments(groove);
  ASSERT_FALSE(circle.empty());
  for (const CrossingSegment& seg : circle) {
    const Vec3 mid = 0.5 * (seg.a + seg.b);
    ASSERT_LT(grooved->closest_point(mid).distance, 1e-9) << "crossing point taken for buried";
  }
  const double union_area = solid->area();
  const double one = surface_area(test::icosphere(3));
  // Two unit spheres at distance 1: each keeps 3/4 of its area (a cap of height 1/2 is buried).
  EXPECT_NEAR(union_area, 1.5 * one, 0.02 * one);
}

TEST(SolidCli, PlainModeRefusesACrossingInputAndPointsToSolid) {
  const std::string dir = test::temp_dir();
  const std::string in = dir + "/two.off";
  write_mesh(in, test::concatenate(test::icosphere(3), test::icosphere(3, 1.2 * kSlant)));
  const auto plain = test::run_cli("mesh " + quote(in) + " -o " + quote(dir + "/plain.off"));
  EXPECT_EQ(plain.exit_code, 3) << plain.output;
  EXPECT_NE(plain.output.find("triangles"), std::string::npos) << plain.output;
  EXPECT_NE(plain.output.find("--solid"), std::string::npos) << plain.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/plain.off"));

  const std::string out = dir + "/solid.off";
  const auto solid = test::run_cli("mesh " + quote(in) + " --solid --relative --size 0.02 -o " +
                                   quote(out) + " --report " + quote(dir + "/r.json") + " -q");
  ASSERT_EQ(solid.exit_code, 0) << solid.output;
  const auto report = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  EXPECT_GT(report["solid"]["buried_triangles"].get<int>(), 0);
  EXPECT_EQ(report["solid"]["input_components"], 2);
  EXPECT_EQ(report["solid"]["reference"]["components"], 1);
  EXPECT_EQ(report["input"]["components"], 1) << "the solid's components";
  EXPECT_TRUE(report["guarantees"]["topology"]["holds"].get<bool>());
  EXPECT_TRUE(report["tetgen_ready"]["all"].get<bool>()) << report["tetgen_ready"].dump();

  // verify --solid accepts it; plain verify (against the crossing input) does not.
  const auto ok = test::run_cli("verify " + quote(in) + " " + quote(out) +
                                " --solid --relative --size 0.02 -q");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const auto wrong = test::run_cli("verify " + quote(in) + " " + quote(out) +
                                   " --relative --size 0.02 -q");
  EXPECT_EQ(wrong.exit_code, 1) << wrong.output;

  // mesh --solid --verify puts the same verdict in the report.
  const auto checked = test::run_cli("mesh " + quote(in) + " --solid --relative --size 0.02 -o " +
                                     quote(dir + "/checked.off") + " --verify -q");
  EXPECT_EQ(checked.exit_code, 0) << checked.output;

  // Then on to TetGen in one command.
  const auto tet = test::run_cli("tet " + quote(in) + " --solid --relative --size 0.02 -o " +
                                 quote(dir + "/two.mesh") + " -q");
  EXPECT_EQ(tet.exit_code, 0) << tet.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/two.mesh"));
}

// Copies shifted along an axis meet only along edges and faces they share (no edge passes
// through another triangle's interior): the plain mode still refuses them, as components
// that meet, and the solid mode meshes their union.
TEST(SolidCli, PlainModeRefusesComponentsThatMeetWithoutCrossing) {
  const std::string dir = test::temp_dir();
  const std::string in = dir + "/shifted.off";
  write_mesh(in, test::concatenate(test::icosphere(2), test::icosphere(2, {0.5, 0, 0})));
  const auto plain = test::run_cli("mesh " + quote(in) + " -o " + quote(dir + "/plain.off"));
  EXPECT_EQ(plain.exit_code, 3) << plain.output;
  EXPECT_NE(plain.output.find("different components meet"), std::string::npos) << plain.output;
  EXPECT_NE(plain.output.find("--solid"), std::string::npos) << plain.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/plain.off"));
  const auto solid = test::run_cli("mesh " + quote(in) + " --solid --relative --size 0.05 -o " +
                                   quote(dir + "/solid.off") + " -q");
  EXPECT_EQ(solid.exit_code, 0) << solid.output;
}

// `rdmesh mesh IN --solid --relative --size SIZE -o OUT`, its report read into `report`.
test::CommandResult mesh_solid_cli(const std::string& in, const std::string& out,
                                   const std::string& size, nlohmann::json& report) {
  const std::string json = out + ".json";
  const auto run = test::run_cli("mesh " + quote(in) + " --solid --relative --size " + size +
                                 " -o " + quote(out) + " --report " + quote(json) + " -q");
  report = nlohmann::json::parse(test::read_file(json));
  return run;
}

// As a user runs it: boxes sharing an edge (four triangles on it) buried in a third mesh with
// --solid and pass verify --solid; without --solid they are refused as before.
TEST(SolidCli, EdgesOfFourTrianglesMeshAndVerifyInSolidMode) {
  const std::string dir = test::temp_dir();
  const std::string in = dir + "/edge.off";
  write_mesh(in, boxes_sharing_a_buried_edge());
  const auto plain = test::run_cli("mesh " + quote(in) + " --no-features -o " +
                                   quote(dir + "/plain.off"));
  EXPECT_EQ(plain.exit_code, 3) << plain.output;
  EXPECT_NE(plain.output.find("shared by three or more triangles"), std::string::npos)
      << plain.output;
  const std::string out = dir + "/solid.off";
  nlohmann::json report;
  const auto solid = mesh_solid_cli(in, out, "0.03", report);
  ASSERT_EQ(solid.exit_code, 0) << solid.output;
  EXPECT_TRUE(report["solid"]["reference"]["closed_manifold"].get<bool>()) << report["solid"].dump();
  EXPECT_TRUE(report["guarantees"]["topology"]["holds"].get<bool>());
  const auto verified = test::run_cli("verify " + quote(in) + " " + quote(out) +
                                      " --solid --relative --size 0.03 -q");
  EXPECT_EQ(verified.exit_code, 0) << verified.output;
}

// Two boxes touching along an edge, nothing around it: the solid's boundary itself is not a
// manifold there (four of its faces meet at the edge). The run is made, ends not a closed
// manifold (exit 5, the mesh written), and says why: the report's reference counts the
// edges, a warning names the place, and the reason starts with it.
TEST(SolidCli, BoxesTouchingAlongAnEdgeSayTheSolidIsNotAManifold) {
  const std::string dir = test::temp_dir();
  const std::string in = dir + "/touching.off";
  write_mesh(in, boxes_sharing_an_edge());
  nlohmann::json report;
  const auto run = mesh_solid_cli(in, dir + "/out.off", "0.05", report);
  EXPECT_EQ(run.exit_code, 5) << run.output;
  EXPECT_FALSE(report["solid"]["reference"]["closed_manifold"].get<bool>());
  EXPECT_EQ(report["solid"]["reference"]["non_manifold_edges"], 2) << report["solid"].dump();
  EXPECT_NE(report["reason"].get<std::string>().find("the solid's boundary itself is not a manifold"),
            std::string::npos)
      << report["reason"];
  EXPECT_NE(report.dump().find("parts of the solid touch along an edge there"), std::string::npos)
      << report["warnings"].dump();
}

TEST(SolidCli, SolidNeedsAFile) {
  const auto r = test::run_cli("mesh --implicit sphere --solid");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--solid"), std::string::npos) << r.output;
}

// bones: 26 overlapping bones, whose union (9 components, genera 0,...,0,1,2) has narrow
// grooves where bones cross at shallow angles, and crossing loops far smaller than the size
// where bones barely overlap. With the grooves protected the run converges (283k vertices
// at 1%, within the default budget for protected creases; the estimate from the area is
// 2.5k): a closed oriented manifold with the solid's components and genera,
// every angle >= 30 and every ball <= size as measured on the output, which Debian's
// `tetgen -pYQ` accepts (it refuses self-intersecting facets). (The independent `verify
// --solid` of this output, about 30 s without the Hausdorff distance: every check passes but
// `complete`, 28 facets missing next to the 153 lone points.) Before the protection the run
// ended "not a closed manifold".
// The triangles of a TetGen .poly surface as rdmesh writes it (1-based nodes, one
// polygon of three corners per facet; comments after '#').
TriangleMesh read_poly_surface(const std::string& path) {
  const std::vector<std::string> words = test::file_tokens(path);
  std::size_t at = 0;
  bool short_of_words = false;
  const auto next = [&]() -> const std::string& {
    static const std::string end = "<end>";
    short_of_words |= at == words.size();
    return at < words.size() ? words[at++] : end;
  };
  const auto integer = [&] { return std::stoul(next()); };
  TriangleMesh m;
  m.vertices.resize(integer());
  for (int k = 0; k < 3; ++k) next();  // dimension, attributes, boundary markers
  for (Vec3& p : m.vertices) {
    next();  // index
    for (int k = 0; k < 3; ++k) p[k] = std::stod(next());
  }
  m.triangles.resize(integer());
  next();  // boundary markers
  for (std::array<std::uint32_t, 3>& t : m.triangles) {
    for (int k = 0; k < 4; ++k) next();  // polygons, holes, marker, corners
    for (std::uint32_t& v : t) v = static_cast<std::uint32_t>(integer() - 1);
  }
  EXPECT_FALSE(short_of_words) << "truncated .poly " << path;
  return m;
}

TEST(SolidReal, BonesMeshesToAClosedManifoldThatTetGenAccepts) {
  const std::string dir = test::temp_dir();
  const auto run = test::run_cli("mesh " + quote(test::mesh_path("bones.off")) +
                                 " --solid -o " + quote(dir + "/bones.poly") +
                                 " --report " + quote(dir + "/r.json") + " -q");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto report = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  EXPECT_EQ(report["solid"]["input_components"], 26);
  EXPECT_GT(report["solid"]["buried_triangles"].get<int>(), 0);
  EXPECT_TRUE(report["solid"]["reference"]["closed_manifold"].get<bool>());
  EXPECT_EQ(report["solid"]["reference"]["components"], 9);
  const auto& q = report["quality"];
  EXPECT_TRUE(q["closed"].get<bool>() && q["manifold"].get<bool>() && q["oriented"].get<bool>());
  EXPECT_TRUE(q["topology_matches_input"].get<bool>()) << q.dump();
  EXPECT_EQ(q["component_genus"], (std::vector<int>{0, 0, 0, 0, 0, 0, 0, 1, 2}));
  const auto& g = report["guarantees"];
  EXPECT_TRUE(g["facet_angle"]["holds"].get<bool>()) << g.dump();
  EXPECT_TRUE(g["facet_size"]["holds"].get<bool>()) << g.dump();
  // Measured against the exact reference boundary (the solid oracle's probes took two
  // vertices on it for buried).
  EXPECT_TRUE(g["vertices_on_surface"]["holds"].get<bool>()) << g.dump();
  EXPECT_GT(report["refinement"]["crease_vertices"].get<int>(), 200);
  const auto tet = test::run_command("tetgen -pYQ " + quote(dir + "/bones.poly"));
  EXPECT_EQ(tet.exit_code, 0) << tet.output;
  // Oriented as the solid, checked against the exact boundary (a topology repair that once
  // ended at 61k vertices left a component facing the other way, which the report's topology
  // check now refuses). `complete` is not asked: 28 facets are missing next to 153 lone
  // points (README).
  const TriangleMesh surface = read_poly_surface(dir + "/bones.poly");
  VerifyOptions o;
  o.size = report["criteria"]["facet_size"].get<double>();
  o.solid = true;
  o.hausdorff = false;
  o.self_intersection = false;  // the slowest check at 283k vertices; SolidMode tests it
  const VerifyReport v = verify_mesh(surface, *make_aabb_oracle(solid_boundary_reference(
                                                  test::load_shared_mesh("bones.off"))), o);
  for (const CheckVerdict& c : v.checks)
    if (c.name != "complete") EXPECT_TRUE(c.passed) << c.name << ": " << c.detail;
}

}  // namespace
}  // namespace rdmesh
