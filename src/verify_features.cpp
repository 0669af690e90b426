// The piecewise certificate (verify.h, verify_piecewise_mesh). It places every output vertex
// on the input's patches and curves by geometry alone — a vertex is on a patch when one of
// the patch's triangles is within the surface tolerance of it (an exact AABB oracle per
// patch), on a curve when a segment of the curve's polyline is — and never reads what the
// mesher said of them. From those places: the curves must be chains of output edges, each
// facet must lie on one patch, each patch's facets must have its topology and be the
// restricted Delaunay triangulation of its vertices against its own triangles, as the mesher
// builds them (verify.cpp's checks, one patch at a time).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "feature_curves.h"
#include "rdmesh/errors.h"
#include "rdmesh/feature_measures.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/verify.h"
#include "verify_parts.h"

namespace rdmesh {
namespace {

using namespace verify_parts;
constexpr std::uint32_t kNone = 0xFFFFFFFFu;

std::string id_list(const std::vector<std::uint32_t>& ids) {
  std::string s = "{";
  for (std::size_t k = 0; k < ids.size(); ++k) s += (k ? ", " : "") + std::to_string(ids[k]);
  return s + "}";
}

// The input's curves as polylines with their arclengths, and which segments of them come
// within a distance of a point: each segment is registered in the cells of a hashed grid
// that its pieces (no longer than a cell), grown by that distance, overlap; a query looks
// in the point's cell only.
class CurveIndex {
 public:
  CurveIndex(const FeatureSet& features, double cell, double tolerance)
      : cell_(cell), tolerance_(tolerance) {
    const Box3 box = bounding_box(features.mesh);
    origin_ = box.min - (2 * tolerance) * Vec3{1, 1, 1};
    for (std::uint32_t c = 0; c < features.curves.size(); ++c) {
      Polyline points;
      std::vector<double> s;
      for (const std::uint32_t v : features.curves[c].vertices) {
        const Vec3& p = features.mesh.vertices[v];
        s.push_back(points.empty() ? 0.0 : s.back() + distance(points.back(), p));
        points.push_back(p);
      }
      for (std::uint32_t k = 0; k + 1 < points.size(); ++k) add_segment(c, k, points[k], points[k + 1]);
      points_.push_back(std::move(points));
      arclength_.push_back(std::move(s));
    }
  }

  double length(std::uint32_t c) const { return arclength_[c].empty() ? 0.0 : arclength_[c].back(); }
  const Polyline& points(std::uint32_t c) const { return points_[c]; }

  // Each curve within the tolerance of p, with the arclength of its nearest point there (a
  // point at a polyline's vertex once, a closed curve's start at 0 and at its length).
  void places(const Vec3& p, std::vector<std::pair<std::uint32_t, double>>& out) const {
    out.clear();
    const auto it = cells_.find(key(p));
    if (it == cells_.end()) return;
    for (const auto& [c, k] : it->second) {
      const Vec3& a = points_[c][k];
      const Vec3& b = points_[c][k + 1];
      const Vec3 q = closest_point_on_segment(p, a, b);
      if (distance(p, q) > tolerance_) continue;
      const double s = arclength_[c][k] + distance(a, q);
      const bool seen = std::any_of(out.begin(), out.end(), [&](const auto& x) {
        return x.first == c && std::abs(x.second - s) <= 2 * tolerance_;
      });
      if (!seen) out.emplace_back(c, s);
    }
  }

 private:
  std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::uint64_t>(x & 0x1FFFFF) << 42 | static_cast<std::uint64_t>(y & 0x1FFFFF) << 21 |
           static_cast<std::uint64_t>(z & 0x1FFFFF);
  }
  std::array<std::int64_t, 3> cell_of(const Vec3& p) const {
    return {static_cast<std::int64_t>(std::floor((p.x - origin_.x) / cell_)),
            static_cast<std::int64_t>(std::floor((p.y - origin_.y) / cell_)),
            static_cast<std::int64_t>(std::floor((p.z - origin_.z) / cell_))};
  }
  std::uint64_t key(const Vec3& p) const {
    const auto c = cell_of(p);
    return key(c[0], c[1], c[2]);
  }
  void add_segment(std::uint32_t curve, std::uint32_t k, const Vec3& a, const Vec3& b) {
    const double pieces = std::max(1.0, std::ceil(distance(a, b) / cell_));
    for (double i = 0; i < pieces; ++i) {
      const Vec3 p = a + (i / pieces) * (b - a), q = a + ((i + 1) / pieces) * (b - a);
      const Vec3 grow = (2 * tolerance_) * Vec3{1, 1, 1};
      const auto lo = cell_of(Vec3{std::min(p.x, q.x), std::min(p.y, q.y), std::min(p.z, q.z)} - grow);
      const auto hi = cell_of(Vec3{std::max(p.x, q.x), std::max(p.y, q.y), std::max(p.z, q.z)} + grow);
      for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
          for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
            auto& cell = cells_[key(x, y, z)];
            if (cell.empty() || cell.back() != std::pair{curve, k}) cell.emplace_back(curve, k);
          }
    }
  }

  double cell_, tolerance_;
  Vec3 origin_;
  std::vector<Polyline> points_;
  std::vector<std::vector<double>> arclength_;
  std::unordered_map<std::uint64_t, std::vector<std::pair<std::uint32_t, std::uint32_t>>> cells_;
};

// Where each output vertex lies on the input: its patches (ascending) and its curves with
// the arclength there.
struct Places {
  std::vector<std::vector<std::uint32_t>> patches;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> curves;
};

Places place_vertices(const TriangleMesh& mesh, const std::vector<std::unique_ptr<SurfaceOracle>>& patch,
                      const CurveIndex& index, double tolerance) {
  std::vector<Box3> boxes;
  for (const auto& p : patch) boxes.push_back(p->bounding_box().inflated(tolerance));
  Places out;
  out.patches.resize(mesh.vertices.size());
  out.curves.resize(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3& x = mesh.vertices[v];
    if (!is_finite(x)) continue;
    for (std::uint32_t p = 0; p < patch.size(); ++p)
      if (boxes[p].contains(x) && patch[p]->closest_point(x).distance <= tolerance)
        out.patches[v].push_back(p);
    index.places(x, out.curves[v]);
  }
  return out;
}

bool on_kind(const Places& at, const FeatureSet& f, std::uint32_t v, FeatureCurve::Kind kind) {
  return std::any_of(at.curves[v].begin(), at.curves[v].end(),
                     [&](const auto& c) { return f.curves[c.first].kind == kind; });
}

bool on_common_curve(const Places& at, const FeatureSet& f, std::uint32_t a, std::uint32_t b,
                     FeatureCurve::Kind kind) {
  for (const auto& [c, s] : at.curves[a])
    if (f.curves[c].kind == kind &&
        std::any_of(at.curves[b].begin(), at.curves[b].end(), [&](const auto& x) { return x.first == c; }))
      return true;
  return false;
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::uint64_t>(std::min(a, b)) << 32 | std::max(a, b);
}

// feature_curves_kept: the vertices along each curve, by arclength, joined one to the next
// by output edges from end to end, and every corner a vertex. The chain edges found go to
// `chain` (as degenerate triangles (a, b, b), whose edges are the chain edge and a point on
// it, for curve_distance).
CheckVerdict check_curves(const TriangleMesh& mesh, const FeatureSet& features, const CurveIndex& index,
                          const Places& at, const std::vector<CornerShape>& corners, double tolerance,
                          TriangleMesh& chain, FeatureVerifyReport& fr) {
  CheckVerdict v = make("feature_curves_kept");
  Tally tally{v};
  std::unordered_set<std::uint64_t> edges;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) edges.insert(edge_key(t[k], t[(k + 1) % 3]));
  std::vector<std::vector<std::pair<double, std::uint32_t>>> along(features.curves.size());
  for (std::uint32_t x = 0; x < mesh.vertices.size(); ++x) {
    for (const auto& [c, s] : at.curves[x]) along[c].emplace_back(s, x);
    if (!at.curves[x].empty()) ++fr.curve_vertices;
  }
  chain.vertices = mesh.vertices;
  for (std::uint32_t c = 0; c < features.curves.size(); ++c) {
    const double length = index.length(c);
    if (!(length > 0.0)) continue;  // a degenerate curve: nothing to keep
    auto& a = along[c];
    std::sort(a.begin(), a.end());
    const bool closed = features.curves[c].closed;
    bool broken = false;
    const auto broke = [&](const std::string& what, const Vec3& where) {
      tally.fail("curve " + std::to_string(c) + ": " + what, where);
      broken = true;
    };
    std::size_t distinct = 0;
    for (std::size_t k = 0; k < a.size(); ++k) distinct += k == 0 || a[k].second != a[k - 1].second;
    if (a.empty() || (closed && distinct < 3)) {
      const Polyline& p = index.points(c);
      broke(std::to_string(distinct) + " output vertices on it: not a chain of output edges",
            p[p.size() / 2]);
    } else {
      if (!closed && a.front().first > 2 * tolerance)
        broke("no output vertex at its start", index.points(c).front());
      if (!closed && a.back().first < length - 2 * tolerance)
        broke("no output vertex at its end", index.points(c).back());
      const std::size_t pairs = closed ? a.size() : a.size() - 1;
      for (std::size_t k = 0; k < pairs; ++k) {
        const std::uint32_t v0 = a[k].second, v1 = a[(k + 1) % a.size()].second;
        if (v0 == v1) continue;
        if (edges.count(edge_key(v0, v1))) {
          chain.triangles.push_back({v0, v1, v1});
          continue;
        }
        std::ostringstream s;
        s << "output vertices " << v0 << " and " << v1
          << ", consecutive along it, are not joined by an output edge";
        broke(s.str(), 0.5 * (mesh.vertices[v0] + mesh.vertices[v1]));
      }
    }
    fr.curves_broken += broken;
  }
  for (std::uint32_t k = 0; k < corners.size(); ++k) {
    const Vec3& o = features.mesh.vertices[features.corners[k]];
    bool found = corners[k].ends.empty();  // a corner of degenerate curves only
    for (const auto& [c, at_start] : corners[k].ends)
      for (const auto& [s, x] : along[c]) found |= distance(mesh.vertices[x], o) <= tolerance;
    if (!found) {
      ++fr.corners_missing;
      tally.fail("corner " + std::to_string(k) + " (input vertex " + std::to_string(features.corners[k]) +
                     ") is no output vertex",
                 o, -1, -1, 1.0);  // a missing corner is named before a broken chain
    }
  }
  return v;
}

// The patch of each facet: the one its three vertices share; when they share several (a
// facet of vertices on the curves between two patches), the one whose triangles are nearest
// to its centroid; kNone when they share none (counted by facets_on_one_patch).
std::vector<std::uint32_t> assign_facets(const TriangleMesh& mesh, const Places& at,
                                         const std::vector<std::unique_ptr<SurfaceOracle>>& patch,
                                         CheckVerdict& v, std::size_t& ambiguous) {
  Tally tally{v};
  std::vector<std::uint32_t> facet_patch(mesh.triangles.size(), kNone);
  std::vector<std::uint32_t> common, both;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    common = at.patches[t[0]];
    for (int k = 1; k < 3; ++k) {
      both.clear();
      std::set_intersection(common.begin(), common.end(), at.patches[t[k]].begin(), at.patches[t[k]].end(),
                            std::back_inserter(both));
      common.swap(both);
    }
    if (common.empty()) {
      tally.fail("facet " + std::to_string(f) + " straddles patches: its vertices " + std::to_string(t[0]) +
                     ", " + std::to_string(t[1]) + ", " + std::to_string(t[2]) + " lie on patches " +
                     id_list(at.patches[t[0]]) + ", " + id_list(at.patches[t[1]]) + ", " +
                     id_list(at.patches[t[2]]),
                 centroid(mesh, f), static_cast<std::int64_t>(f));
      continue;
    }
    facet_patch[f] = common[0];
    if (common.size() == 1) continue;
    ++ambiguous;
    const Vec3 c = centroid(mesh, f);
    double best = std::numeric_limits<double>::infinity();
    for (const std::uint32_t p : common)
      if (const double d = patch[p]->closest_point(c).distance; d < best) best = d, facet_patch[f] = p;
  }
  return facet_patch;
}

// Whether facet `ids` of patch `patch` lies at a small corner of that patch: each vertex
// within its reach (the corner's shape from the input; FeatureCurves::at_small_corner).
bool at_small_corner(const TriangleMesh& mesh, const FeatureSet& features,
                     const std::vector<CornerShape>& corners, const std::vector<std::uint32_t>& small,
                     const std::array<std::uint32_t, 3>& ids, std::uint32_t patch, double angle_deg,
                     double tolerance) {
  for (const std::uint32_t k : small) {
    if (!(corners[k].angle_at(patch) < angle_deg)) continue;
    const Vec3& o = features.mesh.vertices[features.corners[k]];
    const auto near = [&](std::uint32_t v) {
      const double d = distance(mesh.vertices[v], o);
      return d <= tolerance || d <= corners[k].reach * (1.0 + 1e-9);
    };
    if (near(ids[0]) && near(ids[1]) && near(ids[2])) return true;
  }
  return false;
}

}  // namespace

VerifyReport verify_piecewise_mesh(const TriangleMesh& mesh, const FeatureSet& features,
                                   const VerifyOptions& options_in) {
  if (!(options_in.size > 0) || !std::isfinite(options_in.size))
    throw CriteriaError("verify: the size bound must be positive and finite");
  const auto start = std::chrono::steady_clock::now();
  VerifyOptions options = options_in;
  options.solid = false;  // the patches are surfaces, not the boundary of a solid
  const FeatureSet& f = features;
  const std::size_t n = f.patches.size();

  // The whole surface, with its topology known when it is a manifold (open or not), and
  // each patch's triangles alone.
  const MeshTopology input_topology = analyze_topology(f.mesh);
  std::unique_ptr<SurfaceOracle> whole = make_aabb_oracle(f.mesh);
  if (input_topology.manifold())
    whole = with_topology(std::move(whole), SurfaceTopology::of(input_topology));
  std::vector<std::unique_ptr<SurfaceOracle>> patch;
  for (TriangleMesh& m : split_by_label(f.mesh, f.triangle_patch, n)) patch.push_back(make_aabb_oracle(std::move(m)));

  VerifyReport report;
  report.diagonal = whole->bounding_box().diagonal();
  FeatureVerifyReport& fr = report.features.emplace();
  fr.curves = f.curves.size();
  fr.corners = f.corners.size();
  fr.patches = n;
  const double tolerance = options.surface_tolerance * report.diagonal;
  // Grid cells of about the size: a curve's samples are at most that far apart. Not below
  // 2^-20 of the diagonal, so that the 21-bit cell coordinates do not wrap.
  const CurveIndex index(f, std::max(options.size, report.diagonal * 0x1p-20), tolerance);
  const Places at = place_vertices(mesh, patch, index, tolerance);

  // The manifold, but along the input's own border and non-manifold curves.
  const bool open = f.border_edges > 0 || f.non_manifold_edges > 0;
  EdgeAllowance allow;
  allow.border = [&](std::uint32_t a, std::uint32_t b) {
    return on_common_curve(at, f, a, b, FeatureCurve::Kind::Border);
  };
  allow.non_manifold = [&](std::uint32_t a, std::uint32_t b) {
    return on_common_curve(at, f, a, b, FeatureCurve::Kind::NonManifold);
  };
  allow.fan = [&](std::uint32_t v) { return on_kind(at, f, v, FeatureCurve::Kind::Border); };
  allow.any_link = [&](std::uint32_t v) { return on_kind(at, f, v, FeatureCurve::Kind::NonManifold); };
  CheckVerdict manifold = make(open ? "oriented_manifold_with_border" : "closed_oriented_manifold");
  const bool indices_ok = check_combinatorics(mesh, *whole, manifold, open ? &allow : nullptr);
  report.checks.push_back(manifold);
  const bool any_facet = indices_ok && !mesh.triangles.empty();
  check_self_intersection(mesh, any_facet, options, report);

  // Each facet's patch (facets_on_one_patch, reported below), for the angle rule.
  CheckVerdict one = make("facets_on_one_patch");
  std::size_t ambiguous = 0;
  const std::vector<std::uint32_t> facet_patch =
      any_facet ? assign_facets(mesh, at, patch, one, ambiguous) : std::vector<std::uint32_t>();

  // facet_angle: below the bound only at the small corners, in the patches whose own angle
  // there is small.
  const std::vector<CornerShape> corners = corner_shapes(f, options.size);
  std::vector<std::uint32_t> small;
  for (std::uint32_t k = 0; k < corners.size(); ++k)
    if (corners[k].min_angle_deg < options.angle_deg) small.push_back(k);
  fr.small_corners = small.size();
  const auto exempt = [&](std::size_t facet) {
    return facet_patch[facet] != kNone && at_small_corner(mesh, f, corners, small, mesh.triangles[facet],
                                                          facet_patch[facet], options.angle_deg, tolerance);
  };
  fr.min_angle_deg_elsewhere = check_angles(mesh, any_facet, options, "facet_angle", exempt,
                                            fr.facets_below_angle_at_small_corners, report);
  if (report.checks.back().passed && !report.checks.back().skipped)
    report.checks.back().detail += "; the input has " + std::to_string(small.size()) +
                                   " small corners (curves along a patch meeting below it)";

  if (!any_facet) {
    for (const char* name : {"feature_curves_kept", "facets_on_one_patch", "patch_topology",
                             "restricted_delaunay", "ball_radius", "complete"})
      report.checks.push_back(skipped(name, kNeedsIndices));
  } else {
    // feature_curves_kept, with the distance from the curves to the chains' edges; where a
    // chain is broken, to every output edge instead (how far the mesh cuts the curve off:
    // a few chain edges would be far from most of the curves, and slow to search from them).
    TriangleMesh chain;
    CheckVerdict curves = check_curves(mesh, f, index, at, corners, tolerance, chain, fr);
    const bool chains = curves.passed && !chain.triangles.empty();
    const CurveDistance cd = curve_distance(curve_polylines(f), chains ? chain : mesh, options.size / 50.0);
    fr.curve_distance_mean = cd.mean;
    fr.curve_distance_max = cd.max;
    std::ostringstream s;
    s << std::setprecision(6) << "; from the curves (every size/50) to "
      << (chains ? "the edges along them" : "the output's edges") << ": mean " << cd.mean
      << ", largest " << cd.max << " = " << cd.max / options.size << " x size";
    if (curves.passed)
      curves.detail = std::to_string(fr.curves) + " curves, each a chain of output edges, and " +
                      std::to_string(fr.corners) + " corners, each an output vertex (" +
                      std::to_string(fr.curve_vertices) + " vertices on the curves)";
    curves.detail += s.str();
    report.checks.push_back(curves);

    // facets_on_one_patch
    fr.straddling_facets = one.failures;
    if (one.passed)
      one.detail = "every facet's three vertices lie on a common patch (" + std::to_string(ambiguous) +
                   " facets of vertices on the curves between patches go to the patch nearest "
                   "their centroid)";
    report.checks.push_back(one);

    // patch_topology
    CheckVerdict topo = make("patch_topology");
    Tally topo_tally{topo};
    const std::vector<TriangleMesh> output_patch = split_by_label(mesh, facet_patch, n);
    for (std::uint32_t p = 0; p < n; ++p) {
      FeatureVerifyReport::Patch pq;
      pq.input = f.patches[p];
      pq.output = facets_topology(output_patch[p]);
      pq.matches = same_patch_topology(pq.output, pq.input);
      if (!pq.matches) {
        std::ostringstream m;
        m << "patch " << p << ": its " << pq.output.triangles << " facets have Euler characteristic "
          << pq.output.euler_characteristic << " and " << pq.output.border_loops
          << " border loops, the input patch " << pq.input.euler_characteristic << " and "
          << pq.input.border_loops;
        const auto first = std::find(f.triangle_patch.begin(), f.triangle_patch.end(), p);
        topo_tally.fail(m.str(), centroid(f.mesh, static_cast<std::size_t>(first - f.triangle_patch.begin())));
      }
      fr.per_patch.push_back(pq);
    }
    if (topo.passed)
      topo.detail = "the facets of every patch (" + std::to_string(n) +
                    ") have the Euler characteristic and border loops of the input patch";
    report.checks.push_back(topo);

    // restricted_delaunay, ball_radius, complete: patch by patch.
    std::vector<std::vector<std::uint32_t>> vertices(n), facets(n);
    for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v)
      for (const std::uint32_t p : at.patches[v]) vertices[p].push_back(v);
    for (std::uint32_t k = 0; k < facet_patch.size(); ++k)
      if (facet_patch[k] != kNone) facets[facet_patch[k]].push_back(k);
    RestrictedTallies tallies;
    for (std::uint32_t p = 0; p < n; ++p) {
      fr.per_patch[p].vertices = vertices[p].size();
      if (vertices[p].empty()) continue;  // no facet either: patch_topology says so
      RestrictedScope scope;
      scope.vertices = &vertices[p];
      scope.facets = &facets[p];
      scope.far_points_if_flat = true;
      scope.label = " (patch " + std::to_string(p) + ")";
      check_restricted(mesh, *patch[p], scope, options, tallies);
    }
    add_restricted(tallies, options.size, options.size_field != nullptr,
                   "every restricted facet of each patch's Delaunay triangulation of its vertices, "
                   "against its own triangles, is in the mesh",
                   report);
  }
  check_on_surface(mesh, *whole, indices_ok, options, report);
  check_topology(mesh, *whole, indices_ok, report.checks[0].passed, options, report);
  check_hausdorff(mesh, *whole, any_facet, options, report);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace rdmesh
