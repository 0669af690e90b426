// End-to-end meshing of the shared real meshes through the production (Embree) oracle,
// checked with the exact reference (AABB) oracle and exact predicates.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <optional>

#include "rdmesh/certify.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "test_support.h"

namespace rdmesh {
namespace {

struct RealCase {
  const char* file;
  double relative_size;  // fraction of the bounding-box diagonal
  double relative_distance = 0.0;  // facet distance criterion, same unit; 0: off
};

std::string case_name(const testing::TestParamInfo<RealCase>& info) {
  std::string name = info.param.file;
  name = name.substr(0, name.find('.'));
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  name += "_" + std::to_string(static_cast<int>(info.param.relative_size * 1000 + 0.5)) +
          "permille";
  if (info.param.relative_distance > 0.0)
    name += "_distance" +
            std::to_string(static_cast<int>(info.param.relative_distance * 10000 + 0.5)) + "bp";
  return name;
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
  if (rc.relative_distance > 0.0)
    c.facet_distance = rc.relative_distance * embree->bounding_box().diagonal();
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
  // The output's vertices are sample points. Near sharp blades a few samples can end with
  // no restricted facet at all (their restricted Voronoi region is an island inside one
  // neighbour's, touching no Voronoi edge): cheese leaves 5 of 20k, which the output omits;
  // femur, with its creases of 40–50° mirrored too, 7 of 4.8k at 2% and 9 of 5.5k (0.16%)
  // at 1% (where they are far from the facets, the refinement inserts the samples near them:
  // FemurBenchmarkCriteria below).
  const std::size_t samples = result.stats.initial_points + result.stats.insertions;
  EXPECT_LE(result.mesh.vertices.size(), samples);
  EXPECT_GE(result.mesh.vertices.size() * 1000, samples * 995);
  // They are counted, and the reason says so.
  EXPECT_EQ(result.mesh.vertices.size() + result.stats.lone_points, samples);
  EXPECT_EQ(result.reason.find("in no restricted facet") != std::string::npos,
            result.stats.lone_points > 0)
      << result.reason;
  test::expect_certified(rc.file, result.mesh, *reference, {.size = c.facet_size, .genera = genera});
}

// The list (sphere966, elephant, knot1, hand, cheese) and every other closed,
// self-intersection-free shared mesh, at 1% of the diagonal; the smaller ones also at 0.5%.
// Cheese (blades at 20–40°) runs at 2% and 1%. femur's coarse triangulation folds at acute
// angles (57 edges below 80°, 218 above 280°), its air gaps are 1e-4 of the diagonal, and at
// a four-faced spike (creases of 63–72°) the manifold repair only settles with balls near
// 1e-7 of the diagonal: the case for the repair floor of size/2^20 and for verify's
// absolute tolerance of the empty-ball test. At 2% its small features need 10 times the
// estimated vertex count (4.8k; 15k before the topology repair went to the narrow places
// first).
INSTANTIATE_TEST_SUITE_P(
    SharedMeshes, MeshReal,
    testing::Values(RealCase{"sphere966.off", 0.01}, RealCase{"elephant.off", 0.01},
                    RealCase{"knot1.off", 0.01}, RealCase{"hand.off", 0.01},
                    RealCase{"cheese.off", 0.02}, RealCase{"cheese.off", 0.01},
                    RealCase{"anchor.off", 0.01},
                    RealCase{"pinion.off", 0.01}, RealCase{"cube-meshed.off", 0.01},
                    RealCase{"handle.off", 0.01}, RealCase{"blobby.off", 0.01},
                    RealCase{"fandisk.off", 0.01}, RealCase{"femur.off", 0.01},
                    RealCase{"femur.off", 0.02},
                    RealCase{"elephant.off", 0.005}, RealCase{"sphere966.off", 0.005},
                    RealCase{"hand.off", 0.005}, RealCase{"knot1.off", 0.005},
                    // The side-by-side benchmark's criteria (facet distance 0.1% of the
                    // diagonal): hand's two 2.1° folds once drew mirrors without end there.
                    RealCase{"hand.off", 0.01, 0.001}, RealCase{"hand.off", 0.005, 0.001}),
    case_name);

// Blades narrower than the mirror gate of an input's creases (50 degrees): without mirrors a sample off the blade
// is nearer to part of the other face than any sample of that face, at every scale, and
// the manifold repairs are abandoned; with each insertion near the blade
// mirrored across its bisector plane the sample stays symmetric there and the run converges
// to a certified mesh.
class SharpBlade : public testing::TestWithParam<double> {};

TEST_P(SharpBlade, MirroredSamplesMakeItCertified) {
  const TriangleMesh wedge = test::blade_prism(GetParam());
  const auto oracle = make_embree_oracle(wedge);
  const auto reference = make_aabb_oracle(wedge);
  Criteria c;
  c.facet_size = 0.02 * oracle->bounding_box().diagonal();
  const Result r = mesh_surface(*oracle, c);
  ASSERT_EQ(r.status, Status::Converged) << r.reason;
  EXPECT_GT(r.stats.by_mirror, 0u);
  EXPECT_EQ(r.stats.manifold_repairs_abandoned, 0u);
  test::expect_certified("blade of " + std::to_string(GetParam()) + " degrees", r.mesh,
                         *reference, {.size = c.facet_size, .genera = {0}});
}

INSTANTIATE_TEST_SUITE_P(Wedges, SharpBlade, testing::Values(20.0, 30.0, 40.0, 45.0));

// The side-by-side benchmark's criteria: ε a fraction of the diagonal, facet distance 0.1%
// of it.
Criteria benchmark_criteria(const SurfaceOracle& oracle, double size) {
  Criteria c;
  c.facet_size = size * oracle.bounding_box().diagonal();
  c.facet_distance = 0.001 * oracle.bounding_box().diagonal();
  return c;
}

// hand at 0.5% with the benchmark's facet distance, turned by a few rounding errors' worth
// (1.3e-7 and 3.9e-7 rad about z): with mirrors only across creases up to 40 degrees both
// ended NotManifold (24k manifold repairs abandoned beside its 41° and 46° creases, next to
// a 2.1° fold), the untouched mesh converging by the luck of its insertion order.
class TurnedHand : public testing::TestWithParam<double> {};

TEST_P(TurnedHand, ConvergesAndIsCertified) {
  TriangleMesh input = test::load_shared_mesh("hand.off");
  const double a = GetParam();
  for (Vec3& v : input.vertices)
    v = {std::cos(a) * v.x - std::sin(a) * v.y, std::sin(a) * v.x + std::cos(a) * v.y, v.z};
  const auto oracle = make_embree_oracle(input);
  const auto reference = make_aabb_oracle(input);
  const Criteria c = benchmark_criteria(*oracle, 0.005);
  const Result r = mesh_surface(*oracle, c);
  ASSERT_EQ(r.status, Status::Converged) << r.reason;
  EXPECT_EQ(r.stats.manifold_repairs_abandoned, 0u);
  test::expect_certified("hand turned by " + std::to_string(a), r.mesh, *reference,
                         {.size = c.facet_size, .genera = analyze_topology(input).sorted_genera()});
}

INSTANTIATE_TEST_SUITE_P(ByRoundings, TurnedHand, testing::Values(1.3e-7, 3.9e-7));

// A 10-degree blade: the mirrors and the angle repairs at its tip feed each other down to
// the vertex budget (here 8000, where the default allows 22k). The run must stop by itself
// (at the budget or with the manifold repairs abandoned) and say why; the size criterion
// holds on what is returned.
TEST(SharpBladeTooNarrow, StopsInBoundedTimeAndSaysSo) {
  const TriangleMesh wedge = test::blade_prism(10.0);
  const auto oracle = make_embree_oracle(wedge);
  Criteria c;
  c.facet_size = 0.02 * oracle->bounding_box().diagonal();
  Options options;
  options.max_vertices = 8000;
  const Result r = mesh_surface(*oracle, c, options);
  if (r.status == Status::Converged) {
    EXPECT_TRUE(r.quality.closed && r.quality.manifold && r.quality.oriented);
    EXPECT_GE(r.quality.min_angle_deg, 30.0 - 1e-9);
  } else {
    ASSERT_TRUE(r.status == Status::VertexLimitReached || r.status == Status::NotManifold)
        << to_string(r.status) << ": " << r.reason;
    EXPECT_FALSE(r.reason.empty());
    EXPECT_FALSE(r.quality.closed && r.quality.manifold && r.quality.min_angle_deg >= 30.0);
  }
  EXPECT_LE(r.quality.max_ball_radius, c.facet_size);
}

// A box of 12 triangles, the simplest CAD part. Its faces lie in the coordinate planes, and
// the refinement's ball centres, circumcentres and Voronoi vertices fall exactly on them
// (the sample at a 90-degree edge is symmetric): a Voronoi vertex on a face ended several
// dual edges, and taking every one that touched the face as restricted gave edges in three
// or four facets, repaired down to the floor (the unit cube at 0.5% of its diagonal, and
// the shifted one at 0.8%, ended "not a closed manifold"). Turned about the z axis, a
// Voronoi edge or a facet's axis can lie in the plane of a face to rounding: the crossing
// point the oracles construct along it means nothing and is taken to the nearest point of
// the face (turned by 0.3 radian, the exact reference put a ball centre 0.045 above the
// box), and verify tries the axis moved by its tolerance (turned by 0.5, the rounded axis
// of a facet centred on an edge passed just outside the face it meets).
struct BoxCase {
  const char* name;
  Vec3 lo, hi;
  double turn;
  double relative_size;
};

// `box` meshed at `relative_size` of its diagonal: converged, with no repair abandoned, and
// certified against the exact reference.
void expect_box_certified(const TriangleMesh& box, double relative_size) {
  const auto embree = make_embree_oracle(box);
  const auto reference = make_aabb_oracle(box);
  Criteria c;
  c.facet_size = relative_size * embree->bounding_box().diagonal();
  const Result r = mesh_surface(*embree, c);
  ASSERT_EQ(r.status, Status::Converged) << r.reason;
  EXPECT_EQ(r.stats.manifold_repairs_abandoned, 0u);
  test::expect_certified("box", r.mesh, *reference, {.size = c.facet_size, .genera = {0}});
}

class BoxOf12Triangles : public testing::TestWithParam<BoxCase> {};

TEST_P(BoxOf12Triangles, ConvergesAndIsCertified) {
  const BoxCase& b = GetParam();
  expect_box_certified(test::box(b.lo, b.hi, b.turn), b.relative_size);
}

INSTANTIATE_TEST_SUITE_P(
    Boxes, BoxOf12Triangles,
    testing::Values(BoxCase{"UnitCubeAtHalfAPercent", {0, 0, 0}, {1, 1, 1}, 0.0, 0.005},
                    BoxCase{"ShiftedCubeAt8Permille", {0.3, 0.1, 0}, {1.3, 1.1, 1}, 0.0, 0.008},
                    BoxCase{"TurnedCubeAtOnePercent", {0, 0, 0}, {1, 1, 1}, 0.5, 0.01},
                    BoxCase{"CubeTurnedLessAtOnePercent", {0, 0, 0}, {1, 1, 1}, 0.3, 0.01}),
    [](const testing::TestParamInfo<BoxCase>& info) { return std::string(info.param.name); });

// The turned cube again, its caps split along the other diagonals: a Voronoi edge of the
// output meets S on the vertical edge at the origin and goes on along a face, to rounding.
// Whether it crosses is decided by rounding; the mesh leaves the facet out and verify,
// which moves such an edge across itself by its tolerance, does not demand it.
TEST(BoxOf12TrianglesOtherDiagonals, ConvergeAndAreCertified) {
  TriangleMesh input;
  for (const double z : {0.0, 1.0})
    for (const auto& [x, y] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}})
      input.vertices.push_back({std::cos(0.5) * x - std::sin(0.5) * y,
                                std::sin(0.5) * x + std::cos(0.5) * y, z});
  input.triangles = {{3, 1, 0}, {7, 4, 5}, {1, 3, 2}, {5, 6, 7}, {0, 1, 5}, {0, 5, 4},
                     {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  expect_box_certified(input, 0.01);
}

// `input` meshed at `relative_size` of its diagonal on `a` threads and on `b` threads (the
// oracle built with as many).
std::pair<Result, Result> mesh_on(const TriangleMesh& input, double relative_size, int a, int b) {
  auto run = [&](int threads) {
    EmbreeOracleOptions oo;
    oo.threads = threads;
    const auto oracle = make_embree_oracle(input, oo);
    Criteria c;
    c.facet_size = relative_size * oracle->bounding_box().diagonal();
    Options o;
    o.threads = threads;
    return mesh_surface(*oracle, c, o);
  };
  return {run(a), run(b)};
}

TEST(MeshRealDeterminism, SameOutputForAnyThreadCount) {
  const auto [r1, r2] = mesh_on(test::load_shared_mesh("elephant.off"), 0.01, 1, 2);
  EXPECT_EQ(r1.mesh.vertices, r2.mesh.vertices);
  EXPECT_EQ(r1.mesh.triangles, r2.mesh.triangles);
}

// Triangles turned against their neighbours (an inconsistently oriented input) are no
// crease: elephant with every seventh triangle turned meshes to the same output as elephant
// (with them taken for 0° blades it drew mirrors and angle repairs there).
TEST(MeshRealOrientation, TurnedTrianglesChangeNothing) {
  const TriangleMesh elephant = test::load_shared_mesh("elephant.off");
  TriangleMesh turned = elephant;
  for (std::size_t t = 0; t < turned.triangles.size(); t += 7)
    std::swap(turned.triangles[t][1], turned.triangles[t][2]);
  Criteria c;
  const auto plain = make_embree_oracle(elephant);
  c.facet_size = 0.01 * plain->bounding_box().diagonal();
  const Result a = mesh_surface(*plain, c);
  const Result b = mesh_surface(*make_embree_oracle(turned), c);
  ASSERT_EQ(a.status, Status::Converged) << a.reason;
  ASSERT_EQ(b.status, Status::Converged) << b.reason;
  EXPECT_EQ(b.stats.by_mirror, 0u);
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
}

// The same oracle without its triangles (triangle_mesh() is null): the refiner has no voxel
// grid then, and asks the oracle about every dual segment.
class WithoutTriangles final : public test::ForwardingOracle {
 public:
  using ForwardingOracle::ForwardingOracle;
  const TriangleMesh* triangle_mesh() const override { return nullptr; }
};

// The voxel grid of the input's triangles (src/surface_grid.h) only spares the oracle
// questions whose answer is "no hit": the output is the same without it, and the questions
// it spared plus those asked are the questions asked without it (counting on both sides
// those that kept balls spared: the grid answers some of them first, where a ball is lost).
TEST(MeshRealGrid, SkipsOnlyQueriesThatMissAndChangesNothing) {
  for (const char* name : {"pinion.off", "knot1.off"}) {
    const auto oracle = make_embree_oracle(test::load_shared_mesh(name));
    Criteria c;
    c.facet_size = 0.01 * oracle->bounding_box().diagonal();
    c.facet_distance = 0.001 * oracle->bounding_box().diagonal();
    Options o;
    o.threads = 1;
    const Result with = mesh_surface(*oracle, c, o);
    const Result without = mesh_surface(WithoutTriangles(*oracle), c, o);
    ASSERT_EQ(with.status, Status::Converged) << name << ": " << with.reason;
    EXPECT_GT(with.stats.oracle_queries_skipped, with.stats.oracle_queries / 4) << name;
    EXPECT_EQ(without.stats.oracle_queries_skipped, 0u) << name;
    EXPECT_EQ(with.stats.oracle_queries + with.stats.oracle_queries_skipped +
                  with.stats.oracle_queries_spared,
              without.stats.oracle_queries + without.stats.oracle_queries_spared)
        << name;
    EXPECT_EQ(with.stats.insertions, without.stats.insertions) << name;
    EXPECT_EQ(with.mesh.vertices, without.mesh.vertices) << name;
    EXPECT_EQ(with.mesh.triangles, without.mesh.triangles) << name;
  }
}

// femur with the side-by-side benchmark's criteria (facet distance 0.1% of the diagonal).
// - At 1% the restricted facets first close over its small tunnel (0.4% of the diagonal
//   wide): genus 1 for genus 2. The topology repair compares the input's and the facets'
//   handles at the input's narrow places, and inserts the input's own vertices where they
//   differ. It used to refine every ball and sample of a round instead: 694 topology
//   insertions and 14.6k vertices, against 33 and 9.3k.
// - A thin spike ends inside the Voronoi cell of a vertex in no restricted facet (a lone
//   point): the facets around it closed over the spike, whose tip stayed 1.31ε from the
//   mesh at 1%, and at 0.5% a restricted facet of the final vertices was missing from the
//   output (verify's `complete`). The samples nearest to a lone vertex and far from the
//   facets are now inserted: the mesh is certified, and S is within ε of it.
class FemurBenchmarkCriteria : public testing::TestWithParam<double> {};

TEST_P(FemurBenchmarkCriteria, TunnelAndSpikeAreFollowed) {
  const TriangleMesh input = test::load_shared_mesh("femur.off");
  const auto oracle = make_embree_oracle(input);
  const Criteria c = benchmark_criteria(*oracle, GetParam());
  const Result r = mesh_surface(*oracle, c);
  ASSERT_EQ(r.status, Status::Converged) << r.reason;
  // At 1% the spike's tip is an input crease point: the creases' pass inserts it first.
  EXPECT_GT(r.stats.by_lone + r.stats.by_feature, 0u);
  if (GetParam() == 0.01) {
    EXPECT_GT(r.stats.by_topology, 0u);
    EXPECT_LT(r.stats.by_topology * 50, r.stats.insertions);
  }
  test::expect_certified("femur", r.mesh, *make_aabb_oracle(input),
                         {.size = c.facet_size,
                          .genera = analyze_topology(input).sorted_genera(),
                          .hausdorff_over_size = 1.0});
}

INSTANTIATE_TEST_SUITE_P(Sizes, FemurBenchmarkCriteria, testing::Values(0.01, 0.005));

// The distance criterion measures each facet at its ball centre, and a facet across a
// crease passes it while cutting the crease off: before the creases' pass, cube-meshed at
// 0.5% (facet distance δ = 0.1%) left its corner (1, -1, -1) 2.8δ from the facets, and
// pinion at 1% a crease point 4.3δ. Every sample of the input's creases and corners is now
// within 2.5δ of the output, measured here on the output mesh alone.
TEST(MeshRealFeatures, CreasesAndCornersStayNearTheFacets) {
  for (const auto& [name, size] : {std::pair{"cube-meshed.off", 0.005}, {"pinion.off", 0.01}}) {
    const auto oracle = make_embree_oracle(test::load_shared_mesh(name));
    const Criteria c = benchmark_criteria(*oracle, size);
    const Result r = mesh_surface(*oracle, c);
    ASSERT_EQ(r.status, Status::Converged) << name << ": " << r.reason;
    EXPECT_GT(r.stats.by_feature, 0u) << name;
    const std::vector<Vec3> creases = oracle->feature_samples(c.facet_size / 8);
    ASSERT_FALSE(creases.empty()) << name;
    const double farthest = max_distance_to(creases, *make_embree_oracle(r.mesh));
    EXPECT_LE(farthest, 2.5 * *c.facet_distance) << name;
    // Without a facet distance there is no bound to keep them to.
    Criteria plain = c;
    plain.facet_distance.reset();
    EXPECT_EQ(mesh_surface(*oracle, plain).stats.by_feature, 0u) << name;
  }
}

// The refinement classifies vertices for the manifold and coverage checks, and examines the
// new facets of large batches of insertions (the coverage and topology repairs), on several
// threads. femur at 1% goes through every repair (manifold, mirror across a sharp crease,
// topology, coverage); fandisk is the CAD model. Three threads split the work differently
// from two.
TEST(MeshRealDeterminism, SameOutputOnOneAndThreeThreadsThroughEveryRepair) {
  for (const char* name : {"femur.off", "fandisk.off"}) {
    const auto [r1, r3] = mesh_on(test::load_shared_mesh(name), 0.01, 1, 3);
    ASSERT_EQ(r1.status, Status::Converged) << name << ": " << r1.reason;
    if (std::string(name) == "femur.off") {
      EXPECT_GT(r1.stats.by_manifold, 0u);
      EXPECT_GT(r1.stats.by_mirror, 0u);
      EXPECT_GT(r1.stats.by_topology, 0u);
      EXPECT_GT(r1.stats.by_coverage, 0u);
    }
    EXPECT_EQ(r1.stats.insertions, r3.stats.insertions) << name;
    EXPECT_EQ(r1.stats.oracle_queries, r3.stats.oracle_queries) << name;
    EXPECT_EQ(r1.mesh.vertices, r3.mesh.vertices) << name;
    EXPECT_EQ(r1.mesh.triangles, r3.mesh.triangles) << name;
  }
}

// The splits (Options::split_from_estimate): rounds in which two parts of the triangulation
// are refined at once, one per thread. Told to split at any size, knot1 and femur at 1%
// (femur: mirrors across sharp creases, manifold and topology repairs after the splits)
// are certified, the splits made most of knot1's insertions, and one, two and three
// threads give the same output and the same counts.
TEST(MeshRealSplit, SameCertifiedOutputOnOneTwoAndThreeThreads) {
  for (const char* name : {"knot1.off", "femur.off"}) {
    const TriangleMesh input = test::load_shared_mesh(name);
    const std::vector<int> genera = analyze_topology(input).sorted_genera();
    std::optional<Result> first;
    for (const int threads : {1, 2, 3}) {
      EmbreeOracleOptions oo;
      oo.threads = threads;
      const auto oracle = make_embree_oracle(input, oo);
      Criteria c;
      c.facet_size = 0.01 * oracle->bounding_box().diagonal();
      Options o;
      o.threads = threads;
      o.split_from_estimate = 0;
      Result r = mesh_surface(*oracle, c, o);
      ASSERT_EQ(r.status, Status::Converged) << name << ": " << r.reason;
      EXPECT_GE(r.stats.split_parts, 4u) << name;
      EXPECT_GT(r.stats.split_insertions, 1000u) << name;
      if (std::string(name) == "knot1.off")  // femur's repairs come after
        EXPECT_GT(2 * r.stats.split_insertions, r.stats.insertions) << name;
      if (!first) {
        test::expect_certified(name, r.mesh, *make_aabb_oracle(input),
                               {.size = c.facet_size, .genera = genera});
        first = std::move(r);
        continue;
      }
      EXPECT_EQ(r.stats.insertions, first->stats.insertions) << name << ", " << threads << " threads";
      EXPECT_EQ(r.stats.split_insertions, first->stats.split_insertions) << name;
      EXPECT_EQ(r.stats.oracle_queries, first->stats.oracle_queries) << name;
      EXPECT_EQ(r.mesh.vertices, first->mesh.vertices) << name << ", " << threads << " threads";
      EXPECT_EQ(r.mesh.triangles, first->mesh.triangles) << name << ", " << threads << " threads";
    }
  }
}

// The dense first sample (Options::dense_first_sample): the coverage samples thinned to
// 1.1 ε, inserted by CGAL's range insertion and examined at once. knot1 (smooth) and femur
// (mirrors, manifold and topology repairs after it) at 1%, facet distance 0.1% (the
// benchmark's criteria; without a distance femur takes 60% more vertices than from the
// sparse first sample, in angle repairs along its sharp ridges) are certified, the first sample
// holds more than half the estimated vertices, the output is within 10% of the sparse first
// sample's vertex count, and one, two and three threads give the same output and counts.
TEST(MeshRealDenseFirstSample, SameCertifiedOutputOnOneTwoAndThreeThreads) {
  for (const char* name : {"knot1.off", "femur.off"}) {
    const TriangleMesh input = test::load_shared_mesh(name);
    const std::vector<int> genera = analyze_topology(input).sorted_genera();
    std::optional<Result> first;
    for (const int threads : {1, 2, 3}) {
      EmbreeOracleOptions oo;
      oo.threads = threads;
      const auto oracle = make_embree_oracle(input, oo);
      Criteria c;
      c.facet_size = 0.01 * oracle->bounding_box().diagonal();
      c.facet_distance = 0.001 * oracle->bounding_box().diagonal();
      Options o;
      o.threads = threads;
      o.dense_first_sample = true;
      Result r = mesh_surface(*oracle, c, o);
      ASSERT_EQ(r.status, Status::Converged) << name << ": " << r.reason;
      EXPECT_GT(2 * r.stats.initial_points, r.stats.estimated_vertices) << name;
      if (!first) {
        test::expect_certified(name, r.mesh, *make_aabb_oracle(input),
                               {.size = c.facet_size, .genera = genera});
        o.dense_first_sample = false;
        const Result sparse = mesh_surface(*oracle, c, o);
        EXPECT_NEAR(static_cast<double>(r.mesh.vertices.size()),
                    static_cast<double>(sparse.mesh.vertices.size()),
                    0.1 * static_cast<double>(sparse.mesh.vertices.size()))
            << name;
        first = std::move(r);
        continue;
      }
      EXPECT_EQ(r.stats.initial_points, first->stats.initial_points) << name;
      EXPECT_EQ(r.stats.insertions, first->stats.insertions) << name << ", " << threads << " threads";
      EXPECT_EQ(r.stats.oracle_queries, first->stats.oracle_queries) << name;
      EXPECT_EQ(r.mesh.vertices, first->mesh.vertices) << name << ", " << threads << " threads";
      EXPECT_EQ(r.mesh.triangles, first->mesh.triangles) << name << ", " << threads << " threads";
    }
  }
}

// By default only outputs estimated at 2000 vertices or more are split: none at 2% of
// elephant (estimate about 640), elephant at 1% (estimate about 2500) is.
TEST(MeshRealSplit, OnlyLargerOutputsAreSplitByDefault) {
  const TriangleMesh elephant = test::load_shared_mesh("elephant.off");
  const auto small = mesh_on(elephant, 0.02, 2, 2).first;
  EXPECT_LT(small.stats.estimated_vertices, Options{}.split_from_estimate);
  EXPECT_EQ(small.stats.split_parts, 0u);
  EXPECT_EQ(small.stats.split_insertions, 0u);
  const auto large = mesh_on(elephant, 0.01, 2, 2).first;
  EXPECT_GE(large.stats.estimated_vertices, Options{}.split_from_estimate);
  EXPECT_GT(large.stats.split_parts, 0u);
}

// sphere966's vertices are cospherical and centrally symmetric: facets come in antipodal
// pairs with priorities a rounding apart, and anything in the queue's handling that depends
// on memory layout refines a pair in either order (5 runs in 7 differed from the first in
// one trial; found by the side-by-side benchmark, whose runs are forked from one process;
// again when queue entries named a facet by whichever of its cells an iterator gave). Five
// runs in one process, on 1 and 2 threads, with the benchmark's criteria: byte-identical
// output.
TEST(MeshRealDeterminism, SameOutputForRepeatedRunsOnACosphericalInput) {
  const TriangleMesh input = test::load_shared_mesh("sphere966.off");
  const double diag = bounding_box(input).diagonal();
  Criteria c;
  c.facet_size = 0.01 * diag;
  c.facet_distance = 0.001 * diag;
  std::optional<Result> first;
  for (int run = 0; run < 5; ++run) {
    EmbreeOracleOptions oracle_options;
    oracle_options.threads = 1 + run % 2;
    Options options;
    options.threads = 1 + run % 2;
    const auto oracle = make_embree_oracle(input, oracle_options);
    Result r = mesh_surface(*oracle, c, options);
    ASSERT_EQ(r.status, Status::Converged) << r.reason;
    if (!first) {
      first = std::move(r);
      continue;
    }
    EXPECT_EQ(r.mesh.vertices, first->mesh.vertices) << "run " << run;
    EXPECT_EQ(r.mesh.triangles, first->mesh.triangles) << "run " << run;
  }
}

}  // namespace
}  // namespace rdmesh
