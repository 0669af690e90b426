// The independent checker: it passes what the mesher makes, and it catches each way a mesh
// can be broken — a facet deleted, a vertex moved off the surface, facets flipped, an edge
// flipped (a facet that is not Delaunay), a bad angle, a ball larger than the bound — naming
// the failed check and where. With features (verify_piecewise_mesh) the same for the
// piecewise-smooth meshes: it passes the mesher's, and catches a corner or a curve vertex
// moved off, a facet across a crease, a patch with a hole, a smooth mesh that cuts creases.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include "rdmesh/feature_measures.h"
#include "rdmesh/features.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/pipeline.h"
#include "rdmesh/verify.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace rdmesh {
namespace {

using test::quote;
using test::run_cli;

struct Meshed {
  std::unique_ptr<SurfaceOracle> surface;
  TriangleMesh mesh;
  double size = 0.0;
};

// A torus (genus 1) meshed at 4% of its diagonal: small enough to run fast, large enough
// that every mutation has room.
const Meshed& torus() {
  static const Meshed m = [] {
    Meshed r;
    r.surface = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
    r.size = 0.04 * r.surface->bounding_box().diagonal();
    Criteria c;
    c.facet_size = r.size;
    const Result result = mesh_surface(*r.surface, c);
    EXPECT_EQ(result.status, Status::Converged) << result.reason;
    r.mesh = result.mesh;
    return r;
  }();
  return m;
}

VerifyReport check(const TriangleMesh& mesh, double size) {
  VerifyOptions o;
  o.size = size;
  o.hausdorff_spacing = size / 4;
  return verify_mesh(mesh, *torus().surface, o);
}

// Expects exactly the named checks to fail (skipped ones aside).
void expect_failed(const VerifyReport& r, std::vector<std::string> names) {
  std::vector<std::string> failed;
  for (const CheckVerdict& c : r.checks)
    if (!c.passed) failed.push_back(c.name);
  std::sort(names.begin(), names.end());
  std::sort(failed.begin(), failed.end());
  EXPECT_EQ(failed, names) << format_verdicts(r);
}

TEST(Verify, PassesTheMeshersOutput) {
  const VerifyReport r = check(torus().mesh, torus().size);
  EXPECT_TRUE(r.passed()) << format_verdicts(r);
  for (const CheckVerdict& c : r.checks) EXPECT_FALSE(c.skipped) << c.name;
  EXPECT_EQ(r.mesh_genera, std::vector<int>{1});
  EXPECT_GE(r.min_angle_deg, 30.0 - 1e-6);
  EXPECT_LE(r.max_ball_radius, torus().size * (1 + 1e-9));
  EXPECT_GT(r.max_ball_radius, 0.5 * torus().size);
  EXPECT_EQ(r.restricted_facets, torus().mesh.triangles.size());
  EXPECT_EQ(r.missing_restricted_facets, 0u);
  EXPECT_LT(r.max_vertex_distance, 1e-12);
  EXPECT_GT(r.hausdorff_backward, 0.0);
  // The same balls as found by a point grid instead of a triangulation.
  const test::BallCheck grid = test::check_surface_delaunay_balls(torus().mesh, *torus().surface);
  EXPECT_EQ(grid.facets_without_empty_ball, 0u);
  EXPECT_NEAR(grid.max_radius, r.max_ball_radius, 1e-12 * torus().size);
}

TEST(Verify, CatchesADeletedFacet) {
  TriangleMesh m = torus().mesh;
  const auto gone = m.triangles[m.triangles.size() / 2];
  m.triangles.erase(m.triangles.begin() + m.triangles.size() / 2);
  const VerifyReport r = check(m, torus().size);
  // The hole has a border, and the missing facet is a restricted facet of the vertices'
  // Delaunay triangulation.
  expect_failed(r, {"closed_oriented_manifold", "complete"});
  EXPECT_EQ(r.missing_restricted_facets, 1u);
  EXPECT_NE(r.find("closed_oriented_manifold")->detail.find("border"), std::string::npos);
  const Vec3 c = (m.vertices[gone[0]] + m.vertices[gone[1]] + m.vertices[gone[2]]) / 3.0;
  ASSERT_TRUE(r.find("complete")->where.has_value());
  EXPECT_LT(distance(*r.find("complete")->where, c), torus().size);
}

TEST(Verify, CatchesAVertexMovedOffTheSurface) {
  TriangleMesh m = torus().mesh;
  const std::size_t v = 17;
  const ClosestPoint cp = torus().surface->closest_point(m.vertices[v]);
  m.vertices[v] = m.vertices[v] + 0.05 * torus().size * cp.normal;
  const VerifyReport r = check(m, torus().size);
  ASSERT_FALSE(r.passed());
  const CheckVerdict* c = r.find("on_surface");
  EXPECT_FALSE(c->passed) << format_verdicts(r);
  EXPECT_EQ(c->vertex, static_cast<std::int64_t>(v));
  EXPECT_EQ(c->failures, 1u);
  EXPECT_TRUE(r.find("closed_oriented_manifold")->passed);
}

TEST(Verify, CatchesFacetsWithSwappedOrientation) {
  TriangleMesh m = torus().mesh;
  for (std::size_t f : {std::size_t{3}, m.triangles.size() - 5}) std::swap(m.triangles[f][1], m.triangles[f][2]);
  const VerifyReport r = check(m, torus().size);
  expect_failed(r, {"closed_oriented_manifold"});
  EXPECT_NE(r.find("closed_oriented_manifold")->detail.find("inconsistently"), std::string::npos);
  // Three edges per flipped facet.
  EXPECT_EQ(r.find("closed_oriented_manifold")->failures, 6u);
}

TEST(Verify, CatchesAComponentTurnedInsideOut) {
  TriangleMesh m = torus().mesh;
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  const VerifyReport r = check(m, torus().size);
  expect_failed(r, {"closed_oriented_manifold"});
  EXPECT_NE(r.find("closed_oriented_manifold")->detail.find("oriented against"), std::string::npos);
}

TEST(Verify, CatchesANonDelaunayFacetFromAFlippedEdge) {
  TriangleMesh m = torus().mesh;
  // Facets (a, b, c) and (b, a, d) around the edge ab become (a, d, c) and (b, c, d): the
  // mesh stays a closed oriented manifold, but the new facets are not Delaunay.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> by_edge;
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) by_edge[{m.triangles[f][k], m.triangles[f][(k + 1) % 3]}] = f;
  bool flipped = false;
  for (std::size_t f = m.triangles.size() / 3; f < m.triangles.size() && !flipped; ++f) {
    const auto t = m.triangles[f];
    const std::uint32_t a = t[0], b = t[1], c = t[2];
    const std::size_t g = by_edge.at({b, a});
    std::uint32_t d = 0;
    for (std::uint32_t x : m.triangles[g])
      if (x != a && x != b) d = x;
    if (by_edge.count({c, d}) || by_edge.count({d, c})) continue;  // cd exists already
    m.triangles[f] = {a, d, c};
    m.triangles[g] = {b, c, d};
    flipped = true;
  }
  ASSERT_TRUE(flipped);
  const VerifyReport r = check(m, torus().size);
  ASSERT_FALSE(r.passed());
  EXPECT_TRUE(r.find("closed_oriented_manifold")->passed) << format_verdicts(r);
  EXPECT_FALSE(r.find("restricted_delaunay")->passed) << format_verdicts(r);
  EXPECT_FALSE(r.find("complete")->passed) << format_verdicts(r);
  EXPECT_EQ(r.missing_restricted_facets, 2u);
}

TEST(Verify, CatchesABadAngle) {
  TriangleMesh m = torus().mesh;
  // Slide a vertex most of the way to a neighbour, staying on the surface.
  const auto t = m.triangles[40];
  const Vec3 p = m.vertices[t[0]] + 0.8 * (m.vertices[t[1]] - m.vertices[t[0]]);
  m.vertices[t[0]] = torus().surface->closest_point(p).point;
  const VerifyReport r = check(m, torus().size);
  const CheckVerdict* c = r.find("min_angle");
  EXPECT_FALSE(c->passed) << format_verdicts(r);
  EXPECT_TRUE(r.find("on_surface")->passed) << format_verdicts(r);
  EXPECT_LT(r.min_angle_deg, 30.0);
  ASSERT_GE(c->facet, 0);
  const auto& bad = m.triangles[static_cast<std::size_t>(c->facet)];
  EXPECT_TRUE(std::find(bad.begin(), bad.end(), t[0]) != bad.end())
      << "the worst facet should touch the moved vertex";
}

TEST(Verify, CatchesABallLargerThanTheBound) {
  // The same mesh against a bound below its largest ball.
  const double bound = 0.6 * torus().size;
  const VerifyReport r = check(torus().mesh, bound);
  expect_failed(r, {"ball_radius"});
  const CheckVerdict* c = r.find("ball_radius");
  EXPECT_GT(c->failures, 0u);
  EXPECT_NE(c->detail.find("x size"), std::string::npos);
  ASSERT_TRUE(c->where.has_value());
}

TEST(Verify, WrongTopologyIsNamed) {
  // A torus mesh checked against a sphere: wrong genus (and far off the surface).
  const auto sphere = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  VerifyOptions o;
  o.size = torus().size;
  o.hausdorff = false;
  const VerifyReport r = verify_mesh(torus().mesh, *sphere, o);
  EXPECT_FALSE(r.find("topology")->passed);
  EXPECT_NE(r.find("topology")->detail.find("genus 1"), std::string::npos);
  EXPECT_FALSE(r.find("on_surface")->passed);
}

TEST(Verify, IndicesOutOfRangeFailWithoutCrashing) {
  TriangleMesh m = torus().mesh;
  m.triangles[0][1] = static_cast<std::uint32_t>(m.vertices.size() + 3);
  const VerifyReport r = check(m, torus().size);
  EXPECT_FALSE(r.find("closed_oriented_manifold")->passed);
  EXPECT_TRUE(r.find("ball_radius")->skipped);
}

TEST(Verify, CoincidentVerticesAndDuplicateFacetsAreNamed) {
  TriangleMesh m = torus().mesh;
  m.vertices.push_back(m.vertices[5]);
  m.triangles.push_back({m.triangles[9][1], m.triangles[9][2], m.triangles[9][0]});
  const VerifyReport r = check(m, torus().size);
  const CheckVerdict* c = r.find("closed_oriented_manifold");
  EXPECT_FALSE(c->passed);
  EXPECT_GE(c->failures, 3u) << format_verdicts(r);  // coincide, unused, duplicate facet, ...
}

// --- the command line ---------------------------------------------------------------------

TEST(VerifyCli, PassesAndFailsWithExitCodes) {
  const std::string dir = test::temp_dir();
  const std::string input = (fs::path(dir) / "torus.off").string();
  // The torus mesh as the "input" surface, and a remesh of it.
  write_mesh(input, torus().mesh);
  const std::string good = (fs::path(dir) / "good.off").string();
  const auto meshed = run_cli("mesh " + quote(input) + " -o " + quote(good) +
                              " --size 0.05 --relative --quiet");
  ASSERT_EQ(meshed.exit_code, 0) << meshed.output;
  const auto ok = run_cli("verify " + quote(input) + " " + quote(good) +
                          " --size 0.05 --relative --report -");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("all checks pass"), std::string::npos) << ok.output;

  // Delete a facet of the good mesh: exit 1, the failed checks named with coordinates.
  PreparedInput p = prepare_input(read_polygon_soup(good));
  p.mesh.triangles.pop_back();
  const std::string bad = (fs::path(dir) / "bad.off").string();
  write_mesh(bad, p.mesh);
  const auto no = run_cli("verify " + quote(input) + " " + quote(bad) + " --size 0.05 --relative");
  EXPECT_EQ(no.exit_code, 1) << no.output;
  EXPECT_NE(no.output.find("FAIL closed_oriented_manifold"), std::string::npos) << no.output;
  EXPECT_NE(no.output.find("FAIL complete"), std::string::npos) << no.output;
  EXPECT_NE(no.output.find(" at ("), std::string::npos) << no.output;

  const auto missing = run_cli("verify " + quote(input) + " " + quote(dir + "/none.off"));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  const auto alone = run_cli("verify " + quote(input));
  EXPECT_EQ(alone.exit_code, 1) << alone.output;
}

TEST(VerifyCli, MeshVerifyPutsTheVerdictInTheReport) {
  const auto r = run_cli("mesh --implicit two-spheres --size 0.03 --relative --verify --quiet "
                         "--report -");
  ASSERT_EQ(r.exit_code, 0) << r.output.substr(0, 3000);
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_TRUE(j["verify"]["passed"].get<bool>());
  EXPECT_EQ(j["verify"]["mesh_component_genus"], (std::vector<int>{0, 0}));
  EXPECT_TRUE(j["verify"]["checks"]["complete"]["passed"].get<bool>());
}

// --- piecewise-smooth meshes: verify --features --------------------------------------------

// A mesher's run with features (the default) and what verify needs to check it: the input
// as prepared, its features found afresh with the mesher's options (never the run's labels).
struct Piecewise {
  TriangleMesh mesh;
  FeatureSet features;
  double size = 0.0;
  bool kept = false;  // the run kept the features (no fallback to the smooth mode)
};

Piecewise mesh_piecewise(MeshJob job, double relative_size) {
  job.size = relative_size;
  job.relative = true;
  job.keep_reference = true;
  const MeshJobResult run = run_mesh_job(job);
  Piecewise p;
  EXPECT_EQ(run.result.status, Status::Converged) << run.result.reason;
  p.kept = run.result.features && run.result.features->kept;
  p.mesh = run.result.mesh;
  p.size = run.result.criteria.facet_size;
  if (!job.features_angle_deg) job.features_angle_deg = 60.0;  // a smooth run checked at 60
  p.features = detect_features(*run.reference, mesher_feature_options(job, p.size));
  return p;
}

Piecewise mesh_piecewise(const TriangleMesh& input, double relative_size) {
  MeshJob job;
  job.input_mesh = input;
  return mesh_piecewise(job, relative_size);
}

Piecewise mesh_piecewise(const std::string& shared, double relative_size) {
  MeshJob job;
  job.input_path = test::mesh_path(shared);
  return mesh_piecewise(job, relative_size);
}

VerifyReport check_piecewise(const Piecewise& p, const TriangleMesh& mesh) {
  VerifyOptions o;
  o.size = p.size;
  o.hausdorff_spacing = p.size / 4;
  return verify_piecewise_mesh(mesh, p.features, o);
}

struct PiecewiseCase {
  std::string name;
  std::function<Piecewise()> make;
  std::size_t patches;  // of the input
  bool open;
  bool small_corners;  // the input has corners below the angle bound
};

const std::vector<PiecewiseCase>& piecewise_cases() {
  static const std::vector<PiecewiseCase> cases = {
      {"Box", [] { return mesh_piecewise(test::box({0, 0, 0}, {1, 1, 1}), 0.05); }, 6, false, false},
      {"TenDegreeBlade", [] { return mesh_piecewise(test::blade_prism(10), 0.05); }, 5, false, true},
      {"CappedCylinder", [] { return mesh_piecewise(test::cylinder(32, 5, 2.0, true), 0.04); }, 3, false,
       false},
      {"OpenHalfSphere", [] { return mesh_piecewise(test::half_sphere(24, 8), 0.04); }, 1, true, false},
      {"OpenCylinder", [] { return mesh_piecewise(test::cylinder(24, 4, 1.5, false), 0.04); }, 1, true,
       false},
      // Fandisk's inner crease meets a curve at less than 30°: a small corner.
      // Its 12 faces at 60°, two of them cut in two by creases continued along their folds.
      {"Fandisk", [] { return mesh_piecewise("fandisk.off", 0.01); }, 14, false, true},
      {"U", [] { return mesh_piecewise("u.off", 0.01); }, 8, false, false},
      {"MeshWithBorder", [] { return mesh_piecewise("mesh_with_border.off", 0.01); }, 1, true, false},
  };
  return cases;
}

// Each case's mesh, made once.
const Piecewise& piecewise(const std::string& name) {
  static std::map<std::string, Piecewise> made;
  if (const auto it = made.find(name); it != made.end()) return it->second;
  for (const PiecewiseCase& c : piecewise_cases())
    if (c.name == name) return made.emplace(name, c.make()).first->second;
  throw std::logic_error("no piecewise case " + name);
}

void PrintTo(const PiecewiseCase& c, std::ostream* os) { *os << c.name; }

class VerifyFeaturesOfTheMesher : public testing::TestWithParam<PiecewiseCase> {};

TEST_P(VerifyFeaturesOfTheMesher, PassesEveryCheck) {
  const PiecewiseCase& c = GetParam();
  const Piecewise& p = piecewise(c.name);
  ASSERT_TRUE(p.kept) << c.name << ": the run fell back to the smooth mode";
  ASSERT_EQ(p.features.patches.size(), c.patches);
  const VerifyReport r = check_piecewise(p, p.mesh);
  EXPECT_TRUE(r.passed()) << c.name << "\n" << format_verdicts(r);
  for (const CheckVerdict& v : r.checks)
    EXPECT_FALSE(v.skipped) << c.name << ": " << v.name << " " << v.detail;
  for (const char* name : {"feature_curves_kept", "facets_on_one_patch", "patch_topology",
                           "restricted_delaunay", "ball_radius", "complete", "facet_angle"})
    EXPECT_NE(r.find(name), nullptr) << name;
  EXPECT_NE(r.find(c.open ? "oriented_manifold_with_border" : "closed_oriented_manifold"), nullptr);
  ASSERT_TRUE(r.features);
  const FeatureVerifyReport& f = *r.features;
  EXPECT_EQ(f.curves, p.features.curves.size());
  EXPECT_EQ(f.curves_broken, 0u);
  EXPECT_EQ(f.corners_missing, 0u);
  EXPECT_EQ(f.straddling_facets, 0u);
  EXPECT_GT(f.curve_vertices, f.corners);
  // Each curve edge is within FeatureCurves::kChord = 0.01 ε of its curve.
  EXPECT_LE(f.curve_distance_max, 0.0101 * p.size) << c.name;
  EXPECT_LE(f.curve_distance_mean, f.curve_distance_max);
  ASSERT_EQ(f.per_patch.size(), c.patches);
  for (const auto& patch : f.per_patch) EXPECT_TRUE(patch.matches);
  EXPECT_EQ(r.missing_restricted_facets, 0u);
  EXPECT_EQ(r.restricted_facets, p.mesh.triangles.size());
  EXPECT_LE(r.max_ball_radius, p.size * (1 + 1e-9));
  EXPECT_EQ(f.small_corners > 0, c.small_corners);
  if (c.small_corners) {
    // Facets below 30° at the input's own small angles (the blade's 10°), and only there.
    EXPECT_GT(f.facets_below_angle_at_small_corners, 0u);
    EXPECT_LT(r.min_angle_deg, 30.0);
  }
  EXPECT_GE(f.min_angle_deg_elsewhere, 30.0 - 1e-6);
}

INSTANTIATE_TEST_SUITE_P(, VerifyFeaturesOfTheMesher, testing::ValuesIn(piecewise_cases()),
                         [](const testing::TestParamInfo<PiecewiseCase>& i) { return i.param.name; });

// The output vertex nearest to p.
std::uint32_t vertex_near(const TriangleMesh& m, const Vec3& p) {
  std::uint32_t best = 0;
  for (std::uint32_t v = 1; v < m.vertices.size(); ++v)
    if (distance(m.vertices[v], p) < distance(m.vertices[best], p)) best = v;
  return best;
}

TEST(VerifyFeatures, CatchesACornerMovedOffItsCorner) {
  const Piecewise& box = piecewise("Box");
  TriangleMesh m = box.mesh;
  const std::uint32_t corner = vertex_near(m, {0, 0, 0});
  ASSERT_EQ(distance(m.vertices[corner], {0, 0, 0}), 0.0);
  // Into the face z = 0, along its diagonal: still on the surface.
  m.vertices[corner] = Vec3{1, 1, 0} * (0.1 * box.size);
  const VerifyReport r = check_piecewise(box, m);
  const CheckVerdict* kept = r.find("feature_curves_kept");
  EXPECT_FALSE(kept->passed) << format_verdicts(r);
  EXPECT_NE(kept->detail.find("is no output vertex"), std::string::npos) << kept->detail;
  ASSERT_TRUE(kept->where);
  EXPECT_EQ(*kept->where, (Vec3{0, 0, 0}));
  EXPECT_EQ(r.features->corners_missing, 1u);
  EXPECT_TRUE(r.find("on_surface")->passed) << format_verdicts(r);
}

TEST(VerifyFeatures, CatchesACurveVertexMovedOffTheCurve) {
  const Piecewise& box = piecewise("Box");
  TriangleMesh m = box.mesh;
  // A vertex on the edge x = y = 0 of the box, halfway up, moved into the face y = 0.
  const std::uint32_t v = vertex_near(m, {0, 0, 0.5});
  ASSERT_EQ(m.vertices[v].x, 0.0);
  ASSERT_EQ(m.vertices[v].y, 0.0);
  m.vertices[v].x += 0.05 * box.size;
  const VerifyReport r = check_piecewise(box, m);
  const CheckVerdict* kept = r.find("feature_curves_kept");
  EXPECT_FALSE(kept->passed) << format_verdicts(r);
  EXPECT_NE(kept->detail.find("not joined by an output edge"), std::string::npos) << kept->detail;
  EXPECT_EQ(r.features->curves_broken, 1u);
  EXPECT_EQ(r.features->corners_missing, 0u);
  // Its facets on the face x = 0 now reach across the crease.
  EXPECT_FALSE(r.find("facets_on_one_patch")->passed);
  EXPECT_TRUE(r.find("on_surface")->passed) << format_verdicts(r);
}

TEST(VerifyFeatures, CatchesAFacetAcrossACreaseFromAFlippedEdge) {
  const Piecewise& p = piecewise("Fandisk");
  TriangleMesh m = p.mesh;
  // The two facets (a, b, c) and (b, a, d) around an edge ab along a crease become (a, d, c)
  // and (b, c, d): still a closed oriented manifold, but each new facet has c on one patch
  // and d on the other.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> by_edge;
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) by_edge[{m.triangles[f][k], m.triangles[f][(k + 1) % 3]}] = f;
  const VerifyReport before = check_piecewise(p, m);
  const auto normal = [&](std::size_t f) {
    const auto& t = m.triangles[f];
    return normalized(cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]));
  };
  // The patch of the input triangle nearest to a point (by brute force).
  const TriangleMesh& in = p.features.mesh;
  const auto patch_at = [&](const Vec3& x) {
    std::size_t best = 0;
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < in.triangles.size(); ++t) {
      const auto& tri = in.triangles[t];
      const double e = distance(x, closest_point_on_triangle(x, in.vertices[tri[0]], in.vertices[tri[1]],
                                                              in.vertices[tri[2]]));
      if (e < d) d = e, best = t;
    }
    return p.features.triangle_patch[best];
  };
  bool flipped = false;
  for (std::size_t f = 0; f < m.triangles.size() && !flipped; ++f) {
    const auto t = m.triangles[f];
    const std::uint32_t a = t[0], b = t[1], c = t[2];
    const std::size_t g = by_edge.at({b, a});
    if (dot(normal(f), normal(g)) > 0.5) continue;  // not across a crease of 60° or more
    std::uint32_t d = 0;
    for (std::uint32_t x : m.triangles[g])
      if (x != a && x != b) d = x;
    if (by_edge.count({c, d}) || by_edge.count({d, c})) continue;
    // Across a crease between two patches (not one inside a patch).
    if (patch_at(m.vertices[c]) == patch_at(m.vertices[d])) continue;
    m.triangles[f] = {a, d, c};
    m.triangles[g] = {b, c, d};
    flipped = true;
  }
  ASSERT_TRUE(flipped);
  ASSERT_TRUE(before.passed());
  const VerifyReport r = check_piecewise(p, m);
  const CheckVerdict* one = r.find("facets_on_one_patch");
  EXPECT_FALSE(one->passed) << format_verdicts(r);
  EXPECT_EQ(one->failures, 2u);
  EXPECT_EQ(r.features->straddling_facets, 2u);
  EXPECT_NE(one->detail.find("straddles patches"), std::string::npos) << one->detail;
  EXPECT_TRUE(r.find("closed_oriented_manifold")->passed) << format_verdicts(r);
  // The crease lost its edge ab.
  EXPECT_FALSE(r.find("feature_curves_kept")->passed);
}

TEST(VerifyFeatures, CatchesAPatchWithAHole) {
  const Piecewise& p = piecewise("U");
  TriangleMesh m = p.mesh;
  // A facet inside a patch: none of its vertices on a curve.
  const VerifyReport before = check_piecewise(p, m);
  ASSERT_TRUE(before.passed());
  std::vector<char> on_curve(m.vertices.size(), 0);
  for (const Polyline& curve : curve_polylines(p.features))
    for (std::size_t k = 0; k + 1 < curve.size(); ++k)
      for (std::uint32_t v = 0; v < m.vertices.size(); ++v)
        if (distance(m.vertices[v], closest_point_on_segment(m.vertices[v], curve[k], curve[k + 1])) < p.size)
          on_curve[v] = 1;
  std::size_t gone = m.triangles.size();
  for (std::size_t f = 0; f < m.triangles.size() && gone == m.triangles.size(); ++f)
    if (!on_curve[m.triangles[f][0]] && !on_curve[m.triangles[f][1]] && !on_curve[m.triangles[f][2]]) gone = f;
  ASSERT_LT(gone, m.triangles.size());
  m.triangles.erase(m.triangles.begin() + static_cast<std::ptrdiff_t>(gone));
  const VerifyReport r = check_piecewise(p, m);
  const CheckVerdict* topo = r.find("patch_topology");
  EXPECT_FALSE(topo->passed) << format_verdicts(r);
  EXPECT_EQ(topo->failures, 1u);
  EXPECT_NE(topo->detail.find("border loops"), std::string::npos) << topo->detail;
  EXPECT_FALSE(r.find("closed_oriented_manifold")->passed);
  EXPECT_FALSE(r.find("complete")->passed);
  EXPECT_EQ(r.missing_restricted_facets, 1u);
  EXPECT_TRUE(r.find("feature_curves_kept")->passed) << format_verdicts(r);
  EXPECT_TRUE(r.find("facets_on_one_patch")->passed) << format_verdicts(r);
}

TEST(VerifyFeatures, AnOpenMeshWithAHoleFailsItsBorderAndItsPatch) {
  const Piecewise& p = piecewise("MeshWithBorder");
  TriangleMesh m = p.mesh;
  m.triangles.erase(m.triangles.begin() + static_cast<std::ptrdiff_t>(m.triangles.size() / 2));
  const VerifyReport r = check_piecewise(p, m);
  const CheckVerdict* manifold = r.find("oriented_manifold_with_border");
  EXPECT_FALSE(manifold->passed) << format_verdicts(r);
  EXPECT_NE(manifold->detail.find("not along the input's border"), std::string::npos) << manifold->detail;
  EXPECT_FALSE(r.find("patch_topology")->passed);
}

TEST(VerifyFeatures, ASmoothMeshOfACadPartCutsItsCreases) {
  MeshJob job;
  job.input_path = test::mesh_path("fandisk.off");
  job.features_angle_deg.reset();  // --no-features
  const Piecewise p = mesh_piecewise(job, 0.01);
  ASSERT_FALSE(p.kept);
  ASSERT_EQ(p.features.patches.size(), 14u);  // as in VerifyFeaturesOfTheMesher
  const VerifyReport r = check_piecewise(p, p.mesh);
  const CheckVerdict* kept = r.find("feature_curves_kept");
  EXPECT_FALSE(kept->passed) << format_verdicts(r);
  EXPECT_GT(r.features->corners_missing, 0u);
  EXPECT_GT(r.features->curves_broken, 0u);
  // Measured to every output edge then: the creases are cut off by a good part of ε.
  EXPECT_GT(r.features->curve_distance_max, 0.1 * p.size);
  EXPECT_FALSE(r.find("facets_on_one_patch")->passed);
  // The smooth certificate still holds for it.
  VerifyOptions o;
  o.size = p.size;
  o.hausdorff = false;
  EXPECT_TRUE(verify_mesh(p.mesh, *make_aabb_oracle(p.features.mesh), o).passed());
}

TEST(VerifyFeatures, ABadAngleAwayFromTheSmallCornersFails) {
  // The blade's facets below 30° are exempt at its 10° corners only: the same mesh checked
  // with a bound of 40° fails away from them.
  const Piecewise& p = piecewise("TenDegreeBlade");
  VerifyOptions o;
  o.size = p.size;
  o.angle_deg = 40.0;
  o.hausdorff = false;
  const VerifyReport r = verify_piecewise_mesh(p.mesh, p.features, o);
  EXPECT_FALSE(r.find("facet_angle")->passed) << format_verdicts(r);
  EXPECT_GT(r.features->facets_below_angle_at_small_corners, 0u);
}

// --- the command line with features -------------------------------------------------------

TEST(VerifyCli, FeaturesChecksThePiecewiseMeshAndRefusesBadArguments) {
  const std::string dir = test::temp_dir();
  const std::string in = test::mesh_path("u.off");
  const std::string out = (fs::path(dir) / "u-out.off").string();
  const auto meshed = run_cli("mesh " + quote(in) + " -o " + quote(out) + " --size 0.02 --relative -q");
  ASSERT_EQ(meshed.exit_code, 0) << meshed.output;
  const std::string args = "verify " + quote(in) + " " + quote(out) + " --size 0.02 --relative --no-hausdorff";
  const auto ok = run_cli(args + " --features 60 --report -");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("PASS feature_curves_kept"), std::string::npos) << ok.output;
  const auto j = nlohmann::json::parse(ok.output.substr(0, ok.output.rfind("}") + 1));
  EXPECT_EQ(j["features_angle_deg"].get<double>(), 60.0);
  EXPECT_EQ(j["verify"]["features"]["patches"].get<std::size_t>(), 8u);
  EXPECT_TRUE(j["verify"]["checks"]["complete"]["passed"].get<bool>());
  // Without --features: the smooth certificate, as before.
  const auto smooth = run_cli(args);
  EXPECT_EQ(smooth.output.find("feature_curves_kept"), std::string::npos) << smooth.output;
  EXPECT_NE(smooth.output.find("min_angle"), std::string::npos) << smooth.output;

  EXPECT_EQ(run_cli(args + " --features 200").exit_code, 1);
  EXPECT_EQ(run_cli(args + " --features sharp").exit_code, 1);
  EXPECT_EQ(run_cli(args + " --feature-file " + quote(dir + "/none.pl")).exit_code, 1)
      << "a feature file needs --features";
  EXPECT_EQ(run_cli(args + " --features 60 --solid").exit_code, 1);
  // As mesh: a feature file that cannot be read exits 2, one that cannot be parsed 3.
  EXPECT_EQ(run_cli(args + " --features 60 --feature-file " + quote(dir + "/none.pl")).exit_code, 2);
  const std::string bad = (fs::path(dir) / "bad.pl").string();
  test::write_file(bad, "# a comment\n2 0 0 0 1 1\n");
  const auto parse = run_cli(args + " --features 60 --feature-file " + quote(bad));
  EXPECT_EQ(parse.exit_code, 3) << parse.output;
  EXPECT_NE(parse.output.find("bad.pl:2"), std::string::npos) << parse.output;
}

TEST(VerifyCli, MeshVerifyChecksFeaturesWhenTheRunKeptThem) {
  const auto kept = run_cli("mesh " + quote(test::mesh_path("mesh_with_border.off")) +
                            " --size 0.02 --relative --verify --quiet --report -");
  ASSERT_EQ(kept.exit_code, 0) << kept.output.substr(0, 3000);
  const auto j = nlohmann::json::parse(kept.output);
  EXPECT_TRUE(j["features"]["kept"].get<bool>());
  EXPECT_TRUE(j["verify"]["passed"].get<bool>()) << j["verify"].dump(1);
  EXPECT_TRUE(j["verify"]["checks"].contains("feature_curves_kept"));
  EXPECT_TRUE(j["verify"]["checks"].contains("oriented_manifold_with_border"));
  // A run whose features fell back to the smooth mode (here: the budget) is checked smooth.
  const auto fallback = run_cli("mesh " + quote(test::mesh_path("fandisk.off")) +
                                " --size 0.01 --relative --max-vertices 4100 --verify --quiet --report -");
  ASSERT_EQ(fallback.exit_code, 5) << fallback.output.substr(0, 3000);
  const auto k = nlohmann::json::parse(fallback.output);
  EXPECT_FALSE(k["features"]["kept"].get<bool>());
  EXPECT_FALSE(k["verify"]["checks"].contains("feature_curves_kept"));
  EXPECT_TRUE(k["verify"]["checks"].contains("min_angle"));
}

}  // namespace
}  // namespace rdmesh
