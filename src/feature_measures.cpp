// Distances from an input's feature curves to an output's edges (rdmesh/feature_measures.h).
// No CGAL: the curves come from detect_features, the output's edges go into a hashed uniform
// grid, and each sample's nearest edge is found by searching the grid ring by ring around
// the sample's cell.

#include "rdmesh/feature_measures.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include "rdmesh/errors.h"
#include "threads.h"

namespace rdmesh {
namespace {

/// More samples than this is a spacing far too small for the curves (about 20 s of queries
/// on one core at the 5 M/s the grid answers on the shared meshes), not a measurement.
constexpr double kMaxSamples = 1e8;

/// Samples per block of the parallel loop: the blocks are fixed (not the scheduler's), so
/// the sum behind the mean is added in one order whatever the number of threads.
constexpr std::size_t kBlock = 4096;

void validate_output(const TriangleMesh& mesh, const char* who) {
  const char* which = "output";
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!is_finite(mesh.vertices[v]))
      throw InvalidInputError(std::string(who) + ": vertex " + std::to_string(v) + " of the " +
                                  which + " has a non-finite coordinate",
                              -1, static_cast<std::int64_t>(v));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (const std::uint32_t v : mesh.triangles[t])
      if (v >= mesh.vertices.size())
        throw InvalidInputError(std::string(who) + ": triangle " + std::to_string(t) +
                                    " of the " + which + " uses vertex " + std::to_string(v) +
                                    ", but it has " + std::to_string(mesh.vertices.size()) +
                                    " vertices",
                                static_cast<std::int64_t>(t), v);
}

void validate_spacing(double spacing, const char* who) {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw InvalidInputError(std::string(who) + ": spacing must be positive and finite, got " +
                            std::to_string(spacing));
}

// The output's edges in a hashed uniform grid. Each edge is registered in every cell its
// pieces' bounding boxes touch (pieces no longer than a cell, so at most 2 × 2 × 2 cells
// each); nearest() then searches the cells ring by ring (Chebyshev distance in cells from
// the query's cell) and stops once the best distance found is at most the distance any
// unsearched cell could have: a cell r + 1 rings out lies more than r cells away along
// one axis, so after ring r every edge not yet seen is farther than r × cell.
class EdgeGrid {
 public:
  explicit EdgeGrid(const TriangleMesh& mesh) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    edges.reserve(3 * mesh.triangles.size());
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    if (edges.empty()) return;
    Box3 box;
    double total = 0.0;
    for (const auto& [a, b] : edges) {
      segments_.push_back({mesh.vertices[a], mesh.vertices[b]});
      box.extend(mesh.vertices[a]);
      box.extend(mesh.vertices[b]);
      total += distance(mesh.vertices[a], mesh.vertices[b]);
    }
    origin_ = box.min;
    // Cells as long as the mean edge: a sample on the surface has its nearest edge within
    // a cell or two, so the search stops after the first ring. At least 2^-21 of the box
    // (21-bit cell coordinates) and a millionth of its diagonal (all edges of zero length).
    const Vec3 extent = box.max - box.min;
    cell_ = std::max({total / static_cast<double>(segments_.size()), 1e-6 * box.diagonal(),
                      extent.x / kMaxCellsPerAxis, extent.y / kMaxCellsPerAxis,
                      extent.z / kMaxCellsPerAxis});
    if (!(cell_ > 0.0)) cell_ = 1.0;  // every edge at one point
    for (int k = 0; k < 3; ++k)
      n_[k] = static_cast<std::int64_t>(std::floor(extent[k] / cell_)) + 1;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;
    const double pad = 1e-9 * cell_;  // rounding of the pieces' ends
    for (std::uint32_t s = 0; s < segments_.size(); ++s) {
      const auto& [a, b] = segments_[s];
      const auto pieces =
          static_cast<std::size_t>(std::max(1.0, std::ceil(distance(a, b) / cell_)));
      for (std::size_t i = 0; i < pieces; ++i) {
        const Vec3 p = a + (static_cast<double>(i) / static_cast<double>(pieces)) * (b - a);
        const Vec3 q = i + 1 == pieces
                           ? b
                           : a + (static_cast<double>(i + 1) / static_cast<double>(pieces)) * (b - a);
        const Vec3 lo{std::min(p.x, q.x) - pad, std::min(p.y, q.y) - pad, std::min(p.z, q.z) - pad};
        const Vec3 hi{std::max(p.x, q.x) + pad, std::max(p.y, q.y) + pad, std::max(p.z, q.z) + pad};
        const auto c0 = clamped_cell(lo), c1 = clamped_cell(hi);
        for (std::int64_t x = c0[0]; x <= c1[0]; ++x)
          for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
            for (std::int64_t z = c0[2]; z <= c1[2]; ++z) entries.emplace_back(pack(x, y, z), s);
      }
    }
    std::sort(entries.begin(), entries.end());
    entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
    items_.reserve(entries.size());
    for (std::size_t i = 0; i < entries.size();) {
      std::size_t j = i;
      while (j < entries.size() && entries[j].first == entries[i].first) items_.push_back(entries[j++].second);
      cells_.emplace(entries[i].first, std::make_pair(static_cast<std::uint32_t>(i),
                                                      static_cast<std::uint32_t>(j)));
      i = j;
    }
  }

  bool empty() const { return segments_.empty(); }

  // The point of an edge nearest to p, and the squared distance; ties go to the edge first
  // in (lower vertex, higher vertex) order.
  std::pair<Vec3, double> nearest(const Vec3& p) const {
    std::array<std::int64_t, 3> c{};
    std::int64_t first_ring = 0, last_ring = 0;
    for (int k = 0; k < 3; ++k) {
      const double f = std::floor((p[k] - origin_[k]) / cell_);
      if (!(std::fabs(f) < kFarCells)) return nearest_by_scan(p);
      c[k] = static_cast<std::int64_t>(f);
      first_ring = std::max({first_ring, -c[k], c[k] - (n_[k] - 1)});
      last_ring = std::max({last_ring, c[k], n_[k] - 1 - c[k]});
    }
    Best best;
    for (std::int64_t r = first_ring; r <= last_ring; ++r) {
      visit_ring(c, r, p, best);
      if (best.found && best.d2 <= square(static_cast<double>(r) * cell_)) break;
    }
    return {best.point, best.d2};
  }

 private:
  static constexpr double kMaxCellsPerAxis = double(1 << 21) - 2.0;
  // A query this many cells from the grid is searched by a scan of every edge instead (its
  // cell coordinates would not fit the ring arithmetic; no sample of a real input is there).
  static constexpr double kFarCells = 1e15;

  struct Best {
    Vec3 point;
    double d2 = std::numeric_limits<double>::infinity();
    std::uint32_t segment = 0;
    bool found = false;
  };

  static double square(double x) { return x * x; }
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>(x) << 42 | static_cast<std::uint64_t>(y) << 21 |
           static_cast<std::uint64_t>(z);
  }
  std::array<std::int64_t, 3> clamped_cell(const Vec3& p) const {
    std::array<std::int64_t, 3> c{};
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp<std::int64_t>(
          static_cast<std::int64_t>(std::floor((p[k] - origin_[k]) / cell_)), 0, n_[k] - 1);
    return c;
  }

  void consider(std::uint32_t s, const Vec3& p, Best& best) const {
    const Vec3 q = closest_point_on_segment(p, segments_[s][0], segments_[s][1]);
    const double d2 = squared_distance(p, q);
    if (!best.found || d2 < best.d2 || (d2 == best.d2 && s < best.segment)) {
      best = {q, d2, s, true};
    }
  }

  void visit_cell(std::int64_t x, std::int64_t y, std::int64_t z, const Vec3& p, Best& best) const {
    const auto it = cells_.find(pack(x, y, z));
    if (it == cells_.end()) return;
    for (std::uint32_t i = it->second.first; i < it->second.second; ++i) consider(items_[i], p, best);
  }

  // The cells at Chebyshev distance exactly r from c, those inside the grid.
  void visit_ring(const std::array<std::int64_t, 3>& c, std::int64_t r, const Vec3& p,
                  Best& best) const {
    const auto lo = [&](int k) { return std::max<std::int64_t>(c[k] - r, 0); };
    const auto hi = [&](int k) { return std::min<std::int64_t>(c[k] + r, n_[k] - 1); };
    for (std::int64_t x = lo(0); x <= hi(0); ++x)
      for (std::int64_t y = lo(1); y <= hi(1); ++y) {
        if (std::abs(x - c[0]) == r || std::abs(y - c[1]) == r) {
          for (std::int64_t z = lo(2); z <= hi(2); ++z) visit_cell(x, y, z, p, best);
        } else {
          for (const std::int64_t z : {c[2] - r, c[2] + r}) {
            if (z >= 0 && z < n_[2]) visit_cell(x, y, z, p, best);
            if (r == 0) break;
          }
        }
      }
  }

  std::pair<Vec3, double> nearest_by_scan(const Vec3& p) const {
    Best best;
    for (std::uint32_t s = 0; s < segments_.size(); ++s) consider(s, p, best);
    return {best.point, best.d2};
  }

  std::vector<std::array<Vec3, 2>> segments_;
  Vec3 origin_;
  double cell_ = 1.0;
  std::int64_t n_[3] = {0, 0, 0};
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> cells_;
  std::vector<std::uint32_t> items_;  // segment ids, cell by cell
};

// The part of the result one block of samples contributes.
struct Partial {
  double sum = 0.0;
  double max = -1.0;
  std::size_t count = 0;
  Vec3 max_at, max_nearest;
  void add(const Vec3& sample, const std::pair<Vec3, double>& nearest) {
    const double d = std::sqrt(nearest.second);
    sum += d;
    ++count;
    if (d > max) {
      max = d;
      max_at = sample;
      max_nearest = nearest.first;
    }
  }
};

// Samples the segments (each at most `spacing` apart, its ends excluded) and the points
// `ends` (distinct), and measures each against the grid of `output`'s edges.
CurveDistance measure(const std::vector<std::array<Vec3, 2>>& segments, std::vector<Vec3> ends,
                      const TriangleMesh& output, double spacing, int threads, const char* who) {
  CurveDistance out;
  out.segments = segments.size();
  std::sort(ends.begin(), ends.end(), [](const Vec3& a, const Vec3& b) {
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
  });
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  // Sample k of segment s is global sample first[s] + k - 1, for k in [1, pieces).
  std::vector<std::size_t> first(segments.size() + 1, 0);
  double total = static_cast<double>(ends.size());
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const double length = distance(segments[s][0], segments[s][1]);
    out.length += length;
    const double pieces = std::max(1.0, std::ceil(length / spacing));
    total += pieces - 1.0;
    if (total > kMaxSamples)
      throw InvalidInputError(std::string(who) + ": spacing " + std::to_string(spacing) +
                              " is too small for curves of total length over " +
                              std::to_string(out.length) + " (more than 1e8 samples)");
    first[s + 1] = first[s] + static_cast<std::size_t>(pieces) - 1;
  }
  const std::size_t interior = first.back();
  out.samples = ends.size() + interior;
  if (out.samples == 0) return out;
  const EdgeGrid grid(output);
  if (grid.empty()) {
    out.mean = out.max = std::numeric_limits<double>::infinity();
    out.max_at = ends.empty() ? segments[0][0] : ends[0];
    out.max_nearest = out.max_at;
    return out;
  }

  const std::size_t blocks = (out.samples + kBlock - 1) / kBlock;
  std::vector<Partial> partial(blocks);
  in_arena(threads, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t b = range.begin(); b != range.end(); ++b) {
        const std::size_t lo = b * kBlock, hi = std::min(out.samples, lo + kBlock);
        Partial& part = partial[b];
        // Interior samples first (global ids [0, interior)), then the ends.
        std::size_t s = static_cast<std::size_t>(
            std::upper_bound(first.begin(), first.end(), lo) - first.begin()) - 1;
        for (std::size_t i = lo; i < hi; ++i) {
          Vec3 p;
          if (i < interior) {
            while (first[s + 1] <= i) ++s;
            const auto& [a, z] = segments[s];
            const double pieces = static_cast<double>(first[s + 1] - first[s] + 1);
            p = a + (static_cast<double>(i - first[s] + 1) / pieces) * (z - a);
          } else {
            p = ends[i - interior];
          }
          part.add(p, grid.nearest(p));
        }
      }
    });
    return 0;
  });
  double sum = 0.0;
  out.max = -1.0;
  for (const Partial& part : partial) {
    sum += part.sum;
    if (part.max > out.max) {
      out.max = part.max;
      out.max_at = part.max_at;
      out.max_nearest = part.max_nearest;
    }
  }
  out.mean = sum / static_cast<double>(out.samples);
  return out;
}

// curve_distance, its errors named as `who`'s.
CurveDistance distance_from_polylines(const std::vector<Polyline>& curves,
                                      const TriangleMesh& output, double spacing, int threads,
                                      const char* who) {
  validate_spacing(spacing, who);
  validate_output(output, who);
  std::vector<std::array<Vec3, 2>> segments;
  std::vector<Vec3> ends;
  for (std::size_t c = 0; c < curves.size(); ++c)
    for (std::size_t k = 0; k < curves[c].size(); ++k) {
      const Vec3& p = curves[c][k];
      if (!is_finite(p))
        throw InvalidInputError(std::string(who) + ": point " + std::to_string(k) +
                                " of polyline " + std::to_string(c) + " is not finite");
      ends.push_back(p);
      if (k > 0 && p != curves[c][k - 1]) segments.push_back({curves[c][k - 1], p});
    }
  return measure(segments, std::move(ends), output, spacing, threads, who);
}

}  // namespace

CurveDistance crease_distance(const TriangleMesh& input, double angle_deg,
                              const TriangleMesh& output, double spacing, int threads) {
  constexpr const char* who = "crease_distance";
  validate_spacing(spacing, who);  // before the creases are looked for
  validate_output(output, who);
  FeatureOptions options;
  options.angle_deg = angle_deg;
  return distance_from_polylines(
      curve_polylines(detect_features(input, options), FeatureCurve::Kind::Sharp), output,
      spacing, threads, who);
}

CurveDistance curve_distance(const std::vector<Polyline>& curves, const TriangleMesh& output,
                             double spacing, int threads) {
  return distance_from_polylines(curves, output, spacing, threads, "curve_distance");
}

std::vector<Polyline> curve_polylines(const FeatureSet& features) {
  std::vector<Polyline> out;
  for (const FeatureCurve& c : features.curves) {
    Polyline& line = out.emplace_back();
    for (const std::uint32_t v : c.vertices) line.push_back(features.mesh.vertices[v]);
  }
  return out;
}

std::vector<Polyline> curve_polylines(const FeatureSet& features, FeatureCurve::Kind kind) {
  std::vector<Polyline> all = curve_polylines(features), out;
  for (std::size_t c = 0; c < all.size(); ++c)
    if (features.curves[c].kind == kind) out.push_back(std::move(all[c]));
  return out;
}

}  // namespace rdmesh
