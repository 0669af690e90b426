// Tests of the three surface oracles: analytic truth for the implicit one, agreement
// between the Embree oracle and the CGAL AABB reference on real meshes, and the contract of
// SurfaceOracle (determinism, thread safety, samples, areas, topology, errors).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "rdmesh/certify.h"
#include "rdmesh/errors.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/mesh.h"
#include "rdmesh/mesh_oracles.h"
#include "test_support.h"

namespace rdmesh {
namespace {

constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------
// Helpers

// Shared meshes, read and prepared by the IO module.
TriangleMesh load_off(const std::string& name) { return test::load_shared_mesh(name); }

// Deterministic uniform doubles from a 64-bit generator (std distributions are not
// specified bit for bit).
struct Random {
  std::mt19937_64 rng;
  explicit Random(std::uint64_t seed) : rng(seed) {}
  double uniform() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  Vec3 in_box(const Box3& b) {
    return {uniform(b.min.x, b.max.x), uniform(b.min.y, b.max.y), uniform(b.min.z, b.max.z)};
  }
  Vec3 direction() {
    const double z = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2.0 * kPi);
    const double r = std::sqrt(1.0 - z * z);
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
  Vec3 in_ball(double radius) {
    return (radius * std::cbrt(uniform())) * direction();
  }
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(rng() % n); }
  // A point of triangle (a, b, c), uniform.
  Vec3 on_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
    double u = uniform();
    double v = uniform();
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    return a + u * (b - a) + v * (c - a);
  }
};

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = squared_norm(ab);
  const double t = len2 > 0.0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return distance(p, a + t * ab);
}

// Independent brute-force point–triangle distance: the minimum of the distance to the
// plane (when the projection is inside) and to the three edges.
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = cross(b - a, c - a);
  const double n2 = squared_norm(n);
  double best = std::min({point_segment_distance(p, a, b), point_segment_distance(p, b, c),
                          point_segment_distance(p, c, a)});
  if (n2 > 0.0) {
    const double h = dot(p - a, n) / n2;
    const Vec3 q = p - h * n;
    const bool inside = dot(cross(b - a, q - a), n) >= 0.0 && dot(cross(c - b, q - b), n) >= 0.0 &&
                        dot(cross(a - c, q - c), n) >= 0.0;
    if (inside) best = std::min(best, distance(p, q));
  }
  return best;
}

double brute_distance_to_mesh(const TriangleMesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles)
    best = std::min(best, point_triangle_distance(p, m.vertices[t[0]], m.vertices[t[1]],
                                                  m.vertices[t[2]]));
  return best;
}

// Signed distance to the torus of radii (a, b) about local z.
double torus_g(double a, double b, const Vec3& p) {
  return std::hypot(std::hypot(p.x, p.y) - a, p.z) - b;
}

Vec3 torus_point(double a, double b, double u, double v) {
  const double r = a + b * std::cos(v);
  return {r * std::cos(u), r * std::sin(u), b * std::sin(v)};
}

Similarity some_placement() {
  Similarity s = Similarity::rotation_about({1.0, 2.0, -0.5}, 0.7);
  s.translation = {0.3, -1.2, 2.5};
  s.scale = 1.5;
  return s;
}

// ---------------------------------------------------------------------------------------
// Implicit oracle: analytic truth

TEST(ImplicitOracleTest, SimilarityRoundTripsAndRotationIsOrthonormal) {
  const Similarity s = some_placement();
  Random rnd(1);
  for (int i = 0; i < 100; ++i) {
    const Vec3 p = rnd.in_box({{-5, -5, -5}, {5, 5, 5}});
    EXPECT_LT(distance(s.apply_inverse(s.apply(p)), p), 1e-13);
  }
  // Rotation about z by 90°: x → y.
  const Similarity r = Similarity::rotation_about({0, 0, 2}, kPi / 2);
  const Vec3 y = r.apply({1, 0, 0});
  EXPECT_NEAR(y.x, 0.0, 1e-15);
  EXPECT_NEAR(y.y, 1.0, 1e-15);
  EXPECT_NEAR(y.z, 0.0, 1e-15);
  // Distances scale by `scale`.
  EXPECT_NEAR(distance(s.apply({0, 0, 0}), s.apply({1, 0, 0})), 1.5, 1e-14);
}

TEST(ImplicitOracleTest, SphereHitsLieOnSurface) {
  const Vec3 center{0.3, -0.2, 0.5};
  const double r = 1.7;
  const auto oracle = make_implicit_oracle({ImplicitShape::sphere(r, center)});
  Random rnd(2);
  const Box3 box = oracle->bounding_box().inflated(1.0);
  std::vector<SurfaceHit> hits;
  std::size_t total = 0;
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Segment3 s{rnd.in_box(box), rnd.in_box(box)};
    oracle->all_hits(s, hits);
    for (const SurfaceHit& h : hits) {
      ++total;
      worst = std::max(worst, std::abs(distance(h.point, center) - r) / r);
      EXPECT_NEAR(distance(h.point, s.point(h.t)), 0.0, 1e-12 * r);
      EXPECT_NEAR(norm(h.normal), 1.0, 1e-14);
      EXPECT_GT(dot(h.normal, h.point - center), 0.0);  // outward
      EXPECT_GE(h.t, 0.0);
      EXPECT_LE(h.t, 1.0);
    }
    for (std::size_t k = 1; k < hits.size(); ++k) EXPECT_LE(hits[k - 1].t, hits[k].t);
  }
  EXPECT_GT(total, 500u);
  EXPECT_LE(worst, 1e-12) << "hits must lie on the sphere to 1e-12 relative";
}

TEST(ImplicitOracleTest, EllipsoidAndTorusHitsLieOnSurface) {
  const Similarity place = some_placement();
  const double ea = 2.0, eb = 1.0, ec = 0.5;
  const double ta = 1.0, tb = 0.3;
  Similarity torus_place = Similarity::rotation_about({0.2, -1.0, 0.4}, 1.1);
  torus_place.translation = {10.0, 0.0, 0.0};
  torus_place.scale = 0.8;
  const auto ellipsoid = make_implicit_oracle({ImplicitShape::ellipsoid(ea, eb, ec, place)});
  const auto torus = make_implicit_oracle({ImplicitShape::torus(ta, tb, torus_place)});
  Random rnd(3);
  std::vector<SurfaceHit> hits;
  double worst_f = 0.0, worst_g = 0.0;
  std::size_t n_ell = 0, n_tor = 0;
  for (int i = 0; i < 3000; ++i) {
    {
      const Box3 box = ellipsoid->bounding_box().inflated(0.5);
      const Segment3 s{rnd.in_box(box), rnd.in_box(box)};
      ellipsoid->all_hits(s, hits);
      for (const SurfaceHit& h : hits) {
        ++n_ell;
        const Vec3 q = place.apply_inverse(h.point);
        const double f = q.x * q.x / (ea * ea) + q.y * q.y / (eb * eb) + q.z * q.z / (ec * ec) - 1.0;
        worst_f = std::max(worst_f, std::abs(f));
        EXPECT_NEAR(norm(h.normal), 1.0, 1e-14);
        // Outward: the gradient direction, mapped to world.
        const Vec3 inward_probe = h.point - 1e-6 * h.normal;
        const Vec3 ql = place.apply_inverse(inward_probe);
        EXPECT_LT(ql.x * ql.x / (ea * ea) + ql.y * ql.y / (eb * eb) + ql.z * ql.z / (ec * ec), 1.0);
      }
    }
    {
      const Box3 box = torus->bounding_box().inflated(0.3);
      const Segment3 s{rnd.in_box(box), rnd.in_box(box)};
      torus->all_hits(s, hits);
      for (const SurfaceHit& h : hits) {
        ++n_tor;
        const Vec3 q = torus_place.apply_inverse(h.point);
        worst_g = std::max(worst_g, std::abs(torus_g(ta, tb, q)) / ta);
        EXPECT_NEAR(norm(h.normal), 1.0, 1e-14);
        EXPECT_LT(torus_g(ta, tb, torus_place.apply_inverse(h.point - 1e-6 * h.normal)), 0.0);
        EXPECT_GT(torus_g(ta, tb, torus_place.apply_inverse(h.point + 1e-6 * h.normal)), 0.0);
      }
    }
  }
  EXPECT_GT(n_ell, 1000u);
  EXPECT_GT(n_tor, 1000u);
  EXPECT_LE(worst_f, 1e-12);
  EXPECT_LE(worst_g, 1e-12);
}

TEST(ImplicitOracleTest, TorusHitCountsAlongAxes) {
  const auto torus = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
  std::vector<SurfaceHit> hits;
  // Along x through the whole torus: enters and leaves the tube twice.
  torus->all_hits({{-3, 0, 0}, {3, 0, 0}}, hits);
  ASSERT_EQ(hits.size(), 4u);
  const double expected[4] = {-1.4, -0.6, 0.6, 1.4};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(hits[i].point.x, expected[i], 1e-14);
    EXPECT_NEAR(hits[i].t, (expected[i] + 3.0) / 6.0, 1e-15);
  }
  EXPECT_NEAR(hits[0].normal.x, -1.0, 1e-14);  // outer side, outward = −x
  EXPECT_NEAR(hits[1].normal.x, 1.0, 1e-14);   // inner side of the tube faces the hole
  // Along the axis, through the hole: nothing.
  torus->all_hits({{0, 0, -3}, {0, 0, 3}}, hits);
  EXPECT_TRUE(hits.empty());
  // Vertically through the tube's centre circle: twice, at z = ±0.4.
  torus->all_hits({{1, 0, -3}, {1, 0, 3}}, hits);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NEAR(hits[0].point.z, -0.4, 1e-14);
  EXPECT_NEAR(hits[1].point.z, 0.4, 1e-14);
  // A segment starting inside the tube: once.
  const auto first = torus->first_hit(Segment3{{1, 0, 0}, {3, 0, 0}});
  ASSERT_TRUE(first.has_value());
  EXPECT_NEAR(first->point.x, 1.4, 1e-14);
  // A ray from outside along −x: the outer wall at x = 1.4.
  const auto ray = torus->first_hit(Ray3{{5, 0, 0}, {-2, 0, 0}});
  ASSERT_TRUE(ray.has_value());
  EXPECT_NEAR(ray->point.x, 1.4, 1e-12);
  EXPECT_NEAR(ray->t, 1.8, 1e-12);
}

TEST(ImplicitOracleTest, SphereAndEllipsoidHitCounts) {
  const auto both = make_implicit_oracle(
      {ImplicitShape::sphere(1.0), ImplicitShape::ellipsoid(0.5, 0.2, 0.3,
                                                            Similarity{{1, 0, 0, 0, 1, 0, 0, 0, 1},
                                                                       {5, 0, 0}, 1.0})});
  std::vector<SurfaceHit> hits;
  both->all_hits({{-2, 0, 0}, {6, 0, 0}}, hits);
  ASSERT_EQ(hits.size(), 4u);
  const double xs[4] = {-1.0, 1.0, 4.5, 5.5};
  const std::int64_t prims[4] = {0, 0, 1, 1};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(hits[i].point.x, xs[i], 1e-14);
    EXPECT_EQ(hits[i].primitive, prims[i]);
  }
  // Nested spheres (allowed by the precondition): a radius crosses both.
  const auto nested = make_implicit_oracle({ImplicitShape::sphere(1.0), ImplicitShape::sphere(0.5)});
  nested->all_hits({{0, 0, 0}, {0, 0, 2}}, hits);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NEAR(hits[0].point.z, 0.5, 1e-15);
  EXPECT_NEAR(hits[1].point.z, 1.0, 1e-15);
  // A miss and a segment entirely inside.
  both->all_hits({{-2, 2, 0}, {2, 2, 0}}, hits);
  EXPECT_TRUE(hits.empty());
  both->all_hits({{-0.1, 0, 0}, {0.1, 0, 0}}, hits);
  EXPECT_TRUE(hits.empty());
}

TEST(ImplicitOracleTest, ClosestPointMatchesBruteForce) {
  const Similarity place = some_placement();
  const auto oracle = make_implicit_oracle({ImplicitShape::ellipsoid(2.0, 1.0, 0.5, place),
                                            ImplicitShape::torus(1.0, 0.3, [] {
                                              Similarity s = Similarity::rotation_about({1, 1, 0}, 0.5);
                                              s.translation = {8, 0, 0};
                                              return s;
                                            }())});
  const double spacing = 0.01;
  const std::vector<Vec3> dense = oracle->surface_samples(spacing);
  ASSERT_GT(dense.size(), 10000u);
  Random rnd(4);
  const Box3 box = oracle->bounding_box().inflated(1.0);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p = rnd.in_box(box);
    const ClosestPoint c = oracle->closest_point(p);
    double brute = std::numeric_limits<double>::infinity();
    for (const Vec3& s : dense) brute = std::min(brute, distance(p, s));
    // The exact distance is at most the distance to any sample, and at least that minus
    // the sample spacing (every surface point is within `spacing` of a sample).
    EXPECT_LE(c.distance, brute + 1e-12) << "query " << i;
    EXPECT_GE(c.distance, brute - spacing) << "query " << i;
    EXPECT_NEAR(c.distance, distance(p, c.point), 1e-12);
    EXPECT_NEAR(norm(c.normal), 1.0, 1e-12);
    // The closest point is a hit of the segment from p through it, and p − c is along the
    // normal (first-order optimality).
    if (c.distance > 1e-3) {
      const Vec3 u = (p - c.point) / c.distance;
      EXPECT_GT(std::abs(dot(u, c.normal)), 1.0 - 1e-9) << "query " << i;
    }
  }
}

TEST(ImplicitOracleTest, ClosestPointOnEllipsoidIsOnSurface) {
  const double a = 3.0, b = 1.0, c = 0.2;
  const auto oracle = make_implicit_oracle({ImplicitShape::ellipsoid(a, b, c)});
  Random rnd(5);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    // Inside and outside, and on the symmetry planes (the special cases of Eberly's method).
    Vec3 p = rnd.in_box({{-4, -2, -1}, {4, 2, 1}});
    if (i % 4 == 1) p.z = 0.0;
    if (i % 4 == 2) p.y = 0.0;
    if (i % 8 == 3) p.x = 0.0;
    const ClosestPoint cp = oracle->closest_point(p);
    const Vec3 q = cp.point;
    worst = std::max(worst, std::abs(q.x * q.x / (a * a) + q.y * q.y / (b * b) + q.z * q.z / (c * c) - 1.0));
    // No sample of a local patch around q is closer than q (local optimality check).
    for (int k = 0; k < 20; ++k) {
      const Vec3 other = oracle->closest_point(q + rnd.in_ball(0.05)).point;
      EXPECT_GE(distance(p, other), cp.distance - 1e-12) << "query " << i;
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(ImplicitOracleTest, InitialPointsPerComponentOnSurface) {
  Similarity far;
  far.translation = {5, 0, 0};
  const auto oracle = make_implicit_oracle(
      {ImplicitShape::sphere(1.0), ImplicitShape::torus(1.0, 0.25, far),
       ImplicitShape::ellipsoid(0.5, 0.8, 1.2, Similarity{{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 5, 0}, 1.0})});
  const std::vector<Vec3> pts = oracle->initial_points(12, 42);
  ASSERT_EQ(pts.size(), 36u);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const ClosestPoint c = oracle->closest_point(pts[i]);
    EXPECT_LT(c.distance, 1e-14) << "point " << i;
    EXPECT_EQ(c.primitive, static_cast<std::int64_t>(i / 12)) << "point " << i;
  }
  // Well spread: on the unit sphere, 12 Fibonacci points are ≥ 0.8 apart (optimum ~1.05).
  double min_d = 1e9;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < i; ++j) min_d = std::min(min_d, distance(pts[i], pts[j]));
  EXPECT_GT(min_d, 0.8);
  // Deterministic for a seed, different for another.
  EXPECT_EQ(pts, oracle->initial_points(12, 42));
  EXPECT_NE(pts, oracle->initial_points(12, 43));
}

TEST(ImplicitOracleTest, SurfaceSamplesCoverTheSurface) {
  const double spacing = 0.05;
  const Similarity place = some_placement();
  const auto torus = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4, place)});
  const auto ellipsoid = make_implicit_oracle({ImplicitShape::ellipsoid(1.5, 0.5, 0.3, place)});
  Random rnd(6);
  for (const auto* oracle : {torus.get(), ellipsoid.get()}) {
    const std::vector<Vec3> samples = oracle->surface_samples(spacing);
    double worst = 0.0;
    for (int i = 0; i < 2000; ++i) {
      // A random surface point: the closest point to a random point of the box.
      const Vec3 p = oracle->closest_point(rnd.in_box(oracle->bounding_box())).point;
      double best = std::numeric_limits<double>::infinity();
      for (const Vec3& s : samples) best = std::min(best, distance(p, s));
      worst = std::max(worst, best);
    }
    EXPECT_LE(worst, spacing) << oracle->description();
    EXPECT_GT(worst, 0.35 * spacing) << "samples much denser than needed: " << oracle->description();
    for (const Vec3& s : samples) EXPECT_LT(oracle->closest_point(s).distance, 1e-12);
  }
}

// Area of a fine parametric triangulation: converges to the true area from below.
double torus_mesh_area(double a, double b, int nu, int nv) {
  double area = 0.0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u0 = 2 * kPi * i / nu, u1 = 2 * kPi * (i + 1) / nu;
      const double v0 = 2 * kPi * j / nv, v1 = 2 * kPi * (j + 1) / nv;
      const Vec3 p00 = torus_point(a, b, u0, v0), p10 = torus_point(a, b, u1, v0);
      const Vec3 p01 = torus_point(a, b, u0, v1), p11 = torus_point(a, b, u1, v1);
      area += 0.5 * norm(cross(p10 - p00, p11 - p00)) + 0.5 * norm(cross(p11 - p00, p01 - p00));
    }
  return area;
}

double ellipsoid_mesh_area(double a, double b, double c, int n) {
  auto pt = [&](double th, double ph) {
    return Vec3{a * std::sin(th) * std::cos(ph), b * std::sin(th) * std::sin(ph), c * std::cos(th)};
  };
  double area = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const double t0 = kPi * i / n, t1 = kPi * (i + 1) / n;
      const double p0 = kPi * j / n, p1 = kPi * (j + 1) / n;
      const Vec3 q00 = pt(t0, p0), q10 = pt(t1, p0), q01 = pt(t0, p1), q11 = pt(t1, p1);
      area += 0.5 * norm(cross(q10 - q00, q11 - q00)) + 0.5 * norm(cross(q11 - q00, q01 - q00));
    }
  return area;
}

TEST(ImplicitOracleTest, AreaMatchesMeshEstimate) {
  Similarity scaled;
  scaled.scale = 2.0;
  const auto torus = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4, scaled)});
  EXPECT_NEAR(torus->area(), 4 * kPi * kPi * 0.4 * 4.0, 1e-12);
  EXPECT_NEAR(torus->area() / (4.0 * torus_mesh_area(1.0, 0.4, 400, 200)), 1.0, 0.01);

  const auto sphere = make_implicit_oracle({ImplicitShape::sphere(1.5)});
  EXPECT_NEAR(sphere->area(), 4 * kPi * 2.25, 1e-12);

  for (const auto& axes : {std::array<double, 3>{2.0, 1.0, 0.5}, std::array<double, 3>{1.0, 1.0, 0.2},
                           std::array<double, 3>{0.3, 0.3, 3.0}, std::array<double, 3>{1.0, 3.0, 2.0}}) {
    const auto e = make_implicit_oracle({ImplicitShape::ellipsoid(axes[0], axes[1], axes[2])});
    const double mesh_area = ellipsoid_mesh_area(axes[0], axes[1], axes[2], 400);
    EXPECT_NEAR(e->area() / mesh_area, 1.0, 1e-3) << axes[0] << " " << axes[1] << " " << axes[2];
    // Knud Thomsen's approximation, within its 1.061%.
    const double p = 1.6075;
    const double ap = std::pow(axes[0], p), bp = std::pow(axes[1], p), cp = std::pow(axes[2], p);
    const double thomsen = 4 * kPi * std::pow((ap * bp + ap * cp + bp * cp) / 3.0, 1.0 / p);
    EXPECT_NEAR(e->area() / thomsen, 1.0, 0.01061);
  }
}

TEST(ImplicitOracleTest, TopologyAndDescription) {
  const auto oracle =
      make_implicit_oracle({ImplicitShape::torus(1.0, 0.4), ImplicitShape::sphere(0.1)});
  const auto topo = oracle->topology();
  ASSERT_TRUE(topo.has_value());
  EXPECT_EQ(topo->component_genus, (std::vector<int>{1, 0}));
  EXPECT_EQ(oracle->description(), "implicit: torus(R=1, r=0.4) + sphere(r=0.1)");
}

TEST(ImplicitOracleTest, InvalidParametersThrow) {
  using V = std::vector<ImplicitShape>;
  EXPECT_THROW(make_implicit_oracle(V{}), InvalidInputError);
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::sphere(0.0)}), InvalidInputError);
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::sphere(-1.0)}), InvalidInputError);
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::sphere(std::nan(""))}), InvalidInputError);
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::ellipsoid(1, 0, 1)}), InvalidInputError);
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::torus(1.0, 1.0)}), InvalidInputError);
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::torus(1.0, 1.5)}), InvalidInputError);
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::torus(1.0, 0.0)}), InvalidInputError);
  Similarity bad_scale;
  bad_scale.scale = 0.0;
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::torus(1.0, 0.5, bad_scale)}), InvalidInputError);
  Similarity shear;
  shear.rotation = {1, 0.1, 0, 0, 1, 0, 0, 0, 1};
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::ellipsoid(1, 2, 3, shear)}), InvalidInputError);
  Similarity mirror;
  mirror.rotation = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
  EXPECT_THROW(make_implicit_oracle({ImplicitShape::ellipsoid(1, 2, 3, mirror)}), InvalidInputError);
  EXPECT_THROW(Similarity::rotation_about({0, 0, 0}, 1.0), InvalidInputError);
  const auto ok = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  EXPECT_THROW(ok->surface_samples(0.0), InvalidInputError);
  EXPECT_NO_THROW(make_implicit_oracle({ImplicitShape::ellipsoid(1, 2, 3, some_placement())}));
}

// ---------------------------------------------------------------------------------------
// Mesh oracles

TEST(MeshOracleTest, InvalidMeshesThrow) {
  EXPECT_THROW(make_embree_oracle(TriangleMesh{}), InvalidInputError);
  EXPECT_THROW(make_aabb_oracle(TriangleMesh{}), InvalidInputError);
  TriangleMesh bad;
  bad.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  bad.triangles = {{0, 1, 3}};
  EXPECT_THROW(make_embree_oracle(bad), InvalidInputError);
  EXPECT_THROW(make_aabb_oracle(bad), InvalidInputError);
  bad.triangles = {{0, 1, 2}};
  bad.vertices[1].x = std::numeric_limits<double>::infinity();
  EXPECT_THROW(make_embree_oracle(bad), InvalidInputError);
}

// A segment through the midpoint of every edge, and through every vertex, of a closed
// mesh, along the local normal: one crossing, reported once, by both oracles. This is the
// case where a float BVH and a per-triangle test would otherwise report two hits, or none.
TEST(MeshOracleTest, CrossingThroughSharedEdgeOrVertexReportedOnce) {
  const TriangleMesh mesh = load_off("sphere966.off");
  const auto embree = make_embree_oracle(mesh);
  const auto aabb = make_aabb_oracle(mesh);
  const double diag = embree->bounding_box().diagonal();
  const double half = 0.02 * diag;  // short against the sphere's radius (~0.29 diag)
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a < b) edges.push_back({a, b});
    }
  const Vec3 center = embree->bounding_box().center();
  std::vector<SurfaceHit> hits;
  std::size_t cases = 0;
  auto check = [&](const Vec3& m, const char* what, std::size_t id) {
    ++cases;
    const Vec3 n = normalized(m - center);
    const Segment3 s{m + half * n, m - half * n};
    for (const SurfaceOracle* o : {embree.get(), aabb.get()}) {
      o->all_hits(s, hits);
      ASSERT_EQ(hits.size(), 1u) << o->description() << " " << what << " " << id;
      EXPECT_LT(distance(hits[0].point, m), 1e-12 * diag) << what << " " << id;
      EXPECT_NEAR(hits[0].t, 0.5, 1e-9);
      EXPECT_GT(dot(hits[0].normal, n), 0.5);  // outward
      const auto first = o->first_hit(s);
      ASSERT_TRUE(first.has_value());
      EXPECT_EQ(first->point, hits[0].point);
    }
  };
  for (std::size_t e = 0; e < edges.size(); ++e)
    check(0.5 * (mesh.vertices[edges[e][0]] + mesh.vertices[edges[e][1]]), "edge", e);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) check(mesh.vertices[v], "vertex", v);
  EXPECT_EQ(cases, edges.size() + mesh.vertices.size());
}

// A segment starting exactly at a vertex and leaving through the surface (within 60° of
// the vertex normal, inward or outward). The Embree oracle takes a segment's end lying on a
// triangle's plane to be on one side of it (a fixed direction decides), so of the segment
// and its opposite (inward and outward) at least one crosses there, at t = 0, found even
// though the float ray starts there too; the exact reference (which counts touching) finds
// both.
TEST(MeshOracleTest, SegmentStartingOnTheSurface) {
  const TriangleMesh mesh = load_off("elephant.off");
  const auto embree = make_embree_oracle(mesh);
  const auto aabb = make_aabb_oracle(mesh);
  const double diag = embree->bounding_box().diagonal();
  std::vector<Vec3> vertex_normal(mesh.vertices.size());
  for (const auto& t : mesh.triangles) {
    const Vec3 n = cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                         mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    for (std::uint32_t v : t) vertex_normal[v] = vertex_normal[v] + n;
  }
  Random rnd(7);
  std::size_t tested = 0, both = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3 n = normalized(vertex_normal[v]);
    const Vec3 dir = normalized(n + 0.5 * rnd.direction());
    const Vec3 p = mesh.vertices[v];
    // Keep the directions that leave the fan through its interior side: every incident
    // triangle's plane is crossed (not just touched) by the line, in the same sense.
    bool crosses = true;
    for (const auto& t : mesh.triangles) {
      if (t[0] != v && t[1] != v && t[2] != v) continue;
      const Vec3 tn = normalized(cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                                       mesh.vertices[t[2]] - mesh.vertices[t[0]]));
      crosses = crosses && std::abs(dot(tn, dir)) > 0.2 && dot(tn, dir) * dot(n, dir) > 0.0;
    }
    if (!crosses) continue;
    ++tested;
    std::size_t found = 0;
    for (const double sense : {1.0, -1.0}) {
      const Segment3 s{p, p + 0.01 * diag * sense * dir};
      const auto ha = aabb->first_hit(s);
      ASSERT_TRUE(ha.has_value()) << "vertex " << v;
      EXPECT_LT(distance(ha->point, p), 1e-12 * diag);
      // (The segment may cross S again farther on: a thin part.)
      const auto he = embree->first_hit(s);
      if (!he || he->t > 0.0) continue;
      ++found;
      EXPECT_EQ(he->point, p);
    }
    EXPECT_GE(found, 1u) << "vertex " << v;
    both += found == 2;
  }
  EXPECT_GT(tested, mesh.vertices.size() / 2);
  RecordProperty("crossing_both_ways", std::to_string(both));
}

// A segment with an end exactly inside a face of an axis-aligned box (as a Voronoi vertex of
// a symmetric sample lands there): the end is on one side of the face, the same for every
// segment through it, so of a segment going out and one going in exactly one crosses; one
// lying in the face crosses nothing.
TEST(MeshOracleTest, EndOnAFaceIsOnOneSideOfIt) {
  const auto embree = make_embree_oracle(test::box({0, 0, 0}, {1, 1, 1}));
  for (const Vec3 p : {Vec3{0.3, 0.4, 1.0}, Vec3{1.0, 0.25, 0.5}, Vec3{0.5, 0.0, 0.125}}) {
    const Vec3 n = p.z == 1.0 ? Vec3{0, 0, 1} : p.x == 1.0 ? Vec3{1, 0, 0} : Vec3{0, -1, 0};
    const bool out = embree->first_hit(Segment3{p, p + 0.25 * n}).has_value();
    const bool in = embree->first_hit(Segment3{p, p - 0.25 * n}).has_value();
    EXPECT_NE(out, in) << p.x << " " << p.y << " " << p.z;
    // Both ends on the face: no crossing, whichever way the segment runs across it.
    const Vec3 along = p.z == 1.0 ? Vec3{0.1, 0.1, 0} : Vec3{0, 0.1, 0.1};
    EXPECT_FALSE(embree->first_hit(Segment3{p, p + along}).has_value()) << p.x << " " << p.y << " " << p.z;
    // And the reversed segments agree with the forward ones (the side is the end's, not
    // the segment's).
    EXPECT_EQ(embree->first_hit(Segment3{p + 0.25 * n, p}).has_value(), out) << p.x << " " << p.y << " " << p.z;
    EXPECT_EQ(embree->first_hit(Segment3{p - 0.25 * n, p}).has_value(), in) << p.x << " " << p.y << " " << p.z;
  }
}

// Crossings of a face lying in a coordinate plane (a box's) are on it exactly: z = 0 on the
// bottom face, not a rounding off it (left a rounding off, ball centres got coordinates such
// as 1e-109, and exact computations on the flat cells near them spanned 1e4 to 1e-126).
TEST(MeshOracleTest, CrossingsOfAFaceInACoordinatePlaneLieOnIt) {
  const auto embree = make_embree_oracle(test::box({0, 0, 0}, {1e4, 1e4, 1e4}));
  Random rnd(11);
  std::size_t exact = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 a{1e4 * rnd.uniform(0.1, 0.9), 1e4 * rnd.uniform(0.1, 0.9), 1e4 * rnd.uniform(0.01, 0.3)};
    const Vec3 b{1e4 * rnd.uniform(0.1, 0.9), 1e4 * rnd.uniform(0.1, 0.9), -1e4 * rnd.uniform(1e-9, 0.3)};
    const auto hit = embree->first_hit(Segment3{a, b});
    ASSERT_TRUE(hit.has_value()) << "segment " << k;
    exact += hit->point.z == 0.0;
  }
  EXPECT_EQ(exact, 200u);
}

// A segment across a needle (a CAD export's triangle 56 long and 0.002 wide at its far end,
// from anc101) meets it where the segment crosses its plane: the exact crossing, not the
// nearest point of the triangle as computed in floating point (off by about 1e-7 for such a
// needle, which moved verify's ball centres off their facets' axes and failed an empty ball).
TEST(MeshOracleTest, CrossingOfANeedleIsWhereTheSegmentMeetsItsPlane) {
  TriangleMesh needle;
  needle.vertices = {{73.6503, 2.15366, 32.3551}, {73.6503, 58.1887, 31.6964}, {73.6503, 58.188, 31.6982}};
  needle.triangles = {{0, 1, 2}};
  const auto aabb = make_aabb_oracle(needle);
  const Vec3 at{73.6503, 40.94141747, 31.90012532};  // inside the needle, 0.0013 wide there
  std::vector<SurfaceHit> hits;
  aabb->all_hits(Segment3{at - Vec3{2.0, 0, 0}, at + Vec3{2.0, 0, 0}}, hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].primitive, 0u);
  EXPECT_LE(distance(hits[0].point, at), 1e-12) << hits[0].point.y - at.y << " " << hits[0].point.z - at.z;
}

// Segments lying in the plane of a face of a turned box to rounding (from outside the box,
// beyond a vertical edge, into the face): the exact classification of the rounded ends says
// crossing or not as they fall, and where it says crossing, t from the ends' signed volumes
// means nothing; the point reported must still be on the face, not anywhere along the
// segment.
TEST(MeshOracleTest, SegmentInAFacePlaneGivesAPointOnTheFace) {
  const TriangleMesh mesh = test::box({0, 0, 0}, {1, 1, 1}, 0.5);
  const auto embree = make_embree_oracle(mesh);
  const auto aabb = make_aabb_oracle(mesh);
  const Vec3 along{std::cos(0.5), std::sin(0.5), 0.0};  // the face y' = 0 of the turned box
  std::size_t crossings = 0;
  std::vector<SurfaceHit> hits;
  for (int k = 0; k < 400; ++k) {
    const double h = 0.1 + 0.002 * k;
    const Segment3 s{-(0.3 + 0.001 * k) * along + Vec3{0, 0, h}, (0.2 + 0.0013 * k) * along + Vec3{0, 0, h}};
    embree->all_hits(s, hits);
    for (const SurfaceHit& hit : hits) {
      ++crossings;
      EXPECT_LT(aabb->closest_point(hit.point).distance, 1e-12) << "segment " << k;
    }
  }
  EXPECT_GT(crossings, 0u);
  RecordProperty("crossings", std::to_string(crossings));
}

struct AgreementStats {
  std::size_t segments = 0;
  std::size_t hit_segments = 0;
  std::size_t total_hits = 0;
  std::size_t grazing = 0;
  std::size_t grazing_disagreements = 0;
  std::size_t disagreements = 0;
  double max_deviation = 0.0;  // over non-grazing segments, / diagonal
};

// Whether a hit is a grazing case, measured in double on its triangle: within `edge_tol`
// of the triangle's boundary, or the segment nearly parallel to the triangle's plane.
bool is_grazing(const TriangleMesh& m, const Segment3& s, const SurfaceHit& h, double edge_tol) {
  const auto& t = m.triangles[static_cast<std::size_t>(h.primitive)];
  const Vec3& a = m.vertices[t[0]];
  const Vec3& b = m.vertices[t[1]];
  const Vec3& c = m.vertices[t[2]];
  const double to_boundary = std::min({point_segment_distance(h.point, a, b),
                                       point_segment_distance(h.point, b, c),
                                       point_segment_distance(h.point, c, a)});
  // |sin| of the angle between the segment and the plane = |cos| of its angle to the normal.
  const double sin_angle = std::abs(dot(normalized(s.target - s.source), h.normal));
  return to_boundary < edge_tol || sin_angle < 1e-6;
}

TEST(MeshOracleAgreementTest, EmbreeMatchesAabbOnRandomSegments) {
  const char* names[] = {"sphere966.off", "elephant.off", "knot1.off", "fandisk.off", "cheese.off"};
  // 2400 segments per mesh, 12,000 in all: half long chords, half short dual-edge-like ones.
  constexpr int kPerMesh = 2400;
  AgreementStats all;
  for (const char* name : names) {
    const TriangleMesh mesh = load_off(name);
    const auto embree = make_embree_oracle(mesh);
    const auto aabb = make_aabb_oracle(mesh);
    const Box3 box = embree->bounding_box();
    const double diag = box.diagonal();
    const double edge_tol = 1e-7 * diag;
    Random rnd(1234);
    AgreementStats st;
    std::vector<SurfaceHit> he, ha;
    for (int i = 0; i < kPerMesh; ++i) {
      Segment3 s;
      if (i % 2 == 0) {
        const Vec3 mid = rnd.in_box(box);
        const Vec3 d = 0.5 * diag * rnd.direction();
        s = {mid - d, mid + d};
      } else {
        const auto& t = mesh.triangles[rnd.index(mesh.triangles.size())];
        const Vec3 on = rnd.on_triangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
        const Vec3 mid = on + rnd.in_ball(0.01 * diag);
        const Vec3 d = (0.5 * rnd.uniform(0.005, 0.02) * diag) * rnd.direction();
        s = {mid - d, mid + d};
      }
      ++st.segments;
      embree->all_hits(s, he);
      aabb->all_hits(s, ha);
      const auto fe = embree->first_hit(s);
      const auto fa = aabb->first_hit(s);
      bool grazing = false;
      for (const auto* list : {&he, &ha})
        for (const SurfaceHit& h : *list) grazing = grazing || is_grazing(mesh, s, h, edge_tol);
      bool agree = fe.has_value() == fa.has_value() && he.size() == ha.size();
      double deviation = 0.0;
      if (agree && fe) deviation = std::max(deviation, distance(fe->point, fa->point));
      if (agree)
        for (std::size_t k = 0; k < he.size(); ++k)
          deviation = std::max(deviation, distance(he[k].point, ha[k].point));
      if (agree && fe) agree = fe->point == he.front().point;  // first_hit = all_hits[0]
      agree = agree && deviation <= 1e-9 * diag;
      if (grazing) {
        ++st.grazing;
        if (!agree) ++st.grazing_disagreements;
        continue;
      }
      st.hit_segments += fe ? 1 : 0;
      st.total_hits += he.size();
      st.max_deviation = std::max(st.max_deviation, deviation / diag);
      if (!agree) {
        ++st.disagreements;
        ADD_FAILURE() << name << " segment " << i << ": embree " << he.size() << " hits, aabb "
                      << ha.size() << ", deviation " << deviation / diag << " diag";
      }
    }
    std::printf("[ agreement ] %-14s %zu segments, %zu hit, %zu crossings, %zu grazing "
                "(%zu of them disagree), max deviation %.3g diag\n",
                name, st.segments, st.hit_segments, st.total_hits, st.grazing,
                st.grazing_disagreements, st.max_deviation);
    all.segments += st.segments;
    all.hit_segments += st.hit_segments;
    all.total_hits += st.total_hits;
    all.grazing += st.grazing;
    all.grazing_disagreements += st.grazing_disagreements;
    all.disagreements += st.disagreements;
    all.max_deviation = std::max(all.max_deviation, st.max_deviation);
  }
  std::printf("[ agreement ] total %zu segments, %zu hit, %zu crossings, %zu grazing (%zu "
              "disagree), %zu non-grazing disagreements, max deviation %.3g diag\n",
              all.segments, all.hit_segments, all.total_hits, all.grazing,
              all.grazing_disagreements, all.disagreements, all.max_deviation);
  EXPECT_GE(all.segments, 10000u);
  EXPECT_EQ(all.disagreements, 0u);
  EXPECT_LT(static_cast<double>(all.grazing), 0.01 * static_cast<double>(all.segments));
  EXPECT_GT(all.hit_segments, all.segments / 4) << "the segments must actually meet the meshes";
  EXPECT_LE(all.max_deviation, 1e-9);
}

// Adversarial segments: through a vertex, an edge midpoint or a point of an edge, in a
// random direction. Here the segment often only touches S at that point (it "kisses" the
// fan of a vertex or the dihedral of an edge), a grazing case the contract leaves open:
// the exact reference reports the touch, Embree's float BVH may propose no candidate.
// What must hold: every Embree crossing is an AABB crossing (Embree never invents one),
// and every AABB crossing Embree misses is grazing (on an edge or vertex to 1e-7 diag).
TEST(MeshOracleAgreementTest, ThroughVerticesAndEdgesEmbreeMissesOnlyGrazingTouches) {
  std::size_t segments = 0, disagreements = 0;
  for (const char* name : {"sphere966.off", "elephant.off", "fandisk.off", "cube-meshed.off"}) {
    const TriangleMesh mesh = load_off(name);
    const auto embree = make_embree_oracle(mesh);
    const auto aabb = make_aabb_oracle(mesh);
    const double diag = embree->bounding_box().diagonal();
    Random rnd(99);
    std::vector<SurfaceHit> he, ha;
    std::size_t missed = 0, missed_not_grazing = 0;
    for (int i = 0; i < 3000; ++i) {
      const auto& t = mesh.triangles[rnd.index(mesh.triangles.size())];
      const Vec3& p = mesh.vertices[t[0]];
      const Vec3& q = mesh.vertices[t[1]];
      const Vec3 c = i % 3 == 0 ? p : (i % 3 == 1 ? 0.5 * (p + q) : p + rnd.uniform() * (q - p));
      const Vec3 d = ((i % 2 == 0) ? 0.5 : 0.01) * diag * rnd.direction();
      const Segment3 s{c - d, c + d};
      ++segments;
      embree->all_hits(s, he);
      aabb->all_hits(s, ha);
      std::vector<char> matched(ha.size(), 0);
      for (const SurfaceHit& h : he) {
        bool found = false;
        for (std::size_t k = 0; k < ha.size() && !found; ++k) {
          if (distance(h.point, ha[k].point) <= 1e-9 * diag) {
            found = true;
            matched[k] = 1;
          }
        }
        EXPECT_TRUE(found) << name << " segment " << i << ": Embree crossing at t=" << h.t
                           << " unknown to the reference";
      }
      bool differs = he.size() != ha.size();
      for (std::size_t k = 0; k < ha.size(); ++k) {
        if (matched[k]) continue;
        differs = true;
        ++missed;
        const bool grazing = is_grazing(mesh, s, ha[k], 1e-7 * diag);
        missed_not_grazing += !grazing;
        EXPECT_TRUE(grazing)
            << name << " segment " << i << ": Embree misses a non-grazing crossing at t="
            << ha[k].t;
      }
      disagreements += differs;
    }
    std::printf("[ adversarial ] %-16s 3000 segments, Embree misses %zu touches (%zu not grazing)\n",
                name, missed, missed_not_grazing);
  }
  std::printf("[ adversarial ] total %zu segments through vertices/edges, %zu disagree (grazing)\n",
              segments, disagreements);
  // Touches are a minority even here (measured: 1–3%); many more would mean lost crossings.
  EXPECT_LT(static_cast<double>(disagreements), 0.05 * static_cast<double>(segments));
}

TEST(MeshOracleTest, ClosestPointAgreesWithBruteForce) {
  for (const char* name : {"elephant.off", "knot1.off"}) {
    const TriangleMesh mesh = load_off(name);
    const auto embree = make_embree_oracle(mesh);
    const auto aabb = make_aabb_oracle(mesh);
    const Box3 box = embree->bounding_box();
    const double diag = box.diagonal();
    Random rnd(8);
    for (int i = 0; i < 300; ++i) {
      // Far points, near points, and points on the surface.
      Vec3 p = rnd.in_box(box.inflated(0.3 * diag));
      if (i % 3 == 1) {
        const auto& t = mesh.triangles[rnd.index(mesh.triangles.size())];
        p = rnd.on_triangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]) +
            rnd.in_ball(0.01 * diag);
      }
      const double brute = brute_distance_to_mesh(mesh, p);
      const ClosestPoint ce = embree->closest_point(p);
      const ClosestPoint ca = aabb->closest_point(p);
      EXPECT_NEAR(ce.distance, brute, 1e-12 * diag) << name << " query " << i;
      EXPECT_NEAR(ca.distance, brute, 1e-12 * diag) << name << " query " << i;
      EXPECT_NEAR(distance(ce.point, p), ce.distance, 1e-14 * diag);
      EXPECT_NEAR(norm(ce.normal), 1.0, 1e-12);
      const auto& t = mesh.triangles[static_cast<std::size_t>(ce.primitive)];
      EXPECT_LT(point_triangle_distance(ce.point, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                        mesh.vertices[t[2]]),
                1e-12 * diag);
    }
  }
}

TEST(MeshOracleTest, InitialPointsPerComponent) {
  const TriangleMesh bones = load_off("bones.off");
  const auto oracle = make_embree_oracle(bones);
  const std::vector<std::uint32_t> comp = component_ids(bones);
  const std::size_t ncomp = *std::max_element(comp.begin(), comp.end()) + 1;
  ASSERT_EQ(ncomp, 26u);
  std::vector<int> vertex_comp(bones.vertices.size(), -1);
  for (std::size_t t = 0; t < bones.triangles.size(); ++t)
    for (std::uint32_t v : bones.triangles[t]) vertex_comp[v] = static_cast<int>(comp[t]);
  const std::vector<Vec3> pts = oracle->initial_points(5, 3);
  ASSERT_EQ(pts.size(), 5 * ncomp);
  std::vector<int> per(ncomp, 0);
  for (const Vec3& p : pts) {
    const auto it = std::find(bones.vertices.begin(), bones.vertices.end(), p);
    ASSERT_NE(it, bones.vertices.end()) << "initial points are vertices";
    ++per[vertex_comp[it - bones.vertices.begin()]];
  }
  for (std::size_t k = 0; k < ncomp; ++k) EXPECT_EQ(per[k], 5) << "component " << k;
  EXPECT_EQ(pts, oracle->initial_points(5, 3));
  EXPECT_NE(pts, oracle->initial_points(5, 4));

  // Well spread on a sphere: 8 farthest points are far apart (optimum ≈ 1.2 r ≈ 0.35 diag).
  const TriangleMesh sphere = load_off("sphere966.off");
  const auto s = make_aabb_oracle(sphere);
  const std::vector<Vec3> sp = s->initial_points(8, 9);
  ASSERT_EQ(sp.size(), 8u);
  double min_d = 1e9;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < i; ++j) min_d = std::min(min_d, distance(sp[i], sp[j]));
  EXPECT_GT(min_d, 0.2 * s->bounding_box().diagonal());
  // Fewer only when there are fewer vertices.
  TriangleMesh tet;
  tet.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  EXPECT_EQ(make_aabb_oracle(tet)->initial_points(10, 1).size(), 4u);
}

// The largest distance from `points` random points of the mesh (a random triangle, then a
// uniform point of it) to their nearest sample, by brute force.
double farthest_from_samples(const TriangleMesh& mesh, const std::vector<Vec3>& samples,
                             int points, std::uint64_t seed) {
  Random rnd(seed);
  double worst = 0.0;
  for (int i = 0; i < points; ++i) {
    const auto& t = mesh.triangles[rnd.index(mesh.triangles.size())];
    const Vec3 p = rnd.on_triangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    double best = std::numeric_limits<double>::infinity();
    for (const Vec3& s : samples) best = std::min(best, distance(p, s));
    worst = std::max(worst, best);
  }
  return worst;
}

// A long thin prism: its six side triangles are needles (10 long, 0.05 across). The
// barycentric grid would put (n+1)(n+2)/2 = 5151 points on each at spacing 0.1; the cover
// must stay proportional to area and perimeter, and still put every point within
// spacing/√3 of a sample.
TEST(MeshOracleTest, SurfaceSamplesOfNeedleTrianglesFollowTheirArea) {
  const double length = 10.0, width = 0.05, spacing = 0.1;
  TriangleMesh prism;
  prism.vertices = {{0, 0, 0}, {0, width, 0}, {0, 0, width},
                    {length, 0, 0}, {length, width, 0}, {length, 0, width}};
  prism.triangles = {{0, 2, 1}, {3, 4, 5}};
  for (std::uint32_t a = 0; a < 3; ++a) {
    const std::uint32_t b = (a + 1) % 3;
    prism.triangles.push_back({a, b, b + 3});
    prism.triangles.push_back({a, b + 3, a + 3});
  }
  const auto oracle = make_embree_oracle(prism);
  const std::vector<Vec3> samples = oracle->surface_samples(spacing);
  double area = 0.0, perimeter = 0.0;
  for (const auto& t : prism.triangles) {
    const Vec3 &a = prism.vertices[t[0]], &b = prism.vertices[t[1]], &c = prism.vertices[t[2]];
    area += 0.5 * norm(cross(b - a, c - a));
    perimeter += distance(a, b) + distance(b, c) + distance(c, a);
  }
  EXPECT_LT(static_cast<double>(samples.size()), 4.0 * (area / (spacing * spacing) + perimeter / spacing))
      << "area " << area << ", perimeter " << perimeter;
  EXPECT_LE(farthest_from_samples(prism, samples, 3000, 11), spacing / std::sqrt(3.0));
  for (const Vec3& s : samples) EXPECT_LT(oracle->closest_point(s).distance, 1e-12);
}

TEST(MeshOracleTest, SurfaceSamplesCoverTheMesh) {
  const TriangleMesh mesh = load_off("fandisk.off");
  const auto oracle = make_embree_oracle(mesh);
  const double spacing = 0.01 * oracle->bounding_box().diagonal();
  const std::vector<Vec3> samples = oracle->surface_samples(spacing);
  EXPECT_LE(farthest_from_samples(mesh, samples, 1000, 10), spacing / std::sqrt(3.0));
  for (std::size_t i = 0; i < samples.size(); i += 13)
    EXPECT_LT(oracle->closest_point(samples[i]).distance, 1e-12 * spacing);
  EXPECT_THROW(oracle->surface_samples(-1.0), InvalidInputError);
}

TEST(MeshOracleTest, AreaTopologyDescription) {
  const TriangleMesh elephant = load_off("elephant.off");
  const auto e = make_embree_oracle(elephant);
  const auto a = make_aabb_oracle(elephant);
  EXPECT_DOUBLE_EQ(e->area(), surface_area(elephant));
  EXPECT_DOUBLE_EQ(a->area(), surface_area(elephant));
  ASSERT_TRUE(e->topology().has_value());
  EXPECT_EQ(e->topology()->component_genus, std::vector<int>{3});
  EXPECT_EQ(a->topology()->component_genus, std::vector<int>{3});
  EXPECT_NE(e->description().find("embree"), std::string::npos);
  EXPECT_NE(a->description().find("aabb"), std::string::npos);
  TriangleMesh open;  // a tetrahedron without its last face: three border edges
  open.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  open.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}};
  EXPECT_FALSE(make_aabb_oracle(open)->topology().has_value());
}

TEST(MeshOracleTest, RayFirstHit) {
  const TriangleMesh mesh = load_off("sphere966.off");
  const auto embree = make_embree_oracle(mesh);
  const auto aabb = make_aabb_oracle(mesh);
  const Box3 box = embree->bounding_box();
  const Vec3 c = box.center();
  Random rnd(11);
  for (int i = 0; i < 200; ++i) {
    const Vec3 dir = rnd.direction();
    const Ray3 out{c, 3.0 * dir};  // from inside: exactly one crossing
    const auto he = embree->first_hit(out);
    const auto ha = aabb->first_hit(out);
    ASSERT_TRUE(he && ha);
    EXPECT_LT(distance(he->point, ha->point), 1e-9 * box.diagonal());
    EXPECT_LT(distance(he->point, out.point(he->t)), 1e-12 * box.diagonal());
    EXPECT_GT(dot(he->normal, dir), 0.0);
  }
}

// Several threads querying one oracle at once give exactly the serial answers.
TEST(MeshOracleTest, ThreadSafeQueries) {
  const TriangleMesh mesh = load_off("elephant.off");
  std::vector<std::unique_ptr<SurfaceOracle>> oracles;
  oracles.push_back(make_embree_oracle(mesh, {.threads = 2}));
  oracles.push_back(make_aabb_oracle(mesh));
  oracles.push_back(make_implicit_oracle({ImplicitShape::torus(0.3, 0.1)}));
  for (const auto& oracle : oracles) {
    const Box3 box = oracle->bounding_box();
    Random rnd(12);
    std::vector<Segment3> segments(3000);
    for (auto& s : segments) s = {rnd.in_box(box), rnd.in_box(box)};
    struct Answer {
      std::vector<Vec3> points;
      std::vector<double> distances;
    };
    auto run = [&](Answer& out) {
      std::vector<SurfaceHit> hits;
      for (const Segment3& s : segments) {
        const auto f = oracle->first_hit(s);
        out.points.push_back(f ? f->point : Vec3{-1e300, 0, 0});
        oracle->all_hits(s, hits);
        for (const SurfaceHit& h : hits) out.points.push_back(h.point);
        out.distances.push_back(oracle->closest_point(s.source).distance);
      }
    };
    Answer serial;
    run(serial);
    constexpr int kThreads = 4;
    std::vector<Answer> parallel(kThreads);
    std::vector<std::thread> threads;
    for (int k = 0; k < kThreads; ++k) threads.emplace_back(run, std::ref(parallel[k]));
    for (auto& t : threads) t.join();
    for (int k = 0; k < kThreads; ++k) {
      EXPECT_EQ(parallel[k].points, serial.points) << oracle->description();
      EXPECT_EQ(parallel[k].distances, serial.distances) << oracle->description();
    }
  }
}

// Both mesh oracles mirror a point near a blade narrower than 40 degrees across the blade's
// bisector plane onto the other face, only within reach of the crease, and never across a
// wider blade.
TEST(MeshOracleTest, MirrorsAcrossNarrowBladesOnly) {
  const double a = 30.0 * std::numbers::pi / 180.0;
  const TriangleMesh narrow = test::blade_prism(30.0);
  const TriangleMesh wide = test::blade_prism(60.0);
  const Vec3 p{0.05, 0.0, 0.5};  // on the face y = 0, 0.05 from the crease (the z axis)
  const Vec3 expected{0.05 * std::cos(a), 0.05 * std::sin(a), 0.5};
  const std::unique_ptr<SurfaceOracle> oracles[] = {make_embree_oracle(narrow),
                                                    make_aabb_oracle(narrow)};
  for (const auto& oracle : oracles) {
    // Reach: 2 scale / sin(30°) = 4 scale.
    const auto m = oracle->mirror_across_sharp_crease(p, 0.02);
    ASSERT_TRUE(m) << oracle->description();
    EXPECT_LT(distance(*m, expected), 1e-12) << oracle->description();
    EXPECT_FALSE(oracle->mirror_across_sharp_crease(p, 0.01)) << "beyond its reach";
    EXPECT_FALSE(oracle->mirror_across_sharp_crease({0.5, 0.0, 0.5}, 0.02)) << "far away";
    ASSERT_TRUE(oracle->nearest_sharp_crease_point(p, 0.1));
    EXPECT_LT(distance(*oracle->nearest_sharp_crease_point(p, 0.1), Vec3{0, 0, 0.5}), 1e-15);
  }
  EXPECT_FALSE(make_embree_oracle(wide)->mirror_across_sharp_crease(p, 0.02));
  EXPECT_FALSE(make_aabb_oracle(wide)->mirror_across_sharp_crease(p, 0.02));
}

// A box's twelve edges turn by 90 degrees, its face diagonals by none: the samples are the
// 8 corners and, on each edge of length L, ceil(L / spacing) - 1 points evenly between its
// ends. A blade prism's crease counts, and a turned triangle (an inconsistently oriented
// input) makes no crease of its own. Analytic surfaces have none.
TEST(MeshOracleTest, FeatureSamplesAreTheSharpEdges) {
  const TriangleMesh cube = test::box({0, 0, 0}, {1, 2, 3});
  const std::vector<Vec3> samples = make_embree_oracle(cube)->feature_samples(0.25);
  // Edges 1, 2, 3 long, four of each: 4 × (3 + 7 + 11) interior points.
  ASSERT_EQ(samples.size(), 8u + 4u * (3u + 7u + 11u));
  std::size_t corners = 0;
  for (const Vec3& p : samples) {
    int on_faces = 0;  // coordinates at a bound
    for (int k = 0; k < 3; ++k) on_faces += p[k] == 0.0 || p[k] == (k + 1.0);
    EXPECT_GE(on_faces, 2) << "not on an edge: " << p.x << " " << p.y << " " << p.z;
    corners += on_faces == 3;
  }
  EXPECT_EQ(corners, 8u);
  TriangleMesh turned = cube;
  std::swap(turned.triangles[5][1], turned.triangles[5][2]);
  EXPECT_EQ(make_aabb_oracle(turned)->feature_samples(0.25).size(), samples.size());
  EXPECT_FALSE(make_aabb_oracle(test::blade_prism(30.0))->feature_samples(0.1).empty());
  EXPECT_TRUE(make_implicit_oracle({ImplicitShape::sphere(1.0, Vec3{0, 0, 0})})
                  ->feature_samples(0.1)
                  .empty());
  EXPECT_THROW(make_embree_oracle(cube)->feature_samples(0.0), InvalidInputError);
}

// The largest distance from an icosahedron's points to its circumscribed unit sphere is at
// the face centres: 1 - inradius = 1 - 0.7946544722917661. The bound brackets it within the
// tolerance (the sphere has no triangles: the Lipschitz bound alone).
TEST(DistanceBoundTest, IcosahedronToItsSphereIsBracketedAtTheFaceCentres) {
  const TriangleMesh ico = test::icosphere(0);
  const auto sphere = make_implicit_oracle({ImplicitShape::sphere(1.0)});
  const double exact = 1.0 - 0.7946544722917661;
  for (const double tolerance : {1e-2, 1e-3}) {
    const DistanceBound b = max_distance_from_mesh(ico, *sphere, tolerance);
    EXPECT_LE(b.lower, exact + 1e-12) << tolerance;
    EXPECT_GE(b.upper, exact - 1e-12) << tolerance;
    EXPECT_LE(b.upper - b.lower, tolerance) << tolerance;
    EXPECT_GT(b.queries, ico.vertices.size()) << tolerance;
  }
  // A tolerance it cannot reach: it stops at the query budget, still bounding from above.
  const DistanceBound capped = max_distance_from_mesh(ico, *sphere, 1e-300, 0, 5000);
  EXPECT_LE(capped.queries, 5000u + 3 * 2048u);
  EXPECT_GE(capped.upper, exact - 1e-12);
  EXPECT_LE(capped.lower, exact + 1e-12);
  EXPECT_FALSE(capped.within_tolerance);
  EXPECT_TRUE(max_distance_from_mesh(ico, *sphere, 1e-2).within_tolerance);
}

// Against a triangle surface (where the convexity bound applies too): every sampled
// distance is at most the upper bound, the lower bound is within the tolerance of the
// sampled maximum, far fewer queries than the samples, and the same answer on 1 and 2
// threads.
TEST(DistanceBoundTest, CoarseSphereToFineSphereAgreesWithDenseSampling) {
  const TriangleMesh coarse = test::icosphere(1, {0.1, 0, 0}, {1.0, 0.9, 0.8});
  const TriangleMesh fine = test::icosphere(3, {}, {1.0, 0.9, 0.8});
  const auto fine_oracle = make_aabb_oracle(fine);
  const auto coarse_oracle = make_aabb_oracle(coarse);
  const double tolerance = 2e-2;
  for (const auto& [from, to] : {std::pair{&coarse, fine_oracle.get()},
                                 std::pair{&fine, coarse_oracle.get()}}) {
    const DistanceBound b = max_distance_from_mesh(*from, *to, tolerance, 1);
    const DistanceBound b2 = max_distance_from_mesh(*from, *to, tolerance, 2);
    EXPECT_EQ(b.lower, b2.lower);
    EXPECT_EQ(b.upper, b2.upper);
    double sampled = 0.0;
    std::size_t samples = 0;
    const double spacing = tolerance / 2;
    for (const auto& t : from->triangles) {
      const Vec3& a = from->vertices[t[0]];
      const Vec3& p = from->vertices[t[1]];
      const Vec3& q = from->vertices[t[2]];
      const int n = static_cast<int>(std::ceil(std::max(distance(a, p), distance(a, q)) / spacing));
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
          const Vec3 x = a + (static_cast<double>(i) / n) * (p - a) + (static_cast<double>(j) / n) * (q - a);
          sampled = std::max(sampled, to->closest_point(x).distance);
          ++samples;
        }
    }
    EXPECT_LE(sampled, b.upper + 1e-12);
    EXPECT_GE(b.lower, sampled - tolerance);
    EXPECT_LE(b.upper - b.lower, tolerance);
    EXPECT_LT(b.queries * 10, samples);
  }
}

}  // namespace
}  // namespace rdmesh
