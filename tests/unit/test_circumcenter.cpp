// Circumcentres with an error bound, and the in-sphere test the bound decides
// (src/circumcenter.h), against CGAL's exact kernel on random tetrahedra of every shape the
// refinement meets: well-shaped, slivers, needles, nearly flat, far from the origin, tiny.

#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "circumcenter.h"

namespace rdmesh {
namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;

EK::Point_3 exact(const Vec3& p) { return {p.x, p.y, p.z}; }

struct Shape {
  std::string name;
  std::array<Vec3, 4> p;
};

// Tetrahedra of the given kind around `offset`, of size `scale`.
Shape random_tetrahedron(std::mt19937_64& rng, int kind, double scale, const Vec3& offset) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto random_unit = [&] {
    for (;;) {
      const Vec3 v{u(rng), u(rng), u(rng)};
      if (squared_norm(v) > 0.01 && squared_norm(v) <= 1.0) return normalized(v);
    }
  };
  std::array<Vec3, 4> p;
  std::string name;
  switch (kind) {
    case 0:  // well-shaped: four points on a sphere
      for (Vec3& q : p) q = random_unit();
      name = "well-shaped";
      break;
    case 1: {  // sliver: four points near the equator of a sphere, alternately up and down
      const double h = std::pow(10.0, -1.0 - 5.0 * (u(rng) + 1.0) / 2.0);  // 1e-1 .. 1e-6
      for (int k = 0; k < 4; ++k) {
        const double a = k * 1.5707963267948966 + 0.2 * u(rng);
        p[k] = {std::cos(a), std::sin(a), (k % 2 ? h : -h)};
      }
      name = "sliver";
      break;
    }
    case 2: {  // needle: one edge much shorter than the others
      for (int k = 0; k < 3; ++k) p[k] = random_unit();
      const double s = std::pow(10.0, -2.0 - 4.0 * (u(rng) + 1.0) / 2.0);  // 1e-2 .. 1e-6
      p[3] = p[0] + s * random_unit();
      name = "needle";
      break;
    }
    default: {  // nearly flat: the fourth point barely off the plane of the other three
      for (int k = 0; k < 3; ++k) p[k] = random_unit();
      const Vec3 n = normalized(cross(p[1] - p[0], p[2] - p[0]));
      const double h = std::pow(10.0, -6.0 - 8.0 * (u(rng) + 1.0) / 2.0);  // 1e-6 .. 1e-14
      p[3] = (p[0] + p[1] + p[2]) / 3.0 + 0.3 * random_unit() + h * n;
      p[3] = p[3] - dot(p[3] - p[0], n) * n + h * n;
      name = "nearly flat";
      break;
    }
  }
  for (Vec3& q : p) q = offset + scale * q;
  return {name, p};
}

TEST(Circumcenter, ErrorBoundHoldsOnEveryShapeAndIsTightOnWellShapedCells) {
  std::mt19937_64 rng(20261217);
  const Vec3 offsets[] = {{0, 0, 0}, {1e3, -2e3, 5e2}, {0.1, 0.2, 0.3}};
  const double scales[] = {1.0, 1e-6, 37.0};
  int checked = 0;
  for (int kind = 0; kind < 4; ++kind)
    for (const Vec3& offset : offsets)
      for (const double scale : scales)
        for (int trial = 0; trial < 60; ++trial) {
          const Shape s = random_tetrahedron(rng, kind, scale, offset);
          const EK::Point_3 e0 = exact(s.p[0]), e1 = exact(s.p[1]), e2 = exact(s.p[2]),
                            e3 = exact(s.p[3]);
          if (CGAL::coplanar(e0, e1, e2, e3)) continue;
          const Circumcenter cc = tetrahedron_circumcenter(s.p[0], s.p[1], s.p[2], s.p[3]);
          const EK::Point_3 truth = CGAL::circumcenter(e0, e1, e2, e3);
          ASSERT_TRUE(std::isfinite(cc.error)) << s.name;
          const EK::FT sq_error = EK::FT(cc.error) * EK::FT(cc.error);
          EXPECT_NE(CGAL::compare(CGAL::squared_distance(exact(cc.center), truth), sq_error),
                    CGAL::LARGER)
              << s.name << " scale " << scale << " trial " << trial;
          if (kind == 0) {
            // A useful bound: far below the circumradius on well-shaped cells (random points
            // on a sphere include a few flat ones: 1e-9, not the typical 1e-14).
            const double radius = std::sqrt(CGAL::to_double(CGAL::squared_distance(truth, e0)));
            EXPECT_LT(cc.error, 1e-9 * (radius + norm(offset))) << "scale " << scale;
          }
          ++checked;
        }
  EXPECT_GT(checked, 2000);
}

// A nearly flat cell from a box scaled by 1e4: two of its points a rounding off the face
// z = 0 (z = 1e-109 and 6e-126). A numerator of the exact formula converts to 0 in double,
// and stepping up from that estimate through the subnormals never ended (the run hung).
// The exact path must still give the circumcentre, each coordinate within an ulp.
TEST(Circumcenter, NumbersBeyondTheDoubleRangeOfTheEstimate) {
  const std::array<Vec3, 4> p{Vec3{6875, 6875, 0}, Vec3{7187.5, 6875, 1.0644899600020377e-109},
                              Vec3{7031.25, 7031.25, 0}, Vec3{7031.25, 6718.75, 5.9091063153828709e-126}};
  const Vec3 c = exact_circumcenter(p[0], p[1], p[2], p[3]);
  const EK::Point_3 truth = CGAL::circumcenter(exact(p[0]), exact(p[1]), exact(p[2]), exact(p[3]));
  const std::array<double, 3> got{c.x, c.y, c.z};
  for (int k = 0; k < 3; ++k) {
    const double want = CGAL::to_double(truth[k]);
    ASSERT_TRUE(std::isfinite(got[k])) << "coordinate " << k;
    EXPECT_LE(std::abs(got[k] - want), 2.0 * std::abs(std::nextafter(want, 0.0) - want) + 1e-300)
        << "coordinate " << k << ": " << got[k] << " against " << want;
  }
}

TEST(Circumcenter, InsideSphereAgreesWithTheExactPredicateWhenItDecides) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int decided = 0, undecided = 0, decided_far = 0, far = 0;
  for (int kind = 0; kind < 4; ++kind)
    for (int trial = 0; trial < 150; ++trial) {
      const Shape s = random_tetrahedron(rng, kind, 1.0, {0.5, -0.25, 2.0});
      const EK::Point_3 e0 = exact(s.p[0]), e1 = exact(s.p[1]), e2 = exact(s.p[2]),
                        e3 = exact(s.p[3]);
      if (CGAL::coplanar(e0, e1, e2, e3)) continue;
      const Circumcenter cc = tetrahedron_circumcenter(s.p[0], s.p[1], s.p[2], s.p[3]);
      const double radius = distance(cc.center, s.p[0]);
      for (const double gap : {1e-2, 1e-6, 1e-10, 1e-14, 0.0}) {
        for (int side : {-1, 1}) {
          Vec3 dir{u(rng), u(rng), u(rng)};
          if (!(squared_norm(dir) > 0.0)) continue;
          dir = normalized(dir);
          const Vec3 p = cc.center + (radius * (1.0 + side * gap)) * dir;
          const std::optional<bool> inside = inside_sphere(cc.center, cc.error, s.p[1], p);
          const CGAL::Bounded_side truth = CGAL::side_of_bounded_sphere(e0, e1, e2, e3, exact(p));
          if (gap == 1e-2 && kind != 3) ++far;
          if (!inside) {
            ++undecided;
            continue;
          }
          ++decided;
          if (gap == 1e-2 && kind != 3) ++decided_far;
          EXPECT_EQ(*inside, truth == CGAL::ON_BOUNDED_SIDE)
              << s.name << " trial " << trial << " gap " << gap << " side " << side;
        }
      }
    }
  EXPECT_GT(decided, 0);
  EXPECT_GT(undecided, 0);  // points on the sphere (gap 0) are left to the exact predicate
  // Points 1% off the sphere are decided on all but nearly flat cells, slivers included.
  EXPECT_EQ(decided_far, far);
}

}  // namespace
}  // namespace rdmesh
