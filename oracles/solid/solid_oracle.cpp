// The solid-boundary oracle: the surface is ∂{x : w(x) ≥ 1/2}, w the winding number of the
// (oriented, closed, possibly self-crossing) input.
//
// For closed consistently oriented triangle sets w is an integer, and it steps by exactly
// ±1 across every input triangle: +1 entering through the back of a triangle, −1 leaving
// through its front (normals point out). A crossing of a query segment with triangle t is
// therefore on the solid's boundary iff w steps between 0 and 1 there. The refiner's
// segments are classified with one winding number, at the middle of the widest gap between
// the input crossings Embree reports along it, and the steps of those crossings. That
// point's winding number is the signed count of the crossings of a ray to outside the box,
// the majority of up to three rays in fixed directions (a ray grazing an edge can miscount;
// two disagreeing rays are settled by a third).
//
// Everything else the interface asks (samples, initial points, area, closest point) comes
// from points on the input triangles kept when they are on the boundary: a point p on
// triangle t is when the short segment through p along t's normal has a boundary crossing
// at p itself. Grooves (where two sheets cross with their normals more than 90 degrees
// apart) are reported as sharp creases, and narrow ones offer mirror points.

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/solid.h"
#include "mesh_queries.h"

namespace rdmesh {
namespace {

// Half length of the probe segment through a surface point, × box diagonal: far above the
// float error of the Embree scene (≈ 1e-7 × diagonal), far below any feature size that
// matters; a point nearer than this to another sheet may be misclassified.
constexpr double kProbeHalfLength = 1e-5;
// Input crossings closer than this (× diagonal) are at one point of the segment: as the
// mesh oracles' merge distance, far above the rounding of one crossing recomputed on two
// triangles, far below any feature.
constexpr double kMergeDistance = 1e-10;
// A point this near a crossing segment (× diagonal) is on it: far above the rounding of a
// point interpolated along one, far below any feature.
constexpr double kOnCrossing = 1e-12;
// Grooves up to this wedge angle are mirrored across (see mirror_across_sharp_crease).
constexpr double kGrooveMirrorMaxWedgeDeg = 90.0;
// After an ambiguous crossing the winding number is counted again, in a gap at least
// kRecountGap × diagonal long (shorter gaps are too near the sheets for the rays).
constexpr double kRecountGap = 1e-7;
// A point of an input triangle is classified this fraction of the way towards the
// triangle's centroid (on_boundary_in): off its edges, within 1e-6 of the triangle's size.
constexpr double kNudge = 1e-6;
// Spacing of the classification samples on each triangle, × box diagonal; at least 2×2
// sub-triangles per triangle.
constexpr double kClassificationSpacing = 1.0 / 250.0;
constexpr int kMinSubdivisions = 2;
// Directions of the winding rays: fixed, irrational slopes, far apart.
constexpr std::array<Vec3, 3> kRayDirections = {Vec3{0.5773502691896258, 0.5773502691896258, 0.5773502691896258},
                                                Vec3{-0.8017837257372732, 0.2672612419124244, 0.5345224838248488},
                                                Vec3{0.2182178902359924, -0.8728715609439696, 0.4364357804719848}};

struct Sample {
  Vec3 point;
  std::uint32_t triangle;
};

// Centroids of the n×n sub-triangles of triangle (a, b, c): strictly inside it.
template <class F>
void subtriangle_centroids(const Vec3& a, const Vec3& b, const Vec3& c, int n, F&& emit) {
  const Vec3 u = (b - a) / static_cast<double>(n);
  const Vec3 v = (c - a) / static_cast<double>(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      emit(a + (i + 1.0 / 3.0) * u + (j + 1.0 / 3.0) * v);
      if (i + j < n - 1) emit(a + (i + 2.0 / 3.0) * u + (j + 2.0 / 3.0) * v);
    }
}

int subdivisions(const Vec3& a, const Vec3& b, const Vec3& c, double spacing, int at_least) {
  const double longest = std::sqrt(
      std::max({squared_distance(a, b), squared_distance(b, c), squared_distance(c, a)}));
  const double n = std::ceil(longest / spacing);
  return std::max(at_least, static_cast<int>(std::min(n, 1e4)));
}

class SolidOracle final : public SolidSurfaceOracle {
 public:
  SolidOracle(TriangleMesh mesh, const SolidOracleOptions& options)
      : mesh_(mesh), topology_(options.topology) {
    base_ = make_embree_oracle(std::move(mesh), options.embree);
    box_ = base_->bounding_box();
    diagonal_ = box_.diagonal();
    probe_ = kProbeHalfLength * diagonal_;
    component_ = component_ids(mesh_);
    classify();
    find_grooves();
  }

  const SolidInputInfo& solid_info() const override { return info_; }

  Box3 bounding_box() const override { return box_; }

  void all_hits(const Segment3& segment, std::vector<SurfaceHit>& hits) const override {
    hits.clear();
    const Vec3 direction = segment.target - segment.source;
    thread_local std::vector<Crossing> crossings;
    crossings_along(segment, crossings);
    if (crossings.empty()) return;
    // w is counted at the middle of the widest gap between crossings (or the segment's
    // ends), as far from every sheet on the segment as it gets: at a point nearly on a sheet
    // the rays could count that sheet or not, and the whole segment would be misread.
    const std::size_t n = crossings.size();
    auto lo_of = [&](std::size_t g) { return g == 0 ? 0.0 : crossings[g - 1].t; };
    auto hi_of = [&](std::size_t g) { return g == n ? 1.0 : crossings[g].t; };
    std::size_t gap = 0;  // the gap before crossings[gap] (n: after the last)
    for (std::size_t g = 1; g <= n; ++g)
      if (hi_of(g) - lo_of(g) > hi_of(gap) - lo_of(gap)) gap = g;
    // w in every gap, from the widest one outwards: across a crossing w steps by its net
    // step, except after an ambiguous one (a fold's edge the segment only touches, or a
    // vertex where the sheet turns), where w is counted again in the next gap when that gap
    // is wide enough for the rays.
    const double length = norm(direction);
    auto middle = [&](std::size_t g) { return segment.point(0.5 * (lo_of(g) + hi_of(g))); };
    auto recount = [&](const Crossing& c, std::size_t g) {
      return c.ambiguous && (hi_of(g) - lo_of(g)) * length > kRecountGap * diagonal_;
    };
    gap_winding_.assign(n + 1, 0);
    gap_winding_[gap] = winding(middle(gap));
    for (std::size_t g = gap; g > 0; --g)  // gap g-1 lies before crossing g-1
      gap_winding_[g - 1] = recount(crossings[g - 1], g - 1) ? winding(middle(g - 1))
                                                           : gap_winding_[g] - crossings[g - 1].step;
    for (std::size_t g = gap; g < n; ++g)  // gap g+1 lies after crossing g
      gap_winding_[g + 1] = recount(crossings[g], g + 1) ? winding(middle(g + 1))
                                                       : gap_winding_[g] + crossings[g].step;
    for (std::size_t k = 0; k < n; ++k) {
      const bool before = gap_winding_[k] >= 1, after = gap_winding_[k + 1] >= 1;
      if (before == after) continue;
      // The boundary's normal points out of the solid (along the segment when leaving it):
      // a triangle crossed that way, or else (a step against the majority of the group's
      // ambiguous crossings) the first one turned round.
      const Crossing& c = crossings[k];
      if (before && c.has_leaving) {
        hits.push_back(c.leaving);
      } else if (!before && c.has_entering) {
        hits.push_back(c.entering);
      } else {
        hits.push_back(c.hit);
        hits.back().normal = -1.0 * c.hit.normal;
      }
    }
  }

  ClosestPoint closest_point(const Vec3& p) const override {
    const ClosestPoint near = base_->closest_point(p);
    if (near.primitive >= 0 && on_boundary_in(near.point, near.primitive)) return near;
    // On a crossing curve of the boundary (a crease vertex): there the probes of
    // on_boundary_in run into the other sheet, or along it.
    if (near.primitive >= 0 && crossings_.nearest(near.point, kOnCrossing * diagonal_)) return near;
    // The input point nearest to p is buried: the nearest boundary sample, then the point
    // of its triangle nearest to p when that one is on the boundary.
    const Sample* best = nearest_boundary_sample(p);
    if (!best) return near;  // no boundary at all (every triangle buried)
    const auto& tri = mesh_.triangles[best->triangle];
    const Vec3 n = normal_of(best->triangle);
    const Vec3 q = closest_point_on_triangle(p, mesh_.vertices[tri[0]], mesh_.vertices[tri[1]],
                                             mesh_.vertices[tri[2]]);
    ClosestPoint out;
    out.point = on_boundary_in(q, best->triangle) ? q : best->point;
    out.distance = std::sqrt(squared_distance(p, out.point));
    out.normal = n;
    out.primitive = best->triangle;
    return out;
  }

  // The input oracle's initial points and samples, less those buried in the solid: where
  // nothing is buried (disjoint components) they are the same, and so is the mesh.
  std::vector<Vec3> initial_points(std::size_t per_component, std::uint64_t seed) const override {
    std::vector<Vec3> points = keep_on_boundary(base_->initial_points(per_component, seed));
    // A component that lost most of its points to the solid gets some of its boundary
    // samples instead (farthest-point order, from a seeded start), so that every component
    // of the boundary, made of pieces of the input's components, has a few.
    std::vector<std::size_t> have(by_component_.size(), 0);
    for (const Vec3& p : points) {
      const ClosestPoint c = base_->closest_point(p);
      if (c.primitive >= 0) ++have[component_[static_cast<std::size_t>(c.primitive)]];
    }
    for (std::size_t c = 0; c < by_component_.size(); ++c) {
      const std::vector<std::uint32_t>& samples = by_component_[c];
      if (samples.empty() || 2 * have[c] >= per_component) continue;
      std::vector<double> gap(samples.size(), std::numeric_limits<double>::infinity());
      std::size_t next = static_cast<std::size_t>(seed % samples.size());
      for (std::size_t k = 0; k < std::min(per_component, samples.size()); ++k) {
        const Vec3 chosen = boundary_samples_[samples[next]].point;
        points.push_back(chosen);
        std::size_t farthest = 0;
        for (std::size_t i = 0; i < samples.size(); ++i) {
          gap[i] = std::min(gap[i], squared_distance(boundary_samples_[samples[i]].point, chosen));
          if (gap[i] > gap[farthest]) farthest = i;
        }
        if (gap[farthest] == 0.0) break;
        next = farthest;
      }
    }
    return points;
  }

  std::vector<Vec3> surface_samples(double spacing) const override {
    return keep_on_boundary(base_->surface_samples(spacing));
  }

  // The input's own sharp creases, and the grooves where two sheets cross at more than 90
  // degrees (the solid's boundary turns sharply there, as at a blade).
  std::optional<Vec3> nearest_sharp_crease_point(const Vec3& p, double radius) const override {
    std::optional<Vec3> best = base_->nearest_sharp_crease_point(p, radius);
    const double reach = best ? std::sqrt(squared_distance(p, *best)) : radius;
    if (const auto g = grooves_.nearest(p, reach)) best = g->point;
    return best;
  }

  // The crossing curves that are narrow grooves somewhere, whole: protecting only their
  // sharp parts left the ends of those parts, where a groove widens past 90 degrees,
  // unprotected, and the refinement crowded there (bones: crease vertices 1e-5 apart).
  // (A groove is a crossing whose wedge is narrower than 90 degrees: find_grooves.)
  std::vector<std::vector<Vec3>> protected_creases() const override {
    return crossings_.polylines(90.0);
  }

  // Across a groove (CreaseIndex::mirror), up to 90 degrees: every groove is protected
  // (protected_creases), and a symmetric sample keeps the cells across a groove's bottom
  // on its bisector, in the air, so that the groove is not filled there and its crease
  // vertices stay output vertices. Measured on two copies of knot1, fandisk and hand turned
  // 17° and on knot1, blobby, elephant and handle with turned copies: with mirrors up to 40
  // degrees (as for an input's own creases, where the refiner protects nothing) 4 of 10 runs
  // left crease vertices out of the output (verify's `complete` failed); up to 90, 9 of 10
  // pass verify, with 10–40% more vertices (elephant's fails either way: at 400k vertices it
  // converges without one of the solid's two components).
  // (Before the creases were protected: two unit spheres 1.95 apart, a 26-degree wedge,
  // abandoned manifold repairs by the thousand without mirrors, and mirroring a wider wedge,
  // 52 degrees at distance 1.8, broke convergence.)
  std::optional<Vec3> mirror_across_sharp_crease(const Vec3& p, double scale) const override {
    return grooves_.mirror(*this, p, scale);
  }

  double area() const override { return info_.boundary_area; }

  std::optional<SurfaceTopology> topology() const override { return topology_; }

  std::string description() const override {
    return "boundary of the solid (winding number >= 1/2) enclosed by " +
           std::to_string(mesh_.triangles.size()) + " triangles, " +
           std::to_string(info_.buried_triangles) + " of them buried; " + base_->description();
  }

 private:
  enum class State : std::uint8_t { kVisible, kPartial, kBuried };

  Vec3 normal_of(std::uint32_t t) const {
    const auto& tri = mesh_.triangles[t];
    const Vec3 n = cross(mesh_.vertices[tri[1]] - mesh_.vertices[tri[0]],
                         mesh_.vertices[tri[2]] - mesh_.vertices[tri[0]]);
    const double len = norm(n);
    return len > 0.0 ? n / len : n;
  }

  // One crossing of a segment with the input, as the winding number sees it: the input
  // crossings at one point (within kMergeDistance) taken together. Each crossing of a
  // triangle's interior steps w by ±1 (+1 entering through its back), so coplanar sheets
  // that overlap step by 2 and two faces in contact by 0. Crossings through an edge or a
  // vertex are reported by every triangle around it: those of triangles joined by a shared
  // vertex count once when they agree, and make the step ambiguous when they do not.
  struct Crossing {
    SurfaceHit hit;  // the first input crossing of the group
    SurfaceHit leaving;  // the first one leaving through its triangle's front, if any
    bool has_leaving = false;
    SurfaceHit entering;  // the first one entering through its triangle's back, if any
    bool has_entering = false;
    double t = 0.0;
    int step = 0;    // w after − w before
    bool ambiguous = false;
    bool on_edge = false;  // some input crossing of the group is on an edge or a vertex
  };

  // The crossings of `segment` (sorted by t), grouped as above.
  void crossings_along(const Segment3& segment, std::vector<Crossing>& out) const {
    thread_local std::vector<SurfaceHit> raw;
    thread_local std::vector<char> raw_on_edge;
    thread_local std::vector<std::uint32_t> cluster;
    out.clear();
    base_->all_crossings(segment, raw, raw_on_edge);
    const Vec3 d = segment.target - segment.source;
    const double merge2 = (kMergeDistance * diagonal_) * (kMergeDistance * diagonal_);
    auto sign = [&](const SurfaceHit& h) { return dot(h.normal, d) > 0.0 ? -1 : 1; };
    for (std::size_t i = 0; i < raw.size();) {
      std::size_t j = i + 1;
      while (j < raw.size() && squared_distance(raw[j].point, raw[i].point) <= merge2) ++j;
      Crossing c;
      c.hit = raw[i];
      c.t = raw[i].t;
      // Edge crossings: clusters of triangles sharing a vertex (one sheet around the point).
      cluster.assign(j - i, 0);
      for (std::size_t a = i; a < j; ++a) {
        if (sign(raw[a]) < 0 && !c.has_leaving) {
          c.leaving = raw[a];
          c.has_leaving = true;
        } else if (sign(raw[a]) > 0 && !c.has_entering) {
          c.entering = raw[a];
          c.has_entering = true;
        }
        if (!raw_on_edge[a]) {
          c.step += sign(raw[a]);
          continue;
        }
        c.on_edge = true;
        if (cluster[a - i] != 0) continue;  // already in a cluster
        const std::uint32_t id = static_cast<std::uint32_t>(a - i) + 1;
        cluster[a - i] = id;
        bool grew = true;
        while (grew) {
          grew = false;
          for (std::size_t b = i; b < j; ++b) {
            if (!raw_on_edge[b] || cluster[b - i] != 0) continue;
            for (std::size_t m = i; m < j && cluster[b - i] == 0; ++m)
              if (cluster[m - i] == id && share_vertex(raw[m].primitive, raw[b].primitive)) {
                cluster[b - i] = id;
                grew = true;
              }
          }
        }
        int up = 0, down = 0;
        for (std::size_t b = i; b < j; ++b)
          if (cluster[b - i] == id) (sign(raw[b]) > 0 ? up : down)++;
        if (up > 0 && down > 0) c.ambiguous = true;
        else c.step += up > 0 ? 1 : -1;
      }
      out.push_back(c);
      i = j;
    }
  }

  bool share_vertex(std::int64_t s, std::int64_t t) const {
    if (s < 0 || t < 0) return false;
    const auto& a = mesh_.triangles[static_cast<std::size_t>(s)];
    const auto& b = mesh_.triangles[static_cast<std::size_t>(t)];
    for (std::uint32_t u : a)
      for (std::uint32_t v : b)
        if (u == v) return true;
    return false;
  }

  // The winding number of p counted along the ray from p in direction d: minus the sum of
  // the steps of its crossings (w is 0 beyond the box). `clean` when no crossing was on an
  // edge or a vertex of its triangle (otherwise the count may be off by one).
  int ray_winding(const Vec3& p, const Vec3& d, bool& clean) const {
    thread_local std::vector<Crossing> crossings;
    const double reach = std::sqrt(squared_distance(p, box_.center())) + diagonal_;
    crossings_along(Segment3{p, p + reach * d}, crossings);
    int w = 0;
    clean = true;
    for (const Crossing& c : crossings) {
      w -= c.step;
      clean = clean && !c.on_edge;
    }
    return w;
  }

  // The majority of up to three rays in fixed directions, clean rays first: a ray through
  // an edge or a vertex of the input can miscount.
  int winding(const Vec3& p) const {
    std::array<int, 3> w{};
    std::array<bool, 3> clean{};
    for (std::size_t k = 0; k < kRayDirections.size(); ++k) {
      w[k] = ray_winding(p, kRayDirections[k], clean[k]);
      for (std::size_t j = 0; j < k; ++j)
        if (w[j] == w[k] && clean[j] && clean[k]) return w[k];
    }
    for (std::size_t j = 0; j < 3; ++j)  // no two clean rays agree: two that agree at all
      for (std::size_t k = j + 1; k < 3; ++k)
        if (w[j] == w[k]) return w[k];
    for (std::size_t k = 0; k < 3; ++k)
      if (clean[k]) return w[k];
    return w[0];
  }

  // The points of `points` (on the input) that are on the solid's boundary, in order.
  std::vector<Vec3> keep_on_boundary(std::vector<Vec3> points) const {
    if (info_.buried_triangles == 0 && info_.partly_buried_triangles == 0) return points;
    std::vector<char> keep(points.size(), 0);
    tbb::parallel_for(std::size_t{0}, points.size(), [&](std::size_t k) {
      const ClosestPoint c = base_->closest_point(points[k]);
      keep[k] = c.primitive >= 0 &&
                state_[static_cast<std::size_t>(c.primitive)] != State::kBuried &&
                on_boundary_in(c.point, c.primitive);
    });
    std::size_t kept = 0;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (keep[k]) points[kept++] = points[k];
    points.resize(kept);
    return points;
  }

  // Whether the point p of input triangle t is on the solid's boundary, judged a little
  // inside t (kNudge of the way to its centroid): at an edge or a corner of the input the
  // probe along t's normal can run along the neighbouring faces (at a box's corner, along
  // its edge) and start on the surface. On a crossing curve of two sheets t's side towards
  // its centroid may be buried while p is not: there p itself is judged.
  bool on_boundary_in(const Vec3& p, std::int64_t t) const {
    const Vec3 n = normal_of(static_cast<std::uint32_t>(t));
    const auto& tri = mesh_.triangles[static_cast<std::size_t>(t)];
    const Vec3 centroid =
        (mesh_.vertices[tri[0]] + mesh_.vertices[tri[1]] + mesh_.vertices[tri[2]]) / 3.0;
    if (on_boundary(p + kNudge * (centroid - p), n)) return true;
    Vec3 out;
    return sheets_crossing_at(p, n, out) >= 2 && on_boundary(p, n);
  }

  // How many sheets the probe through p along n crosses at p itself, all inside their
  // triangles (0 when one of them is crossed on an edge or at a vertex); `out` is the sum
  // of their normals, the direction out of all of them.
  int sheets_crossing_at(const Vec3& p, const Vec3& n, Vec3& out) const {
    thread_local std::vector<SurfaceHit> hits;
    thread_local std::vector<char> on_edge;
    const double tolerance = 1e-3 * probe_;
    base_->all_crossings(Segment3{p - probe_ * n, p + probe_ * n}, hits, on_edge);
    out = Vec3{0, 0, 0};
    int sheets = 0;
    for (std::size_t k = 0; k < hits.size(); ++k)
      if (squared_distance(hits[k].point, p) <= tolerance * tolerance) {
        if (on_edge[k]) return 0;
        out = out + hits[k].normal;
        ++sheets;
      }
    return sheets;
  }

  // Whether the point p of an input triangle with unit normal n is on the solid's boundary.
  // With `owner` (the triangle p is inside of), the boundary crossing must also be that
  // triangle's: where coplanar sheets overlap facing the same way, the crossing is the
  // first triangle's (by t, then id), so their shared part is counted once.
  bool on_boundary(const Vec3& p, const Vec3& n, std::int64_t owner = -1) const {
    thread_local std::vector<SurfaceHit> hits;
    // The boundary crossing must be p's own: another sheet within the probe's reach (near a
    // crossing curve) may be the boundary while p is buried.
    const double tolerance = 1e-3 * probe_;
    auto probe = [&](const Vec3& d) {
      all_hits(Segment3{p - probe_ * d, p + probe_ * d}, hits);
      for (const SurfaceHit& h : hits)
        if (squared_distance(h.point, p) <= tolerance * tolerance)
          return owner < 0 || h.primitive == owner ? 1 : 0;
      return -1;  // no boundary crossing at p
    };
    const int along_normal = probe(n);
    if (along_normal >= 0) return along_normal == 1;
    // On a crossing curve of several sheets the line along n can pass from inside one to
    // inside another (w the same on both sides) while an air wedge opens beside it: the
    // direction out of every sheet there (the sum of their normals) crosses into it. Only
    // where the sheets cross inside their triangles: at a corner or an edge of the input
    // that direction can run into another part.
    Vec3 out;
    if (sheets_crossing_at(p, n, out) < 2) return false;
    const double len = norm(out);
    if (!(len > 1e-3)) return false;
    return probe(out / len) == 1;
  }

  void classify() {
    const std::size_t nt = mesh_.triangles.size();
    state_.assign(nt, State::kVisible);
    std::vector<std::vector<Sample>> kept(nt);
    std::vector<double> area(nt, 0.0);
    const double spacing = kClassificationSpacing * diagonal_;
    tbb::parallel_for(std::size_t{0}, nt, [&](std::size_t t) {
      const auto& tri = mesh_.triangles[t];
      const Vec3 &a = mesh_.vertices[tri[0]], &b = mesh_.vertices[tri[1]], &c = mesh_.vertices[tri[2]];
      const Vec3 n = normal_of(static_cast<std::uint32_t>(t));
      std::size_t total = 0;
      subtriangle_centroids(a, b, c, subdivisions(a, b, c, spacing, kMinSubdivisions),
                            [&](const Vec3& p) {
                              ++total;
                              if (on_boundary(p, n, static_cast<std::int64_t>(t)))
                                kept[t].push_back({p, static_cast<std::uint32_t>(t)});
                            });
      state_[t] = kept[t].size() == total ? State::kVisible
                  : kept[t].empty()       ? State::kBuried
                                          : State::kPartial;
      area[t] = 0.5 * norm(cross(b - a, c - a)) * static_cast<double>(kept[t].size()) /
                static_cast<double>(total);
    });
    info_.triangles = nt;
    for (std::size_t t = 0; t < nt; ++t) {
      if (state_[t] == State::kBuried) ++info_.buried_triangles;
      if (state_[t] == State::kPartial) ++info_.partly_buried_triangles;
      info_.boundary_area += area[t];
      boundary_samples_.insert(boundary_samples_.end(), kept[t].begin(), kept[t].end());
    }
    for (std::uint32_t k = 0; k < boundary_samples_.size(); ++k) {
      const std::uint32_t c = component_[boundary_samples_[k].triangle];
      if (c >= by_component_.size()) by_component_.resize(c + 1);
      by_component_[c].push_back(k);
    }
    // A uniform grid over the samples for the closest-point fallback.
    cell_ = std::max(spacing * 4.0, std::numeric_limits<double>::min());
    for (std::uint32_t k = 0; k < boundary_samples_.size(); ++k)
      grid_[key(cell_index(boundary_samples_[k].point))].push_back(k);
  }

  // Crossing segments of two sheets whose outward normals are more than 90 degrees apart,
  // on the solid's boundary: there the air between them is a wedge narrower than 90 degrees.
  void find_grooves() {
    for (const CrossingSegment& s : crossing_segments(mesh_)) {
      const Vec3 na = normal_of(s.first);
      const Vec3 nb = normal_of(s.second);
      // The air wedge lies along na + nb; a crease buried in a third body has none.
      const Vec3 mid = 0.5 * (s.a + s.b);
      const Vec3 out = na + nb;
      const double len = norm(out);
      if (len > 1e-6 && winding(mid + (10.0 * probe_ / len) * out) != 0) continue;
      crossings_.add(s.a, s.b, na, nb);
      if (dot(na, nb) < 0.0) grooves_.add(s.a, s.b, na, nb);
    }
    grooves_.build(box_.min, kClassificationSpacing * diagonal_, 0.0, kGrooveMirrorMaxWedgeDeg);
    crossings_.build(box_.min, kClassificationSpacing * diagonal_);
    info_.groove_segments = grooves_.size();
  }

  std::array<long, 3> cell_index(const Vec3& p) const {
    return {static_cast<long>(std::floor((p.x - box_.min.x) / cell_)),
            static_cast<long>(std::floor((p.y - box_.min.y) / cell_)),
            static_cast<long>(std::floor((p.z - box_.min.z) / cell_))};
  }
  static std::uint64_t key(const std::array<long, 3>& c) {
    return (static_cast<std::uint64_t>(c[0]) * 73856093u) ^
           (static_cast<std::uint64_t>(c[1]) * 19349663u) ^
           (static_cast<std::uint64_t>(c[2]) * 83492791u);
  }

  // The boundary sample nearest to p: grid shells of growing radius until the best found is
  // nearer than every unvisited cell.
  const Sample* nearest_boundary_sample(const Vec3& p) const {
    if (boundary_samples_.empty()) return nullptr;
    const std::array<long, 3> c = cell_index(p);
    std::size_t best = boundary_samples_.size();
    double best2 = std::numeric_limits<double>::infinity();
    const long max_ring = static_cast<long>(std::ceil(
        (std::sqrt(squared_distance(p, box_.center())) + diagonal_) / cell_)) + 1;
    for (long r = 0; r <= max_ring; ++r) {
      for (long x = c[0] - r; x <= c[0] + r; ++x)
        for (long y = c[1] - r; y <= c[1] + r; ++y)
          for (long z = c[2] - r; z <= c[2] + r; ++z) {
            if (std::max({std::labs(x - c[0]), std::labs(y - c[1]), std::labs(z - c[2])}) != r)
              continue;  // only the shell
            const auto it = grid_.find(key({x, y, z}));
            if (it == grid_.end()) continue;
            for (std::uint32_t k : it->second) {
              const double d2 = squared_distance(p, boundary_samples_[k].point);
              if (d2 < best2 || (d2 == best2 && k < best)) {  // ties: the smaller index
                best2 = d2;
                best = k;
              }
            }
          }
      // Cells beyond ring r are at least r × cell away.
      if (std::sqrt(best2) <= static_cast<double>(r) * cell_) break;
    }
    return best < boundary_samples_.size() ? &boundary_samples_[best] : nullptr;
  }

  TriangleMesh mesh_;
  std::optional<SurfaceTopology> topology_;
  std::unique_ptr<SurfaceOracle> base_;
  Box3 box_;
  double diagonal_ = 0.0;
  double probe_ = 0.0;
  std::vector<std::uint32_t> component_;
  std::vector<State> state_;
  std::vector<Sample> boundary_samples_;
  std::vector<std::vector<std::uint32_t>> by_component_;  // boundary sample ids per component
  SolidInputInfo info_;
  double cell_ = 1.0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
  mesh_queries::CreaseIndex grooves_;
  mesh_queries::CreaseIndex crossings_;  // every crossing curve on the boundary
  static thread_local std::vector<int> gap_winding_;  // scratch of all_hits
};

thread_local std::vector<int> SolidOracle::gap_winding_;

}  // namespace

std::unique_ptr<SolidSurfaceOracle> make_solid_oracle(TriangleMesh oriented,
                                                      const SolidOracleOptions& options) {
  return std::make_unique<SolidOracle>(std::move(oriented), options);
}

}  // namespace rdmesh
