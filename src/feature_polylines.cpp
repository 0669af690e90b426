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

/// Where a segment's trace goes astray (longer than kMaxTraceOverSegment, or back on
/// itself: on a curved part the section through its ends need not join them), the segment
/// is halved at the surface's point nearest to its midpoint, up to this many times (16
/// pieces): random segments a few triangles long went astray in 15 of 2,200 tries on eleven
/// shared meshes (femur, hand, part, joint, spool), in none of those after halving, and in
/// 2 of 1,400 other tries even so (next to creases of femur and hand, where the chord cuts
/// over a convex corner at every scale). Past that, too few points are given for the
/// curvature, and the user is asked for more. A trace that meets a border, or whose ends' normals run
/// along the segment or cancel, is refused at once: no path is made up around a hole or
/// over an edge.
constexpr int kMaxHalvings = 4;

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

  // The triangles whose boxes, grown by the margin, may come within r of p: sorted, unique.
  std::vector<std::uint32_t> within(const Vec3& p, double r) const {
    const auto lo = key_.at(p - Vec3{r, r, r});
    const auto hi = key_.at(p + Vec3{r, r, r});
    const double cells = static_cast<double>(hi[0] - lo[0] + 1) *
                         static_cast<double>(hi[1] - lo[1] + 1) * static_cast<double>(hi[2] - lo[2] + 1);
    std::vector<std::uint32_t> out;
    if (cells > static_cast<double>(cells_.size())) {  // as many cells as entries: take all
      for (const auto& [cell, t] : cells_) out.push_back(t);
    } else {
      for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
          for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
            const std::uint64_t key = GridKey::pack(x, y, z);
            for (auto it = std::lower_bound(cells_.begin(), cells_.end(),
                                            std::pair<std::uint64_t, std::uint32_t>{key, 0});
                 it != cells_.end() && it->first == key; ++it)
              out.push_back(it->second);
          }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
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
        if (ids[i][k - 1] != ids[i][k]) lay(i, k - 1, ids[i][k - 1], ids[i][k], 0);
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
  // the tolerance, else a new one on an edge of it within the tolerance (at q's projection,
  // so more than √3 times the tolerance from the edge's ends), else one inside it.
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

  // The area-weighted normal of the triangles around v, each turned to agree with its
  // neighbours in the fan (two triangles sharing the edge (v, x) agree when one runs from v
  // to x and the other from x to v), so that a triangle turned against the others counts
  // the right way; the sign of the whole is arbitrary.
  Vec3 vertex_normal(std::uint32_t v) const {
    const auto& pos = edit_.mesh.vertices;
    struct Around {
      std::uint32_t next, prev;  // the triangle runs v -> next -> prev
      Vec3 n;
      int sign = 0;
    };
    std::vector<Around> fan;
    for (const std::uint32_t t : edit_.triangles_at(v)) {
      const auto& tri = edit_.mesh.triangles[t];
      const int c = tri[0] == v ? 0 : (tri[1] == v ? 1 : 2);
      fan.push_back({tri[(c + 1) % 3], tri[(c + 2) % 3],
                     cross(pos[tri[1]] - pos[tri[0]], pos[tri[2]] - pos[tri[0]])});
    }
    // Signs spread from the first triangle across shared edges (a fan has a few triangles;
    // one not reached, across a non-manifold edge or a pinch, starts again with +1).
    for (std::size_t seed = 0; seed < fan.size(); ++seed) {
      if (fan[seed].sign != 0) continue;
      fan[seed].sign = 1;
      for (bool grew = true; grew;) {
        grew = false;
        for (Around& x : fan) {
          if (x.sign != 0) continue;
          for (const Around& y : fan) {
            if (y.sign == 0) continue;
            if (x.next == y.prev || x.prev == y.next) x.sign = y.sign;       // agree
            else if (x.next == y.next || x.prev == y.prev) x.sign = -y.sign;  // turned
            if (x.sign != 0) break;
          }
          grew = grew || x.sign != 0;
        }
      }
    }
    Vec3 n;
    for (const Around& x : fan) n = n + static_cast<double>(x.sign) * x.n;
    return normalized(n);
  }

  /* The segment from vertex vp (P) to vq (Q) is traced on the section of the surface by
     the plane through P and Q that holds the mean n of the unit normals at them:
       m = unit(d × n⊥),  d = unit(Q − P),  n⊥ = n − (n·d) d,   s(x) = m · (x − P),
     (n⊥ is taken as the mean of the normals' parts across d, u and w, or of u and −w when
     u · w < 0, so that the orientation of the triangles does not matter).
     The plane is s = 0 (s within the tolerance counts as 0; P and Q are on it). On a flat
     part the section is the segment itself. The walk goes from a vertex along an edge to a
     vertex on the plane, or through a triangle whose two other vertices are on either side
     to the crossing on their edge; from a crossing, through each other triangle of that
     edge, to its third vertex when on the plane, else to the crossing on the edge whose ends
     are on either side. Of the ways out, not back where it came from, it takes the one
     nearest in direction to its last step (at P: to Q). The walk is a dry run: the mesh is
     split at its crossings only once it has reached Q. */
  struct Step {
    std::uint32_t vertex = UINT32_MAX;  // a vertex on the plane, or
    std::uint32_t a = 0, b = 0;         // the crossing of edge (a, b) at x
    Vec3 x;
    std::uint32_t through = UINT32_MAX;  // the triangle walked through to it (none: an edge)
  };
  static Step at_vertex(std::uint32_t v, std::uint32_t through = UINT32_MAX) {
    return {v, 0, 0, Vec3{}, through};
  }
  struct Walk {
    std::vector<Step> steps;  // from P (excluded) to Q (included)
    std::string why;          // empty when it reached Q
    Vec3 at;
    // It went astray (too long, or back on itself), rather than meeting a border or
    // starting from normals along the segment: a shorter segment may do.
    bool astray = false;
  };

  Walk walk(std::uint32_t vp, std::uint32_t vq) const {
    const auto& pos = edit_.mesh.vertices;
    const Vec3 p = pos[vp];
    const double length = distance(p, pos[vq]);
    Walk w;
    const auto failed = [&](const std::string& why, const Vec3& at, bool astray = false) {
      w.why = why;
      w.at = at;
      w.astray = astray;
      return w;
    };
    if (length == 0.0) return failed("its ends are two vertices at the same point", p);
    const Vec3 d = (pos[vq] - p) / length;
    // The normals' parts across the segment, the second turned when that makes them agree:
    // the sign of a normal (the orientation of its triangles: turned against their
    // neighbours, or on two sheets of a non-manifold edge) then does not matter, and where
    // the orientation is consistent and the parts agree, as on a smooth part or across a
    // convex or concave crease, this is the mean of the normals.
    const Vec3 np = vertex_normal(vp), nq = vertex_normal(vq);
    const Vec3 up = np - dot(np, d) * d, uq = nq - dot(nq, d) * d;
    const Vec3 across = 0.5 * (dot(up, uq) >= 0.0 ? up + uq : up - uq);
    if (norm(across) < kMinNormalAcrossSegment)
      return failed("the surface's mean normal at its ends runs along it, or the normals there "
                    "cancel (its ends are on different sheets, or a point between is missing)",
                    p);
    const Vec3 m = normalized(cross(d, across));
    const auto side = [&](std::uint32_t v, double& s) {
      s = v == vp || v == vq ? 0.0 : dot(m, pos[v] - p);
      return std::abs(s) <= tolerance_ ? 0 : (s > 0.0 ? 1 : -1);
    };
    const auto crossing = [&](std::uint32_t a, std::uint32_t b, double sa, double sb) {
      return pos[a] + (sa / (sa - sb)) * (pos[b] - pos[a]);
    };

    Step here = at_vertex(vp);
    std::uint32_t came_along = UINT32_MAX;  // the vertex before, when it came along an edge
    Vec3 heading = d;
    double travelled = 0.0;
    std::unordered_set<std::uint32_t> vertices{vp};
    std::set<std::array<std::uint32_t, 2>> edges;
    while (here.vertex != vq) {
      const Vec3 from = here.vertex != UINT32_MAX ? pos[here.vertex] : here.x;
      std::optional<Step> best;
      double best_score = -std::numeric_limits<double>::infinity();
      const auto consider = [&](const Step& e) {
        const Vec3 to = (e.vertex != UINT32_MAX ? pos[e.vertex] : e.x) - from;
        if (squared_norm(to) == 0.0) return;
        const double score = dot(normalized(to), heading);
        if (score > best_score) {
          best_score = score;
          best = e;
        }
      };
      if (here.vertex != UINT32_MAX) {
        for (const std::uint32_t t : edit_.triangles_at(here.vertex)) {
          if (t == here.through) continue;
          const auto& tri = edit_.mesh.triangles[t];
          const int c = tri[0] == here.vertex ? 0 : (tri[1] == here.vertex ? 1 : 2);
          const std::uint32_t a = tri[(c + 1) % 3], b = tri[(c + 2) % 3];
          double sa = 0.0, sb = 0.0;
          const int side_a = side(a, sa), side_b = side(b, sb);
          if (side_a == 0 && a != came_along) consider(at_vertex(a));
          if (side_b == 0 && b != came_along) consider(at_vertex(b));
          if (side_a * side_b < 0) consider({UINT32_MAX, a, b, crossing(a, b, sa, sb), t});
        }
      } else {
        double sa = 0.0, sb = 0.0;
        const int side_a = side(here.a, sa);
        side(here.b, sb);
        for (const std::uint32_t t : edit_.triangles_at(here.a)) {
          if (t == here.through || !edit_.has(t, here.b)) continue;
          const auto& tri = edit_.mesh.triangles[t];
          std::uint32_t c = tri[0];
          for (const std::uint32_t v : tri)
            if (v != here.a && v != here.b) c = v;
          double sc = 0.0;
          const int side_c = side(c, sc);
          if (side_c == 0)
            consider(at_vertex(c, t));
          else if (side_c != side_a)
            consider({UINT32_MAX, here.a, c, crossing(here.a, c, sa, sc), t});
          else
            consider({UINT32_MAX, c, here.b, crossing(c, here.b, sc, sb), t});
        }
      }
      if (!best) return failed("the trace reached a border of the surface", from);
      const Vec3 to = best->vertex != UINT32_MAX ? pos[best->vertex] : best->x;
      travelled += distance(from, to);
      if (travelled > kMaxTraceOverSegment * length)
        return failed("the trace ran " + number_text(kMaxTraceOverSegment) +
                          " times the segment's length without reaching its end",
                      to, true);
      const bool again =
          best->vertex != UINT32_MAX
              ? !vertices.insert(best->vertex).second
              : !edges.insert({std::min(best->a, best->b), std::max(best->a, best->b)}).second;
      if (again) return failed("the trace came back on itself", to, true);
      came_along = here.vertex != UINT32_MAX && best->vertex != UINT32_MAX &&
                           best->through == UINT32_MAX
                       ? here.vertex
                       : UINT32_MAX;
      heading = normalized(to - from);
      here = *best;
      w.steps.push_back(here);
    }
    return w;
  }

  // The point of the surface nearest to p, searched within r of it.
  Vec3 nearest_point(const Vec3& p, double r) const {
    std::vector<std::uint32_t> candidates;
    for (const std::uint32_t o : grid_.within(p, r))
      for (const std::uint32_t t : edit_.pieces(o)) candidates.push_back(t);
    const Nearest n = nearest_on(edit_.mesh, candidates, p);
    return n.triangle == UINT32_MAX ? p : n.point;
  }

  // Lays the segment's trace into the mesh; where the walk goes astray, the segment is cut
  // at the surface's point nearest to its midpoint and each half laid so, kMaxHalvings deep
  // at most.
  void lay(std::size_t i, std::size_t k, std::uint32_t vp, std::uint32_t vq, int depth) {
    const Walk w = walk(vp, vq);
    if (w.why.empty()) {
      std::uint32_t cur = vp;
      for (const Step& s : w.steps) {
        const std::uint32_t next = s.vertex != UINT32_MAX ? s.vertex : edit_.split_edge(s.a, s.b, s.x);
        edit_.add_user_edge(cur, next);
        cur = next;
      }
      return;
    }
    const auto& pos = edit_.mesh.vertices;
    const double half = 0.5 * distance(pos[vp], pos[vq]);
    const std::uint32_t vm =
        w.astray && depth < kMaxHalvings
            ? insert_point(nearest_point(0.5 * (pos[vp] + pos[vq]), half + tolerance_))
            : vp;
    if (vm == vp || vm == vq) {
      const Polyline& line = options_.polylines[i];
      std::string piece;
      if (depth > 0)
        piece = ", its piece from " + point_text(pos[vp]) + " to " + point_text(pos[vq]) +
                " (halved " + std::to_string(depth) + " times)";
      throw InvalidInputError("detect_features: " + polyline_name(i) + ", segment " +
                              std::to_string(k) + " from point " + std::to_string(k) + " " +
                              point_text(line[k]) + " to point " + std::to_string(k + 1) + " " +
                              point_text(line[k + 1]) + piece + ": " + w.why + " (at " +
                              point_text(w.at) + ")");
    }
    lay(i, k, vp, vm, depth + 1);
    lay(i, k, vm, vq, depth + 1);
  }

  const FeatureOptions& options_;
  double diagonal_;
  double tolerance_;
  TriangleGrid grid_;
  EditableMesh edit_;
};

}  // namespace

PolylineEdit insert_polylines(const TriangleMesh& mesh, const FeatureOptions& options) {
  if (mesh.triangles.empty())
    throw InvalidInputError("detect_features: polylines are given but the mesh has no triangle");
  return PolylineLayer(mesh, options).run(mesh);
}

}  // namespace rdmesh
