// Analytic surfaces (sphere, ellipsoid, torus) under similarity placements.
//
// Every query is answered in the shape's local frame: x_local = Rᵀ (x_world − T) / s. A
// similarity is affine, so a segment maps to a segment with the same parameter t, and
// distances scale by s.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "rdmesh/errors.h"
#include "rdmesh/implicit_oracle.h"

namespace rdmesh {

// ---------------------------------------------------------------------------------------
// Similarity

Vec3 Similarity::apply(const Vec3& local) const {
  const auto& r = rotation;
  const Vec3 rotated{r[0] * local.x + r[1] * local.y + r[2] * local.z,
                     r[3] * local.x + r[4] * local.y + r[5] * local.z,
                     r[6] * local.x + r[7] * local.y + r[8] * local.z};
  return scale * rotated + translation;
}

Vec3 Similarity::apply_inverse(const Vec3& world) const {
  const auto& r = rotation;
  const Vec3 d = world - translation;
  // Rᵀ d: R is orthonormal, so its transpose is its inverse.
  const Vec3 rotated{r[0] * d.x + r[3] * d.y + r[6] * d.z, r[1] * d.x + r[4] * d.y + r[7] * d.z,
                     r[2] * d.x + r[5] * d.y + r[8] * d.z};
  return rotated / scale;
}

Similarity Similarity::rotation_about(const Vec3& axis, double angle_rad) {
  /* Rodrigues: R = cos θ I + sin θ [k]× + (1 − cos θ) k kᵀ, k the unit axis. */
  const Vec3 k = normalized(axis);
  if (squared_norm(k) == 0.0) throw InvalidInputError("Similarity::rotation_about: zero axis");
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  const double v = 1.0 - c;
  Similarity result;
  result.rotation = {c + v * k.x * k.x,       v * k.x * k.y - s * k.z, v * k.x * k.z + s * k.y,
                     v * k.y * k.x + s * k.z, c + v * k.y * k.y,       v * k.y * k.z - s * k.x,
                     v * k.z * k.x - s * k.y, v * k.z * k.y + s * k.x, c + v * k.z * k.z};
  return result;
}

// ---------------------------------------------------------------------------------------
// Shapes

ImplicitShape ImplicitShape::sphere(double radius, const Vec3& center) {
  ImplicitShape shape;
  shape.kind = ShapeKind::Sphere;
  shape.a = shape.b = shape.c = radius;
  shape.placement.translation = center;
  return shape;
}

ImplicitShape ImplicitShape::ellipsoid(double a, double b, double c, const Similarity& placement) {
  ImplicitShape shape;
  shape.kind = ShapeKind::Ellipsoid;
  shape.a = a;
  shape.b = b;
  shape.c = c;
  shape.placement = placement;
  return shape;
}

ImplicitShape ImplicitShape::torus(double major, double minor, const Similarity& placement) {
  ImplicitShape shape;
  shape.kind = ShapeKind::Torus;
  shape.a = major;
  shape.b = minor;
  shape.c = minor;  // unused; kept equal to the tube radius for readability when printed
  shape.placement = placement;
  return shape;
}

namespace {

constexpr double kPi = std::numbers::pi;

// Rotations are accepted when ‖RᵀR − I‖_max and |det R − 1| are below this: 1e-9 admits
// matrices typed with ~10 digits or composed from a few products, and rejects any real
// shear or reflection.
constexpr double kOrthonormalTolerance = 1e-9;

// Torus roots are bracketed by sampling the segment at steps of at most the tube radius
// divided by this (the brief's b/8): two crossings closer than b/8 along a segment are a
// chord through the tube at distance > 0.998 b from its centre circle, i.e. near-tangent
// (grazing), where missing the pair is allowed.
constexpr double kTorusStepsPerMinorRadius = 8.0;

// Bisection stops when the bracket no longer shrinks (machine precision); this bounds it.
constexpr int kMaxBisections = 200;

// ---- local-frame geometry of each kind ------------------------------------------------

struct LocalHit {
  double t;
  Vec3 point;   // local frame
  Vec3 normal;  // local frame, unit, outward
};

// Roots t ∈ [0, 1] of A t² + B t + C = 0, ascending, computed without cancellation:
// q = −(B + sign(B) √disc) / 2, roots q / A and C / q (Numerical Recipes §5.6).
int quadratic_roots_in_unit(double A, double B, double C, double roots[2]) {
  if (!(A > 0.0)) return 0;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return 0;
  double r0;
  double r1;
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
  if (q == 0.0) {  // B = 0 and disc = 0, hence C = 0: the double root 0
    r0 = r1 = 0.0;
  } else {
    r0 = q / A;
    r1 = C / q;
  }
  if (r0 > r1) std::swap(r0, r1);
  int n = 0;
  if (r0 >= 0.0 && r0 <= 1.0) roots[n++] = r0;
  if (r1 >= 0.0 && r1 <= 1.0 && (n == 0 || r1 != roots[0])) roots[n++] = r1;
  return n;
}

// Ellipsoid (sphere when a = b = c): with u = (x/a, y/b, z/c), |u(t)|² = 1 is a quadratic.
void ellipsoid_hits(const ImplicitShape& s, const Vec3& p0, const Vec3& p1,
                    std::vector<LocalHit>& out) {
  const Vec3 inv{1.0 / s.a, 1.0 / s.b, 1.0 / s.c};
  const Vec3 u0{p0.x * inv.x, p0.y * inv.y, p0.z * inv.z};
  const Vec3 u1{p1.x * inv.x, p1.y * inv.y, p1.z * inv.z};
  const Vec3 du = u1 - u0;
  const double A = dot(du, du);
  const double B = 2.0 * dot(u0, du);
  const double C = dot(u0, u0) - 1.0;
  double roots[2];
  const int n = quadratic_roots_in_unit(A, B, C, roots);
  for (int i = 0; i < n; ++i) {
    const double t = roots[i];
    Vec3 p = p0 + t * (p1 - p0);
    if (s.kind == ShapeKind::Sphere) {
      // One projection onto the sphere removes the rounding of the root (|p| = a to one ulp).
      const double r = norm(p);
      if (r > 0.0) p = (s.a / r) * p;
    }
    const Vec3 g{p.x * inv.x * inv.x, p.y * inv.y * inv.y, p.z * inv.z * inv.z};
    out.push_back({t, p, normalized(g)});
  }
}

/* Torus of major radius a, minor radius b, axis z: with ρ = √(x² + y²),
     f(x) = (|x|² + a² − b²)² − 4a²ρ² = ((ρ − a)² + z² − b²) · ((ρ + a)² + z² − b²),
   and the second factor is ≥ a² − b² > 0, so f has the sign of
     g(x) = √((ρ − a)² + z²) − b,
   the exact signed distance to the torus. Roots are bracketed and bisected on g: same zero
   set and sign as the quartic f, but well conditioned (g is 1-Lipschitz, no squaring), so
   the bisected point is on the surface to the rounding of g. */
double torus_distance(double a, double b, const Vec3& p) {
  const double rho = std::sqrt(p.x * p.x + p.y * p.y);
  return std::sqrt((rho - a) * (rho - a) + p.z * p.z) - b;
}

Vec3 torus_normal(double a, const Vec3& p) {
  const double rho = std::sqrt(p.x * p.x + p.y * p.y);
  // Gradient of g: from the nearest point of the tube's centre circle to p.
  const Vec3 on_circle = rho > 0.0 ? Vec3{a * p.x / rho, a * p.y / rho, 0.0} : Vec3{a, 0.0, 0.0};
  return normalized(p - on_circle);
}

void torus_hits(const ImplicitShape& s, const Vec3& p0, const Vec3& p1,
                std::vector<LocalHit>& out) {
  const double a = s.a;
  const double b = s.b;
  const Vec3 d = p1 - p0;
  const double length = norm(d);
  if (!(length > 0.0)) return;
  // Only the part of the segment inside the torus's box can cross it; a margin of 1% of b
  // keeps crossings on the box faces inside.
  const double reach = a + b * 1.01;
  Box3 box;
  box.min = {-reach, -reach, -1.01 * b};
  box.max = {reach, reach, 1.01 * b};
  double t0 = 0.0;
  double t1 = 1.0;
  if (!clip_segment({p0, p1}, box, t0, t1)) return;
  // Samples at steps of max(|g|, b/8) along the segment (local lengths): g is the exact
  // distance to the torus, so no root lies within |g| of a sample; where |g| < b/8 the step
  // is b/8, the bracketing resolution. Far from the torus this takes a few steps instead of
  // (length / (b/8)).
  const double min_step = b / kTorusStepsPerMinorRadius;
  auto g = [&](double t) { return torus_distance(a, b, p0 + t * d); };
  double t_prev = t0;
  double g_prev = g(t0);
  // The clipped range starts at the box boundary or at the segment's own source; a root
  // exactly there is kept when g vanishes at it.
  if (g_prev == 0.0 && t0 == 0.0) {
    const Vec3 p = p0;
    out.push_back({0.0, p, torus_normal(a, p)});
  }
  while (t_prev < t1) {
    const double step = std::max(std::abs(g_prev), min_step) / length;
    double t_next = std::min(t1, t_prev + step);
    // A segment some 1e16 times longer than the tube has steps below the resolution of t:
    // such a query cannot resolve the torus anyway; finish instead of looping forever.
    if (!(t_next > t_prev)) t_next = t1;
    const double g_next = g(t_next);
    if (g_next == 0.0) {
      out.push_back({t_next, p0 + t_next * d, torus_normal(a, p0 + t_next * d)});
    } else if (g_prev != 0.0 && (g_prev < 0.0) != (g_next < 0.0)) {
      // Bisection on [lo, hi] with g(lo), g(hi) of opposite signs, until no double lies
      // strictly between them.
      double lo = t_prev;
      double hi = t_next;
      const bool lo_negative = g_prev < 0.0;
      for (int k = 0; k < kMaxBisections; ++k) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        const double gm = g(mid);
        if (gm == 0.0) {
          lo = hi = mid;
          break;
        }
        if ((gm < 0.0) == lo_negative)
          lo = mid;
        else
          hi = mid;
      }
      double t = 0.5 * (lo + hi);
      // One Newton step on g (dg/dt = ∇g · d), kept only if it stays in the bracket and
      // lowers |g|: at machine precision it rarely moves, but it never makes things worse.
      const Vec3 p = p0 + t * d;
      const double gp = torus_distance(a, b, p);
      const double slope = dot(torus_normal(a, p), d);
      if (slope != 0.0) {
        const double tn = t - gp / slope;
        if (tn >= lo && tn <= hi && std::abs(g(tn)) < std::abs(gp)) t = tn;
      }
      const Vec3 q = p0 + t * d;
      out.push_back({t, q, torus_normal(a, q)});
    }
    t_prev = t_next;
    g_prev = g_next;
  }
}

// ---- closest points, local frame -----------------------------------------------------

/* Eberly, "Distance from a Point to an Ellipse, an Ellipsoid, or a Hyperellipsoid"
   (Geometric Tools, 2013). For e0 ≥ e1 (≥ e2) > 0 and a query y in the first octant, the
   closest point is x_i = r_i y_i / (s + r_i) with r_i = (e_i / e_last)², where s is the
   unique root of F(s) = Σ (r_i z_i / (s + r_i))² − 1, z_i = y_i / e_i, on the bracket
   [z_last − 1, |r ∘ z| − 1] (or [z_last − 1, 0] when y is inside). F is monotone there, so
   bisection converges to machine precision (at most ~1075 halvings of a double; in practice
   ~60); the closest point is then accurate to a few ulps of the semi-axes. The cases
   with zero coordinates follow the paper. */
double robust_length(double v0, double v1) {
  return std::hypot(v0, v1);
}
double robust_length(double v0, double v1, double v2) {
  const double m = std::max({std::abs(v0), std::abs(v1), std::abs(v2)});
  if (m == 0.0) return 0.0;
  const double a = v0 / m;
  const double b = v1 / m;
  const double c = v2 / m;
  return m * std::sqrt(a * a + b * b + c * c);
}

// Iterations for the root of F; the bracket stops shrinking long before (machine epsilon).
constexpr int kMaxEberlyIterations = 1100;

double ellipse_root(double r0, double z0, double z1, double g) {
  const double n0 = r0 * z0;
  double s0 = z1 - 1.0;
  double s1 = g < 0.0 ? 0.0 : robust_length(n0, z1) - 1.0;
  double s = 0.0;
  for (int i = 0; i < kMaxEberlyIterations; ++i) {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1) break;
    const double ratio0 = n0 / (s + r0);
    const double ratio1 = z1 / (s + 1.0);
    const double f = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
    if (f > 0.0)
      s0 = s;
    else if (f < 0.0)
      s1 = s;
    else
      break;
  }
  return s;
}

double ellipsoid_root(double r0, double r1, double z0, double z1, double z2, double g) {
  const double n0 = r0 * z0;
  const double n1 = r1 * z1;
  double s0 = z2 - 1.0;
  double s1 = g < 0.0 ? 0.0 : robust_length(n0, n1, z2) - 1.0;
  double s = 0.0;
  for (int i = 0; i < kMaxEberlyIterations; ++i) {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1) break;
    const double ratio0 = n0 / (s + r0);
    const double ratio1 = n1 / (s + r1);
    const double ratio2 = z2 / (s + 1.0);
    const double f = ratio0 * ratio0 + ratio1 * ratio1 + ratio2 * ratio2 - 1.0;
    if (f > 0.0)
      s0 = s;
    else if (f < 0.0)
      s1 = s;
    else
      break;
  }
  return s;
}

// e0 ≥ e1 > 0, y0, y1 ≥ 0.
void closest_on_ellipse(double e0, double e1, double y0, double y1, double& x0, double& x1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0;
      const double z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g != 0.0) {
        const double r0 = (e0 / e1) * (e0 / e1);
        const double s = ellipse_root(r0, z0, z1, g);
        x0 = r0 * y0 / (s + r0);
        x1 = y1 / (s + 1.0);
      } else {
        x0 = y0;
        x1 = y1;
      }
    } else {
      x0 = 0.0;
      x1 = e1;
    }
  } else {
    const double numer0 = e0 * y0;
    const double denom0 = e0 * e0 - e1 * e1;
    if (numer0 < denom0) {
      const double xde0 = numer0 / denom0;
      x0 = e0 * xde0;
      x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
    } else {
      x0 = e0;
      x1 = 0.0;
    }
  }
}

// e0 ≥ e1 ≥ e2 > 0, y ≥ 0 componentwise.
void closest_on_sorted_ellipsoid(const double e[3], const double y[3], double x[3]) {
  if (y[2] > 0.0) {
    if (y[1] > 0.0) {
      if (y[0] > 0.0) {
        const double z0 = y[0] / e[0];
        const double z1 = y[1] / e[1];
        const double z2 = y[2] / e[2];
        const double g = z0 * z0 + z1 * z1 + z2 * z2 - 1.0;
        if (g != 0.0) {
          const double r0 = (e[0] / e[2]) * (e[0] / e[2]);
          const double r1 = (e[1] / e[2]) * (e[1] / e[2]);
          const double s = ellipsoid_root(r0, r1, z0, z1, z2, g);
          x[0] = r0 * y[0] / (s + r0);
          x[1] = r1 * y[1] / (s + r1);
          x[2] = y[2] / (s + 1.0);
        } else {
          x[0] = y[0];
          x[1] = y[1];
          x[2] = y[2];
        }
      } else {
        x[0] = 0.0;
        closest_on_ellipse(e[1], e[2], y[1], y[2], x[1], x[2]);
      }
    } else {
      x[1] = 0.0;
      if (y[0] > 0.0) {
        closest_on_ellipse(e[0], e[2], y[0], y[2], x[0], x[2]);
      } else {
        x[0] = 0.0;
        x[2] = e[2];
      }
    }
  } else {
    const double denom0 = e[0] * e[0] - e[2] * e[2];
    const double denom1 = e[1] * e[1] - e[2] * e[2];
    const double numer0 = e[0] * y[0];
    const double numer1 = e[1] * y[1];
    bool computed = false;
    if (numer0 < denom0 && numer1 < denom1) {
      const double xde0 = numer0 / denom0;
      const double xde1 = numer1 / denom1;
      const double discr = 1.0 - xde0 * xde0 - xde1 * xde1;
      if (discr > 0.0) {
        x[0] = e[0] * xde0;
        x[1] = e[1] * xde1;
        x[2] = e[2] * std::sqrt(discr);
        computed = true;
      }
    }
    if (!computed) {
      x[2] = 0.0;
      closest_on_ellipse(e[0], e[1], y[0], y[1], x[0], x[1]);
    }
  }
}

Vec3 closest_on_ellipsoid(double a, double b, double c, const Vec3& p) {
  // Sort the semi-axes descending, reflect the query into the first octant, solve, undo.
  const double axes[3] = {a, b, c};
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return axes[i] > axes[j]; });
  double e[3];
  double y[3];
  double x[3];
  for (int k = 0; k < 3; ++k) {
    e[k] = axes[order[k]];
    y[k] = std::abs(p[order[k]]);
  }
  closest_on_sorted_ellipsoid(e, y, x);
  Vec3 result;
  for (int k = 0; k < 3; ++k) result[order[k]] = std::copysign(x[k], p[order[k]]);
  return result;
}

Vec3 closest_on_torus(double a, double b, const Vec3& p) {
  const double rho = std::sqrt(p.x * p.x + p.y * p.y);
  // On the axis every point of the centre circle is nearest; pick the one on +x.
  const Vec3 on_circle = rho > 0.0 ? Vec3{a * p.x / rho, a * p.y / rho, 0.0} : Vec3{a, 0.0, 0.0};
  Vec3 dir = p - on_circle;
  const double len = norm(dir);
  // On the centre circle every point of the tube's cross-section is nearest; pick outward.
  dir = len > 0.0 ? dir / len : normalized(on_circle);
  return on_circle + b * dir;
}

Vec3 ellipsoid_normal(double a, double b, double c, const Vec3& p) {
  return normalized(Vec3{p.x / (a * a), p.y / (b * b), p.z / (c * c)});
}

// ---- area -------------------------------------------------------------------------------

/* Ellipsoid area, Legendre's formula (DLMF 19.33.2): for a ≥ b ≥ c, cos φ = c/a,
   k² = a²(b² − c²) / (b²(a² − c²)),
     S = 2πc² + (2πab / sin φ) (E(φ, k) sin²φ + F(φ, k) cos²φ),
   exact up to the evaluation of the incomplete elliptic integrals (std::ellint_1/2). This
   replaces Knud Thomsen's approximation S ≈ 4π((aᵖbᵖ + aᵖcᵖ + bᵖcᵖ)/3)^(1/p), p = 1.6075
   (relative error ≤ 1.061%, which exceeds the 1% the interface promises); the tests check
   the two against each other. */
double ellipsoid_area(double a0, double b0, double c0) {
  double ax[3] = {a0, b0, c0};
  std::sort(ax, ax + 3, std::greater<>());
  const double a = ax[0];
  const double b = ax[1];
  const double c = ax[2];
  // Relative difference below which a − c loses the formula to cancellation (sin φ → 0):
  // a sphere to 1e-12, area 4πa² within ~1e-12 relative.
  if (a - c <= 1e-12 * a) return 4.0 * kPi * a * a;
  const double phi = std::acos(c / a);
  const double sin_phi = std::sin(phi);
  const double cos_phi = c / a;
  const double k2 = (a * a * (b * b - c * c)) / (b * b * (a * a - c * c));
  const double k = std::sqrt(std::clamp(k2, 0.0, 1.0));
  const double E = std::ellint_2(k, phi);
  const double F = std::ellint_1(k, phi);
  return 2.0 * kPi * c * c +
         (2.0 * kPi * a * b / sin_phi) * (E * sin_phi * sin_phi + F * cos_phi * cos_phi);
}

// ---- parametric sampling --------------------------------------------------------------

// The point of the unit sphere at polar angle `theta` (from +z) and azimuth `phi`.
Vec3 unit_sphere_point(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

Vec3 torus_point(double a, double b, double u, double v) {
  // u: around the axis, v: around the tube.
  const double r = a + b * std::cos(v);
  return {r * std::cos(u), r * std::sin(u), b * std::sin(v)};
}

// Seed-dependent rotation for the initial points: Rodrigues about a random unit axis by a
// random angle, from std::mt19937_64 (deterministic for a seed, with any standard library:
// raw 64-bit outputs are turned into doubles by hand, not by std distributions).
std::array<double, 9> seeded_rotation(std::uint64_t seed, std::size_t shape_id) {
  std::mt19937_64 rng(seed + 0x9E3779B97F4A7C15ull * (shape_id + 1));
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const double z = 2.0 * uniform() - 1.0;
  const double azimuth = 2.0 * kPi * uniform();
  const double ring = std::sqrt(std::max(0.0, 1.0 - z * z));
  const Vec3 axis{ring * std::cos(azimuth), ring * std::sin(azimuth), z};
  return Similarity::rotation_about(axis, 2.0 * kPi * uniform()).rotation;
}

Vec3 rotate(const std::array<double, 9>& r, const Vec3& v) {
  return {r[0] * v.x + r[1] * v.y + r[2] * v.z, r[3] * v.x + r[4] * v.y + r[5] * v.z,
          r[6] * v.x + r[7] * v.y + r[8] * v.z};
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// ---------------------------------------------------------------------------------------

class ImplicitOracle final : public SurfaceOracle {
 public:
  explicit ImplicitOracle(std::vector<ImplicitShape> shapes) : shapes_(std::move(shapes)) {
    for (ImplicitShape& s : shapes_) {
      // A sphere is the ellipsoid with three equal semi-axes; only `a` is its radius.
      if (s.kind == ShapeKind::Sphere) s.b = s.c = s.a;
      box_.extend(shape_box(s));
    }
  }

  Box3 bounding_box() const override { return box_; }

  void all_hits(const Segment3& segment, std::vector<SurfaceHit>& hits) const override {
    hits.clear();
    std::vector<LocalHit> local;
    for (std::size_t i = 0; i < shapes_.size(); ++i) {
      const ImplicitShape& s = shapes_[i];
      const Vec3 p0 = s.placement.apply_inverse(segment.source);
      const Vec3 p1 = s.placement.apply_inverse(segment.target);
      local.clear();
      if (s.kind == ShapeKind::Torus)
        torus_hits(s, p0, p1, local);
      else
        ellipsoid_hits(s, p0, p1, local);
      for (const LocalHit& h : local) {
        SurfaceHit hit;
        hit.t = h.t;
        hit.point = s.placement.apply(h.point);
        hit.normal = rotate_to_world(s, h.normal);
        hit.primitive = static_cast<std::int64_t>(i);
        hits.push_back(hit);
      }
    }
    std::sort(hits.begin(), hits.end(), [](const SurfaceHit& x, const SurfaceHit& y) {
      return x.t != y.t ? x.t < y.t : x.primitive < y.primitive;
    });
  }

  ClosestPoint closest_point(const Vec3& p) const override {
    ClosestPoint best;
    best.distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < shapes_.size(); ++i) {
      const ImplicitShape& s = shapes_[i];
      const Vec3 q = s.placement.apply_inverse(p);
      Vec3 c;
      Vec3 n;
      switch (s.kind) {
        case ShapeKind::Sphere: {
          const double r = norm(q);
          const Vec3 dir = r > 0.0 ? q / r : Vec3{1.0, 0.0, 0.0};
          c = s.a * dir;
          n = dir;
          break;
        }
        case ShapeKind::Ellipsoid:
          c = closest_on_ellipsoid(s.a, s.b, s.c, q);
          n = ellipsoid_normal(s.a, s.b, s.c, c);
          break;
        case ShapeKind::Torus:
          c = closest_on_torus(s.a, s.b, q);
          n = torus_normal(s.a, c);
          break;
      }
      const Vec3 world = s.placement.apply(c);
      const double d = distance(p, world);
      if (d < best.distance) {
        best.point = world;
        best.distance = d;
        best.normal = rotate_to_world(s, n);
        best.primitive = static_cast<std::int64_t>(i);
      }
    }
    return best;
  }

  std::vector<Vec3> initial_points(std::size_t per_component,
                                   std::uint64_t seed) const override {
    std::vector<Vec3> points;
    if (per_component == 0) return points;
    const double n = static_cast<double>(per_component);
    // Golden angle: consecutive points turn by 2π/φ², the most irrational rotation, so no
    // two points line up (the Fibonacci lattice).
    const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
    for (std::size_t id = 0; id < shapes_.size(); ++id) {
      const ImplicitShape& s = shapes_[id];
      const std::array<double, 9> spin = seeded_rotation(seed, id);
      for (std::size_t i = 0; i < per_component; ++i) {
        Vec3 local;
        if (s.kind == ShapeKind::Torus) {
          // A lattice on the (u, v) parameter torus: u = 2π i/n, v = i × golden angle, both
          // offset by the seed's rotation angles so the lattice moves with the seed.
          const double u = 2.0 * kPi * (i + 0.5) / n + std::atan2(spin[3], spin[0]);
          const double v = golden_angle * i + std::atan2(spin[7], spin[8]);
          local = torus_point(s.a, s.b, u, v);
        } else {
          // Fibonacci sphere, rotated by the seed, then stretched onto the ellipsoid.
          const double z = 1.0 - (2.0 * i + 1.0) / n;
          const double ring = std::sqrt(std::max(0.0, 1.0 - z * z));
          const double phi = golden_angle * i;
          const Vec3 u = rotate(spin, Vec3{ring * std::cos(phi), ring * std::sin(phi), z});
          local = Vec3{s.a * u.x, s.b * u.y, s.c * u.z};
          if (s.kind == ShapeKind::Sphere) local = (s.a / norm(local)) * local;
        }
        points.push_back(s.placement.apply(local));
      }
    }
    return points;
  }

  std::vector<Vec3> surface_samples(double spacing) const override {
    if (!(spacing > 0.0) || !std::isfinite(spacing))
      throw InvalidInputError("surface_samples: spacing must be positive and finite");
    // 1e9 points are 24 GB: a spacing that small is a caller's mistake.
    constexpr double kMaxSamples = 1e9;
    double estimate = 0.0;
    for (const ImplicitShape& s : shapes_) {
      const double h = spacing / s.placement.scale;
      const double extent = s.kind == ShapeKind::Torus ? s.a + s.b : std::max({s.a, s.b, s.c});
      estimate += 4.0 * kPi * kPi * extent * extent / (h * h) + 4.0 * kPi * extent / h + 2.0;
    }
    if (estimate > kMaxSamples)
      throw InvalidInputError("surface_samples: spacing too small (over 1e9 samples)");

    /* Coverage argument (every point within `spacing` of a sample, in world units; h is
       spacing in local units). Rings are curves of constant first parameter, spaced so that
       moving along the second coordinate curve from any point to the nearest ring costs at
       most h/2 of arc length; on each ring the samples are spaced so that moving along the
       ring to the nearest one costs at most h/2. The arc length bounds the distance, so
       every point is within h of a sample.
       - ellipsoid (x, y, z) = (a sinθ cosφ, b sinθ sinφ, c cosθ): |∂/∂θ| ≤ max(a, b, c),
         so n_θ = ⌈π max(a,b,c) / h⌉ rings; on ring θ_i, |∂/∂φ| ≤ max(a, b) sin θ_i, so
         ⌈2π max(a, b) sin θ_i / h⌉ samples.
       - torus ((a + b cos v) cos u, (a + b cos v) sin u, b sin v): |∂/∂v| = b, so
         ⌈2π b / h⌉ rings; on ring v_j, |∂/∂u| = a + b cos v_j, so ⌈2π (a + b cos v_j)/h⌉
         samples. */
    std::vector<Vec3> samples;
    samples.reserve(static_cast<std::size_t>(estimate));
    for (const ImplicitShape& s : shapes_) {
      const double h = spacing / s.placement.scale;
      if (s.kind == ShapeKind::Torus) {
        const int rings = std::max(3, static_cast<int>(std::ceil(2.0 * kPi * s.b / h)));
        for (int j = 0; j < rings; ++j) {
          const double v = 2.0 * kPi * j / rings;
          const double radius = s.a + s.b * std::cos(v);
          const int count = std::max(3, static_cast<int>(std::ceil(2.0 * kPi * radius / h)));
          for (int i = 0; i < count; ++i)
            samples.push_back(s.placement.apply(torus_point(s.a, s.b, 2.0 * kPi * i / count, v)));
        }
      } else {
        const double meridian_speed = std::max({s.a, s.b, s.c});
        const double ring_speed = std::max(s.a, s.b);
        const int rings = std::max(2, static_cast<int>(std::ceil(kPi * meridian_speed / h)));
        for (int j = 0; j <= rings; ++j) {
          const double theta = kPi * j / rings;
          const double sin_theta = std::sin(theta);
          const int count =
              (j == 0 || j == rings)
                  ? 1
                  : std::max(3, static_cast<int>(std::ceil(2.0 * kPi * ring_speed * sin_theta / h)));
          for (int i = 0; i < count; ++i) {
            const Vec3 u = unit_sphere_point(theta, 2.0 * kPi * i / count);
            Vec3 local{s.a * u.x, s.b * u.y, s.c * u.z};
            if (j == rings) local = Vec3{0.0, 0.0, -s.c};  // exact pole
            samples.push_back(s.placement.apply(local));
          }
        }
      }
    }
    return samples;
  }

  double area() const override {
    double total = 0.0;
    for (const ImplicitShape& s : shapes_) {
      const double s2 = s.placement.scale * s.placement.scale;
      switch (s.kind) {
        case ShapeKind::Sphere:
          total += 4.0 * kPi * s.a * s.a * s2;
          break;
        case ShapeKind::Ellipsoid:
          total += ellipsoid_area(s.a, s.b, s.c) * s2;
          break;
        case ShapeKind::Torus:
          total += 4.0 * kPi * kPi * s.a * s.b * s2;
          break;
      }
    }
    return total;
  }

  std::optional<SurfaceTopology> topology() const override {
    SurfaceTopology topo;
    for (const ImplicitShape& s : shapes_) {
      topo.component_genus.push_back(s.genus());
      topo.component_orientation.push_back(1);  // normals point out of each solid
    }
    return topo;
  }

  std::string description() const override {
    std::string text = "implicit: ";
    for (std::size_t i = 0; i < shapes_.size(); ++i) {
      const ImplicitShape& s = shapes_[i];
      const double k = s.placement.scale;
      if (i > 0) text += " + ";
      switch (s.kind) {
        case ShapeKind::Sphere:
          text += "sphere(r=" + number(k * s.a) + ")";
          break;
        case ShapeKind::Ellipsoid:
          text += "ellipsoid(a=" + number(k * s.a) + ", b=" + number(k * s.b) +
                  ", c=" + number(k * s.c) + ")";
          break;
        case ShapeKind::Torus:
          text += "torus(R=" + number(k * s.a) + ", r=" + number(k * s.b) + ")";
          break;
      }
    }
    return text;
  }

 private:
  static Vec3 rotate_to_world(const ImplicitShape& s, const Vec3& n) {
    return normalized(rotate(s.placement.rotation, n));
  }

  // Exact axis-aligned box of a placed shape.
  static Box3 shape_box(const ImplicitShape& s) {
    const auto& r = s.placement.rotation;
    const double k = s.placement.scale;
    Vec3 half;
    for (int i = 0; i < 3; ++i) {
      const double r0 = r[3 * i + 0];
      const double r1 = r[3 * i + 1];
      const double r2 = r[3 * i + 2];
      if (s.kind == ShapeKind::Torus) {
        // The centre circle (radius a, in the plane ⊥ local z) reaches a √(1 − n_i²) along
        // world axis i, with n = R e_z; the tube adds b in every direction.
        half[i] = k * (s.a * std::sqrt(std::max(0.0, 1.0 - r2 * r2)) + s.b);
      } else {
        // Support function of the ellipsoid along world axis i: |diag(a,b,c) Rᵀ e_i|.
        half[i] = k * std::sqrt(r0 * r0 * s.a * s.a + r1 * r1 * s.b * s.b + r2 * r2 * s.c * s.c);
      }
    }
    const Vec3 c = s.placement.translation;
    Box3 box;
    box.extend(c - half);
    box.extend(c + half);
    return box;
  }

  std::vector<ImplicitShape> shapes_;
  Box3 box_;
};

void validate(const ImplicitShape& s, std::size_t id) {
  const std::string who = "make_implicit_oracle: shape " + std::to_string(id) + ": ";
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  switch (s.kind) {
    case ShapeKind::Sphere:
      if (!positive(s.a)) throw InvalidInputError(who + "sphere radius must be > 0");
      break;
    case ShapeKind::Ellipsoid:
      if (!positive(s.a) || !positive(s.b) || !positive(s.c))
        throw InvalidInputError(who + "ellipsoid semi-axes must be > 0");
      break;
    case ShapeKind::Torus:
      if (!positive(s.a) || !positive(s.b))
        throw InvalidInputError(who + "torus radii must be > 0");
      if (!(s.b < s.a))
        throw InvalidInputError(who + "torus minor radius must be < major radius");
      break;
    default:
      throw InvalidInputError(who + "unknown shape kind");
  }
  if (!positive(s.placement.scale)) throw InvalidInputError(who + "placement scale must be > 0");
  if (!is_finite(s.placement.translation))
    throw InvalidInputError(who + "placement translation must be finite");
  const auto& r = s.placement.rotation;
  for (double v : r)
    if (!std::isfinite(v)) throw InvalidInputError(who + "rotation must be finite");
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      // (RᵀR)_ij = column i · column j.
      const double d = r[i] * r[j] + r[3 + i] * r[3 + j] + r[6 + i] * r[6 + j];
      if (std::abs(d - (i == j ? 1.0 : 0.0)) > kOrthonormalTolerance)
        throw InvalidInputError(who + "rotation is not orthonormal");
    }
  }
  const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                     r[2] * (r[3] * r[7] - r[4] * r[6]);
  if (std::abs(det - 1.0) > kOrthonormalTolerance)
    throw InvalidInputError(who + "rotation is a reflection (det −1)");
}

}  // namespace

std::unique_ptr<SurfaceOracle> make_implicit_oracle(std::vector<ImplicitShape> shapes) {
  if (shapes.empty()) throw InvalidInputError("make_implicit_oracle: no shape");
  for (std::size_t i = 0; i < shapes.size(); ++i) validate(shapes[i], i);
  return std::make_unique<ImplicitOracle>(std::move(shapes));
}

}  // namespace rdmesh
