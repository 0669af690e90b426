// The library entry point of a whole run (pipeline.h): the same run as `rdmesh mesh`, from
// C++, on inputs generated here and given in memory or as a file.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "rdmesh/errors.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/pipeline.h"
#include "test_support.h"

namespace rdmesh {
namespace {

// A unit vector in no special direction, so that the two spheres' facets share no plane.
const Vec3 kSlant = Vec3{0.8, 0.36, 0.48};

// Byte-for-byte the same mesh (a short message instead of gtest's dump of both).
testing::AssertionResult same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.vertices == b.vertices && a.triangles == b.triangles) return testing::AssertionSuccess();
  return testing::AssertionFailure() << "meshes differ: " << a.vertices.size() << " vertices, "
                                     << a.triangles.size() << " facets against "
                                     << b.vertices.size() << " and " << b.triangles.size();
}

bool has_warning(const MeshJobResult& run, const std::string& words) {
  return std::any_of(run.warnings.begin(), run.warnings.end(), [&](const std::string& w) {
    return w.find(words) != std::string::npos;
  });
}

// A dirty export of two overlapping parts: the second sphere inside out, one triangle of the
// first turned against its neighbours. Solid mode turns both back, meshes the union (one
// sphere-like component), and says so in the warnings and the solid summary.
TEST(Pipeline, SolidJobMeshesTheUnionOfADirtyInputAndSaysWhatItRepaired) {
  TriangleMesh first = test::icosphere(4);
  std::swap(first.triangles[7][1], first.triangles[7][2]);
  MeshJob job;
  job.input_mesh = test::concatenate(first, test::flipped(test::icosphere(4, 1.2 * kSlant)));
  job.solid = true;
  job.size = 0.05;
  const MeshJobResult run = run_mesh_job(job);
  ASSERT_EQ(run.result.status, Status::Converged) << run.result.reason;

  const MeshTopology topo = analyze_topology(run.result.mesh);
  EXPECT_TRUE(topo.closed() && topo.manifold() && topo.oriented());
  EXPECT_EQ(topo.sorted_genera(), std::vector<int>{0}) << "the union is one sphere";
  for (const auto& c : topo.components) EXPECT_GT(c.signed_volume, 0.0) << "normals out";
  for (const Vec3& v : run.result.mesh.vertices) {
    EXPECT_GT(norm(v), 0.99) << "vertex inside the first sphere";
    EXPECT_GT(norm(v - 1.2 * kSlant), 0.99) << "vertex inside the second sphere";
  }

  EXPECT_EQ(run.input.source, "memory");
  EXPECT_EQ(run.input.facets, 2u * 5120u);
  ASSERT_TRUE(run.input.mesh_topology);
  EXPECT_EQ(run.input.mesh_topology->components.size(), 2u);
  EXPECT_EQ(run.input.component_genus, std::vector<int>{0}) << "the solid's, not the input's";
  EXPECT_TRUE(has_warning(run, "1 input triangles faced against their neighbours"));
  EXPECT_TRUE(has_warning(run, "input component 1 was turned the other way out"));

  ASSERT_TRUE(run.solid);
  const SolidSummary& solid = *run.solid;
  EXPECT_EQ(solid.flipped_components, 1u);
  EXPECT_EQ(solid.reoriented_triangles, 1u);
  EXPECT_EQ(solid.nesting_depth, (std::vector<int>{0, 0}));
  EXPECT_EQ(solid.intersecting_components.size(), 1u);
  EXPECT_EQ(solid.oracle.triangles, 2u * 5120u);
  EXPECT_GT(solid.oracle.buried_triangles, 500u) << "each sphere buries a cap of the other";
  ASSERT_TRUE(solid.reference) << solid.reference_error;
  EXPECT_TRUE(solid.reference->closed_manifold);
  EXPECT_EQ(solid.reference->component_genus, std::vector<int>{0});
  ASSERT_TRUE(run.reference) << "solid mode keeps its reference";
  EXPECT_EQ(run.reference->triangles.size(), solid.reference->triangles);
  // Measured against the reference, not through the solid oracle.
  EXPECT_LE(run.result.quality.max_vertex_distance, 1e-9 * 0.05);

  // What `mesh --solid --verify` checks against: every check passes.
  const auto reference = make_reference_oracle(job, run);
  test::expect_certified("two spheres through the pipeline", run.result.mesh, *reference,
                         {.size = 0.05, .genera = {0}, .solid = true});
}

// The plain mode is the Embree oracle over the input and mesh_surface, nothing more: the
// same bytes as calling them directly, whether the mesh is given in memory or as a file.
TEST(Pipeline, PlainJobGivesTheMeshOfMeshSurfaceOnAnEmbreeOracle) {
  const TriangleMesh torus = test::grid_torus(64, 24, 2.0, 0.6);
  const double diagonal = bounding_box(torus).diagonal();
  Criteria criteria;
  criteria.facet_size = 0.02 * diagonal;
  criteria.facet_distance = 0.002 * diagonal;
  Options options;
  options.seed = 7;
  const Result direct = mesh_surface(*make_embree_oracle(torus), criteria, options);
  ASSERT_EQ(direct.status, Status::Converged) << direct.reason;

  MeshJob job;
  job.input_mesh = torus;
  job.size = 0.02;
  job.distance = 0.002;
  job.relative = true;
  job.options.seed = 7;
  job.keep_reference = true;
  const MeshJobResult run = run_mesh_job(job);
  EXPECT_EQ(run.result.criteria.facet_size, criteria.facet_size);
  EXPECT_EQ(run.result.criteria.facet_distance, criteria.facet_distance);
  EXPECT_TRUE(same_mesh(run.result.mesh, direct.mesh));
  EXPECT_TRUE(run.warnings.empty()) << run.warnings.front();
  EXPECT_FALSE(run.solid);
  EXPECT_EQ(run.input.vertices, torus.vertices.size());
  EXPECT_EQ(run.input.facets, torus.triangles.size());
  EXPECT_EQ(run.input.component_genus, std::vector<int>{1});
  EXPECT_DOUBLE_EQ(run.input.bbox_diagonal, diagonal);
  ASSERT_TRUE(run.reference) << "kept on request";
  EXPECT_EQ(run.reference->triangles, torus.triangles);

  const std::string path = test::temp_dir() + "/torus.off";
  write_mesh(path, torus);
  MeshJob from_file = job;
  from_file.input_mesh.reset();
  from_file.input_path = path;
  from_file.keep_reference = false;
  const MeshJobResult file_run = run_mesh_job(from_file);
  EXPECT_EQ(file_run.input.source, path);
  EXPECT_TRUE(same_mesh(file_run.result.mesh, direct.mesh));
  EXPECT_FALSE(file_run.reference) << "not asked for";
}

// An analytic surface by name is the analytic oracle: the default torus at its default size.
TEST(Pipeline, ImplicitJobGivesTheMeshOfTheAnalyticOracle) {
  const auto torus = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
  Criteria criteria;
  criteria.facet_size = 0.03 * torus->bounding_box().diagonal();
  const Result direct = mesh_surface(*torus, criteria);
  MeshJob job;
  job.size = 0.03;
  job.relative = true;
  const MeshJobResult run = run_mesh_job(job);
  EXPECT_EQ(run.input.source, "implicit:torus");
  EXPECT_TRUE(same_mesh(run.result.mesh, direct.mesh));
  EXPECT_FALSE(run.reference) << "an analytic surface is its own reference";
  EXPECT_NE(make_reference_oracle(job, run), nullptr);
}

// Open inputs are refused in the plain mode (a sphere with a triangle missing), as are jobs
// that do not say what to mesh.
TEST(Pipeline, OpenInputWithoutFeaturesAndMalformedJobsAreRefused) {
  TriangleMesh open = test::icosphere(2);
  open.triangles.pop_back();
  MeshJob job;
  job.input_mesh = open;
  job.features_angle_deg.reset();  // with features (the default) the hole is a border kept
  EXPECT_THROW(run_mesh_job(job), InvalidInputError);
  try {
    run_mesh_job(job);
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("border edges"), std::string::npos) << e.what();
  }

  MeshJob bad_angle;
  bad_angle.input_mesh = test::icosphere(2);
  bad_angle.features_angle_deg = 180.0;
  EXPECT_THROW(run_mesh_job(bad_angle), CriteriaError);

  MeshJob crossing;
  crossing.input_mesh =
      test::concatenate(test::icosphere(2), test::icosphere(2, 1.2 * kSlant));
  try {
    run_mesh_job(crossing);
    ADD_FAILURE() << "two crossing spheres are not a surface";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("--solid"), std::string::npos) << e.what();
  }

  MeshJob two_inputs;
  two_inputs.input_mesh = test::icosphere(2);
  two_inputs.implicit = "sphere";
  EXPECT_THROW(run_mesh_job(two_inputs), InvalidInputError);
  MeshJob solid_analytic;
  solid_analytic.implicit = "sphere";
  solid_analytic.solid = true;
  EXPECT_THROW(run_mesh_job(solid_analytic), InvalidInputError);
  MeshJob unknown;
  unknown.implicit = "cube";
  EXPECT_THROW(run_mesh_job(unknown), InvalidInputError);
  MeshJob missing;
  missing.input_path = test::temp_dir() + "/missing.off";
  EXPECT_THROW(run_mesh_job(missing), IoError);
}

}  // namespace
}  // namespace rdmesh
