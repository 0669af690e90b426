// Property-based tests (RapidCheck): random analytic surfaces under random motions and
// scales, real meshes moved and scaled, determinism across thread counts. A failing case is
// shrunk by RapidCheck toward the simplest surface and printed with everything needed to
// rebuild it (see showValue in rdmesh/testing.h) and the seed to replay it
// (RC_PARAMS="replay=...").

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>
#include <string>

#include "rdmesh/certify.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/features.h"
#include "rdmesh/io.h"
#include "rdmesh/pipeline.h"
#include "rdmesh/size_field.h"
#include "rdmesh/solid.h"
#include "rdmesh/testing.h"
#include "rdmesh/verify.h"
#include "test_support.h"

namespace rdmesh {
namespace {

// Bound on the Hausdorff distance as a multiple of ε²/lfs. A facet whose circumradius is
// ρ = f·r on a sphere of radius r sags by r − √(r² − ρ²) = ρ²/r · (1 − √(1 − f²))/f², and
// (1 − √(1 − f²))/f² ≤ 0.536 for f ≤ 0.5; the radii of curvature of these surfaces are all
// at least their lfs bound. Measured: up to 0.48 (HausdorffIsQuadraticInSize records it).
constexpr double kHausdorffConstant = 0.55;

Result mesh(const SurfaceOracle& oracle, double size, int threads = 0) {
  Criteria c;
  c.facet_size = size;
  Options o;
  o.threads = threads;
  return mesh_surface(oracle, c, o);
}

// The largest distance measured by hausdorff_distance between the mesh and an analytic
// surface (samples every `spacing` on the surface, branch and bound to within `spacing` on
// the mesh): within `spacing` below the true distance, as a dense sampling would be.
double measured_hausdorff(const TriangleMesh& mesh, const SurfaceOracle& surface, double spacing) {
  const auto mesh_oracle = make_aabb_oracle(mesh);
  return hausdorff_distance(mesh, *mesh_oracle, surface, spacing, 0, spacing).lower;
}

// verify_mesh against `reference` with ε = size, Hausdorff skipped; the verdicts are logged.
void assert_passes_verify(const TriangleMesh& mesh, const SurfaceOracle& reference, double size) {
  VerifyOptions o;
  o.size = size;
  o.hausdorff = false;
  const VerifyReport v = verify_mesh(mesh, reference, o);
  RC_LOG() << format_verdicts(v);
  RC_ASSERT(v.passed());
}

SurfaceRequest draw_request(int max_components) {
  SurfaceRequest r;
  r.components = *rc::gen::inRange(1, max_components + 1);
  r.genus = *rc::gen::inRange(0, r.components + 1);
  r.size_over_lfs = *rc::gen::inRange(20, 36) / 100.0;
  return r;
}

RC_GTEST_PROP(RandomSurfaces, MeshesPassVerifyWithTheKnownTopology, ()) {
  const SurfaceRequest request = draw_request(3);
  const RandomSurface s = *testing::gen_random_surface(request);
  const auto oracle = make_implicit_oracle(s.shapes);
  const Result r = mesh(*oracle, s.size);
  RC_LOG() << to_string(r.status) << ": " << r.reason << "\n";
  RC_ASSERT(r.status == Status::Converged);
  const auto reference = make_implicit_oracle(s.shapes);
  VerifyOptions o;
  o.size = s.size;
  o.hausdorff = false;  // measured below
  const VerifyReport v = verify_mesh(r.mesh, *reference, o);
  RC_LOG() << format_verdicts(v);
  RC_ASSERT(v.passed());
  RC_ASSERT(v.mesh_genera == s.genera);
  // On smooth surfaces the error is quadratic in ε (the largest distance measured).
  const double h = measured_hausdorff(r.mesh, *reference, s.size / 4);
  const double constant = h / (s.size * s.size / s.local_feature_size);
  RC_LOG() << "Hausdorff " << constant << " x size^2/lfs\n";
  RC_ASSERT(constant <= kHausdorffConstant);
  // The enclosed volume, within what testing.h promises.
  double volume = 0.0;
  for (const ComponentTopology& c : analyze_topology(r.mesh).components) volume += c.signed_volume;
  RC_ASSERT(std::abs(volume - s.volume) <= s.area * 2 * s.size * s.size / s.local_feature_size);
}

TEST(RandomSurfaces, HausdorffIsQuadraticInSize) {
  // Halving ε on the same random surfaces divides the error by about four.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SurfaceRequest request;
    request.components = 1;
    request.genus = static_cast<int>(seed % 2);
    request.size_over_lfs = 0.4;
    const RandomSurface s = random_surface_from_seed(request, seed);
    const auto oracle = make_implicit_oracle(s.shapes);
    std::vector<double> h;
    for (double f : {1.0, 0.5}) {
      const Result r = mesh(*oracle, f * s.size);
      ASSERT_EQ(r.status, Status::Converged) << r.reason;
      VerifyOptions o;
      o.size = f * s.size;
      const double eps = f * s.size;
      o.hausdorff = false;
      o.self_intersection = false;
      const VerifyReport v = verify_mesh(r.mesh, *oracle, o);
      EXPECT_TRUE(v.passed()) << format_verdicts(v);
      h.push_back(measured_hausdorff(r.mesh, *oracle, eps / 8));
      EXPECT_LE(h.back(), kHausdorffConstant * eps * eps / s.local_feature_size);
      ::testing::Test::RecordProperty("hausdorff_constant_seed" + std::to_string(seed) + "_" +
                                        std::to_string(f),
                                    std::to_string(h.back() * s.local_feature_size / (eps * eps)));
    }
    EXPECT_LT(h[1], 0.45 * h[0]) << "seed " << seed << ": " << h[0] << " then " << h[1];
  }
}

RC_GTEST_PROP(RandomSurfaces, SameBytesForAnyThreadCount, ()) {
  const RandomSurface s = *testing::gen_random_surface(draw_request(2));
  const auto oracle = make_implicit_oracle(s.shapes);
  const Result one = mesh(*oracle, s.size, 1);
  const Result two = mesh(*oracle, s.size, 2);
  RC_ASSERT(one.mesh.vertices == two.mesh.vertices);
  RC_ASSERT(one.mesh.triangles == two.mesh.triangles);
}

RC_GTEST_PROP(RandomSurfaces, GeneratorShrinksTowardSmallMeshes, ()) {
  // The all-zero draws (where shrinking ends) give the smallest surface of a request: no
  // random surface of the request has fewer expected vertices.
  const SurfaceRequest request = draw_request(3);
  const RandomSurface s = *testing::gen_random_surface(request);
  const RandomSurface simplest = build_random_surface(request, {});
  const auto count = [](const RandomSurface& x) { return x.area / (x.size * x.size); };
  RC_ASSERT(count(simplest) <= count(s) * (1 + 1e-9));
  RC_ASSERT(simplest.genera == s.genera);
}

// Real meshes under random rigid motions and scales: the result passes verify, and its
// size stays within 5% of the unmoved mesh's.
struct Unmoved {
  TriangleMesh input;
  double diagonal = 0.0;
  std::size_t vertices = 0;
};

const Unmoved& unmoved(const std::string& name) {
  static std::map<std::string, Unmoved> cache;
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  auto it = cache.find(name);
  if (it == cache.end()) {
    Unmoved u;
    u.input = test::load_shared_mesh(name);
    const auto oracle = make_embree_oracle(u.input);
    u.diagonal = oracle->bounding_box().diagonal();
    const Result r = mesh(*oracle, 0.01 * u.diagonal);
    u.vertices = r.mesh.vertices.size();
    it = cache.emplace(name, std::move(u)).first;
  }
  return it->second;
}

RC_GTEST_PROP(RealMeshes, MovedAndScaledStillCertifiedAndSameSize, ()) {
  const std::string name =
      *rc::gen::element<std::string>("sphere966.off", "elephant.off", "knot1.off", "hand.off");
  const Unmoved& u = unmoved(name);
  const double angle = *rc::gen::inRange(0, 6284) / 1000.0;
  const int axis_x = *rc::gen::inRange(-10, 11), axis_y = *rc::gen::inRange(-10, 11);
  const double scale = std::pow(10.0, *rc::gen::inRange(-3000, 3001) / 1000.0);
  Similarity motion = Similarity::rotation_about({axis_x / 10.0, axis_y / 10.0, 1.0}, angle);
  motion.scale = scale;
  motion.translation = scale * Vec3{*rc::gen::inRange(-100, 101) / 10.0, 3.0, -1.5};
  TriangleMesh moved = u.input;
  for (Vec3& p : moved.vertices) p = motion.apply(p);
  const auto oracle = make_embree_oracle(moved);
  const double size = 0.01 * u.diagonal * scale;
  const Result r = mesh(*oracle, size);
  RC_LOG() << name << " at scale " << scale << ": " << r.mesh.vertices.size() << " vertices vs "
           << u.vertices << " unmoved; " << r.reason << "\n";
  RC_ASSERT(r.status == Status::Converged);
  assert_passes_verify(r.mesh, *make_aabb_oracle(moved), size);
  const double ratio = static_cast<double>(r.mesh.vertices.size()) / u.vertices;
  RC_ASSERT(ratio >= 0.95);
  RC_ASSERT(ratio <= 1.05);
}

// Random smooth size fields on real meshes: h(x) = h0 · exp(a · sin(k · d·x / diagonal + φ)),
// sizes from 1% to 10% of the diagonal varying by up to e^1.4 ≈ 4 across the part; each
// graded mesh converges with the input's topology and passes verify with the same field
// (every ball within ε(x) at its centre), on one or two threads.
RC_GTEST_PROP(RandomSizeFields, GradedMeshesPassVerifyWithTheirField, ()) {
  const std::string name = *rc::gen::element<std::string>("sphere966.off", "elephant.off",
                                                           "knot1.off");
  const Unmoved& u = unmoved(name);
  const double h0 = u.diagonal * *rc::gen::inRange(15, 31) / 1000.0;
  const double a = *rc::gen::inRange(0, 71) / 100.0;
  const double k = *rc::gen::inRange(10, 61) / 10.0;
  const double phase = *rc::gen::inRange(0, 628) / 100.0;
  Vec3 d{*rc::gen::inRange(-10, 11) / 10.0, *rc::gen::inRange(-10, 11) / 10.0, 1.0};
  d = normalized(d);
  std::vector<double> sizes;
  sizes.reserve(u.input.vertices.size());
  for (const Vec3& p : u.input.vertices)
    sizes.push_back(h0 * std::exp(a * std::sin(k * dot(d, p) / u.diagonal + phase)));
  const auto field = std::make_shared<const SizeField>(
      u.input, sizes, std::shared_ptr<const SurfaceOracle>(make_aabb_oracle(u.input)));
  Criteria c;
  c.facet_size = field->max();
  c.facet_size_field = field;
  Options o;
  o.threads = *rc::gen::inRange(1, 3);
  const Result r = mesh_surface(*make_embree_oracle(u.input), c, o);
  RC_LOG() << name << ": field " << field->min() / u.diagonal << "-" << field->max() / u.diagonal
           << " of the diagonal, " << r.mesh.vertices.size() << " vertices; " << r.reason << "\n";
  RC_ASSERT(r.status == Status::Converged);
  RC_ASSERT(r.quality.topology_matches_input.value_or(false));
  VerifyOptions v;
  v.size = field->max();
  v.size_field = field;
  v.hausdorff = false;
  const VerifyReport report = verify_mesh(r.mesh, *make_aabb_oracle(u.input), v);
  RC_LOG() << format_verdicts(report);
  RC_ASSERT(report.passed());
}

// testing.h as a user sees it: the generated meshes carry their properties.
RC_GTEST_PROP(TestingHeader, CertifiedMeshesHaveTheirKnownProperties, ()) {
  SurfaceRequest request;
  request.components = *rc::gen::inRange(1, 3);
  request.genus = *rc::gen::inRange(0, request.components + 1);
  const testing::CertifiedMesh m = *testing::gen_certified_mesh(request);
  const MeshTopology t = analyze_topology(m.mesh);
  RC_ASSERT(t.closed() && t.manifold() && t.oriented());
  RC_ASSERT(t.sorted_genera() == m.genera);
  RC_ASSERT(angle_range(m.mesh).min_deg >= m.min_angle_deg - 1e-6);
  double volume = 0.0;
  for (const ComponentTopology& c : t.components) volume += c.signed_volume;
  RC_ASSERT(std::abs(volume - m.volume) <= m.volume_tolerance);
}

// Random unions of overlapping spheres and ellipsoids, meshed in solid mode. Each pair of
// shapes is drawn either clearly overlapping, with the two surfaces meeting at no more than
// 90 degrees between their normals at the crossing (centre distance² ≤ 0.8 (r₁² + r₂²) for
// the inscribed radii; a narrower groove is the sharp-feature case solid mode does not
// promise), or clearly apart; the union's components are then counted from the pairs alone.
struct Blob {
  Vec3 centre;
  Vec3 axes;
  double inner() const { return std::min({axes.x, axes.y, axes.z}); }
  double outer() const { return std::max({axes.x, axes.y, axes.z}); }
};

RC_GTEST_PROP(SolidUnions, MeshesPassVerifyWithTheUnionsComponents, ()) {
  const int count = *rc::gen::inRange(2, 5);
  std::vector<Blob> blobs;
  for (int k = 0; k < count; ++k) {
    Blob b;
    const double r = *rc::gen::inRange(60, 121) / 100.0;
    const bool sphere = *rc::gen::arbitrary<bool>();
    b.axes = sphere ? Vec3{r, r, r}
                    : Vec3{r, r * *rc::gen::inRange(80, 101) / 100.0, r * *rc::gen::inRange(80, 101) / 100.0};
    if (k > 0) {
      const Blob& other = blobs[static_cast<std::size_t>(*rc::gen::inRange(0, k))];
      const double theta = *rc::gen::inRange(0, 6284) / 1000.0;
      const double z = *rc::gen::inRange(-1000, 1001) / 1000.0;
      const Vec3 dir{std::sqrt(1 - z * z) * std::cos(theta), std::sqrt(1 - z * z) * std::sin(theta), z};
      const bool overlap = *rc::gen::inRange(0, 4) > 0;
      const double d = overlap ? *rc::gen::inRange(40, 101) / 100.0 *
                                     std::sqrt(0.8 * (b.inner() * b.inner() + other.inner() * other.inner()))
                               : b.outer() + other.outer() + 0.5;
      b.centre = other.centre + d * dir;
    }
    blobs.push_back(b);
  }
  // Every pair must be clearly one or the other; the overlaps give the components.
  std::vector<int> parent(blobs.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < blobs.size(); ++i)
    for (std::size_t j = i + 1; j < blobs.size(); ++j) {
      const double d2 = squared_distance(blobs[i].centre, blobs[j].centre);
      const double ri = blobs[i].inner(), rj = blobs[j].inner();
      const bool overlap = d2 <= 0.8 * (ri * ri + rj * rj);
      const double apart = blobs[i].outer() + blobs[j].outer() + 0.3;
      RC_PRE(overlap || d2 >= apart * apart);
      if (overlap) parent[find(static_cast<int>(i))] = find(static_cast<int>(j));
    }
  std::size_t components = 0;
  for (std::size_t i = 0; i < parent.size(); ++i) components += find(static_cast<int>(i)) == static_cast<int>(i);

  TriangleMesh input;
  for (const Blob& b : blobs) input = test::concatenate(input, test::icosphere(4, b.centre, b.axes));
  const SolidOrientation oriented = orient_for_solid(input);
  RC_ASSERT(oriented.flipped_components == 0u);
  const TriangleMesh boundary = solid_boundary_reference(oriented.mesh);
  SolidOracleOptions so;
  SurfaceTopology topo;
  topo.component_genus = analyze_topology(boundary).sorted_genera();
  so.topology = topo;
  RC_ASSERT(topo.component_genus.size() == components);
  const auto oracle = make_solid_oracle(oriented.mesh, so);
  const double size = 0.08;
  const Result r = mesh(*oracle, size);
  RC_LOG() << blobs.size() << " shapes, " << components << " components: " << r.reason << "\n";
  RC_ASSERT(r.status == Status::Converged);
  assert_passes_verify(r.mesh, *make_aabb_oracle(boundary), size);
  RC_ASSERT(analyze_topology(r.mesh).components.size() == components);
}


// A box or a capped cylinder of the piecewise-smooth solids below: a × b (the cylinder: height
// 2a, radius b/2, sunk by a), turned by `angle` about (axis.x, axis.y, 1), moved by `shift`.
struct SolidPiece {
  bool box = true;
  double a = 0.5, b = 0.5;
  Vec3 axis{0, 0, 1};
  double angle = 0.0;
  Vec3 shift{};
};

TriangleMesh pieces_mesh(const std::vector<SolidPiece>& pieces) {
  TriangleMesh input;
  for (const SolidPiece& s : pieces) {
    TriangleMesh shape = s.box ? test::box({-s.a / 2, -s.b / 2, -0.4}, {s.a / 2, s.b / 2, 0.4})
                               : test::cylinder(48, 2, 2 * s.a, true);
    if (!s.box)
      for (Vec3& v : shape.vertices) v = {s.b * 0.5 * v.x, s.b * 0.5 * v.y, v.z - s.a};
    input = test::concatenate(input, test::rotated(shape, {s.axis.x, s.axis.y, 1.0}, s.angle, s.shift));
  }
  return input;
}

// Meshes `boundary` with features at 4% of the diagonal on one thread and two. Every corner
// is an output vertex, every crease within 0.05 ε of the output's edges (0.005 ε on average),
// each patch's topology kept, the output closed, and the same bytes on one thread and two.
// With `may_fall_back`, a run that does not keep the features must instead be the smooth
// mesh (closed, converged) and say so. What failed first, or nothing; `log` says what was
// measured and `kept` whether the features were kept.
std::string piecewise_failure(const TriangleMesh& boundary, bool may_fall_back, std::string& log,
                              bool& kept) {
  const auto run = [&](int threads) {
    MeshJob job;
    job.input_mesh = boundary;
    job.size = 0.04;
    job.relative = true;
    job.options.threads = threads;
    return run_mesh_job(job);
  };
  std::ostringstream out;
  const MeshJobResult one = run(1);
  out << to_string(one.result.status) << ": " << one.result.reason << "\n";
  kept = one.result.features && one.result.features->kept;
  const auto failed = [&](const char* what) {
    log = out.str();
    return std::string(what);
  };
  if (one.result.status != Status::Converged) return failed("not converged");
  // (A union whose creases are all gentler than the feature angle has none to keep.)
  if (one.result.features && (kept || !may_fall_back)) {
    const FeatureQuality& fq = *one.result.features;
    out << "features: " << (fq.kept ? "kept" : fq.not_kept) << "\n";
    if (!fq.kept) return failed("features not kept");
    if (!fq.patches_match) return failed("a patch's topology differs from the input's");
    const double size = one.result.criteria.facet_size;
    out << fq.patches << " patches, " << fq.curves << " curves, " << fq.corners
        << " corners; curve distance mean " << fq.curve_distance_mean / size << " ε, max "
        << fq.curve_distance_max / size << " ε\n";
    if (fq.curve_distance_mean > 0.005 * size) return failed("creases farther than 0.005 ε on average");
    if (fq.curve_distance_max > 0.05 * size) return failed("a crease farther than 0.05 ε");
    // The corners, found again from the prepared input: exact output vertices.
    const FeatureOptions fo = mesher_feature_options(MeshJob{}, size);
    PolygonSoup soup{boundary.vertices, {}};
    for (const auto& t : boundary.triangles) soup.faces.push_back({t[0], t[1], t[2]});
    const FeatureSet fs = detect_features(prepare_input(soup, {.solid = false, .features = true}).mesh, fo);
    for (const std::uint32_t c : fs.corners)
      if (std::find(one.result.mesh.vertices.begin(), one.result.mesh.vertices.end(), fs.mesh.vertices[c]) ==
          one.result.mesh.vertices.end())
        return failed("a corner is not an output vertex");
  }
  const MeshTopology topo = analyze_topology(one.result.mesh);
  if (!(topo.closed() && topo.manifold() && topo.oriented())) return failed("the output is not a closed manifold");
  const MeshJobResult two = run(2);
  if (one.result.mesh.vertices != two.result.mesh.vertices || one.result.mesh.triangles != two.result.mesh.triangles)
    return failed("two threads give other bytes than one");
  log = out.str();
  return {};
}

// Random piecewise-smooth solids: two or three boxes and cylinders, each turned about a random
// axis and placed at random, checked as above. Apart (each shape its own component) or
// overlapping (their union's boundary, as `--solid`'s reference computes it: the crossings of
// the shapes' faces are creases, with corners where they meet the shapes' edges).
// Overlapping shapes may leave corners the mesher cannot keep (curves meeting at a degree or
// two, corners closer than the splits' floor: README, limits); the run then falls back to the
// smooth mesh, closed and converged, and says so. How often is reported (RC_CLASSIFY).
// Two or three random shapes, apart or overlapping (as below).
std::vector<SolidPiece> random_pieces(bool overlapping) {
  const int shapes = *rc::gen::inRange(2, 4);
  std::vector<SolidPiece> pieces;
  for (int k = 0; k < shapes; ++k) {
    SolidPiece s;
    s.box = *rc::gen::arbitrary<bool>();
    s.a = *rc::gen::inRange(30, 100) / 100.0;
    s.b = *rc::gen::inRange(30, 100) / 100.0;
    s.axis = {*rc::gen::inRange(-100, 101) / 100.0, *rc::gen::inRange(-100, 101) / 100.0, 1.0};
    s.angle = *rc::gen::inRange(0, 628) / 100.0;
    // Apart: two and a half units apart along x (every shape lies within 1.3 of its centre).
    // Overlapping: centres within 0.3 of each other along each axis.
    const double spacing = overlapping ? 0.0 : 2.5;
    const int jitter = overlapping ? 30 : 20;
    s.shift = {spacing * k + *rc::gen::inRange(-jitter, jitter + 1) / 100.0,
               *rc::gen::inRange(-2 * jitter, 2 * jitter + 1) / 100.0,
               *rc::gen::inRange(-2 * jitter, 2 * jitter + 1) / 100.0};
    RC_LOG() << (s.box ? "box " : "cylinder ") << s.a << " x " << s.b << ", turned " << s.angle << " about ("
             << s.axis.x << ", " << s.axis.y << ", 1), moved (" << s.shift.x << ", " << s.shift.y << ", "
             << s.shift.z << ")\n";
    pieces.push_back(s);
  }
  return pieces;
}

void check_random_piecewise_solid(bool overlapping) {
  const TriangleMesh input = pieces_mesh(random_pieces(overlapping));
  const TriangleMesh boundary =
      overlapping ? solid_boundary_reference(orient_for_solid(input).mesh) : input;
  // The union's boundary as the reference builds it is closed and manifold (with CGAL's
  // autorefine, used before, it was not in about one case in 600, two boxes' faces nearly
  // coincident; RandomUnionReferences checks it alone).
  const MeshTopology input_topology = analyze_topology(boundary);
  RC_ASSERT(input_topology.closed() && input_topology.manifold());
  std::string log;
  bool kept = false;
  const std::string failure = piecewise_failure(boundary, overlapping, log, kept);
  RC_LOG() << log;
  if (overlapping) RC_CLASSIFY(!kept, "features not kept");
  RC_ASSERT(failure == "");
}

// Unions that fell back to the smooth mesh before the hairpin rule (features.cpp) and the
// corner angle taken along the curves' first edges (corner_shapes), kept now.
TEST(PiecewiseUnions, HairpinsAndCornersSharperAtTheirTipAreKept) {
  // Two cylinders: one's cap rim meets the other's side at 7°, their seam gentler than 15°.
  const std::vector<SolidPiece> hairpin{{false, 0.31, 0.36, {-0.99, -0.96, 1}, 0.24, {-0.26, -0.59, -0.56}},
                                        {false, 0.34, 0.31, {-0.87, -0.95, 1}, 0.01, {-0.3, -0.58, -0.52}}};
  // A box and a cylinder: two creases meet at 28°, at 31° a third of a size from the corner.
  const std::vector<SolidPiece> narrow_tip{{true, 0.35, 0.5, {-0.96, -0.99, 1}, 0.57, {-0.15, -0.51, -0.44}},
                                           {false, 0.51, 0.47, {-0.53, -0.46, 1}, 0.44, {-0.29, -0.45, -0.25}}};
  for (const auto* pieces : {&hairpin, &narrow_tip}) {
    const TriangleMesh boundary = solid_boundary_reference(orient_for_solid(pieces_mesh(*pieces)).mesh);
    std::string log;
    bool kept = false;
    EXPECT_EQ(piecewise_failure(boundary, false, log, kept), "") << log;
    EXPECT_TRUE(kept);
  }
}

// The reference boundary of random unions of the shapes above, alone (no meshing, so five
// unions a case): a closed oriented manifold enclosing a positive volume no larger than the
// shapes' volumes added. With CGAL's autorefine (before the reference split the triangles
// itself) about one union in 600 came out open (18 border edges where two boxes' faces
// nearly coincide); 1,000 unions (seed 47, 100 cases of 10) all pass now.
RC_GTEST_PROP(RandomUnionReferences, AreClosedOrientedManifolds, ()) {
  for (int k = 0; k < 5; ++k) {
    const TriangleMesh input = pieces_mesh(random_pieces(true));
    const TriangleMesh boundary = solid_boundary_reference(orient_for_solid(input).mesh);
    const MeshTopology topo = analyze_topology(boundary);
    RC_LOG() << topo.border_edges << " border edges, " << topo.non_manifold_edges
             << " non-manifold edges, " << topo.non_manifold_vertices << " non-manifold vertices\n";
    RC_ASSERT(topo.closed() && topo.manifold() && topo.oriented());
    double volume = 0.0, pieces_volume = 0.0;
    for (const auto& c : topo.components) volume += c.signed_volume;
    for (const auto& c : analyze_topology(input).components) pieces_volume += std::abs(c.signed_volume);
    RC_ASSERT(volume > 0.0);
    RC_ASSERT(volume <= pieces_volume * (1 + 1e-9));
  }
}

RC_GTEST_PROP(RandomPiecewiseSolids, KeepEveryCreaseAndCornerOnAnyThreadCount, ()) {
  check_random_piecewise_solid(false);
}

RC_GTEST_PROP(RandomPiecewiseUnions, KeepEveryCreaseAndCornerOnAnyThreadCount, ()) {
  check_random_piecewise_solid(true);
}

}  // namespace
}  // namespace rdmesh
