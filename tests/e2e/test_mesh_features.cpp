// Piecewise-smooth meshing end to end (run_mesh_job with features, the default): every
// corner an output vertex, every feature curve a chain of output edges on it, every facet
// on one patch with each patch's topology, the angle bound but at corners where the input's
// own angle is smaller, closed or bordered as the input, free of self-intersections, the
// same bytes for any thread count; on generated shapes (boxes, blades of 5–45°, a cone, a
// capped and an open cylinder, a half sphere) and the shared CAD parts and open surfaces.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "rdmesh/certify.h"
#include "rdmesh/errors.h"
#include "rdmesh/feature_measures.h"
#include "rdmesh/features.h"
#include "rdmesh/io.h"
#include "rdmesh/pipeline.h"
#include "rdmesh/solid.h"
#include "rdmesh/tetgen_ready.h"
#include "test_support.h"

namespace rdmesh {
namespace {

MeshJobResult mesh_with_features(const TriangleMesh& input, double size_relative, int threads = 0) {
  MeshJob job;
  job.input_mesh = input;
  job.size = size_relative;
  job.relative = true;
  job.options.threads = threads;
  return run_mesh_job(job);
}

// The input's features as the mesher takes them at size ε (the pipeline's options).
FeatureSet input_features(const TriangleMesh& input, double size) {
  const FeatureOptions fo = mesher_feature_options(MeshJob{}, size);
  return detect_features(prepare_input({input.vertices, [&] {
                                          FaceList faces;
                                          for (const auto& t : input.triangles) faces.push_back({t[0], t[1], t[2]});
                                          return faces;
                                        }()},
                                       {.solid = false, .features = true})
                             .mesh,
                         fo);
}

double distance_to_polyline(const Vec3& p, const Polyline& line) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < line.size(); ++k)
    best = std::min(best, distance(p, closest_point_on_segment(p, line[k], line[k + 1])));
  return best;
}

// What every piecewise output must hold, measured here on the output and the input.
void expect_features_kept(const std::string& what, const TriangleMesh& input, const MeshJobResult& run,
                          double mean_over_size = 0.005, double max_over_size = 0.05) {
  SCOPED_TRACE(what);
  const Result& r = run.result;
  ASSERT_EQ(r.status, Status::Converged) << r.reason;
  ASSERT_TRUE(r.features.has_value());
  ASSERT_TRUE(r.features->kept) << r.features->not_kept;
  const double size = r.criteria.facet_size;
  const TriangleMesh& out = r.mesh;
  const MeshTopology topo = analyze_topology(out);
  const MeshTopology input_topo = analyze_topology(input);
  EXPECT_TRUE(topo.manifold());
  EXPECT_TRUE(topo.oriented());
  EXPECT_EQ(topo.closed(), input_topo.closed());
  EXPECT_LE(r.quality.max_ball_radius, size * (1 + 1e-9));
  if (topo.closed()) {
    const TetgenReadiness ready = check_tetgen_ready(out);
    EXPECT_TRUE(ready.no_self_intersection) << "self-intersecting";
  }

  const FeatureSet fs = input_features(input, size);
  // Corners: output vertices exactly.
  std::set<std::array<double, 3>> vertices;
  for (const Vec3& v : out.vertices) vertices.insert({v.x, v.y, v.z});
  for (const std::uint32_t c : fs.corners) {
    const Vec3& p = fs.mesh.vertices[c];
    EXPECT_TRUE(vertices.count({p.x, p.y, p.z})) << "corner " << p.x << " " << p.y << " " << p.z;
  }
  // Curves: near the output's edges (every ε/50), within the bounds.
  const std::vector<Polyline> curves = curve_polylines(fs);
  const CurveDistance d = curve_distance(curves, out, size / 50.0);
  EXPECT_LE(d.mean, mean_over_size * size) << "mean " << d.mean / size << " ε";
  EXPECT_LE(d.max, max_over_size * size) << "max " << d.max / size << " ε";
  // Labels: one patch per facet, as many patches as the input's; the curves are chains of
  // output edges whose vertices lie on an input curve.
  ASSERT_EQ(r.labels.facet_patch.size(), out.triangles.size());
  EXPECT_EQ(r.labels.patches, fs.patches.size());
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const auto& t : out.triangles)
    for (int k = 0; k < 3; ++k) edges.insert({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  std::size_t on_curves = 0;
  for (const auto& chain : r.labels.curves)
    for (std::size_t k = 0; k < chain.size(); ++k) {
      if (k + 1 < chain.size())
        EXPECT_TRUE(edges.count({std::min(chain[k], chain[k + 1]), std::max(chain[k], chain[k + 1])}));
      double best = std::numeric_limits<double>::infinity();
      for (const Polyline& c : curves) best = std::min(best, distance_to_polyline(out.vertices[chain[k]], c));
      EXPECT_LE(best, 1e-9 * bounding_box(input).diagonal());
      ++on_curves;
    }
  EXPECT_GT(on_curves, 0u);
  // Each patch's topology is the input patch's.
  EXPECT_TRUE(r.features->patches_match);
  // Angles: a facet below the bound lies at a corner, its three vertices within ε of it (a
  // small corner's reach is at most ε), and the report counts every such facet.
  std::size_t below = 0;
  for (const auto& t : out.triangles) {
    const auto a = triangle_angles_deg(out.vertices[t[0]], out.vertices[t[1]], out.vertices[t[2]]);
    if (std::min({a[0], a[1], a[2]}) >= r.criteria.facet_angle_deg - 1e-9) continue;
    ++below;
    bool at_corner = false;
    for (const std::uint32_t c : fs.corners) {
      const Vec3& o = fs.mesh.vertices[c];
      at_corner |= distance(out.vertices[t[0]], o) <= size && distance(out.vertices[t[1]], o) <= size &&
                   distance(out.vertices[t[2]], o) <= size;
    }
    EXPECT_TRUE(at_corner) << "a facet below the angle bound away from the corners";
  }
  EXPECT_EQ(below, r.features->facets_below_angle_at_features);
  EXPECT_GE(r.features->min_angle_deg_elsewhere, r.criteria.facet_angle_deg - 1e-9);
}

TEST(MeshFeatures, BoxKeepsItsTwelveEdgesAndEightCorners) {
  for (const double size : {0.05, 0.02}) {
    const TriangleMesh box = test::box({0, 0, 0}, {1, 0.6, 0.3});
    const MeshJobResult run = mesh_with_features(box, size);
    expect_features_kept("box at " + std::to_string(size), box, run, 1e-12, 1e-12);
    EXPECT_EQ(run.result.features->patches, 6u);
    EXPECT_EQ(run.result.features->curves, 12u);
    EXPECT_EQ(run.result.features->corners, 8u);
    EXPECT_EQ(run.result.features->facets_below_angle_at_features, 0u);
    EXPECT_GE(run.result.quality.min_angle_deg, 30.0 - 1e-9);
  }
}

TEST(MeshFeatures, TurnedBoxTheSame) {
  const TriangleMesh box = test::rotated(test::box({0, 0, 0}, {1, 0.6, 0.3}), {1, 2, 3}, 0.7, {0.3, -2, 5});
  expect_features_kept("turned box", box, mesh_with_features(box, 0.03), 1e-9, 1e-9);
}

// Blades of 5–45°: each face of the prism a patch of its own, meshed apart from the one it
// meets at the blade, so no mirror is needed and refinement ends at any angle; the end faces
// have a corner as sharp as the blade, whose facets alone are below the bound.
TEST(MeshFeatures, BladesOfFiveToFortyFiveDegreesTerminate) {
  for (const double deg : {5.0, 10.0, 20.0, 45.0})
    for (const double size : {0.05, 0.02}) {
      const TriangleMesh blade = test::blade_prism(deg);
      const MeshJobResult run = mesh_with_features(blade, size);
      expect_features_kept("blade " + std::to_string(deg) + "° at " + std::to_string(size), blade, run, 1e-9, 1e-9);
      EXPECT_EQ(run.result.features->patches, 5u);
      if (deg < 30.0) EXPECT_GE(run.result.features->small_corners, 2u);
    }
}

TEST(MeshFeatures, CappedCylinderKeepsItsRims) {
  const TriangleMesh cylinder = test::cylinder(96, 8, 1.5, true);
  for (const double size : {0.03, 0.015}) {
    const MeshJobResult run = mesh_with_features(cylinder, size);
    expect_features_kept("capped cylinder at " + std::to_string(size), cylinder, run);
    EXPECT_EQ(run.result.features->patches, 3u);
    EXPECT_EQ(run.result.features->curves, 2u);
    EXPECT_EQ(run.result.features->corners, 0u);
  }
}

TEST(MeshFeatures, ConeKeepsItsRimAndMeshesItsApex) {
  const TriangleMesh cone = test::cone(128, 1.2);
  const MeshJobResult run = mesh_with_features(cone, 0.03);
  expect_features_kept("cone", cone, run);
  EXPECT_EQ(run.result.features->patches, 2u);
  // The apex is no corner (no crease reaches it) but the surface's: a vertex lands near it.
  double nearest = std::numeric_limits<double>::infinity();
  for (const Vec3& v : run.result.mesh.vertices) nearest = std::min(nearest, distance(v, {0, 0, 1.2}));
  EXPECT_LE(nearest, run.result.criteria.facet_size);
}

TEST(MeshFeatures, OpenSurfacesKeepTheirBorders) {
  const TriangleMesh half = test::half_sphere(64, 16);
  const MeshJobResult h = mesh_with_features(half, 0.03);
  expect_features_kept("half sphere", half, h);
  const MeshTopology ht = analyze_topology(h.result.mesh);
  ASSERT_EQ(ht.components.size(), 1u);
  EXPECT_EQ(ht.components[0].border_loops, 1u);
  EXPECT_EQ(ht.components[0].genus(), 0);

  const TriangleMesh tube = test::cylinder(64, 6, 1.0, false);
  const MeshJobResult t = mesh_with_features(tube, 0.03);
  expect_features_kept("open cylinder", tube, t);
  const MeshTopology tt = analyze_topology(t.result.mesh);
  ASSERT_EQ(tt.components.size(), 1u);
  EXPECT_EQ(tt.components[0].border_loops, 2u);
}

// A union (solid_boundary_reference of an overlapping box and cylinder, the buried parts
// dropped): the circles where the cylinder leaves the box are creases of their own, kept.
TEST(MeshFeatures, UnionOfABoxAndACylinder) {
  TriangleMesh cylinder = test::cylinder(64, 4, 2.0, true);
  for (Vec3& v : cylinder.vertices) v = {0.3 * v.x, 0.3 * v.y, v.z - 1.0};
  const TriangleMesh parts = test::concatenate(test::box({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}),
                                               test::rotated(cylinder, {1, 0.2, 0}, 0.3));
  const TriangleMesh boundary = solid_boundary_reference(orient_for_solid(parts).mesh);
  const MeshJobResult run = mesh_with_features(boundary, 0.03);
  expect_features_kept("box and cylinder", boundary, run);
  EXPECT_GE(run.result.features->curves, 12u + 2u + 2u);  // the box's, the caps', the crossings
}

// Splits inside the patches (a large one refined in two parts at once) and the threads'
// share of each insertion's facets: the same bytes on one thread and two.
TEST(MeshFeatures, SameBytesForAnyThreadCount) {
  const TriangleMesh fandisk = test::load_shared_mesh("fandisk.off");
  const MeshJobResult one = mesh_with_features(fandisk, 0.005, 1);
  const MeshJobResult two = mesh_with_features(fandisk, 0.005, 2);
  ASSERT_EQ(one.result.status, Status::Converged) << one.result.reason;
  EXPECT_GT(one.result.stats.split_parts, 0u) << "no split: the test does not reach them";
  EXPECT_TRUE(one.result.mesh.vertices == two.result.mesh.vertices);
  EXPECT_TRUE(one.result.mesh.triangles == two.result.mesh.triangles);
  EXPECT_EQ(one.result.labels.facet_patch, two.result.labels.facet_patch);
}

// The shared CAD parts and open surfaces at 2% and 1%: features kept within the bounds of
// the issue (mean ≤ 0.005 ε, largest ≤ 0.05 ε from the curves to the output's edges).
class SharedFeatures : public ::testing::TestWithParam<std::tuple<const char*, double>> {};

TEST_P(SharedFeatures, KeptAndCertified) {
  const auto [name, size] = GetParam();
  // Read as the mesher reads it with features (an open surface is not refused).
  const TriangleMesh input =
      prepare_input(read_polygon_soup(test::mesh_path(std::string(name) + ".off")),
                    {.solid = false, .features = true})
          .mesh;
  expect_features_kept(name, input, mesh_with_features(input, size));
}

INSTANTIATE_TEST_SUITE_P(CadAndOpen, SharedFeatures,
                         ::testing::Combine(::testing::Values("cube-meshed", "fandisk", "pinion", "anchor", "joint",
                                                              "part", "dragknob", "spool", "u", "mesh_with_border",
                                                              "mushroom", "blade"),
                                            ::testing::Values(0.02, 0.01)),
                         [](const auto& info) {
                           std::string n = std::get<0>(info.param);
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n + (std::get<1>(info.param) == 0.02 ? "_2pc" : "_1pc");
                         });

// What is not kept, said so: a scan's noisy creases fall back to the smooth mesh with the
// reason; an open input that folds onto itself ends not a manifold (exit 5 in the CLI).
TEST(MeshFeatures, WhatCannotBeKeptIsSaid) {
  const TriangleMesh femur = test::load_shared_mesh("femur.off");
  const MeshJobResult f = mesh_with_features(femur, 0.01);
  EXPECT_EQ(f.result.status, Status::Converged) << f.result.reason;
  ASSERT_TRUE(f.result.features.has_value());
  EXPECT_FALSE(f.result.features->kept);
  EXPECT_FALSE(f.result.features->not_kept.empty());
  EXPECT_TRUE(f.result.labels.facet_patch.empty());
  EXPECT_FALSE(f.warnings.empty());
  // mech-holes-shark: two single triangles of a hole's rim fold back at 160–172° on either
  // side of a 3° spike of the face, near (0.499, -0.266, 0.396); the spike's creases meet at
  // 21° at (0.5, -0.241, 0.456). The run ends not a manifold, its reason naming one of those
  // places, the patches there and the two triangles turned over.
  const TriangleMesh shark =
      prepare_input(read_polygon_soup(test::mesh_path("mech-holes-shark.off")), {.solid = false, .features = true}).mesh;
  const MeshJobResult m = mesh_with_features(shark, 0.02);
  ASSERT_EQ(m.result.status, Status::NotManifold) << m.result.reason;
  const std::size_t at = m.result.reason.find(" lie within ");
  ASSERT_NE(at, std::string::npos) << m.result.reason;
  double within = 0, x = 0, y = 0, z = 0;
  ASSERT_EQ(std::sscanf(m.result.reason.c_str() + at, " lie within %lf of (%lf, %lf, %lf)", &within, &x, &y, &z), 4)
      << m.result.reason;
  EXPECT_NEAR(within, m.result.criteria.facet_size, 1e-3 * within);
  EXPECT_LE(std::min(distance(Vec3{x, y, z}, Vec3{0.499, -0.266, 0.396}), distance(Vec3{x, y, z}, Vec3{0.5, -0.241, 0.456})),
            m.result.criteria.facet_size)
      << m.result.reason;
  EXPECT_NE(m.result.reason.find("on patches"), std::string::npos) << m.result.reason;
  EXPECT_NE(m.result.reason.find("folds back onto itself: 2 of its triangles are turned over"), std::string::npos)
      << m.result.reason;
  // mask_cone: two components of an open surface cross. Refused, and the message does not
  // send the user to --solid as if the input enclosed a solid.
  MeshJob cone;
  cone.input_path = test::mesh_path("mask_cone.off");
  try {
    run_mesh_job(cone);
    ADD_FAILURE() << "mask_cone was not refused";
  } catch (const InvalidInputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("intersects itself"), std::string::npos) << what;
    EXPECT_NE(what.find("the input is also open (64 border edges)"), std::string::npos) << what;
    EXPECT_EQ(what.find("run again with --solid"), std::string::npos) << what;
  }
}

// A user's polyline across a face: a curve of its own, splitting the face's patch.
TEST(MeshFeatures, FeatureFileSplitsAPatch) {
  const std::string dir = test::temp_dir();
  const std::string input = dir + "/box.off";
  write_mesh(input, test::box({0, 0, 0}, {1, 1, 1}));
  const std::string lines = dir + "/cut.polylines.txt";
  test::write_file(lines, "# across the top face\n2 0 0.5 1 1 0.5 1\n");
  MeshJob job;
  job.input_path = input;
  job.size = 0.05;
  job.relative = true;
  job.feature_file = lines;
  const MeshJobResult run = run_mesh_job(job);
  ASSERT_EQ(run.result.status, Status::Converged) << run.result.reason;
  EXPECT_EQ(run.result.features->patches, 7u);
  EXPECT_EQ(run.result.features->user_edges > 0, true);
  // The cut's points are on output edges: every ε/50 of it within rounding.
  const CurveDistance d = curve_distance({{{0, 0.5, 1}, {1, 0.5, 1}}}, run.result.mesh, 0.001);
  EXPECT_LE(d.max, 1e-9);

  test::write_file(lines, "2 0 0.5 1 1 0.5\n");
  try {
    run_mesh_job(job);
    ADD_FAILURE() << "a line with five coordinates for two points is read";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find(":1"), std::string::npos) << e.what();
  }
  test::write_file(lines, "2 0 0.5 1.5 1 0.5 1\n");
  EXPECT_THROW(run_mesh_job(job), InvalidInputError);  // a point off the surface
}

TEST(MeshFeaturesCli, AngleOutOfRangeAndBadFileExitCodes) {
  const std::string dir = test::temp_dir();
  const std::string input = dir + "/cube.off";
  write_mesh(input, test::box({0, 0, 0}, {1, 1, 1}));
  EXPECT_EQ(test::run_cli("mesh " + test::quote(input) + " --features 0").exit_code, 1);
  EXPECT_EQ(test::run_cli("mesh " + test::quote(input) + " --features 180").exit_code, 1);
  EXPECT_EQ(test::run_cli("mesh " + test::quote(input) + " --no-features --feature-file x").exit_code, 1);
  test::write_file(dir + "/bad.txt", "two 0 0 0\n");
  const auto bad = test::run_cli("mesh " + test::quote(input) + " -q --feature-file " + test::quote(dir + "/bad.txt"));
  EXPECT_EQ(bad.exit_code, 3) << bad.output;
  EXPECT_NE(bad.output.find("bad.txt:1"), std::string::npos) << bad.output;
  // Medit output: one reference per face of the cube (patches 1..6), the edges as curves.
  const std::string out = dir + "/cube.mesh";
  const auto ok = test::run_cli("mesh " + test::quote(input) + " -q --size 0.1 --relative -o " + test::quote(out));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const std::vector<std::string> tokens = test::file_tokens(out);
  const auto at = std::find(tokens.begin(), tokens.end(), "Triangles");
  ASSERT_NE(at, tokens.end());
  const std::size_t n = std::stoul(*(at + 1));
  std::set<std::string> refs;
  for (std::size_t k = 0; k < n; ++k) refs.insert(*(at + 2 + 4 * k + 3));
  EXPECT_EQ(refs, (std::set<std::string>{"1", "2", "3", "4", "5", "6"}));
  EXPECT_NE(std::find(tokens.begin(), tokens.end(), "Edges"), tokens.end());
}

}  // namespace
}  // namespace rdmesh
