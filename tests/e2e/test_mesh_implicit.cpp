// End-to-end meshing of analytic surfaces whose truth is known: every vertex on the surface,
// the ball, angle and topology guarantees, and the Hausdorff bound.

#include <gtest/gtest.h>

#include <cmath>

#include "rdmesh/certify.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "test_support.h"

namespace rdmesh {
namespace {

using test::Expectations;

Result mesh(const SurfaceOracle& oracle, double size, double angle = 30.0) {
  Criteria c;
  c.facet_size = size;
  c.facet_angle_deg = angle;
  return mesh_surface(oracle, c);
}

TEST(MeshImplicit, SphereVerticesOnSurfaceAndGuarantees) {
  const double r = 2.5;
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(r, {0.3, -0.2, 0.1})});
  const double eps = 0.08 * r;
  const Result result = mesh(*oracle, eps);
  ASSERT_EQ(result.status, Status::Converged) << result.reason;
  for (const Vec3& v : result.mesh.vertices)
    ASSERT_NEAR(distance(v, {0.3, -0.2, 0.1}), r, 1e-9 * r);
  EXPECT_EQ(result.stats.initial_points + result.stats.insertions, result.mesh.vertices.size());
  test::expect_certified("sphere", result.mesh, *oracle, {.size = eps, .genera = {0}});
  // The report's own measurements agree with the independent ones.
  EXPECT_LE(result.quality.max_ball_radius, eps);
  EXPECT_GE(result.quality.min_angle_deg, 30.0 - 1e-9);
  EXPECT_TRUE(result.quality.closed && result.quality.manifold && result.quality.oriented);
  ASSERT_TRUE(result.quality.topology_matches_input.has_value());
  EXPECT_TRUE(*result.quality.topology_matches_input);
  // Size: between the ideal equilateral count and a few times it.
  const std::size_t ideal = estimate_vertex_count(4 * M_PI * r * r, eps);
  EXPECT_GE(result.mesh.vertices.size(), ideal);
  EXPECT_LE(result.mesh.vertices.size(), 4 * ideal);
}

TEST(MeshImplicit, TorusHasGenusOne) {
  const auto oracle = make_implicit_oracle(
      {ImplicitShape::torus(1.0, 0.35, Similarity::rotation_about({1, 1, 0}, 0.7))});
  const double eps = 0.05;
  const Result result = mesh(*oracle, eps);
  ASSERT_EQ(result.status, Status::Converged) << result.reason;
  test::expect_certified("torus", result.mesh, *oracle, {.size = eps, .genera = {1}});
}

TEST(MeshImplicit, TwoDisjointSpheresGiveTwoComponents) {
  const auto oracle = make_implicit_oracle(
      {ImplicitShape::sphere(1.0, {-1.6, 0, 0}), ImplicitShape::sphere(0.5, {1.2, 0.3, 0})});
  const double eps = 0.06;
  const Result result = mesh(*oracle, eps);
  ASSERT_EQ(result.status, Status::Converged) << result.reason;
  test::expect_certified("two spheres", result.mesh, *oracle, {.size = eps, .genera = {0, 0}});
}

// An oracle that answers as `o` does but claims another topology for its surface.
class ClaimedTopology final : public test::ForwardingOracle {
 public:
  ClaimedTopology(const SurfaceOracle& o, SurfaceTopology claim)
      : ForwardingOracle(o), claim_(std::move(claim)) {}
  std::optional<SurfaceTopology> topology() const override { return claim_; }

 private:
  SurfaceTopology claim_;
};

// The topology check compares the side each component faces as well as the genera: two
// spheres claimed to be a solid and the wall of a cavity are not what the (outward) facets
// of two spheres show, in the refinement's check and in the report.
TEST(MeshImplicit, TopologyCheckComparesTheSideEachComponentFaces) {
  const auto spheres = make_implicit_oracle(
      {ImplicitShape::sphere(1.0, {-1.6, 0, 0}), ImplicitShape::sphere(0.5, {1.2, 0.3, 0})});
  ASSERT_EQ(spheres->topology()->component_orientation, (std::vector<int>{1, 1}));
  const double eps = 0.15;
  const Result truth = mesh(*spheres, eps);
  ASSERT_EQ(truth.status, Status::Converged) << truth.reason;
  ASSERT_TRUE(truth.quality.topology_matches_input.has_value());
  EXPECT_TRUE(*truth.quality.topology_matches_input);
  EXPECT_EQ(truth.quality.components_facing_in, 0u);
  EXPECT_EQ(truth.quality.input_components_facing_in, std::optional<std::size_t>(0));

  const ClaimedTopology cavity(*spheres, {.component_genus = {0, 0}, .component_orientation = {1, -1}});
  const Result claimed = mesh(cavity, eps);
  EXPECT_EQ(claimed.quality.component_genus, truth.quality.component_genus);
  ASSERT_TRUE(claimed.quality.topology_matches_input.has_value());
  EXPECT_FALSE(*claimed.quality.topology_matches_input);
  EXPECT_EQ(claimed.quality.input_components_facing_in, std::optional<std::size_t>(1));

  // Without orientations the genera decide, as they did alone before.
  const ClaimedTopology genera(*spheres, {.component_genus = {0, 0}});
  const Result unknown = mesh(genera, eps);
  ASSERT_TRUE(unknown.quality.topology_matches_input.has_value());
  EXPECT_TRUE(*unknown.quality.topology_matches_input);
  EXPECT_FALSE(unknown.quality.input_components_facing_in.has_value());
  EXPECT_EQ(unknown.mesh.vertices, truth.mesh.vertices);
}

TEST(MeshImplicit, EllipsoidWithDistanceCriterion) {
  const auto oracle = make_implicit_oracle({ImplicitShape::ellipsoid(1.0, 0.5, 0.3)});
  Criteria c;
  c.facet_size = 0.1;
  c.facet_distance = 0.005;
  const Result result = mesh_surface(*oracle, c);
  ASSERT_EQ(result.status, Status::Converged) << result.reason;
  test::expect_certified("ellipsoid", result.mesh, *oracle, {.size = 0.1, .genera = {0}});
  EXPECT_LE(result.quality.max_center_distance, 0.005 * (1 + 1e-9));
}

TEST(MeshImplicit, AngleBoundIsHonouredBelowThirty) {
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  const Result result = mesh(*oracle, 0.1, 20.0);
  ASSERT_EQ(result.status, Status::Converged);
  EXPECT_GE(angle_range(result.mesh).min_deg, 20.0 - 1e-6);
  // A weaker angle bound needs fewer points than 30 degrees.
  const Result strict = mesh(*oracle, 0.1, 30.0);
  EXPECT_LE(result.mesh.vertices.size(), strict.mesh.vertices.size());
}

TEST(MeshImplicit, VertexBudgetStopsWithStatus) {
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  Criteria c;
  c.facet_size = 0.02;
  Options o;
  const std::size_t estimate = estimate_vertex_count(4 * M_PI, 0.02);
  o.max_vertices = estimate + estimate / 10;
  const Result result = mesh_surface(*oracle, c, o);
  EXPECT_EQ(result.status, Status::VertexLimitReached);
  EXPECT_NE(result.reason.find("budget"), std::string::npos) << result.reason;
  EXPECT_LE(result.stats.initial_points + result.stats.insertions, *o.max_vertices);
  EXPECT_FALSE(result.mesh.triangles.empty());
}

TEST(MeshImplicit, CancelStopsWithStatus) {
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  Criteria c;
  c.facet_size = 0.01;
  Options o;
  o.cancel = [] { return true; };
  const Result result = mesh_surface(*oracle, c, o);
  EXPECT_EQ(result.status, Status::Cancelled);
}

// A budget reached inside a split: each part stops at its share, the refinement after it
// at the budget; the same on one and two threads.
TEST(MeshImplicit, BudgetReachedInASplitStopsAtTheBudget) {
  const auto oracle = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
  Criteria c;
  c.facet_size = 0.05;  // estimate about 2400 vertices; 4167 needed
  std::optional<Result> first;
  for (const int threads : {1, 2}) {
    Options o;
    o.threads = threads;
    o.split_from_estimate = 0;
    o.max_vertices = 2600;  // the first split at 2000 vertices
    Result r = mesh_surface(*oracle, c, o);
    EXPECT_EQ(r.status, Status::VertexLimitReached) << r.reason;
    EXPECT_GT(r.stats.split_insertions, 0u);
    EXPECT_EQ(r.stats.initial_points + r.stats.insertions, *o.max_vertices);
    if (!first) {
      first = std::move(r);
      continue;
    }
    EXPECT_EQ(r.mesh.vertices, first->mesh.vertices);
    EXPECT_EQ(r.mesh.triangles, first->mesh.triangles);
  }
}

// Cancelled during a split (the first poll after the split began): the run stops there.
TEST(MeshImplicit, CancelInASplitStopsWithStatus) {
  const auto oracle = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
  Criteria c;
  c.facet_size = 0.01;  // estimate about 60k: the first split at about 7.6k vertices
  for (const int threads : {1, 2}) {
    Options o;
    o.threads = threads;
    std::size_t vertices = 0;
    o.progress = [&](const Progress& p) { vertices = p.vertices; };
    o.cancel = [&] { return vertices > 8000; };
    const Result r = mesh_surface(*oracle, c, o);
    EXPECT_EQ(r.status, Status::Cancelled) << r.reason;
    EXPECT_GT(r.stats.split_insertions, 0u);
    EXPECT_LT(r.stats.insertions, 30000u);
  }
}

TEST(MeshImplicit, SameSeedSameOutputDifferentSeedStillCertified) {
  const auto oracle = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
  Criteria c;
  c.facet_size = 0.08;
  Options a, b, other;
  a.threads = 1;
  b.threads = 2;
  other.seed = 12345;
  const Result ra = mesh_surface(*oracle, c, a);
  const Result rb = mesh_surface(*oracle, c, b);
  ASSERT_EQ(ra.mesh.vertices, rb.mesh.vertices);
  ASSERT_EQ(ra.mesh.triangles, rb.mesh.triangles);
  const Result ro = mesh_surface(*oracle, c, other);
  test::expect_certified("torus, other seed", ro.mesh, *oracle, {.size = 0.08, .genera = {1}});
}

TEST(MeshImplicit, HausdorffShrinksWithSize) {
  // On a smooth surface the Hausdorff distance is O(ε²): halving ε divides it by ~4.
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  double previous = 0.0;
  for (double eps : {0.4, 0.2, 0.1}) {
    const Result r = mesh(*oracle, eps);
    ASSERT_EQ(r.status, Status::Converged);
    const auto mo = make_aabb_oracle(r.mesh);
    // Mesh to sphere: an upper bound within ε² / 4; sphere to mesh: samples every ε / 20.
    const HausdorffDistance d = hausdorff_distance(r.mesh, *mo, *oracle, 0.25 * eps * eps, 0,
                                                   0.05 * eps);
    const double h = d.value();
    EXPECT_LE(d.forward - d.lower, 0.25 * eps * eps) << "at eps " << eps;
    EXPECT_LE(h, eps * eps) << "at eps " << eps;  // sphere of radius 1: h ≈ ε²/2 at most
    if (previous > 0.0) EXPECT_LT(h, 0.6 * previous) << "at eps " << eps;
    previous = h;
  }
}

}  // namespace
}  // namespace rdmesh
