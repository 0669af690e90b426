#pragma once
// The criteria a restricted facet must meet, one rule each (size, angle, distance), and
// what a facet's dual meets: the facet's frame (its geometry in a canonical vertex order)
// and the dual's crossing with S. A rule sees one facet and its surface Delaunay ball and
// says by how much it fails (value / bound); the worst failure is the facet's priority.
//
// Owns: the bounds (squared, as the tests compare them). May not touch: the triangulation
// or the queue; a rule decides, it never inserts.

#include <array>
#include <cmath>
#include <cstdint>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh_surface.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

// The geometry of one facet, its vertices taken in increasing id order so that the same
// facet seen from either of its cells gives bit-identical numbers.
struct FacetFrame {
  std::array<Vertex_handle, 3> v;
  std::array<Vec3, 3> p;
  std::array<std::uint32_t, 3> ids;
  Vec3 circumcenter;   // of the triangle, in its plane
  Vec3 axis;           // unit normal of (p0, p1, p2): the dual lies on circumcenter + s·axis
  double sq_circumradius = 0.0;
  double sq_shortest_edge = 0.0;
  bool well_conditioned = true;  // false for a nearly collinear triangle
};

// What the dual of a facet meets.
struct DualResult {
  bool restricted = false;
  Vec3 center;         // surface Delaunay ball centre (the meeting point of largest ball)
  double sq_radius = -1.0;
  Vec3 normal;         // surface normal at `center`
  std::size_t hits = 0;
  bool queried = false;  // the dual met the box and the oracle was asked
  bool skipped = false;  // the dual met the box, and the voxel grid showed it misses S
  bool even = false;     // it met S an even number of times (not restricted by parity)
};

// Why a point is inserted (counted per reason in RefinementStats).
enum class Reason {
  Size, Angle, Distance, Manifold, Coverage, Topology, Lone, Feature, Mirror, Crease, Curve,
  Hausdorff
};

struct Badness {
  bool bad = false;
  double priority = 0.0;  // the largest ratio (value / bound) among the failed criteria
  Reason reason = Reason::Size;
  // Records a failure by `ratio`; the largest one names the reason (the first of equals).
  void fail(double ratio, Reason why) {
    if (!bad || ratio > priority) {
      priority = ratio;
      reason = why;
    }
    bad = true;
  }
};

// Size: the ball's radius r against ε, or against ε(c) at the ball's centre c with a size
// field (sq_size() is then the field's largest value, squared).
class SizeRule {
 public:
  SizeRule(double size, const SizeField* field) : sq_size_(size * size), field_(field) {}
  double sq_size() const { return sq_size_; }
  void check(const DualResult& d, const FacetFrame&, Badness& b) const {
    double sq_size = sq_size_;
    if (field_) {
      const double e = field_->at(d.center);
      sq_size = e * e;
    }
    if (d.sq_radius > sq_size) b.fail(std::sqrt(d.sq_radius / sq_size), Reason::Size);
  }

 private:
  double sq_size_;
  const SizeField* field_;
};

// Facets the angle bound does not apply to: at a corner where the input's own angle is
// below it (a patch of a piecewise-smooth surface, patch.h).
class AngleExemption {
 public:
  virtual ~AngleExemption() = default;
  virtual bool exempt(const FacetFrame& f) const = 0;
};

// Angle: the facet's smallest angle against α (off when α = 0).
class AngleRule {
 public:
  explicit AngleRule(double angle_deg) {
    const double alpha = angle_deg * 3.14159265358979323846 / 180.0;
    sq_sin_angle_ = std::sin(alpha) * std::sin(alpha);
  }
  void set_exemption(const AngleExemption* e) { exemption_ = e; }
  void check(const DualResult&, const FacetFrame& f, Badness& b) const {
    if (!(sq_sin_angle_ > 0.0)) return;
    // Law of sines: shortest edge = 2R·sin(smallest angle).
    const double sq_sin = f.sq_shortest_edge / (4.0 * f.sq_circumradius);
    if (!(sq_sin >= sq_sin_angle_)) {
      if (exemption_ && exemption_->exempt(f)) return;
      b.fail(sq_sin > 0.0 ? std::sqrt(sq_sin_angle_ / sq_sin) : kInfinity, Reason::Angle);
    }
  }

 private:
  double sq_sin_angle_ = 0.0;
  const AngleExemption* exemption_ = nullptr;
};

// Distance: how far the facet's circumcentre lies from its ball centre, against δ (off
// without a facet distance). The Hausdorff target's first pass is the same rule against
// kHausdorffFirstPass × H, with its own reason:
//
//   On a sphere of radius ρ a facet of circumradius R lies at ρ − √(ρ² − R²) = |c − o| below
//   the sphere at its circumcentre o, which is the facet's point farthest from it, and the
//   cap over the facet rises |c − o| above it at the ball centre c: both sides of the facet's
//   deviation are |c − o| (its sagitta). On a smooth surface that holds to first order (the
//   principal curvatures in place of 1/ρ).
//
// What it misses (a facet across a crease, a patch's border, a dual through two sheets) the
// certification loop after convergence finds by measuring (hausdorff_repair.h).
class DistanceRule {
 public:
  DistanceRule(const std::optional<double>& distance, Reason why)
      : sq_distance_(distance ? *distance * *distance : 0.0), why_(why) {}
  double sq_bound() const { return sq_distance_; }  // 0: off
  void check(const DualResult& d, const FacetFrame& f, Badness& b) const {
    if (!(sq_distance_ > 0.0)) return;
    const double sq_d = squared_distance(d.center, f.circumcenter);
    if (sq_d > sq_distance_) b.fail(std::sqrt(sq_d / sq_distance_), why_);
  }

 private:
  double sq_distance_;
  Reason why_;
};

// The loop measures against (1 − 0.05) H (hausdorff_repair.h); the first pass aims at that
// too, so that on smooth parts the loop has little left to do.
inline constexpr double kHausdorffFirstPass = 0.95;

// The rules in the order their failures are compared.
class FacetRules {
 public:
  explicit FacetRules(const Criteria& c)
      : size_(c.facet_size, c.facet_size_field.get()), angle_(c.facet_angle_deg),
        distance_(c.facet_distance, Reason::Distance),
        hausdorff_(c.facet_hausdorff ? std::optional<double>(kHausdorffFirstPass * *c.facet_hausdorff)
                                     : std::nullopt,
                   Reason::Hausdorff) {}
  const SizeRule& size() const { return size_; }
  const DistanceRule& distance() const { return distance_; }
  const DistanceRule& hausdorff() const { return hausdorff_; }
  void set_angle_exemption(const AngleExemption* e) { angle_.set_exemption(e); }

  Badness badness(const DualResult& d, const FacetFrame& f) const {
    Badness b;
    if (!d.restricted) return b;
    size_.check(d, f, b);
    angle_.check(d, f, b);
    distance_.check(d, f, b);
    hausdorff_.check(d, f, b);
    return b;
  }

 private:
  SizeRule size_;
  AngleRule angle_;
  DistanceRule distance_;
  DistanceRule hausdorff_;
};

}  // namespace rdmesh::refine
