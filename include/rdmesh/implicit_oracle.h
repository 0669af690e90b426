#pragma once
/// \file implicit_oracle.h
/// Analytic surfaces with known topology (sphere, ellipsoid, torus), placed by similarity
/// transforms, for tests and demos (target rdmesh::oracle_implicit).

#include <array>
#include <memory>
#include <vector>

#include "rdmesh/oracle.h"

namespace rdmesh {

/// x_world = scale · R · x_local + translation, R a rotation (row-major, orthonormal, det 1).
struct Similarity {
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3 translation;
  double scale = 1.0;

  Vec3 apply(const Vec3& local) const;
  Vec3 apply_inverse(const Vec3& world) const;
  /// Rotation of `angle_rad` about unit `axis`.
  static Similarity rotation_about(const Vec3& axis, double angle_rad);
};

enum class ShapeKind { Sphere, Ellipsoid, Torus };

/// One closed analytic surface in its local frame, then placed.
/// - Sphere: radius `a`.                     genus 0
/// - Ellipsoid: semi-axes `a`, `b`, `c` along local x, y, z.   genus 0
/// - Torus: major radius `a` (centre to tube centre), minor radius `b` < `a`, axis local z.
///   genus 1
struct ImplicitShape {
  ShapeKind kind = ShapeKind::Sphere;
  double a = 1.0;
  double b = 1.0;
  double c = 1.0;
  Similarity placement;

  static ImplicitShape sphere(double radius, const Vec3& center = {});
  static ImplicitShape ellipsoid(double a, double b, double c, const Similarity& placement = {});
  static ImplicitShape torus(double major, double minor, const Similarity& placement = {});

  int genus() const { return kind == ShapeKind::Torus ? 1 : 0; }
};

/// Oracle over the union of the shapes' surfaces. Segment–surface crossings are roots of
/// the shapes' defining functions: closed form for spheres and ellipsoids, bracketed by
/// sampling then bisection for tori. Normals point out of each shape.
/// \pre the shapes' surfaces are pairwise disjoint (one may be nested inside another);
///      radii > 0; for a torus b < a.
/// \throws InvalidInputError when a precondition on the parameters fails (disjointness is
///      the caller's promise).
std::unique_ptr<SurfaceOracle> make_implicit_oracle(std::vector<ImplicitShape> shapes);

}  // namespace rdmesh
