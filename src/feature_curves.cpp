// The feature curves as the refinement protects them (see feature_curves.h).

#include "feature_curves.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "rdmesh/errors.h"

namespace rdmesh {

namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return static_cast<std::uint64_t>(a) << 32 | b;
}

// The point at arclength `at` along the polyline `points` whose arclengths are `s`.
Vec3 point_along(const std::vector<Vec3>& points, const std::vector<double>& s, double at) {
  if (at <= 0.0) return points.front();
  if (at >= s.back()) return points.back();
  const std::size_t k = static_cast<std::size_t>(
      std::upper_bound(s.begin(), s.end(), at) - s.begin());  // s[k-1] <= at < s[k]
  const double t = (at - s[k - 1]) / (s[k] - s[k - 1]);
  return points[k - 1] + t * (points[k] - points[k - 1]);
}

// The angle of `patch` in a corner's (patch, angle) list ascending by patch; 180 when absent.
double angle_along(const std::vector<std::pair<std::uint32_t, double>>& patch_angle_deg, std::uint32_t patch) {
  const auto it = std::lower_bound(patch_angle_deg.begin(), patch_angle_deg.end(), patch,
                                   [](const auto& e, std::uint32_t q) { return e.first < q; });
  return it != patch_angle_deg.end() && it->first == patch ? it->second : 180.0;
}

}  // namespace

std::vector<CornerShape> corner_shapes(const FeatureSet& features, double size) {
  const TriangleMesh& mesh = features.mesh;
  std::unordered_map<std::uint32_t, std::uint32_t> corner_of;  // input vertex -> corner index
  for (const std::uint32_t v : features.corners)
    corner_of.emplace(v, static_cast<std::uint32_t>(corner_of.size()));
  std::vector<CornerShape> shapes(features.corners.size());
  // Each curve as points and arclengths.
  std::vector<std::vector<Vec3>> points(features.curves.size());
  std::vector<std::vector<double>> s(features.curves.size());
  for (std::uint32_t c = 0; c < features.curves.size(); ++c) {
    for (const std::uint32_t v : features.curves[c].vertices) {
      const Vec3& p = mesh.vertices[v];
      s[c].push_back(points[c].empty() ? 0.0 : s[c].back() + distance(points[c].back(), p));
      points[c].push_back(p);
    }
    if (points[c].size() < 2 || !(s[c].back() > 0.0)) continue;
    const std::vector<std::uint32_t>& v = features.curves[c].vertices;
    if (const auto it = corner_of.find(v.front()); it != corner_of.end()) shapes[it->second].ends.emplace_back(c, true);
    if (const auto it = corner_of.find(v.back()); it != corner_of.end()) shapes[it->second].ends.emplace_back(c, false);
  }
  for (std::uint32_t k = 0; k < shapes.size(); ++k) {
    CornerShape& shape = shapes[k];
    shape.reach = FeatureCurves::kCornerReach * size;
    for (const auto& [c, at_start] : shape.ends) shape.reach = std::min(shape.reach, s[c].back() / 3.0);
    const Vec3& o = mesh.vertices[features.corners[k]];
    for (std::size_t i = 0; i < shape.ends.size(); ++i)
      for (std::size_t j = i + 1; j < shape.ends.size(); ++j) {
        const auto [ci, i_start] = shape.ends[i];
        const auto [cj, j_start] = shape.ends[j];
        const std::vector<std::uint32_t>& pi = features.curves[ci].patches;
        const std::vector<std::uint32_t>& pj = features.curves[cj].patches;
        std::vector<std::uint32_t> common;
        for (const std::uint32_t p : pi)
          if (std::binary_search(pj.begin(), pj.end(), p)) common.push_back(p);
        if (common.empty()) continue;
        // At a third of the reach, and along the curves' first input edges (their tangents
        // at the corner): a crease that bends away from its neighbour makes its smallest
        // angle right at the corner, where the facets fan.
        const double r = shape.reach / 3.0;
        const auto along = [&](std::uint32_t c, bool at_start, double d) {
          return normalized(point_along(points[c], s[c], at_start ? d : s[c].back() - d) - o);
        };
        const auto first = [&](std::uint32_t c, bool at_start) {
          return std::min(r, at_start ? s[c][1] : s[c].back() - s[c][s[c].size() - 2]);
        };
        double angle = 180.0;
        for (const auto& [di, dj] : {std::pair{along(ci, i_start, r), along(cj, j_start, r)},
                                     std::pair{along(ci, i_start, first(ci, i_start)),
                                               along(cj, j_start, first(cj, j_start))}})
          angle = std::min(angle, std::acos(std::clamp(dot(di, dj), -1.0, 1.0)) * 180.0 / 3.14159265358979323846);
        shape.min_angle_deg = std::min(shape.min_angle_deg, angle);
        for (const std::uint32_t p : common) {
          auto it = std::lower_bound(shape.patch_angle_deg.begin(), shape.patch_angle_deg.end(), p,
                                     [](const auto& e, std::uint32_t q) { return e.first < q; });
          if (it == shape.patch_angle_deg.end() || it->first != p) it = shape.patch_angle_deg.insert(it, {p, angle});
          else it->second = std::min(it->second, angle);
        }
      }
  }
  return shapes;
}

double CornerShape::angle_at(std::uint32_t patch) const { return angle_along(patch_angle_deg, patch); }

std::array<Vec3, 2> far_points_off_plane(const std::vector<Vec3>& points, const Box3& box) {
  const Vec3 a = points.front();
  Vec3 b = a, c = a;
  for (const Vec3& w : points)
    if (squared_distance(w, a) > squared_distance(b, a)) b = w;
  double best = -1.0;
  for (const Vec3& w : points) {
    const double d = squared_norm(cross(b - a, w - a));
    if (d > best) {
      best = d;
      c = w;
    }
  }
  const Vec3 n = normalized(cross(b - a, c - a));
  // Ten diagonals: far enough that no point of the patch is nearer to them than to its
  // own points, near enough that the triangulation's circumcentres stay well conditioned.
  const double reach = 10.0 * box.diagonal();
  return {box.center() + reach * n, box.center() - reach * n};
}

FeatureCurves::FeatureCurves(const FeatureSet& features, double size, const SizeField* field,
                             double chord)
    : size_(size), chord_(std::max(kChord * size, chord)) {
  const TriangleMesh& mesh = features.mesh;
  if (!(size > 0.0)) throw InvalidInputError("feature curves: the size must be positive");
  // The sides of each patch along each curve, from the triangles at its first edge.
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> first_edges;  // -> curves
  for (std::uint32_t c = 0; c < features.curves.size(); ++c) {
    const auto& v = features.curves[c].vertices;
    if (v.size() >= 2) first_edges[edge_key(v[0], v[1])].push_back(c);
  }
  std::vector<std::map<std::uint32_t, int>> sides(features.curves.size());
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto it = first_edges.find(edge_key(mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3]));
      if (it == first_edges.end()) continue;
      for (const std::uint32_t c : it->second) ++sides[c][features.triangle_patch[t]];
    }
  // The corners, with the curves that end at each, their reach and smallest angle.
  std::vector<CornerShape> shapes = corner_shapes(features, size);
  std::vector<int> start_corner(features.curves.size(), -1), end_corner(features.curves.size(), -1);
  for (std::uint32_t k = 0; k < shapes.size(); ++k) {
    for (const auto& [c, at_start] : shapes[k].ends) (at_start ? start_corner : end_corner)[c] = static_cast<int>(k);
    Corner corner;
    corner.sample = static_cast<std::uint32_t>(samples_.size());
    corner.ends = std::move(shapes[k].ends);
    corner.min_angle_deg = shapes[k].min_angle_deg;
    corner.patch_angle_deg = shapes[k].patch_angle_deg;
    corner.reach = shapes[k].reach;
    samples_.push_back({mesh.vertices[features.corners[k]], static_cast<int>(k), {}});
    corners_.push_back(std::move(corner));
  }
  patch_bounds_.resize(features.patches.size());
  Box3 box = bounding_box(mesh);
  origin_ = box.min;
  cell_ = size;
  for (std::uint32_t c = 0; c < features.curves.size(); ++c) {
    const FeatureCurve& fc = features.curves[c];
    Curve curve;
    curve.closed = fc.closed;
    curve.patches = fc.patches;
    for (const std::uint32_t v : fc.vertices) {
      const Vec3& p = mesh.vertices[v];
      curve.s.push_back(curve.points.empty() ? 0.0 : curve.s.back() + distance(curve.points.back(), p));
      curve.points.push_back(p);
    }
    if (curve.points.size() < 2 || !(curve.s.back() > 0.0)) {
      curves_.push_back(std::move(curve));  // a degenerate curve: no samples of its own
      continue;
    }
    curve.start_corner = start_corner[c];
    curve.end_corner = end_corner[c];
    for (const std::uint32_t p : curve.patches) {
      const auto it = sides[c].find(p);
      const int n = it == sides[c].end() ? 1 : std::min(it->second, 2);
      curve.sides.push_back({c, n});
      patch_bounds_[p].push_back({c, n});
    }
    curves_.push_back(std::move(curve));
  }
  // The first samples: corners, each corner's shell at its reach on every curve there, then
  // each curve uniformly between, at most kSpacing × ε apart.
  for (std::uint32_t c = 0; c < curves_.size(); ++c) {
    Curve& curve = curves_[c];
    if (curve.points.size() < 2 || !(length(curve) > 0.0)) continue;
    // With a size field, the curve's smallest size at its input vertices: a facet on a curve
    // edge has a ball of radius at least half the edge, which must be within ε(x) there.
    double curve_size = size;
    if (field)
      for (const Vec3& p : curve.points) curve_size = std::min(curve_size, field->at(p));
    const double spacing = kSpacing * curve_size;
    const double L = length(curve);
    double lo = 0.0, hi = L;
    if (curve.start_corner >= 0) {
      const Corner& k = corners_[curve.start_corner];
      curve.samples.emplace(0.0, k.sample);
      samples_[k.sample].along.emplace_back(c, 0.0);
      if (const auto s = at_distance(curve, 0.0, L, k.reach)) {
        lo = *s;
        curve.samples.emplace(lo, add_sample(point_at(curve, lo), c, lo));
      }
    }
    if (curve.end_corner >= 0) {
      const Corner& k = corners_[curve.end_corner];
      curve.samples.emplace(L, k.sample);
      samples_[k.sample].along.emplace_back(c, L);
      if (const auto s = at_distance(curve, L, lo, k.reach)) {
        hi = *s;
        curve.samples.emplace(hi, add_sample(point_at(curve, hi), c, hi));
      }
    }
    if (curve.start_corner < 0 && curve.closed) {
      // A loop without a corner: at least three samples, the first at the polyline's start.
      const std::size_t n = std::max<std::size_t>(3, static_cast<std::size_t>(std::ceil(L / spacing)));
      for (std::size_t k = 0; k < n; ++k) {
        const double s = L * static_cast<double>(k) / static_cast<double>(n);
        curve.samples.emplace(s, add_sample(point_at(curve, s), c, s));
      }
      continue;
    }
    if (curve.start_corner < 0) {  // an open curve without a corner at an end (cannot happen:
      curve.samples.emplace(0.0, add_sample(point_at(curve, 0.0), c, 0.0));  // its ends are corners)
    }
    if (curve.end_corner < 0) curve.samples.emplace(L, add_sample(point_at(curve, L), c, L));
    const double gap = hi - lo;
    const std::size_t n = static_cast<std::size_t>(std::ceil(gap / spacing));
    for (std::size_t k = 1; k < n; ++k) {
      const double s = lo + gap * static_cast<double>(k) / static_cast<double>(n);
      curve.samples.emplace(s, add_sample(point_at(curve, s), c, s));
    }
  }
  for (std::uint32_t c = 0; c < curves_.size(); ++c) {
    const std::vector<std::uint32_t> ch = chain(c);
    for (std::size_t k = 0; k + 1 < ch.size(); ++k) add_ball(c, ch[k], ch[k + 1]);
  }
  for (const Corner& k : corners_) sample_grid_[cell_key(samples_[k.sample].p, 0, 0, 0)].push_back(k.sample);
  for (std::uint32_t c = 0; c < curves_.size(); ++c) refine_chords(c);
  separate(0, 0);
  splits_ = 0;  // the first sample's refinement is not a split
}

const std::vector<FeatureCurves::Bound>& FeatureCurves::bounds(std::uint32_t patch) const {
  static const std::vector<Bound> none;
  return patch < patch_bounds_.size() ? patch_bounds_[patch] : none;
}

Vec3 FeatureCurves::point_at(const Curve& c, double s) const { return point_along(c.points, c.s, s); }

std::optional<double> FeatureCurves::at_distance(const Curve& c, double from, double towards,
                                                 double r) const {
  // Walk the polyline's vertices between the two arclengths; the first segment where the
  // distance from the point at `from` passes r holds the answer (by bisection on it).
  const Vec3 o = point_at(c, from);
  const bool forward = towards > from;
  std::vector<double> stops{from};
  for (const double s : c.s)
    if (forward ? (s > from && s < towards) : (s < from && s > towards)) stops.push_back(s);
  if (!forward) std::sort(stops.begin() + 1, stops.end(), std::greater<>());
  stops.push_back(towards);
  for (std::size_t k = 0; k + 1 < stops.size(); ++k) {
    double a = stops[k], b = stops[k + 1];
    if (distance(point_at(c, b), o) < r) continue;
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (a + b);
      (distance(point_at(c, m), o) < r ? a : b) = m;
    }
    const double s = 0.5 * (a + b);
    if (forward ? (s <= from || s >= towards) : (s >= from || s <= towards)) return std::nullopt;
    return s;
  }
  return std::nullopt;
}

std::uint32_t FeatureCurves::add_sample(const Vec3& p, std::uint32_t curve, double s) {
  samples_.push_back({p, -1, {{curve, s}}});
  const auto k = static_cast<std::uint32_t>(samples_.size() - 1);
  sample_grid_[cell_key(p, 0, 0, 0)].push_back(k);
  return k;
}

double FeatureCurves::arclength(std::uint32_t k, std::uint32_t c, bool end) const {
  double best = -1.0;
  for (const auto& [curve, s] : samples_[k].along)
    if (curve == c) {
      if (best < 0.0 || (end ? s > best : s < best)) best = s;
    }
  if (end && best == 0.0 && curves_[c].closed && curves_[c].start_corner < 0) return length(curves_[c]);
  return best;
}

void FeatureCurves::add_ball(std::uint32_t curve, std::uint32_t a, std::uint32_t b) {
  const Curve& c = curves_[curve];
  const double sa = arclength(a, curve);
  double sb = arclength(b, curve, true);
  if (sb <= sa) sb = length(c);  // the closing edge of a loop
  const Vec3 m = point_at(c, 0.5 * (sa + sb));
  const double radius = std::max(distance(m, samples_[a].p), distance(m, samples_[b].p));
  const std::uint32_t id = static_cast<std::uint32_t>(balls_.size());
  balls_.push_back({{curve, a, b}, m, radius, true});
  ball_of_edge_[(static_cast<std::uint64_t>(curve) << 44) ^ edge_key(a, b)] = id;
  const auto cell = [&](double x, double o) { return static_cast<long>(std::floor((x - o) / cell_)); };
  for (long x = cell(m.x - radius, origin_.x); x <= cell(m.x + radius, origin_.x); ++x)
    for (long y = cell(m.y - radius, origin_.y); y <= cell(m.y + radius, origin_.y); ++y)
      for (long z = cell(m.z - radius, origin_.z); z <= cell(m.z + radius, origin_.z); ++z)
        grid_[static_cast<std::uint64_t>(x & 0x1FFFFF) << 42 | static_cast<std::uint64_t>(y & 0x1FFFFF) << 21 |
              static_cast<std::uint64_t>(z & 0x1FFFFF)]
            .push_back(id);
}

void FeatureCurves::kill_ball(std::uint32_t curve, std::uint32_t a, std::uint32_t b) {
  const auto it = ball_of_edge_.find((static_cast<std::uint64_t>(curve) << 44) ^ edge_key(a, b));
  if (it == ball_of_edge_.end()) return;
  balls_[it->second].alive = false;
  ball_of_edge_.erase(it);
}

std::uint64_t FeatureCurves::cell_key(const Vec3& p, int dx, int dy, int dz) const {
  const long x = static_cast<long>(std::floor((p.x - origin_.x) / cell_)) + dx;
  const long y = static_cast<long>(std::floor((p.y - origin_.y) / cell_)) + dy;
  const long z = static_cast<long>(std::floor((p.z - origin_.z) / cell_)) + dz;
  return static_cast<std::uint64_t>(x & 0x1FFFFF) << 42 | static_cast<std::uint64_t>(y & 0x1FFFFF) << 21 |
         static_cast<std::uint64_t>(z & 0x1FFFFF);
}

std::vector<std::uint32_t> FeatureCurves::chain(std::uint32_t curve) const {
  const Curve& c = curves_[curve];
  std::vector<std::uint32_t> out;
  for (const auto& [s, k] : c.samples) out.push_back(k);
  if (c.closed && c.start_corner < 0 && !out.empty()) out.push_back(out.front());
  return out;
}

std::vector<std::uint32_t> FeatureCurves::patch_samples(std::uint32_t patch) const {
  std::vector<std::uint32_t> out;
  for (const Bound& b : bounds(patch))
    for (const auto& [s, k] : curves_[b.curve].samples) out.push_back(k);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<std::uint32_t> FeatureCurves::sample_patches(std::uint32_t sample) const {
  std::vector<std::uint32_t> out;
  for (const auto& [c, s] : samples_[sample].along)
    out.insert(out.end(), curves_[c].patches.begin(), curves_[c].patches.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void FeatureCurves::neighbours(std::uint32_t patch, std::uint32_t sample,
                               std::vector<std::pair<std::uint32_t, int>>& out) const {
  out.clear();
  const std::vector<Bound>& along = bounds(patch);
  for (const auto& [c, s] : samples_[sample].along) {
    const auto b = std::lower_bound(along.begin(), along.end(), c,
                                    [](const Bound& x, std::uint32_t y) { return x.curve < y; });
    if (b == along.end() || b->curve != c) continue;
    const Curve& curve = curves_[c];
    const bool loop = curve.closed && curve.start_corner < 0;
    const auto it = curve.samples.find(s);
    if (it == curve.samples.end()) continue;
    // The sample before and after this one along the curve.
    if (it != curve.samples.begin()) out.emplace_back(std::prev(it)->second, b->sides);
    else if (loop) out.emplace_back(std::prev(curve.samples.end())->second, b->sides);
    if (std::next(it) != curve.samples.end()) out.emplace_back(std::next(it)->second, b->sides);
    else if (loop) out.emplace_back(curve.samples.begin()->second, b->sides);
  }
  std::sort(out.begin(), out.end());
  // Two curves between the same samples: the edge carries the sides of both.
  std::size_t w = 0;
  for (std::size_t r = 0; r < out.size(); ++r) {
    if (w > 0 && out[w - 1].first == out[r].first) {
      out[w - 1].second += out[r].second;
      continue;
    }
    out[w++] = out[r];
  }
  out.resize(w);
}

int FeatureCurves::expected_facets(std::uint32_t patch, std::uint32_t a, std::uint32_t b) const {
  int sides = 0;
  for (const Edge& e : edges_between(patch, a, b))
    for (const Bound& x : bounds(patch))
      if (x.curve == e.curve) sides += x.sides;
  return sides > 0 ? sides : 2;
}

std::optional<FeatureCurves::Edge> FeatureCurves::edge(std::uint32_t curve, std::uint32_t a,
                                                       std::uint32_t b) const {
  const auto it = ball_of_edge_.find((static_cast<std::uint64_t>(curve) << 44) ^ edge_key(a, b));
  if (it == ball_of_edge_.end()) return std::nullopt;
  return balls_[it->second].e;
}

std::vector<FeatureCurves::Edge> FeatureCurves::edges_between(std::uint32_t patch, std::uint32_t a,
                                                              std::uint32_t b) const {
  std::vector<Edge> out;
  for (const auto& [c, s] : samples_[a].along) {
    bool along = false;
    for (const Bound& x : bounds(patch)) along |= x.curve == c;
    if (!along) continue;
    if (const auto e = edge(c, a, b)) {
      bool seen = false;
      for (const Edge& f : out) seen |= f.curve == e->curve;
      if (!seen) out.push_back(*e);
    }
  }
  return out;
}

std::optional<FeatureCurves::Edge> FeatureCurves::protecting(std::uint32_t patch, const Vec3& p) const {
  const auto it = grid_.find(cell_key(p, 0, 0, 0));
  if (it == grid_.end()) return std::nullopt;
  const std::vector<Bound>& along = bounds(patch);
  std::optional<Edge> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const std::uint32_t id : it->second) {
    const Ball& ball = balls_[id];
    if (!ball.alive) continue;
    const double d = distance(p, ball.centre);
    if (!(d < ball.radius) || d >= best_distance) continue;
    const bool on_patch = std::binary_search(
        along.begin(), along.end(), Bound{ball.e.curve, 0},
        [](const Bound& x, const Bound& y) { return x.curve < y.curve; });
    if (!on_patch) continue;
    best = ball.e;
    best_distance = d;
  }
  return best;
}

std::uint32_t FeatureCurves::insert_on(std::uint32_t curve, double s) {
  Curve& c = curves_[curve];
  const auto next = c.samples.upper_bound(s);
  const std::uint32_t before = next == c.samples.begin() ? std::prev(c.samples.end())->second
                                                         : std::prev(next)->second;
  const std::uint32_t after = next == c.samples.end() ? c.samples.begin()->second : next->second;
  const std::uint32_t k = add_sample(point_at(c, s), curve, s);
  c.samples.emplace(s, k);
  kill_ball(curve, before, after);
  add_ball(curve, before, k);
  add_ball(curve, k, after);
  return k;
}

std::vector<std::uint32_t> FeatureCurves::split(const Edge& e) {
  const std::size_t balls = balls_.size(), samples = samples_.size();
  std::vector<std::uint32_t> added = split_one(e);
  if (added.empty()) return added;
  const std::vector<std::uint32_t> more = separate(balls, samples);
  added.insert(added.end(), more.begin(), more.end());
  return added;
}

bool FeatureCurves::shares_patch(std::uint32_t curve, std::uint32_t sample) const {
  const std::vector<std::uint32_t>& mine = curves_[curve].patches;
  for (const auto& [c, s] : samples_[sample].along)
    for (const std::uint32_t p : curves_[c].patches)
      if (std::binary_search(mine.begin(), mine.end(), p)) return true;
  return false;
}

bool FeatureCurves::paired_at_corner(std::uint32_t curve, std::uint32_t sample) const {
  const Curve& c = curves_[curve];
  for (const int k : {c.start_corner, c.end_corner}) {
    if (k < 0) continue;
    const Corner& corner = corners_[k];
    if (sample == corner.sample) return true;
    if (distance(samples_[sample].p, samples_[corner.sample].p) > 2.0 * corner.reach) continue;
    for (const auto& [other, at_start] : corner.ends)
      for (const auto& [sc, s] : samples_[sample].along)
        if (sc == other) return true;
  }
  return false;
}

std::vector<std::uint32_t> FeatureCurves::separate(std::size_t first_ball, std::size_t first_sample) {
  std::vector<std::uint32_t> added;
  // The balls to look at: the new ones, and those near the new samples.
  std::vector<std::uint32_t> todo;
  for (std::size_t b = first_ball; b < balls_.size(); ++b) todo.push_back(static_cast<std::uint32_t>(b));
  for (std::size_t k = first_sample; k < samples_.size(); ++k) {
    const auto it = grid_.find(cell_key(samples_[k].p, 0, 0, 0));
    if (it != grid_.end()) todo.insert(todo.end(), it->second.begin(), it->second.end());
  }
  std::sort(todo.begin(), todo.end());
  todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
  for (std::size_t head = 0; head < todo.size(); ++head) {
    const Ball ball = balls_[todo[head]];
    if (!ball.alive) continue;
    bool holds = false;
    const auto cell = [&](double x, double o) { return static_cast<long>(std::floor((x - o) / cell_)); };
    for (long x = cell(ball.centre.x - ball.radius, origin_.x); x <= cell(ball.centre.x + ball.radius, origin_.x) && !holds; ++x)
      for (long y = cell(ball.centre.y - ball.radius, origin_.y); y <= cell(ball.centre.y + ball.radius, origin_.y) && !holds; ++y)
        for (long z = cell(ball.centre.z - ball.radius, origin_.z); z <= cell(ball.centre.z + ball.radius, origin_.z) && !holds; ++z) {
          const auto it = sample_grid_.find(static_cast<std::uint64_t>(x & 0x1FFFFF) << 42 |
                                            static_cast<std::uint64_t>(y & 0x1FFFFF) << 21 |
                                            static_cast<std::uint64_t>(z & 0x1FFFFF));
          if (it == sample_grid_.end()) continue;
          for (const std::uint32_t k : it->second) {
            if (k == ball.e.a || k == ball.e.b) continue;
            if (!(distance(samples_[k].p, ball.centre) < ball.radius)) continue;
            bool own = false;  // a sample of the ball's own curve: its chain, not another curve
            for (const auto& [c, s] : samples_[k].along) own |= c == ball.e.curve;
            if (own || !shares_patch(ball.e.curve, k) || paired_at_corner(ball.e.curve, k)) continue;
            holds = true;
            break;
          }
        }
    if (!holds) continue;
    const std::size_t balls = balls_.size();
    const std::vector<std::uint32_t> split = split_one(ball.e);
    added.insert(added.end(), split.begin(), split.end());
    for (std::size_t b = balls; b < balls_.size(); ++b) todo.push_back(static_cast<std::uint32_t>(b));
  }
  return added;
}

std::vector<std::uint32_t> FeatureCurves::split_one(const Edge& e) {
  if (!edge(e.curve, e.a, e.b)) return {};
  const Curve& c = curves_[e.curve];
  const double sa = arclength(e.a, e.curve);
  double sb = arclength(e.b, e.curve, true);
  if (sb <= sa) sb = length(c);
  if (sb - sa < kFloor * size_) return {};
  const bool a_corner = samples_[e.a].corner >= 0 && sa == 0.0;
  const bool b_corner = samples_[e.b].corner >= 0 && sb == length(c);
  std::vector<std::uint32_t> added;
  if (a_corner != b_corner) {
    // The corner's shell halves on every curve there.
    const Corner& k = corners_[samples_[a_corner ? e.a : e.b].corner];
    const Vec3 o = samples_[k.sample].p;  // a copy: insert_on below grows samples_
    const double r = 0.5 * distance(samples_[a_corner ? e.b : e.a].p, o);
    for (const auto& [curve, at_start] : k.ends) {
      const Curve& other = curves_[curve];
      // This end's first sample after the corner.
      const auto first = at_start ? std::next(other.samples.begin()) : std::prev(std::prev(other.samples.end()));
      if (first == other.samples.end() || first->second == k.sample) continue;
      if (!(distance(samples_[first->second].p, o) > r * (1.0 + 1e-9))) continue;
      const double from = at_start ? 0.0 : length(other);
      if (const auto s = at_distance(other, from, first->first, r)) added.push_back(insert_on(curve, *s));
    }
  } else {
    added.push_back(insert_on(e.curve, 0.5 * (sa + sb)));
  }
  splits_ += added.size();
  return added;
}

double FeatureCurves::chord_error(const Curve& c, double s0, double s1) const {
  const Vec3 a = point_at(c, s0), b = point_at(c, s1);
  double worst = 0.0;
  for (std::size_t k = 0; k < c.points.size(); ++k)
    if (c.s[k] > s0 && c.s[k] < s1)
      worst = std::max(worst, distance(c.points[k], closest_point_on_segment(c.points[k], a, b)));
  return worst;
}

void FeatureCurves::refine_chords(std::uint32_t curve) {
  // Splits until every edge of the curve is within chord_ of the input curve (or at the
  // floor). Splits at a corner also split the corner's other curves; they are looked at
  // when their turn comes, or were already within the bound.
  for (bool again = true; again;) {
    again = false;
    const std::vector<std::uint32_t> ch = chain(curve);
    const Curve& c = curves_[curve];
    for (std::size_t k = 0; k + 1 < ch.size(); ++k) {
      const double s0 = arclength(ch[k], curve);
      double s1 = arclength(ch[k + 1], curve, true);
      if (s1 <= s0) s1 = length(c);
      if (chord_error(c, s0, s1) <= chord_) continue;
      if (!split({curve, ch[k], ch[k + 1]}).empty()) again = true;
    }
  }
}

bool FeatureCurves::at_small_corner(const std::array<Vec3, 3>& points, double angle_deg,
                                    std::uint32_t patch) const {
  for (const Corner& k : corners_) {
    if (!(angle_along(k.patch_angle_deg, patch) < angle_deg)) continue;
    const Vec3& o = samples_[k.sample].p;
    const double reach = k.reach * (1.0 + 1e-9);
    if (distance(points[0], o) <= reach && distance(points[1], o) <= reach && distance(points[2], o) <= reach)
      return true;
  }
  return false;
}

std::size_t FeatureCurves::small_corners(double angle_deg) const {
  return static_cast<std::size_t>(std::count_if(corners_.begin(), corners_.end(), [&](const Corner& k) {
    return k.min_angle_deg < angle_deg;
  }));
}

}  // namespace rdmesh
