// Criteria validation, the vertex estimate and budget, and the refiner's dual-edge
// construction (through the internal probe).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "rdmesh/errors.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "refine_probe.h"
#include "test_support.h"

namespace rdmesh {
namespace {

Criteria with_size(double size) {
  Criteria c;
  c.facet_size = size;
  return c;
}

TEST(Criteria, SizeMustBePositiveAndFinite) {
  EXPECT_NO_THROW(validate_criteria(with_size(0.1), false));
  EXPECT_THROW(validate_criteria(with_size(0.0), false), CriteriaError);
  EXPECT_THROW(validate_criteria(with_size(-1.0), false), CriteriaError);
  EXPECT_THROW(validate_criteria(with_size(NAN), false), CriteriaError);
  EXPECT_THROW(validate_criteria(with_size(INFINITY), false), CriteriaError);
}

TEST(Criteria, AngleAboveThirtyNeedsForceAndSixtyIsImpossible) {
  Criteria c = with_size(1.0);
  c.facet_angle_deg = 30.0;
  EXPECT_NO_THROW(validate_criteria(c, false));
  c.facet_angle_deg = 0.0;
  EXPECT_NO_THROW(validate_criteria(c, false));
  c.facet_angle_deg = 30.5;
  try {
    validate_criteria(c, false);
    ADD_FAILURE() << "accepted 30.5 degrees without force";
  } catch (const CriteriaError& e) {
    EXPECT_NE(std::string(e.what()).find("terminate"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(validate_criteria(c, true));
  c.facet_angle_deg = 60.0;
  EXPECT_THROW(validate_criteria(c, true), CriteriaError);
  c.facet_angle_deg = -1.0;
  EXPECT_THROW(validate_criteria(c, true), CriteriaError);
}

TEST(Criteria, DistanceMustBePositive) {
  Criteria c = with_size(1.0);
  c.facet_distance = 0.01;
  EXPECT_NO_THROW(validate_criteria(c, false));
  c.facet_distance = 0.0;
  EXPECT_THROW(validate_criteria(c, false), CriteriaError);
  c.facet_distance = -0.5;
  EXPECT_THROW(validate_criteria(c, false), CriteriaError);
}

TEST(Criteria, EstimateFollowsAreaOverSizeSquared) {
  // Ideal equilateral mesh: (3√3/2)·ε² of area per vertex.
  const double per_vertex = 1.5 * std::sqrt(3.0);
  EXPECT_NEAR(static_cast<double>(estimate_vertex_count(per_vertex * 1000.0, 1.0)), 1000.0, 1.0);
  EXPECT_NEAR(static_cast<double>(estimate_vertex_count(per_vertex * 1000.0, 0.5)), 4000.0, 1.0);
  EXPECT_GE(estimate_vertex_count(1.0, 1e-12), std::size_t{1} << 40);
  EXPECT_EQ(default_vertex_budget(10), 50'000u);
  EXPECT_EQ(default_vertex_budget(2'000), 50'000u);
  EXPECT_EQ(default_vertex_budget(100'000), 2'000'000u);
  EXPECT_EQ(default_vertex_budget(std::size_t{1} << 40), kMaxDefaultVertices);
}

TEST(Criteria, MeshSurfaceRefusesAnEstimateOverBudgetBeforeStarting) {
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  Options o;
  o.max_vertices = 1000;
  bool progressed = false;
  o.progress = [&](const Progress&) { progressed = true; };
  try {
    mesh_surface(*oracle, with_size(0.01), o);
    ADD_FAILURE() << "no error";
  } catch (const CriteriaError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(std::to_string(estimate_vertex_count(4 * M_PI, 0.01))), std::string::npos)
        << what;
    EXPECT_NE(what.find("budget of 1000"), std::string::npos) << what;
  }
  EXPECT_FALSE(progressed);
}

// Random points on and near a sphere: enough facets of every kind (restricted or not,
// hull facets with ray duals).
std::vector<Vec3> random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> r(0.7, 1.3);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) pts.push_back(r(rng) * normalized({g(rng), g(rng), g(rng)}));
  return pts;
}

// The refiner inserts through its own conflict search and its own construction of the new
// cells (insert_in_hole): the result must be CGAL's triangulation, valid, cell for cell.
TEST(RefinerInsertion, BuildsTheSameDelaunayTriangulationAsCgal) {
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  for (unsigned seed : {1u, 2u, 3u}) {
    std::vector<Vec3> pts = random_points(seed == 3 ? 2000 : 400, seed);
    if (seed == 2)  // far outside the sphere's box too: insertions on the convex hull
      for (int i = 0; i < 20; ++i) pts.push_back(3.0 * pts[static_cast<std::size_t>(i)]);
    const detail::InsertionProbe probe = detail::probe_insertions(pts, *oracle);
    EXPECT_TRUE(probe.valid) << "seed " << seed;
    ASSERT_GT(probe.cells.size(), pts.size()) << "seed " << seed;
    EXPECT_EQ(probe.cells, probe.reference) << "seed " << seed;
  }
}

// The topology repair finds each sample's nearest vertex by a walk over the triangulation's
// edges from the last sample's: it must end at a nearest vertex wherever it starts, the
// queries near the points (as the samples are) or anywhere in and around them.
TEST(RefinerNearestVertex, WalkEndsAtTheNearestPoint) {
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  for (unsigned seed : {4u, 5u}) {
    const std::vector<Vec3> pts = random_points(seed == 4 ? 300 : 1500, seed);
    std::vector<Vec3> queries = random_points(400, seed + 10);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (int i = 0; i < 200; ++i) queries.push_back({u(rng), u(rng), u(rng)});
    const std::vector<std::uint32_t> found = detail::probe_nearest_vertices(pts, queries, *oracle);
    ASSERT_EQ(found.size(), queries.size());
    for (std::size_t q = 0; q < queries.size(); ++q) {
      double best = std::numeric_limits<double>::infinity();
      for (const Vec3& p : pts) best = std::min(best, squared_distance(p, queries[q]));
      ASSERT_LT(found[q], pts.size());
      EXPECT_EQ(squared_distance(pts[found[q]], queries[q]), best)
          << "seed " << seed << ", query " << q;
    }
  }
}

// The output's triangles come in a canonical order, whatever the triangulation's memory
// layout: each starts at its smallest vertex index (orientation kept), and they are sorted.
TEST(RefinerOutput, TrianglesInCanonicalOrder) {
  for (const ImplicitShape& shape :
       {ImplicitShape::torus(1.0, 0.35), ImplicitShape::sphere(1.0)}) {
    const auto oracle = make_implicit_oracle({shape});
    Criteria c;
    c.facet_size = 0.03 * oracle->bounding_box().diagonal();
    const Result r = mesh_surface(*oracle, c, Options());
    ASSERT_EQ(r.status, Status::Converged) << r.reason;
    ASSERT_GT(r.mesh.triangles.size(), 1000u);
    for (const auto& t : r.mesh.triangles) {
      EXPECT_LT(t[0], t[1]);
      EXPECT_LT(t[0], t[2]);
    }
    EXPECT_TRUE(std::is_sorted(r.mesh.triangles.begin(), r.mesh.triangles.end()));
  }
}

// kept_ball (src/refine.cpp) on an analytic surface, whose oracle finds crossings by root
// finding rather than on triangles: each decision agrees with the oracle's own answer, with
// and without the distance criterion (which kept_ball evaluates from the rebuilt centre).
TEST(RefinerKeptBalls, AgreeWithTheOracleOnATorus) {
  const auto oracle = make_implicit_oracle({ImplicitShape::torus(1.0, 0.35)});
  for (const bool distance : {false, true}) {
    Criteria c;
    c.facet_size = 0.03 * oracle->bounding_box().diagonal();
    if (distance) c.facet_distance = 0.002 * oracle->bounding_box().diagonal();
    const detail::KeptBallCheck check = detail::probe_kept_balls(*oracle, c, 1);
    EXPECT_GT(check.kept, 500u) << distance;
    EXPECT_GT(check.lost, 100u) << distance;
    EXPECT_EQ(check.disagreements, 0u) << distance;
    EXPECT_LT(check.max_radius_error, 1e-9) << distance;
  }
}

// The same through the refinement of two real meshes (the production oracle), on one
// thread and during the splits of two.
TEST(RefinerKeptBalls, AgreeWithTheOracleOnRealMeshes) {
  for (const char* name : {"knot1.off", "fandisk.off"}) {
    const auto oracle = make_embree_oracle(test::load_shared_mesh(name));
    Criteria c;
    c.facet_size = 0.01 * oracle->bounding_box().diagonal();
    c.facet_distance = 0.001 * oracle->bounding_box().diagonal();
    for (int threads : {1, 2}) {
      const detail::KeptBallCheck check = detail::probe_kept_balls(*oracle, c, threads);
      EXPECT_GT(check.kept, 5000u) << name << ", " << threads << " threads";
      EXPECT_GT(check.lost, 1000u) << name << ", " << threads << " threads";
      EXPECT_EQ(check.disagreements, 0u) << name << ", " << threads << " threads";
      EXPECT_LT(check.max_radius_error, 1e-9) << name << ", " << threads << " threads";
    }
  }
}

TEST(DualEdge, LiesOnTheFacetAxisBetweenTheCircumcentres) {
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  const std::vector<Vec3> pts = random_points(300, 1);
  const auto duals = detail::probe_facet_duals(pts, *oracle);
  ASSERT_GT(duals.size(), 300u);
  std::size_t rays = 0, restricted = 0, checked = 0;
  for (const auto& d : duals) {
    const Vec3& a = pts[d.vertices[0]];
    const Vec3& b = pts[d.vertices[1]];
    const Vec3& c = pts[d.vertices[2]];
    // The circumcentres of the adjacent cells are equidistant from the facet's vertices.
    for (int k = 0; k < (d.ray ? 1 : 2); ++k) {
      const Vec3& cc = d.cell_circumcenters[k];
      EXPECT_NEAR(distance(cc, a), distance(cc, b), 1e-9 * (1 + distance(cc, a)));
      EXPECT_NEAR(distance(cc, a), distance(cc, c), 1e-9 * (1 + distance(cc, a)));
    }
    if (d.ray) ++rays;
    if (!d.has_dual) {
      EXPECT_FALSE(d.restricted);
      continue;
    }
    ++checked;
    // Every point of the dual is equidistant from the three vertices.
    for (double t : {0.0, 0.5, 1.0}) {
      const Vec3 p = d.dual.point(t);
      const double ra = distance(p, a);
      EXPECT_NEAR(ra, distance(p, b), 1e-9 * (1 + ra));
      EXPECT_NEAR(ra, distance(p, c), 1e-9 * (1 + ra));
    }
    const Vec3 n = normalized(cross(b - a, c - a));
    if (!d.ray) {
      // The clipped dual lies within the segment between the two circumcentres.
      const double s0 = dot(d.cell_circumcenters[0] - a, n);
      const double s1 = dot(d.cell_circumcenters[1] - a, n);
      for (double t : {0.0, 1.0}) {
        const double s = dot(d.dual.point(t) - a, n);
        EXPECT_GE(s, std::min(s0, s1) - 1e-9);
        EXPECT_LE(s, std::max(s0, s1) + 1e-9);
      }
    } else {
      // The ray goes away from the finite cell's fourth vertex.
      const double side = dot(d.finite_opposite - a, n);
      const double s_cc = dot(d.cell_circumcenters[0] - a, n);
      for (double t : {0.0, 1.0}) {
        const double s = dot(d.dual.point(t) - a, n);
        if (side > 0) EXPECT_LE(s, s_cc + 1e-9); else EXPECT_GE(s, s_cc - 1e-9);
      }
    }
    if (d.restricted) {
      ++restricted;
      // The ball centre is on the sphere, and the ball through the facet contains no point.
      EXPECT_NEAR(norm(d.center), 1.0, 1e-12);
      EXPECT_NEAR(distance(d.center, a), d.radius, 1e-9 * d.radius);
      for (const Vec3& q : pts) EXPECT_GE(distance(q, d.center), d.radius * (1 - 1e-9));
    } else {
      // Not restricted: the dual segment does not meet the sphere.
      EXPECT_FALSE(oracle->first_hit(d.dual).has_value());
    }
  }
  EXPECT_GT(rays, 10u);
  EXPECT_GT(restricted, 50u);
  EXPECT_GT(checked, 100u);
}

TEST(DualEdge, RestrictedFacetsOfADenseSampleFormTheSphere) {
  // Points on the sphere only: its restricted Delaunay triangulation is a closed surface
  // whose facets all have ball centres on the sphere.
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  std::vector<Vec3> pts;
  for (const Vec3& p : random_points(400, 7)) pts.push_back(normalized(p));
  const auto duals = detail::probe_facet_duals(pts, *oracle);
  std::size_t restricted = 0;
  for (const auto& d : duals) restricted += d.restricted;
  // A closed triangulation with V vertices has 2V − 4 facets.
  EXPECT_EQ(restricted, 2 * pts.size() - 4);
}

}  // namespace
}  // namespace rdmesh
