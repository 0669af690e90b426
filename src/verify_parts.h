#pragma once
// The pieces of the independent certificate (verify.h) that its two modes share: the smooth
// certificate (verify_mesh) and the piecewise one (verify_piecewise_mesh, verify_features.cpp).
// Internal to rdmesh::verify. No CGAL type here: verify.cpp is the target's one CGAL
// translation unit and holds the triangulations behind check_restricted.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "rdmesh/verify.h"

namespace rdmesh::verify_parts {

inline constexpr const char* kNeedsIndices = "the mesh has indices out of range or non-finite vertices";

CheckVerdict make(const std::string& name);
CheckVerdict skipped(const std::string& name, const std::string& why);
std::string point_text(const Vec3& p);
Vec3 centroid(const TriangleMesh& m, std::size_t f);

using Triple = std::array<std::uint32_t, 3>;
inline Triple sorted(Triple t) {
  if (t[0] > t[1]) std::swap(t[0], t[1]);
  if (t[1] > t[2]) std::swap(t[1], t[2]);
  if (t[0] > t[1]) std::swap(t[0], t[1]);
  return t;
}

struct TripleHash {
  std::size_t operator()(const Triple& t) const {
    std::uint64_t h = t[0];
    h = h * 0x9E3779B97F4A7C15ull ^ t[1];
    h = h * 0x9E3779B97F4A7C15ull ^ t[2];
    return static_cast<std::size_t>(h ^ (h >> 31));
  }
};

// Records the worst offender of a check (the first among equals) and counts the rest.
struct Tally {
  CheckVerdict& v;
  double worst = -std::numeric_limits<double>::infinity();
  void fail(const std::string& what, std::optional<Vec3> where, std::int64_t facet = -1,
            std::int64_t vertex = -1, double severity = 0.0) {
    if (v.failures++ == 0 || severity > worst) {
      worst = severity;
      v.passed = false;
      v.detail = what;
      v.where = where;
      v.facet = facet;
      v.vertex = vertex;
    }
  }
};

// What a mesh of an open or non-manifold input may have that a closed manifold may not: the
// input's border and non-manifold curves are its own. Unset functions allow nothing.
struct EdgeAllowance {
  std::function<bool(std::uint32_t, std::uint32_t)> border;        // edge ab in one facet
  std::function<bool(std::uint32_t, std::uint32_t)> non_manifold;  // ab in three or more
  std::function<bool(std::uint32_t)> fan;  // v's facets one fan, not a cycle (on a border)
  std::function<bool(std::uint32_t)> any_link;  // v's facets anyhow (on a non-manifold curve)
};

// closed_oriented_manifold (verify.h), or with `allowed` a manifold but for what it allows.
// False when an index is out of range or a coordinate not finite (nothing else can be
// checked then).
bool check_combinatorics(const TriangleMesh& m, const SurfaceOracle& surface, CheckVerdict& v,
                         const EdgeAllowance* allowed = nullptr);

// The checks both modes make alike, each adding its verdict to `report` (verify.h says what
// each checks). `any_facet`: the mesh's indices are valid and it has a facet.
void check_self_intersection(const TriangleMesh& mesh, bool any_facet, const VerifyOptions& options,
                             VerifyReport& report);
void check_on_surface(const TriangleMesh& mesh, const SurfaceOracle& reference, bool indices_ok,
                      const VerifyOptions& options, VerifyReport& report);
void check_topology(const TriangleMesh& mesh, const SurfaceOracle& reference, bool indices_ok,
                    bool manifold, const VerifyOptions& options, VerifyReport& report);
void check_hausdorff(const TriangleMesh& mesh, const SurfaceOracle& reference, bool any_facet,
                     const VerifyOptions& options, VerifyReport& report);

// The smallest angles: `name` fails on a facet below the bound unless `exempt` says it may be
// (then counted in `exempted`); report.min_angle_deg is the smallest over every facet, the
// detail of a pass (and the return value) the smallest over the others.
double check_angles(const TriangleMesh& mesh, bool any_facet, const VerifyOptions& options,
                    const std::string& name, const std::function<bool(std::size_t)>& exempt,
                    std::size_t& exempted, VerifyReport& report);

// The verdicts of restricted_delaunay, ball_radius and complete, added to by one or more
// calls of check_restricted (one per patch). Not copyable: the tallies refer to the verdicts.
struct RestrictedTallies {
  CheckVerdict restricted = make("restricted_delaunay");
  CheckVerdict radius = make("ball_radius");
  CheckVerdict complete = make("complete");
  Tally rd{restricted}, ball{radius}, full{complete};
  double max_ball_radius = 0.0;
  std::int64_t worst_facet = 0;        // of max_ball_radius
  double max_size_ratio = 0.0;         // largest radius / ε(centre)
  std::size_t restricted_facets = 0;   // of the triangulations
  std::size_t missing_facets = 0;
  std::string complete_skipped;        // why `complete` could not be checked, if it could not
  RestrictedTallies() = default;
  RestrictedTallies(const RestrictedTallies&) = delete;
  RestrictedTallies& operator=(const RestrictedTallies&) = delete;
};

// What one call of check_restricted triangulates and checks.
struct RestrictedScope {
  const std::vector<std::uint32_t>* vertices = nullptr;  // the vertices triangulated; all when null
  const std::vector<std::uint32_t>* facets = nullptr;    // the facets checked; all when null
  // A coplanar set of vertices gets far_points_off_plane (feature_curves.h) as the mesher
  // gives a flat patch, around the box of `surface`.
  bool far_points_if_flat = false;
  std::string label;  // after "facet N" in messages (" of patch 3")
};

// The restricted Delaunay triangulation of the scope's vertices against `surface`, rebuilt
// from them: each facet of the scope must have a surface Delaunay ball (restricted_delaunay)
// of radius ≤ options.size (ball_radius), and every facet of the triangulation whose dual
// meets `surface` with an empty ball by a clear margin must be one of the scope's
// (complete).
void check_restricted(const TriangleMesh& mesh, const SurfaceOracle& surface,
                      const RestrictedScope& scope, const VerifyOptions& options,
                      RestrictedTallies& out);

// Sets the details of the restricted checks that passed and adds the three verdicts.
void add_restricted(RestrictedTallies& tallies, double size, bool field,
                    const std::string& complete_what,
                    VerifyReport& report);

}  // namespace rdmesh::verify_parts
