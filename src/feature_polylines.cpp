// The user's polylines laid into the mesh (feature_polylines.h). The mesh is edited in
// place, one insertion at a time, so that a segment traced after another crosses the
// other's edges like any edge of the mesh and is split there: crossings need no case of
// their own. No CGAL; double precision with a distance tolerance (kPolylineOnSurface).

#include "feature_polylines.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "grid_key.h"
#include "rdmesh/errors.h"

namespace rdmesh {
namespace {

/// A trace longer than this many times its segment has gone the wrong way round, or round
/// the part: a circular arc is 1.57 times its chord over a half circle and 4 times it over
/// 290°, and a polyline meant to follow the surface has its points closer than that.
constexpr double kMaxTraceOverSegment = 4.0;

/// The cutting plane holds the segment and the mean of the unit normals at its ends; when
/// that mean has less than this across the segment (it runs within 3° of the segment, or the
/// two normals nearly cancel) the ends are on different sheets, the segment leaves the
/// surface straight away, and the plane would be a guess.
constexpr double kMinNormalAcrossSegment = 0.05;

/// A point given on an edge or a triangle up to rounding (this fraction of the diagonal)
/// keeps its coordinates, so that the curve ends exactly where the user said; one farther
/// off (within kPolylineOnSurface) is moved onto the surface.
constexpr double kGivenPointKept = 1e-15;

std::string point_text(const Vec3& p) {
  std::ostringstream s;
  s << std::setprecision(17) << '(' << p.x << ", " << p.y << ", " << p.z << ')';
  return s.str();
}

std::string number_text(double x) {
  std::ostringstream s;
  s << std::setprecision(3) << x;
  return s.str();
}

// The mesh being edited: the input's vertex-to-triangle lists, plus, for the vertices that
// gained triangles since, lists of those; a triangle that loses a vertex keeps its place in
// the vertex's list and is filtered out (a split only ever replaces a vertex of a triangle
// by a new one, so it never comes back).
class EditableMesh {
 public:
  explicit EditableMesh(const TriangleMesh& input)
      : mesh(input), base_vertices_(input.vertices.size()) {
    origin.resize(input.triangles.size());
    std::iota(origin.begin(), origin.end(), 0u);
    start_.assign(base_vertices_ + 1, 0);
    for (const auto& tri : input.triangles)
      for (const std::uint32_t v : tri) ++start_[v + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    incident_.resize(start_.back());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::uint32_t t = 0; t < input.triangles.size(); ++t)
      for (const std::uint32_t v : input.triangles[t]) incident_[fill[v]++] = t;
  }

  TriangleMesh mesh;
  std::vector<std::uint32_t> origin;
  std::set<std::array<std::uint32_t, 2>> user;

  bool has(std::uint32_t t, std::uint32_t v) const {
    const auto& tri = mesh.triangles[t];
    return tri[0] == v || tri[1] == v || tri[2] == v;
  }

  std::vector<std::uint32_t> triangles_at(std::uint32_t v) const {
    std::vector<std::uint32_t> out;
    if (v < base_vertices_)
      for (std::uint32_t i = start_[v]; i < start_[v + 1]; ++i)
        if (has(incident_[i], v)) out.push_back(incident_[i]);
    if (const auto it = extra_.find(v); it != extra_.end())
      for (const std::uint32_t t : it->second)
        if (has(t, v)) out.push_back(t);
    return out;
  }

  // The triangles now covering input triangle o.
  std::vector<std::uint32_t> pieces(std::uint32_t o) const {
    std::vector<std::uint32_t> out{o};
    if (const auto it = pieces_.find(o); it != pieces_.end())
      out.insert(out.end(), it->second.begin(), it->second.end());
    return out;
  }

  void add_user_edge(std::uint32_t a, std::uint32_t b) {
    user.insert({std::min(a, b), std::max(a, b)});
  }

  // Splits edge (a, b) at x in every triangle using it; returns the new vertex.
  std::uint32_t split_edge(std::uint32_t a, std::uint32_t b, const Vec3& x) {
    std::vector<std::uint32_t> around;
    for (const std::uint32_t t : triangles_at(a))
      if (has(t, b)) around.push_back(t);
    const std::uint32_t xv = add_vertex(x);
    for (const std::uint32_t t : around) {
      auto& tri = mesh.triangles[t];
      int k = 0;
      while (!((tri[k] == a && tri[(k + 1) % 3] == b) || (tri[k] == b && tri[(k + 1) % 3] == a)))
        ++k;
      const std::uint32_t w = tri[(k + 1) % 3];
      const std::uint32_t opposite = tri[(k + 2) % 3];
      tri[(k + 1) % 3] = xv;  // t keeps the part from tri[k] to x, same orientation
      extra_[xv].push_back(t);
      add_triangle({xv, w, opposite}, t);
    }
    if (const auto it = user.find({std::min(a, b), std::max(a, b)}); it != user.end()) {
      user.erase(it);
      add_user_edge(a, xv);
      add_user_edge(xv, b);
    }
    return xv;
  }

  // Splits triangle t at x (inside it) into three; returns the new vertex.
  std::uint32_t split_triangle(std::uint32_t t, const Vec3& x) {
    const auto tri = mesh.triangles[t];
    const std::uint32_t xv = add_vertex(x);
    mesh.triangles[t] = {tri[0], tri[1], xv};
    extra_[xv].push_back(t);
    add_triangle({tri[1], tri[2], xv}, t);
    add_triangle({tri[2], tri[0], xv}, t);
    return xv;
  }

 private:
  std::uint32_t add_vertex(const Vec3& x) {
    if (mesh.vertices.size() >= UINT32_MAX - 1)
      throw InvalidInputError("detect_features: the polylines make too many vertices");
    mesh.vertices.push_back(x);
    return static_cast<std::uint32_t>(mesh.vertices.size() - 1);
  }

  void add_triangle(const std::array<std::uint32_t, 3>& tri, std::uint32_t parent) {
    const auto t = static_cast<std::uint32_t>(mesh.triangles.size());
    mesh.triangles.push_back(tri);
    origin.push_back(origin[parent]);
    pieces_[origin[parent]].push_back(t);
    for (const std::uint32_t v : tri) extra_[v].push_back(t);
  }

  std::size_t base_vertices_;
  std::vector<std::uint32_t> start_, incident_;
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> extra_, pieces_;
};

// The input's triangles by grid cell (sorted (cell, triangle) pairs: no hashing, so the
// candidates come in the same order on every run), for the triangles within a small
// distance of a point.
class TriangleGrid {
 public:
  TriangleGrid(const TriangleMesh& mesh, double margin)
      : key_(bounding_box(mesh).inflated(margin), cell_size(mesh)), margin_(margin) {
    // Cells as long as the mean edge, doubled while the triangles' boxes would cover more
    // than 8 cells each on average (long slivers of CAD meshes span many).
    const double budget = 8.0 * static_cast<double>(mesh.triangles.size()) + 1024.0;
    while (cells_covered(mesh) > budget) key_ = GridKey(key_.origin, 2.0 * key_.cell);
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto [lo, hi] = range(mesh, t);
      for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
          for (std::int64_t z = lo[2]; z <= hi[2]; ++z) cells_.emplace_back(GridKey::pack(x, y, z), t);
    }
    std::sort(cells_.begin(), cells_.end());
  }

  // The triangles whose boxes, grown by the margin, hold p: sorted, unique.
  std::vector<std::uint32_t> near(const Vec3& p) const {
    std::vector<std::uint32_t> out;
    const auto c = key_.at(p);
    const auto first = std::lower_bound(cells_.begin(), cells_.end(),
                                        std::pair<std::uint64_t, std::uint32_t>{
                                            GridKey::pack(c[0], c[1], c[2]), 0});
    for (auto it = first; it != cells_.end() && it->first == GridKey::pack(c[0], c[1], c[2]); ++it)
      out.push_back(it->second);
    return out;
  }

 private:
  static double cell_size(const TriangleMesh& mesh) {
    double sum = 0.0;
    for (const auto& tri : mesh.triangles)
      for (int k = 0; k < 3; ++k)
        sum += distance(mesh.vertices[tri[k]], mesh.vertices[tri[(k + 1) % 3]]);
    const double mean = mesh.triangles.empty() ? 0.0 : sum / (3.0 * static_cast<double>(mesh.triangles.size()));
    return mean > 0.0 ? mean : 1.0;
  }

  std::pair<std::array<std::int64_t, 3>, std::array<std::int64_t, 3>> range(
      const TriangleMesh& mesh, std::uint32_t t) const {
    Box3 b;
    for (const std::uint32_t v : mesh.triangles[t]) b.extend(mesh.vertices[v]);
    b = b.inflated(margin_);
    return {key_.at(b.min), key_.at(b.max)};
  }

  double cells_covered(const TriangleMesh& mesh) const {
    double n = 0.0;
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto [lo, hi] = range(mesh, t);
      n += static_cast<double>(hi[0] - lo[0] + 1) * static_cast<double>(hi[1] - lo[1] + 1) *
           static_cast<double>(hi[2] - lo[2] + 1);
    }
    return n;
  }

  GridKey key_;
  double margin_;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cells_;
};

struct Nearest {
  std::uint32_t triangle = UINT32_MAX;
  Vec3 point;
  double distance = std::numeric_limits<double>::infinity();
};

Nearest nearest_on(const TriangleMesh& mesh, const std::vector<std::uint32_t>& triangles,
                   const Vec3& p) {
  Nearest best;
  for (const std::uint32_t t : triangles) {
    const auto& tri = mesh.triangles[t];
    const Vec3 q = closest_point_on_triangle(p, mesh.vertices[tri[0]], mesh.vertices[tri[1]],
                                             mesh.vertices[tri[2]]);
    const double d = distance(p, q);
    if (d < best.distance) best = {t, q, d};
  }
  return best;
}

class PolylineLayer {
 public:
  PolylineLayer(const TriangleMesh& input, const FeatureOptions& options)
      : options_(options),
        diagonal_(bounding_box(input).diagonal()),
        tolerance_(kPolylineOnSurface * diagonal_),
        grid_(input, tolerance_),
        edit_(input) {}

  PolylineEdit run(const TriangleMesh& input) {
    // Every point is checked before the mesh changes.
    for (std::size_t i = 0; i < options_.polylines.size(); ++i)
      for (std::size_t k = 0; k < options_.polylines[i].size(); ++k) check_point(input, i, k);
    std::vector<std::vector<std::uint32_t>> ids(options_.polylines.size());
    for (std::size_t i = 0; i < options_.polylines.size(); ++i)
      for (const Vec3& p : options_.polylines[i]) ids[i].push_back(insert_point(p));
    for (std::size_t i = 0; i < ids.size(); ++i)
      for (std::size_t k = 1; k < ids[i].size(); ++k)
        if (ids[i][k - 1] != ids[i][k]) trace(i, k - 1, ids[i][k - 1], ids[i][k]);
    PolylineEdit out;
    out.mesh = std::move(edit_.mesh);
    out.triangle_origin = std::move(edit_.origin);
    out.user_edges.assign(edit_.user.begin(), edit_.user.end());
    return out;
  }

 private:
  std::string polyline_name(std::size_t i) const {
    std::string s = "polyline " + std::to_string(i);
    if (options_.polyline_lines.size() == options_.polylines.size()) {
      s += " (line " + std::to_string(options_.polyline_lines[i]);
      if (!options_.polylines_path.empty()) s += " of " + options_.polylines_path;
      s += ")";
    } else if (!options_.polylines_path.empty()) {
      s += " of " + options_.polylines_path;
    }
    return s;
  }

  void check_point(const TriangleMesh& input, std::size_t i, std::size_t k) const {
    const Vec3& p = options_.polylines[i][k];
    const std::string where =
        "detect_features: " + polyline_name(i) + ", point " + std::to_string(k) + " " + point_text(p);
    if (!is_finite(p)) throw InvalidInputError(where + " is not finite");
    if (nearest_on(input, grid_.near(p), p).distance <= tolerance_) return;
    if (input.triangles.empty()) throw InvalidInputError(where + ": the mesh has no triangle");
    std::vector<std::uint32_t> all(input.triangles.size());
    std::iota(all.begin(), all.end(), 0u);
    const Nearest n = nearest_on(input, all, p);
    throw InvalidInputError(where + " lies off the surface: " + number_text(n.distance) +
                                " from it (nearest triangle " + std::to_string(n.triangle) +
                                "), farther than " + number_text(tolerance_) + " (" +
                                number_text(kPolylineOnSurface) + " of the bounding-box diagonal)",
                            n.triangle);
  }

  // The vertex at p's nearest point q on the surface: a vertex of q's triangle within twice
  // the tolerance, else a new one on an edge within the tolerance (at q's projection, more
  // than the tolerance from the edge's ends), else one inside the triangle.
  std::uint32_t insert_point(const Vec3& p) {
    std::vector<std::uint32_t> candidates;
    for (const std::uint32_t o : grid_.near(p))
      for (const std::uint32_t t : edit_.pieces(o)) candidates.push_back(t);
    const Nearest n = nearest_on(edit_.mesh, candidates, p);
    const auto tri = edit_.mesh.triangles[n.triangle];
    const auto& v = edit_.mesh.vertices;
    int vertex = -1, edge = -1;
    double best_vertex = 2.0 * tolerance_, best_edge = tolerance_;
    Vec3 on_edge;
    for (int k = 0; k < 3; ++k) {
      const double dv = distance(n.point, v[tri[k]]);
      if (dv <= best_vertex) {
        best_vertex = dv;
        vertex = k;
      }
      const Vec3 c = closest_point_on_segment(n.point, v[tri[k]], v[tri[(k + 1) % 3]]);
      const double de = distance(n.point, c);
      if (de <= best_edge) {
        best_edge = de;
        edge = k;
        on_edge = c;
      }
    }
    if (vertex >= 0) return tri[vertex];
    const double kept = kGivenPointKept * diagonal_;
    if (edge >= 0)
      return edit_.split_edge(tri[edge], tri[(edge + 1) % 3],
                              distance(p, on_edge) <= kept ? p : on_edge);
    return edit_.split_triangle(n.triangle, distance(p, n.point) <= kept ? p : n.point);
  }

  Vec3 vertex_normal(std::uint32_t v) const {
    Vec3 n;
    const auto& pos = edit_.mesh.vertices;
    for (const std::uint32_t t : edit_.triangles_at(v)) {
      const auto& tri = edit_.mesh.triangles[t];
      n = n + cross(pos[tri[1]] - pos[tri[0]], pos[tri[2]] - pos[tri[0]]);
    }
    return normalized(n);
  }

  /* The segment from vertex vp (P) to vq (Q) is traced on the section of the surface by
     the plane through P and Q that holds the mean normal n of the surface at them:
       m = unit(d × n⊥),  d = Q − P,  n⊥ = n − (n·d̂) d̂,   s(x) = m · (x − P),
     the plane being s = 0 (s within the tolerance counts as 0, P and Q are on it). On a flat
     part the section is the segment itself. From the current vertex the trace leaves along
     an edge to a vertex on the plane, or through a triangle whose two other vertices are on
     either side, to the crossing on their edge, which is inserted; of those ways out, not
     back to the previous vertex, it takes the one nearest in direction to the last step (at
     P: to Q). */
  void trace(std::size_t i, std::size_t k, std::uint32_t vp, std::uint32_t vq) {
    const auto& pos = edit_.mesh.vertices;
    const Vec3 p = pos[vp];
    const Vec3 q = pos[vq];
    const double length = distance(p, q);
    const Vec3 d = (q - p) / length;
    const auto fail = [&](const std::string& why, const Vec3& at) {
      throw InvalidInputError("detect_features: " + polyline_name(i) + ", segment " +
                              std::to_string(k) + " from point " + std::to_string(k) + " " +
                              point_text(p) + " to point " + std::to_string(k + 1) + " " +
                              point_text(q) + ": " + why + " (at " + point_text(at) + ")");
    };
    const Vec3 n = 0.5 * (vertex_normal(vp) + vertex_normal(vq));
    const Vec3 across = n - dot(n, d) * d;
    if (norm(across) < kMinNormalAcrossSegment)
      fail("the surface's mean normal at its ends runs along it, or the normals there "
           "cancel (its ends are on different sheets, or a point between is missing)", p);
    const Vec3 m = normalized(cross(d, across));
    const auto side = [&](std::uint32_t v, double& s) {
      s = v == vp || v == vq ? 0.0 : dot(m, pos[v] - p);
      return std::abs(s) <= tolerance_ ? 0 : (s > 0.0 ? 1 : -1);
    };

    struct Exit {
      std::uint32_t to = UINT32_MAX;  // a vertex on the plane, or
      std::uint32_t a = 0, b = 0;     // the edge crossed, at x
      Vec3 x;
    };
    std::uint32_t cur = vp, prev = UINT32_MAX;
    Vec3 heading = d;
    double travelled = 0.0;
    std::unordered_set<std::uint32_t> visited{vp};
    while (cur != vq) {
      std::optional<Exit> best;
      double best_score = -std::numeric_limits<double>::infinity();
      const auto consider = [&](const Exit& e) {
        const Vec3 to = (e.to != UINT32_MAX ? pos[e.to] : e.x) - pos[cur];
        if ((e.to != UINT32_MAX && e.to == prev) || squared_norm(to) == 0.0) return;
        const double score = dot(normalized(to), heading);
        if (score > best_score) {
          best_score = score;
          best = e;
        }
      };
      for (const std::uint32_t t : edit_.triangles_at(cur)) {
        const auto& tri = edit_.mesh.triangles[t];
        const int c = tri[0] == cur ? 0 : (tri[1] == cur ? 1 : 2);
        const std::uint32_t a = tri[(c + 1) % 3], b = tri[(c + 2) % 3];
        double sa = 0.0, sb = 0.0;
        const int side_a = side(a, sa), side_b = side(b, sb);
        if (side_a == 0) consider({a, 0, 0, {}});
        if (side_b == 0) consider({b, 0, 0, {}});
        if (side_a * side_b < 0)
          consider({UINT32_MAX, a, b, pos[a] + (sa / (sa - sb)) * (pos[b] - pos[a])});
      }
      if (!best) fail("the trace reached a border or a fold of the surface and cannot go on", pos[cur]);
      const std::uint32_t next =
          best->to != UINT32_MAX ? best->to : edit_.split_edge(best->a, best->b, best->x);
      const Vec3 step = pos[next] - pos[cur];
      travelled += norm(step);
      if (travelled > kMaxTraceOverSegment * length)
        fail("the trace ran " + number_text(kMaxTraceOverSegment) +
                 " times the segment's length without reaching its end (add points between)",
             pos[next]);
      if (!visited.insert(next).second) fail("the trace came back on itself", pos[next]);
      edit_.add_user_edge(cur, next);
      heading = normalized(step);
      prev = cur;
      cur = next;
    }
  }

  const FeatureOptions& options_;
  double diagonal_;
  double tolerance_;
  TriangleGrid grid_;
  EditableMesh edit_;
};

}  // namespace

PolylineEdit insert_polylines(const TriangleMesh& mesh, const FeatureOptions& options) {
  return PolylineLayer(mesh, options).run(mesh);
}

}  // namespace rdmesh
