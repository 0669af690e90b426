// End-to-end meshing of the shared real meshes through the production (Embree) oracle,
// checked with the exact reference (AABB) oracle and exact predicates.

#include <gtest/gtest.h>

#include <chrono>

#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "test_support.h"

namespace rdmesh {
namespace {

struct RealCase {
  const char* file;
  double relative_size;  // fraction of the bounding-box diagonal
};

std::string case_name(const testing::TestParamInfo<RealCase>& info) {
  std::string name = info.param.file;
  name = name.substr(0, name.find('.'));
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name + "_" + std::to_string(static_cast<int>(info.param.relative_size * 1000 + 0.5)) +
         "permille";
}

class MeshReal : public testing::TestWithParam<RealCase> {};

TEST_P(MeshReal, CertifiedWithInputTopology) {
  const RealCase& rc = GetParam();
  const TriangleMesh input = test::load_shared_mesh(rc.file);
  const std::vector<int> genera = analyze_topology(input).sorted_genera();
  const auto embree = make_embree_oracle(input);
  const auto reference = make_aabb_oracle(input);
  Criteria c;
  c.facet_size = rc.relative_size * embree->bounding_box().diagonal();
  const auto t0 = std::chrono::steady_clock::now();
  const Result result = mesh_surface(*embree, c);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("vertices", std::to_string(result.mesh.vertices.size()));
  RecordProperty("seconds", std::to_string(seconds));
  std::cout << "[ info     ] " << rc.file << " at " << rc.relative_size << ": "
            << result.mesh.vertices.size() << " vertices in " << seconds << " s ("
            << result.stats.by_size << " size, " << result.stats.by_angle << " angle, "
            << result.stats.by_manifold << " manifold, " << result.stats.by_coverage
            << " coverage insertions)\n";
  ASSERT_EQ(result.status, Status::Converged) << result.reason;
  test::expect_certified(rc.file, result.mesh, *reference, {.size = c.facet_size, .genera = genera});
}

// The list (sphere966, elephant, knot1, hand, cheese) and every other closed,
// self-intersection-free shared mesh, at 1% of the diagonal; the smaller ones also at 0.5%.
INSTANTIATE_TEST_SUITE_P(
    SharedMeshes, MeshReal,
    testing::Values(RealCase{"sphere966.off", 0.01}, RealCase{"elephant.off", 0.01},
                    RealCase{"knot1.off", 0.01}, RealCase{"hand.off", 0.01},
                    RealCase{"cheese.off", 0.01}, RealCase{"anchor.off", 0.01},
                    RealCase{"pinion.off", 0.01}, RealCase{"cube-meshed.off", 0.01},
                    RealCase{"handle.off", 0.01}, RealCase{"blobby.off", 0.01},
                    RealCase{"femur.off", 0.01}, RealCase{"fandisk.off", 0.01},
                    RealCase{"elephant.off", 0.005}, RealCase{"sphere966.off", 0.005},
                    RealCase{"hand.off", 0.005}, RealCase{"knot1.off", 0.005}),
    case_name);

TEST(MeshRealDeterminism, SameOutputForAnyThreadCount) {
  const TriangleMesh input = test::load_shared_mesh("elephant.off");
  Criteria c;
  EmbreeOracleOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const auto o1 = make_embree_oracle(input, one);
  const auto o2 = make_embree_oracle(input, two);
  c.facet_size = 0.01 * o1->bounding_box().diagonal();
  Options a, b;
  a.threads = 1;
  b.threads = 2;
  const Result r1 = mesh_surface(*o1, c, a);
  const Result r2 = mesh_surface(*o2, c, b);
  EXPECT_EQ(r1.mesh.vertices, r2.mesh.vertices);
  EXPECT_EQ(r1.mesh.triangles, r2.mesh.triangles);
}

}  // namespace
}  // namespace rdmesh
