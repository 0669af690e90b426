#include "crease_protection.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rdmesh {

CreaseProtection::CreaseProtection(std::vector<std::vector<Vec3>> polylines, double spacing,
                                   double ratio)
    : spacing_(spacing), ratio_(ratio) {
  for (auto& line : polylines) {
    if (line.size() < 2) continue;
    Chain c;
    c.points = std::move(line);
    c.along.assign(c.points.size(), 0.0);
    for (std::size_t k = 1; k < c.points.size(); ++k)
      c.along[k] = c.along[k - 1] + distance(c.points[k - 1], c.points[k]);
    if (c.along.back() > 0.0) chains_.push_back(std::move(c));
  }
}

Vec3 CreaseProtection::point_at(const Chain& c, double s) const {
  const auto it = std::upper_bound(c.along.begin(), c.along.end(), s);
  if (it == c.along.begin()) return c.points.front();
  if (it == c.along.end()) return c.points.back();
  const std::size_t k = static_cast<std::size_t>(it - c.along.begin());
  const double len = c.along[k] - c.along[k - 1];
  const double t = len > 0.0 ? (s - c.along[k - 1]) / len : 0.0;
  return c.points[k - 1] + t * (c.points[k] - c.points[k - 1]);
}

std::uint64_t CreaseProtection::key(const Vec3& p, int dx, int dy, int dz) const {
  auto part = [&](double v, int d) {
    return static_cast<std::uint64_t>(static_cast<long>(std::floor(v / spacing_)) + d) & 0x1FFFFF;
  };
  return part(p.x, dx) | (part(p.y, dy) << 21) | (part(p.z, dz) << 42);
}

template <class F>
void CreaseProtection::near(const Vec3& p, F&& f) const {
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = grid_.find(key(p, dx, dy, dz));
        if (it == grid_.end()) continue;
        for (const std::uint32_t k : it->second) f(k);
      }
}

std::uint32_t CreaseProtection::add(const Vec3& p, std::uint32_t chain, double s) {
  const auto id = static_cast<std::uint32_t>(vertices_.size());
  double radius = ratio_ * spacing_;
  near(p, [&](std::uint32_t k) {
    const double d = distance(p, vertices_[k].p);
    radius = std::min(radius, ratio_ * d);
    vertices_[k].radius = std::min(vertices_[k].radius, ratio_ * d);
  });
  vertices_.push_back({p, chain, s, radius});
  grid_[key(p, 0, 0, 0)].push_back(id);
  chains_[chain].vertices.emplace(s, id);
  return id;
}

std::vector<Vec3> CreaseProtection::initial_points() {
  std::vector<Vec3> out;
  for (std::uint32_t c = 0; c < chains_.size(); ++c) {
    const double length = chains_[c].along.back();
    // A closed loop has three vertices at least.
    const bool closed = chains_[c].points.front() == chains_[c].points.back();
    const auto n = std::max<std::size_t>(closed ? 3 : 1, static_cast<std::size_t>(std::ceil(length / spacing_)));
    for (std::size_t k = 0; k <= n; ++k) {
      const double s = length * static_cast<double>(k) / static_cast<double>(n);
      const Vec3 p = k == n ? chains_[c].points.back() : point_at(chains_[c], s);
      bool crowded = false;
      near(p, [&](std::uint32_t j) {
        if (vertices_[j].chain != c && distance(p, vertices_[j].p) < 0.25 * spacing_) crowded = true;
        if (distance(p, vertices_[j].p) == 0.0) crowded = true;
      });
      if (crowded) continue;
      add(p, c, s);
      out.push_back(p);
    }
  }
  return out;
}

std::int64_t CreaseProtection::protecting(const Vec3& p) const {
  std::int64_t best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  near(p, [&](std::uint32_t k) {
    const double d = distance(p, vertices_[k].p);
    if (d < vertices_[k].radius && d < best_d) {
      best_d = d;
      best = k;
    }
  });
  return best;
}

std::vector<Vec3> CreaseProtection::split_around(const Vec3& p, std::int64_t k, double min_length) {
  std::vector<Vec3> out;
  const Vertex v = vertices_[static_cast<std::size_t>(k)];
  Chain& c = chains_[v.chain];
  const double length = c.along.back();
  const bool closed = c.points.front() == c.points.back();
  const auto it = c.vertices.find(v.s);
  // v's neighbours along the chain (around a closed one: arclengths beyond [0, length)).
  double s0 = 0.0, s1 = length;
  if (it != c.vertices.begin())
    s0 = std::prev(it)->first;
  else if (closed)
    s0 = c.vertices.rbegin()->first - length;
  if (std::next(it) != c.vertices.end())
    s1 = std::next(it)->first;
  else if (closed)
    s1 = c.vertices.begin()->first + length;
  if (closed && s1 <= s0) return out;  // v alone on its loop
  // p's nearest point on the chain, as an arclength in [s0, s1] when it lies there.
  double best_s = v.s, best_d = distance(p, v.p);
  for (std::size_t j = 0; j + 1 < c.points.size(); ++j) {
    const Vec3 q = closest_point_on_segment(p, c.points[j], c.points[j + 1]);
    const double d = distance(p, q);
    if (d < best_d) {
      best_d = d;
      best_s = c.along[j] + distance(c.points[j], q);
    }
  }
  if (closed && best_s < s0) best_s += length;
  if (closed && best_s > s1) best_s -= length;
  // Arclengths around a closed chain are taken into [0, length); a point on top of a crease
  // vertex (an arclength that rounds to one already there) is not added.
  const auto place = [&](double s) {
    if (closed) {
      s -= length * std::floor(s / length);
      if (s >= length) s = 0.0;
    }
    const auto at = c.vertices.lower_bound(s);
    if ((at != c.vertices.end() && at->first - s <= 0.5 * min_length) ||
        (at != c.vertices.begin() && s - std::prev(at)->first <= 0.5 * min_length))
      return;
    const Vec3 q = point_at(c, s);
    if (closed && (q == c.points.front()) && c.vertices.count(0.0)) return;
    add(q, v.chain, s);
    out.push_back(q);
  };
  // The projection itself when it is well inside an interval next to v; else the midpoints
  // of both intervals.
  if (best_s > s0 && best_s < s1) {
    const double lo = best_s >= v.s ? v.s : s0, hi = best_s >= v.s ? s1 : v.s;
    if (hi - lo > min_length && std::min(best_s - lo, hi - best_s) > 0.25 * (hi - lo)) {
      place(best_s);
      return out;
    }
  }
  if (v.s - s0 > min_length) place(0.5 * (s0 + v.s));
  if (s1 - v.s > min_length) place(0.5 * (v.s + s1));
  return out;
}

}  // namespace rdmesh
