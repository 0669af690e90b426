// Circumcentres of tetrahedra (circumcenter.h).

#include "circumcenter.h"

#include <CGAL/Mpzf.h>

#include <cmath>
#include <bit>
#include <cstdint>
#include <limits>

namespace rdmesh {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// num / den rounded toward zero (as a rational's to_double rounds it), num and den exact:
// the largest double t ≥ 0 with t·|den| ≤ |num| (products exact), signed. The estimate
// num.to_double() / den.to_double() is within a few units of the last place unless either
// conversion leaves the double range: nearly flat cells with coordinates of 1e-109 and
// 1e-126 (ball centres a rounding off a face at z = 0, on a box scaled by 1e4) gave a
// numerator that converts to 0, and stepping up from 0 through the subnormals never ended.
// A few steps from the estimate settle it; otherwise bisection over the doubles' order (their
// bit patterns, 64 products at most).
double quotient_toward_zero(const CGAL::Mpzf& num, const CGAL::Mpzf& den) {
  if (CGAL::is_zero(num)) return 0.0;
  const bool negative = (num.sign() == CGAL::NEGATIVE) != (den.sign() == CGAL::NEGATIVE);
  const CGAL::Mpzf n = num.sign() == CGAL::NEGATIVE ? -num : num;
  const CGAL::Mpzf d = den.sign() == CGAL::NEGATIVE ? -den : den;
  const auto fits = [&](double t) { return CGAL::Mpzf(t) * d <= n; };
  const auto signed_result = [&](double t) { return negative ? -t : t; };
  double t = std::abs(num.to_double() / den.to_double());
  if (std::isfinite(t) && t > 0.0) {
    for (int step = 0; step < 4 && !fits(t); ++step) t = std::nextafter(t, 0.0);
    if (fits(t)) {
      int step = 0;
      for (double up = std::nextafter(t, kInfinity); step < 4 && std::isfinite(up) && fits(up);
           up = std::nextafter(t, kInfinity), ++step)
        t = up;
      if (step < 4) return signed_result(t);
    }
  }
  constexpr double kMax = std::numeric_limits<double>::max();
  if (fits(kMax)) return signed_result(kInfinity);  // beyond the double range
  // Bisection on the order of non-negative doubles, which is their bit patterns' order:
  // fits(lo) holds, fits(hi) does not.
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  std::uint64_t lo = bits(0.0), hi = bits(kMax);
  while (hi - lo > 1) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    if (fits(std::bit_cast<double>(mid)))
      lo = mid;
    else
      hi = mid;
  }
  return signed_result(std::bit_cast<double>(lo));
}

}  // namespace

// Exactly, rounded to double: used when the double formula is ill-conditioned (nearly flat
// cells). The numerators and the determinant are exact in CGAL's Mpzf (multi-precision
// floats: exact +, −, ×); each quotient is then rounded toward zero exactly. A rational type
// gives the same doubles, but its normalisations (gcds) took over half the refinement time
// on sphere966, whose flat faces carry many coplanar samples.
Vec3 exact_circumcenter(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  using Q = CGAL::Mpzf;
  const Q ax = Q(p1.x) - Q(p0.x), ay = Q(p1.y) - Q(p0.y), az = Q(p1.z) - Q(p0.z);
  const Q bx = Q(p2.x) - Q(p0.x), by = Q(p2.y) - Q(p0.y), bz = Q(p2.z) - Q(p0.z);
  const Q cx = Q(p3.x) - Q(p0.x), cy = Q(p3.y) - Q(p0.y), cz = Q(p3.z) - Q(p0.z);
  const Q a2 = ax * ax + ay * ay + az * az;
  const Q b2 = bx * bx + by * by + bz * bz;
  const Q c2 = cx * cx + cy * cy + cz * cz;
  // (b × c), (c × a), (a × b)
  const Q bcx = by * cz - bz * cy, bcy = bz * cx - bx * cz, bcz = bx * cy - by * cx;
  const Q cax = cy * az - cz * ay, cay = cz * ax - cx * az, caz = cx * ay - cy * ax;
  const Q abx = ay * bz - az * by, aby = az * bx - ax * bz, abz = ax * by - ay * bx;
  const Q det = Q(2) * (ax * bcx + ay * bcy + az * bcz);
  if (CGAL::is_zero(det)) return {kInfinity, kInfinity, kInfinity};
  const double x = quotient_toward_zero(a2 * bcx + b2 * cax + c2 * abx, det);
  const double y = quotient_toward_zero(a2 * bcy + b2 * cay + c2 * aby, det);
  const double z = quotient_toward_zero(a2 * bcz + b2 * caz + c2 * abz, det);
  return {p0.x + x, p0.y + y, p0.z + z};
}


Circumcenter tetrahedron_circumcenter(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                      const Vec3& p3) {
  const Vec3 a = p1 - p0, b = p2 - p0, d = p3 - p0;
  const Vec3 bd = cross(b, d), da = cross(d, a), ab = cross(a, b);
  const double det = 2.0 * dot(a, bd);
  const double scale = norm(a) * norm(b) * norm(d);
  Circumcenter out;
  // |det| ≥ 1e-6·|a||b||d| bounds the relative error of the double formula by ~1e-10;
  // flatter cells (whose circumcentres run far away) are computed exactly.
  if (std::abs(det) >= 1e-6 * scale) {
    out.center = p0 + (squared_norm(a) * bd + squared_norm(b) * da + squared_norm(d) * ab) / det;
    const double r0 = squared_distance(out.center, p0);
    double residual = 0.0;
    for (const Vec3* q : {&p1, &p2, &p3}) {
      const double rk = squared_distance(out.center, *q);
      residual = std::max(residual, std::abs(r0 - rk) + 1e-15 * (r0 + rk));
    }
    out.error = 1.01 * (norm(bd) + norm(da) + norm(ab)) / std::abs(det) * residual;
  } else {
    out.center = exact_circumcenter(p0, p1, p2, p3);
    out.error = 4e-16 * (std::abs(out.center.x) + std::abs(out.center.y) + std::abs(out.center.z));
  }
  if (!std::isfinite(out.error)) out.error = kInfinity;
  return out;
}

}  // namespace rdmesh
