// Self-intersection test of a triangle soup with exact predicates.
//
// CGAL 5.5 offers PMP::self_intersections for halfedge meshes only (the polygon-soup overload
// came later), and a mesh that is not a manifold surface cannot become one without duplicating
// vertices, after which triangles that share such a vertex would be reported as touching. So
// this is the same algorithm on the soup itself: CGAL's box intersection finds the candidate
// pairs, and CGAL::Polygon_mesh_processing's rules for adjacent faces (do_faces_intersect in
// self_intersections.h) decide, with shared corners told by vertex index.

#include "rdmesh/exact_checks.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Intersections_3/Segment_3_Triangle_3.h>
#include <CGAL/Intersections_3/Triangle_3_Triangle_3.h>
#include <CGAL/box_intersection_d.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "rdmesh/errors.h"

namespace rdmesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Segment = Kernel::Segment_3;
using Box =
    CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::uint32_t,
                                              CGAL::Box_intersection_d::ID_FROM_BOX_ADDRESS>;
using Pair = std::pair<std::uint32_t, std::uint32_t>;

// Whether triangles a and b (both non-degenerate) meet other than in the vertices and the
// edge they share by index.
bool triangles_intersect(const std::array<std::uint32_t, 3>& a,
                         const std::array<std::uint32_t, 3>& b, const std::vector<Point>& p) {
  int shared = 0;
  int ia = -1;  // a corner of a shared with b
  int ib = -1;  // the same corner in b
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) {
        ++shared;
        ia = i;
        ib = j;
      }
  if (shared == 3) return true;  // the same triangle twice
  if (shared == 2) {
    // Sharing the edge (s, t): they overlap iff they are coplanar and their apexes lie on the
    // same side of the edge.
    std::uint32_t apex_a = 0;
    std::uint32_t apex_b = 0;
    for (std::uint32_t v : a)
      if (v != b[0] && v != b[1] && v != b[2]) apex_a = v;
    for (std::uint32_t v : b)
      if (v != a[0] && v != a[1] && v != a[2]) apex_b = v;
    std::array<std::uint32_t, 2> edge{};
    int k = 0;
    for (std::uint32_t v : a)
      if (v != apex_a) edge[k++] = v;
    const Point& s = p[edge[0]];
    const Point& t = p[edge[1]];
    return CGAL::coplanar(s, t, p[apex_a], p[apex_b]) &&
           CGAL::coplanar_orientation(s, t, p[apex_a], p[apex_b]) == CGAL::POSITIVE;
  }
  const Triangle ta(p[a[0]], p[a[1]], p[a[2]]);
  const Triangle tb(p[b[0]], p[b[1]], p[b[2]]);
  if (shared == 1) {
    // Sharing one corner: they meet elsewhere iff the edge opposite the shared corner in one
    // triangle meets the other triangle.
    const Segment opposite_a(p[a[(ia + 1) % 3]], p[a[(ia + 2) % 3]]);
    const Segment opposite_b(p[b[(ib + 1) % 3]], p[b[(ib + 2) % 3]]);
    return CGAL::do_intersect(ta, opposite_b) || CGAL::do_intersect(tb, opposite_a);
  }
  return CGAL::do_intersect(ta, tb);
}

// Whether segment pq passes through the interior of triangle abc: p and q strictly on
// either side of its plane, the crossing strictly inside it.
bool pierces(const Point& p, const Point& q, const Point& a, const Point& b, const Point& c) {
  const CGAL::Orientation op = CGAL::orientation(a, b, c, p);
  const CGAL::Orientation oq = CGAL::orientation(a, b, c, q);
  if (op == CGAL::COPLANAR || oq == CGAL::COPLANAR || op == oq) return false;
  const CGAL::Orientation s1 = CGAL::orientation(p, q, a, b);
  const CGAL::Orientation s2 = CGAL::orientation(p, q, b, c);
  const CGAL::Orientation s3 = CGAL::orientation(p, q, c, a);
  return s1 != CGAL::COPLANAR && s1 == s2 && s2 == s3;
}

// Whether an edge of one triangle passes through the interior of the other. An edge with an
// end at a corner of the other triangle (by index) has that end on the triangle's plane, so it
// does not pierce it: skipped without a predicate. This matters for speed, not for the
// answer: the orientation of a point on the plane is exactly zero, which the floating-point
// filter cannot certify, and neighbours in a mesh share corners, so without the skip most
// candidate pairs went to exact arithmetic.
// How deep segment pq, which pierces triangle abc, crosses it: the least of the distances
// from p and q to the triangle's plane and from the crossing point to the triangle's edges
// (in double precision: it is compared with tolerances far above rounding).
double piercing_depth(const Point& p, const Point& q, const Point& a, const Point& b,
                      const Point& c) {
  const Vec3 va{a.x(), a.y(), a.z()}, vb{b.x(), b.y(), b.z()}, vc{c.x(), c.y(), c.z()};
  const Vec3 vp{p.x(), p.y(), p.z()}, vq{q.x(), q.y(), q.z()};
  const Vec3 n = normalized(cross(vb - va, vc - va));
  const double dp = std::abs(dot(vp - va, n)), dq = std::abs(dot(vq - va, n));
  const Vec3 x = vp + (dp / (dp + dq)) * (vq - vp);
  const auto to_edge = [&](const Vec3& s, const Vec3& t) {
    const Vec3 st = t - s;
    const double u = std::clamp(dot(x - s, st) / squared_norm(st), 0.0, 1.0);
    return distance(x, s + u * st);
  };
  return std::min({dp, dq, to_edge(va, vb), to_edge(vb, vc), to_edge(vc, va)});
}

bool triangles_cross(const std::array<std::uint32_t, 3>& a, const std::array<std::uint32_t, 3>& b,
                     const std::vector<Point>& p, double shallow = 0.0) {
  auto corner_of = [](const std::array<std::uint32_t, 3>& t, std::uint32_t v) {
    return t[0] == v || t[1] == v || t[2] == v;
  };
  auto edge_pierces = [&](const std::array<std::uint32_t, 3>& s, int k,
                          const std::array<std::uint32_t, 3>& t) {
    const std::uint32_t u = s[k], w = s[(k + 1) % 3];
    return !corner_of(t, u) && !corner_of(t, w) &&
           pierces(p[u], p[w], p[t[0]], p[t[1]], p[t[2]]) &&
           (shallow <= 0.0 || piercing_depth(p[u], p[w], p[t[0]], p[t[1]], p[t[2]]) > shallow);
  };
  for (int k = 0; k < 3; ++k)
    if (edge_pierces(a, k, b) || edge_pierces(b, k, a)) return true;
  return false;
}

// The mesh's points as CGAL points.
std::vector<Point> cgal_points(const TriangleMesh& mesh) {
  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) points.emplace_back(v.x, v.y, v.z);
  return points;
}

// Calls pair(i, j) for every two non-degenerate triangles whose bounding boxes meet (CGAL's
// box intersection), and degenerate(t) for each degenerate one. With CGAL::Parallel_tag the
// box intersection runs on TBB's threads and calls pair concurrently (degenerate is called
// before it starts, on the calling thread).
template <class Concurrency = CGAL::Sequential_tag, class Pair, class Degenerate>
void for_each_box_pair(const TriangleMesh& mesh, const std::vector<Point>& points, Pair&& pair,
                       Degenerate&& degenerate) {
  std::vector<Box> boxes;
  boxes.reserve(mesh.triangles.size());
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Point& a = points[tri[0]];
    const Point& b = points[tri[1]];
    const Point& c = points[tri[2]];
    if (CGAL::collinear(a, b, c)) {
      degenerate(t);
      continue;
    }
    boxes.emplace_back(a.bbox() + b.bbox() + c.bbox(), t);
  }
  std::vector<const Box*> box_pointers;
  box_pointers.reserve(boxes.size());
  for (const Box& b : boxes) box_pointers.push_back(&b);
  // Below this many boxes the box intersection scans instead of splitting further. CGAL's
  // default (10) spent most of the time splitting: on 1.42M triangles of a perturbed
  // subdivided elephant the crossing check took 16.8 s with it, 11.0 s with 100, 6.1 s with
  // 1000, 5.2 s with 3000; on elephant, fandisk and bones (4k-13k triangles) 1000 was the
  // fastest too.
  constexpr std::ptrdiff_t kScanBelow = 1000;
  CGAL::box_self_intersection_d<Concurrency>(
      box_pointers.begin(), box_pointers.end(),
      [&](const Box* x, const Box* y) { pair(x->info(), y->info()); }, kScanBelow);
}

// Every two triangles of different groups whose bounding boxes meet (closed boxes, as CGAL's
// box intersection counts them), by a hierarchy of grids: each box is filed at the level of its size, in the
// cell of its lowest corner, and looks for the boxes it may meet in the few cells of its own
// and every coarser level around it.
//
// Level L holds the boxes whose largest extent e is at most h_L = h_0 / 2^L (and above
// h_{L+1}, except at the finest level, which takes all smaller ones), h_0 the largest extent,
// in cells of side 2 h_L. A box B of level L that meets box A has its lowest corner within
// [lo_A - h_L, hi_A] on each axis, so A, no larger than h_L when its level is L or finer,
// looks at two cells per axis (three when it straddles a cell's side), eight to
// twenty-seven in all; the pair is tested once, from the finer box (by index at the same
// level). Each box is filed once, and each cell's boxes lie together in memory, so the work
// is linear in the boxes and the pairs of neighbouring cells' boxes, on every thread TBB
// allows, whatever the sizes (CAD parts mix triangles of the whole part's length with
// triangles a millionth of it), and a pair of one group costs a comparison of labels where
// CGAL's box intersection would report it.
class BoxGrid {
 public:
  struct Box {
    std::array<double, 3> lo, hi;
    std::uint32_t id;     // the triangle
    std::uint32_t group;  // its group: two boxes of one group are no pair
  };

  explicit BoxGrid(std::vector<Box> boxes) {
    if (boxes.empty()) return;
    std::array<double, 3> far{};
    for (int k = 0; k < 3; ++k) {
      origin_[k] = std::numeric_limits<double>::infinity();
      far[k] = -origin_[k];
    }
    for (const Box& b : boxes)
      for (int k = 0; k < 3; ++k) {
        top_ = std::max(top_, b.hi[k] - b.lo[k]);
        origin_[k] = std::min(origin_[k], b.lo[k]);
        far[k] = std::max(far[k], b.hi[k]);
      }
    double span = 0.0;
    for (int k = 0; k < 3; ++k) span = std::max(span, far[k] - origin_[k]);
    if (!(top_ > 0.0)) top_ = std::max(span, 1.0);  // points only: any size will do
    // The finest level has fewer than 2^30 cells along any axis, so cell numbers fit in 32
    // bits; 40 levels (a ratio of 10^12 between the largest box and the finest cell) is far
    // below where doubles stop resolving the boxes.
    while (finest_ < kMaxLevel && side(finest_ + 1) > std::ldexp(span, -30)) ++finest_;
    // The boxes in the order of their cells' hash buckets (a counting sort).
    std::size_t buckets = 1;
    while (buckets < 2 * boxes.size()) buckets *= 2;
    mask_ = buckets - 1;
    std::vector<Key> keys(boxes.size());
    std::vector<std::uint32_t> count(buckets + 1, 0);
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      keys[i] = key_of(boxes[i].lo, level_of(boxes[i]));
      ++count[hash(keys[i]) + 1];
    }
    for (std::size_t b = 0; b < buckets; ++b) count[b + 1] += count[b];
    start_ = count;
    boxes_.resize(boxes.size());
    keys_.resize(boxes.size());
    filed_at_.resize(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const std::uint32_t at = count[hash(keys[i])]++;
      boxes_[at] = boxes[i];
      keys_[at] = keys[i];
      filed_at_[i] = at;
    }
  }

  // Calls pair(i, j) for the triangles i, j of every two meeting boxes, once per pair, from
  // TBB's threads concurrently.
  template <class Pair>
  void for_each_pair(Pair&& pair) const {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, boxes_.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t i = range.begin(); i != range.end(); ++i)
                          pairs_of(filed_at_[i], pair);
                      });
  }

 private:
  static constexpr int kMaxLevel = 40;
  struct Key {
    std::int32_t level, x, y, z;
    bool operator==(const Key&) const = default;
  };

  double side(int level) const { return std::ldexp(2.0 * top_, -level); }
  int level_of(const Box& b) const {
    const double e = std::max({b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]});
    int level = 0;
    while (level < finest_ && e <= 0.5 * side(level + 1)) ++level;
    return level;
  }
  std::int32_t cell(double x, int k, int level) const {
    return static_cast<std::int32_t>(std::floor((x - origin_[k]) / side(level)));
  }
  Key key_of(const std::array<double, 3>& p, int level) const {
    return {level, cell(p[0], 0, level), cell(p[1], 1, level), cell(p[2], 2, level)};
  }
  std::size_t hash(const Key& k) const {
    std::uint64_t h = static_cast<std::uint32_t>(k.level);
    for (std::int32_t c : {k.x, k.y, k.z}) h = (h ^ static_cast<std::uint32_t>(c)) * 0x9E3779B97F4A7C15ull;
    return static_cast<std::size_t>(h ^ (h >> 29)) & mask_;
  }

  template <class Pair>
  void pairs_of(std::size_t a, Pair& pair) const {
    const Box& box = boxes_[a];
    const int own = keys_[a].level;
    for (int level = 0; level <= own; ++level) {
      // The lowest corners of the boxes of this level that may meet box a: from lo - h_L
      // (widened by a hundredth of a cell, far above the rounding of the cell numbers).
      std::array<std::int32_t, 3> first{}, last{};
      for (int k = 0; k < 3; ++k) {
        first[k] = cell(box.lo[k] - 0.51 * side(level), k, level);
        last[k] = cell(box.hi[k], k, level);
      }
      for (std::int32_t x = first[0]; x <= last[0]; ++x)
        for (std::int32_t y = first[1]; y <= last[1]; ++y)
          for (std::int32_t z = first[2]; z <= last[2]; ++z) {
            const Key key{level, x, y, z};
            const std::size_t bucket = hash(key);
            for (std::uint32_t b = start_[bucket]; b < start_[bucket + 1]; ++b) {
              if (!(keys_[b] == key) || (level == own && b <= a)) continue;
              const Box& other = boxes_[b];
              if (other.group == box.group) continue;
              if (box.lo[0] <= other.hi[0] && other.lo[0] <= box.hi[0] &&
                  box.lo[1] <= other.hi[1] && other.lo[1] <= box.hi[1] &&
                  box.lo[2] <= other.hi[2] && other.lo[2] <= box.hi[2])
                pair(box.id, other.id);
            }
          }
    }
  }

  double top_ = 0.0;
  std::array<double, 3> origin_{};
  int finest_ = 0;
  std::size_t mask_ = 0;
  std::vector<std::uint32_t> start_;  // by bucket: the first of its boxes
  std::vector<Box> boxes_;
  std::vector<Key> keys_;
  // Where each box is filed, in the order given: the boxes look for their pairs in that
  // order (a mesh's order, near triangles near each other), which keeps the triangles and
  // points the tests read in cache; in the buckets' order the same tests took twice as long.
  std::vector<std::uint32_t> filed_at_;
};

// The smallest pair that `meet` accepts (meet(pair, points): do these two triangles meet in
// the caller's sense). A degenerate triangle t counts as (t, t), as in CGAL, when
// `degenerate_counts`. The candidates are tested on every thread TBB allows (the command
// line's --threads): the answer is the smallest accepted pair, whatever the order in which
// the candidates are found or the threads test them.
// With `across` (a group per triangle), only pairs of different groups are candidates;
// otherwise every pair of meeting boxes. BoxGrid finds them: on 2.94M triangles (elephant
// split into 23² per triangle, float32 coordinates, two threads) the crossing refusal took
// 8.1-9.3 s with it against 16.7-17.3 s with CGAL's parallel box intersection, whose sorts
// of box pointers were a third of the whole run.
template <class Meet>
std::optional<Pair> smallest_meeting_pair(const TriangleMesh& mesh, bool degenerate_counts,
                                          Meet meet,
                                          const std::vector<std::uint32_t>* across = nullptr) {
  const std::vector<Point> points = cgal_points(mesh);
  // The best pair so far as (first << 32 | second), which orders like the pair.
  constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
  std::atomic<std::uint64_t> best{kNone};
  auto key = [](std::uint32_t i, std::uint32_t j) { return std::uint64_t{i} << 32 | j; };
  auto offer = [&](std::uint64_t k) {
    std::uint64_t current = best.load(std::memory_order_relaxed);
    while (k < current && !best.compare_exchange_weak(current, k, std::memory_order_relaxed)) {
    }
  };
  auto candidate = [&](std::uint32_t i, std::uint32_t j) {
    const Pair pair = i < j ? Pair{i, j} : Pair{j, i};
    const std::uint64_t k = key(pair.first, pair.second);
    // A pair not below the best cannot improve the answer: skip the exact test.
    if (k >= best.load(std::memory_order_relaxed)) return;
    if (meet(pair, points)) offer(k);
  };
  auto degenerate = [&](std::uint32_t t) {
    if (degenerate_counts) offer(key(t, t));
  };
  if (across && std::all_of(across->begin(), across->end(),
                            [&](std::uint32_t g) { return g == across->front(); })) {
    // One group: no pair is a candidate, only the degenerate triangles count.
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      if (CGAL::collinear(points[tri[0]], points[tri[1]], points[tri[2]])) degenerate(t);
    }
  } else {
    // The boxes of the non-degenerate triangles (collinearity decided in parallel, the
    // degenerate ones offered in order).
    std::vector<char> flat(mesh.triangles.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.triangles.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t t = range.begin(); t != range.end(); ++t) {
                          const auto& tri = mesh.triangles[t];
                          flat[t] = CGAL::collinear(points[tri[0]], points[tri[1]], points[tri[2]]);
                        }
                      });
    std::vector<BoxGrid::Box> boxes;
    boxes.reserve(mesh.triangles.size());
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      if (flat[t]) {
        degenerate(t);
        continue;
      }
      BoxGrid::Box& b = boxes.emplace_back();
      b.id = t;
      b.group = across ? (*across)[t] : t;  // without groups, every pair is a candidate
      const auto& tri = mesh.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const double x = mesh.vertices[tri[0]][k], y = mesh.vertices[tri[1]][k],
                     z = mesh.vertices[tri[2]][k];
        b.lo[k] = std::min({x, y, z});
        b.hi[k] = std::max({x, y, z});
      }
    }
    BoxGrid(std::move(boxes)).for_each_pair(candidate);
  }
  const std::uint64_t found = best.load();
  if (found == kNone) return std::nullopt;
  return Pair{static_cast<std::uint32_t>(found >> 32), static_cast<std::uint32_t>(found)};
}

}  // namespace

void check_indices_and_coordinates(const TriangleMesh& mesh, const std::string& who) {
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!is_finite(mesh.vertices[v]))
      throw InvalidInputError(who + ": vertex " + std::to_string(v) +
                                  " has a coordinate that is not finite",
                              -1, static_cast<std::int64_t>(v));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      if (v >= mesh.vertices.size())
        throw InvalidInputError(who + ": triangle " + std::to_string(t) +
                                    " uses vertex " + std::to_string(v) + ", but the mesh has " +
                                    std::to_string(mesh.vertices.size()) + " vertices",
                                static_cast<std::int64_t>(t), v);
}

namespace {

// check_indices_and_coordinates, and one group label per triangle.
void check_groups(const TriangleMesh& mesh, const std::vector<std::uint32_t>& group,
                  const std::string& who) {
  check_indices_and_coordinates(mesh, who);
  if (group.size() != mesh.triangles.size())
    throw InvalidInputError(who + ": " + std::to_string(group.size()) + " group labels for " +
                            std::to_string(mesh.triangles.size()) + " triangles");
}

}  // namespace

std::optional<std::pair<std::uint32_t, std::uint32_t>> find_self_intersection(
    const TriangleMesh& mesh) {
  check_indices_and_coordinates(mesh, "find_self_intersection");
  return smallest_meeting_pair(mesh, true, [&](const Pair& p, const std::vector<Point>& points) {
    return triangles_intersect(mesh.triangles[p.first], mesh.triangles[p.second], points);
  });
}

std::optional<std::pair<std::uint32_t, std::uint32_t>> find_crossing(const TriangleMesh& mesh) {
  check_indices_and_coordinates(mesh, "find_crossing");
  return smallest_meeting_pair(mesh, false, [&](const Pair& p, const std::vector<Point>& points) {
    return triangles_cross(mesh.triangles[p.first], mesh.triangles[p.second], points);
  });
}

namespace {

// The smallest pair of intersecting triangles of different groups (and with
// `degenerate_counts` the degenerate triangles as (t, t)).
std::optional<Pair> smallest_pair_across(const TriangleMesh& mesh,
                                         const std::vector<std::uint32_t>& group,
                                         bool degenerate_counts, const std::string& who) {
  check_groups(mesh, group, who);
  return smallest_meeting_pair(
      mesh, degenerate_counts,
      [&](const Pair& p, const std::vector<Point>& points) {
        return triangles_intersect(mesh.triangles[p.first], mesh.triangles[p.second], points);
      },
      &group);
}

}  // namespace

std::optional<std::pair<std::uint32_t, std::uint32_t>> find_intersection_between_groups(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& group) {
  return smallest_pair_across(mesh, group, false, "find_intersection_between_groups");
}

std::optional<std::pair<std::uint32_t, std::uint32_t>> find_self_intersection_across_groups(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& group) {
  return smallest_pair_across(mesh, group, true, "find_self_intersection_across_groups");
}

std::optional<std::pair<std::uint32_t, std::uint32_t>> find_crossing_or_contact_between_groups(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& group, double shallow) {
  check_groups(mesh, group, "find_crossing_or_contact_between_groups");
  return smallest_meeting_pair(mesh, false, [&](const Pair& p, const std::vector<Point>& points) {
    const auto& a = mesh.triangles[p.first];
    const auto& b = mesh.triangles[p.second];
    return group[p.first] != group[p.second] ? triangles_intersect(a, b, points)
                                             : triangles_cross(a, b, points, shallow);
  });
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> intersecting_group_pairs(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& group) {
  check_groups(mesh, group, "intersecting_group_pairs");
  const std::vector<Point> points = cgal_points(mesh);
  std::vector<Pair> found;  // kept sorted: a pair already known skips the exact test
  for_each_box_pair(
      mesh, points,
      [&](std::uint32_t i, std::uint32_t j) {
        std::uint32_t gi = group[i];
        std::uint32_t gj = group[j];
        if (gi == gj) return;
        if (gj < gi) std::swap(gi, gj);
        const Pair key{gi, gj};
        const auto at = std::lower_bound(found.begin(), found.end(), key);
        if (at != found.end() && *at == key) return;
        if (triangles_intersect(mesh.triangles[i], mesh.triangles[j], points)) found.insert(at, key);
      },
      [](std::uint32_t) {});
  return found;
}

std::vector<CrossingSegment> crossing_segments(const TriangleMesh& mesh) {
  check_indices_and_coordinates(mesh, "crossing_segments");
  const std::vector<Point> points = cgal_points(mesh);
  std::vector<CrossingSegment> out;
  auto triangle = [&](std::uint32_t t) {
    const auto& tri = mesh.triangles[t];
    return Triangle(points[tri[0]], points[tri[1]], points[tri[2]]);
  };
  for_each_box_pair(
      mesh, points,
      [&](std::uint32_t x, std::uint32_t y) {
        const std::uint32_t i = std::min(x, y);
        const std::uint32_t j = std::max(x, y);
        if (!triangles_cross(mesh.triangles[i], mesh.triangles[j], points)) return;
        const auto meet = CGAL::intersection(triangle(i), triangle(j));
        if (!meet) return;
        if (const Segment* s = boost::get<Segment>(&*meet)) {
          const Point& a = s->source();
          const Point& b = s->target();
          out.push_back({{a.x(), a.y(), a.z()}, {b.x(), b.y(), b.z()}, i, j});
        }
      },
      [](std::uint32_t) {});
  std::sort(out.begin(), out.end(), [](const CrossingSegment& a, const CrossingSegment& b) {
    return std::pair(a.first, a.second) < std::pair(b.first, b.second);
  });
  return out;
}

bool is_inside_closed_surface(const TriangleMesh& mesh,
                              const std::vector<std::uint32_t>& triangles, const Vec3& point) {
  Box3 box;
  for (std::uint32_t t : triangles)
    for (std::uint32_t v : mesh.triangles[t]) box.extend(mesh.vertices[v]);
  box.extend(point);
  // A segment longer than the box's diagonal from the point leaves the box: it stands for the
  // ray.
  const double length = 2.0 * box.diagonal() + 1.0;
  const Point p(point.x, point.y, point.z);
  // Directions from the golden-angle spiral on the sphere: deterministic, well spread, and
  // with irrational slopes, so a degenerate one is followed by a generic one.
  constexpr int kDirections = 64;
  constexpr double kGoldenAngle = 2.39996322972865332;
  for (int k = 0; k < kDirections; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kDirections;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = kGoldenAngle * (k + 0.5);
    const Vec3 end = point + length * Vec3{r * std::cos(phi), r * std::sin(phi), z};
    const Point q(end.x, end.y, end.z);
    bool degenerate = false;
    std::size_t crossings = 0;
    for (std::uint32_t t : triangles) {
      const auto& tri = mesh.triangles[t];
      const Point a(mesh.vertices[tri[0]].x, mesh.vertices[tri[0]].y, mesh.vertices[tri[0]].z);
      const Point b(mesh.vertices[tri[1]].x, mesh.vertices[tri[1]].y, mesh.vertices[tri[1]].z);
      const Point c(mesh.vertices[tri[2]].x, mesh.vertices[tri[2]].y, mesh.vertices[tri[2]].z);
      const CGAL::Orientation op = CGAL::orientation(a, b, c, p);
      const CGAL::Orientation oq = CGAL::orientation(a, b, c, q);
      if (op == CGAL::COPLANAR || oq == CGAL::COPLANAR) {
        // The segment touches the triangle's plane at an end: it may touch the triangle.
        if (CGAL::do_intersect(Segment(p, q), Triangle(a, b, c))) degenerate = true;
        if (degenerate) break;
        continue;
      }
      if (op == oq) continue;  // both ends on one side of the plane
      // The segment crosses the plane: inside the triangle iff the three edges turn the same
      // way around it; on an edge or a vertex when one orientation is zero.
      const CGAL::Orientation e0 = CGAL::orientation(p, q, a, b);
      const CGAL::Orientation e1 = CGAL::orientation(p, q, b, c);
      const CGAL::Orientation e2 = CGAL::orientation(p, q, c, a);
      if (e0 == CGAL::COPLANAR || e1 == CGAL::COPLANAR || e2 == CGAL::COPLANAR) {
        degenerate = true;
        break;
      }
      if (e0 == e1 && e1 == e2) ++crossings;
    }
    if (!degenerate) return crossings % 2 == 1;
  }
  throw InternalError("is_inside_closed_surface: every ray from (" + std::to_string(point.x) +
                      ", " + std::to_string(point.y) + ", " + std::to_string(point.z) +
                      ") meets an edge or a vertex: the point is on the surface");
}

}  // namespace rdmesh
