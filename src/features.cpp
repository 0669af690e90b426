// Feature curves, corners and patches of a triangle mesh (rdmesh/features.h), and the
// reader of CGAL's polylines format. No CGAL: the edges come from sorted_edge_uses (a
// counting sort), the patches and border loops from union-find, so everything is linear in
// the mesh and depends on its order only.

#include "rdmesh/features.h"

#include <algorithm>
#include <tuple>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <system_error>

#include "feature_polylines.h"
#include "rdmesh/errors.h"
#include "union_find.h"

namespace rdmesh {
namespace {

/// A triangle whose height is below this fraction of its longest edge has no normal of its
/// own: its cross product is then rounding (a collinear triple rounded to doubles has a
/// height near 1e-16 of its coordinates), and the seam triangles that close T-junctions
/// (prepare_input keeps them) are exactly collinear.
constexpr double kDegenerateHeight = 1e-12;

constexpr double kDegreesPerRadian = 57.295779513082320877;  // 180 / pi
constexpr std::uint8_t kNoFeature = 0xFF;

using Kind = FeatureCurve::Kind;

// One undirected edge: its uses are uses[first, first + count).
struct Edge {
  std::uint32_t lo, hi;
  std::uint32_t first, count;
};

std::vector<Edge> group_edges(const std::vector<EdgeUse>& uses) {
  std::vector<Edge> edges;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i + 1;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    edges.push_back({uses[i].lo, uses[i].hi, static_cast<std::uint32_t>(i),
                     static_cast<std::uint32_t>(j - i)});
    i = j;
  }
  return edges;
}

// Unit normals, made up for zero-area triangles: such a triangle lies along its longest
// edge, so the neighbour across that edge lies on it and lends its normal (turned when the
// two run along the edge the same way, i.e. are oriented against each other). A neighbour
// that has none yet lends later, breadth first from the triangles with normals of their
// own, the lender chosen longest edge first among those that have one; a cluster of
// zero-area triangles with no such neighbour keeps no normal (its edges are never sharp).
struct Normals {
  std::vector<Vec3> n;
  std::vector<char> has;
  std::size_t degenerate = 0;
};

Normals triangle_normals(const TriangleMesh& mesh, const std::vector<EdgeUse>& uses,
                         const std::vector<Edge>& edges,
                         const std::vector<std::uint32_t>& triangle_edges) {
  const std::size_t nt = mesh.triangles.size();
  Normals out;
  out.n.assign(nt, Vec3{});
  out.has.assign(nt, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3& a = mesh.vertices[tri[0]];
    const Vec3& b = mesh.vertices[tri[1]];
    const Vec3& c = mesh.vertices[tri[2]];
    const double longest2 =
        std::max({squared_distance(a, b), squared_distance(b, c), squared_distance(c, a)});
    const Vec3 cr = cross(b - a, c - a);
    const double twice_area = norm(cr);
    if (twice_area > kDegenerateHeight * longest2) {
      out.n[t] = cr / twice_area;
      out.has[t] = 1;
    } else {
      ++out.degenerate;
    }
  }
  if (out.degenerate == 0) return out;

  // The neighbour across edge k of t (the other use of a two-triangle edge), or none.
  const auto across = [&](std::uint32_t t, int k, EdgeUse& mine, EdgeUse& other) {
    const Edge& e = edges[triangle_edges[3 * t + k]];
    if (e.count != 2) return false;
    const EdgeUse& u0 = uses[e.first];
    const EdgeUse& u1 = uses[e.first + 1];
    mine = u0.triangle == t ? u0 : u1;
    other = u0.triangle == t ? u1 : u0;
    return true;
  };
  std::vector<char> queued(nt, 0);
  std::vector<std::uint32_t> queue;
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (out.has[t]) continue;
    for (int k = 0; k < 3 && !queued[t]; ++k) {
      EdgeUse mine{}, other{};
      if (across(t, k, mine, other) && out.has[other.triangle]) {
        queued[t] = 1;
        queue.push_back(t);
      }
    }
  }
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const std::uint32_t t = queue[i];
    const auto& tri = mesh.triangles[t];
    std::array<int, 3> order{0, 1, 2};
    std::array<double, 3> length{};
    for (int k = 0; k < 3; ++k)
      length[k] = squared_distance(mesh.vertices[tri[k]], mesh.vertices[tri[(k + 1) % 3]]);
    std::stable_sort(order.begin(), order.end(),
                     [&](int x, int y) { return length[x] > length[y]; });
    for (const int k : order) {
      EdgeUse mine{}, other{};
      if (!across(t, k, mine, other) || !out.has[other.triangle]) continue;
      out.n[t] = mine.forward != other.forward ? out.n[other.triangle] : -out.n[other.triangle];
      out.has[t] = 1;
      break;
    }
    for (int k = 0; k < 3; ++k) {
      EdgeUse mine{}, other{};
      if (across(t, k, mine, other) && !out.has[other.triangle] && !queued[other.triangle]) {
        queued[other.triangle] = 1;
        queue.push_back(other.triangle);
      }
    }
  }
  return out;
}

void validate(const TriangleMesh& mesh, const FeatureOptions& options) {
  if (!(options.angle_deg > 0.0 && options.angle_deg < 180.0))
    throw InvalidInputError("detect_features: angle_deg must be in (0, 180), got " +
                            std::to_string(options.angle_deg));
  if (!(options.continuation_deg >= 0.0 && options.continuation_deg < 180.0))
    throw InvalidInputError("detect_features: continuation_deg must be in [0, 180), got " +
                            std::to_string(options.continuation_deg));
  if (!(options.corner_turn_deg >= 0.0 && options.corner_turn_deg <= 180.0))
    throw InvalidInputError("detect_features: corner_turn_deg must be in [0, 180], got " +
                            std::to_string(options.corner_turn_deg));
  if (mesh.vertices.size() >= UINT32_MAX || mesh.triangles.size() >= UINT32_MAX / 3)
    throw InvalidInputError("detect_features: the mesh is too large for 32-bit ids");
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!is_finite(mesh.vertices[v]))
      throw InvalidInputError("detect_features: vertex " + std::to_string(v) +
                                  " has a non-finite coordinate",
                              -1, static_cast<std::int64_t>(v));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (const std::uint32_t v : tri)
      if (v >= mesh.vertices.size())
        throw InvalidInputError("detect_features: triangle " + std::to_string(t) +
                                    " uses vertex " + std::to_string(v) + ", but the mesh has " +
                                    std::to_string(mesh.vertices.size()) + " vertices",
                                static_cast<std::int64_t>(t), v);
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0])
      throw InvalidInputError("detect_features: triangle " + std::to_string(t) +
                                  " uses a vertex twice (collapsed; prepare_input removes them)",
                              static_cast<std::int64_t>(t));
  }
}

// The angle in degrees between directions u and w (0 when either is zero).
double turn_deg(const Vec3& u, const Vec3& w) {
  if (squared_norm(u) == 0.0 || squared_norm(w) == 0.0) return 0.0;
  return std::atan2(norm(cross(u, w)), dot(u, w)) * kDegreesPerRadian;
}

// Compressed lists: the items of key k are items[start[k], start[k + 1]), in order of
// insertion (a counting sort, so deterministic).
struct Lists {
  std::vector<std::uint32_t> start, items;
  std::size_t size(std::uint32_t k) const { return start[k + 1] - start[k]; }
  const std::uint32_t* begin(std::uint32_t k) const { return items.data() + start[k]; }
  const std::uint32_t* end(std::uint32_t k) const { return items.data() + start[k + 1]; }
};

template <class ForEach>
Lists make_lists(std::size_t keys, ForEach&& for_each) {
  Lists l;
  l.start.assign(keys + 1, 0);
  for_each([&](std::uint32_t k, std::uint32_t) { ++l.start[k + 1]; });
  for (std::size_t k = 0; k < keys; ++k) l.start[k + 1] += l.start[k];
  l.items.resize(l.start[keys]);
  std::vector<std::uint32_t> fill(l.start.begin(), l.start.end() - 1);
  for_each([&](std::uint32_t k, std::uint32_t item) { l.items[fill[k]++] = item; });
  return l;
}

// Creases continued (FeatureOptions::continuation_deg): from each vertex where sharp edges
// alone end (one of them) or turn by more than corner_turn_deg (two), the surface's fold
// is followed along the sharpest edge whose normals are more than continuation_deg apart
// and that turns by at most corner_turn_deg from the way in, until it reaches a feature
// edge's vertex or itself; such a path becomes sharp edges. A path that runs out of folds
// first, or runs longer than kMaxContinuation edges (a walk across a tessellation whose
// every edge is a fold, not a crease going on), is left. The starts are taken in vertex
// order, each seeing the paths before it; the count of edges made sharp.
//
// At a hairpin (two creases meeting at less than kHairpinDeg) the fold is followed down to
// kHairpinFoldDeg, turning by up to kHairpinTurnDeg. There the surface on the wide side
// usually is two faces meeting along a seam too gentle to be a crease (a cylinder crossing a
// box's edge nearly along it: the box's two faces and the cylinder; the seam is where the
// cylinder meets the top face). Left one patch, that side holds both creases, a few degrees
// apart and as close in space, at every scale down to the corner: its own sample cannot tell
// them apart, and its facets span the narrow face between them (RandomPiecewiseUnions: 5 of
// 160 cases fell back to the smooth mesh so, at hairpins of 1.4–8.9°, and 2 of 400 more at
// 0.6–0.8° whose seams fold by 0.9–1.7°: two boxes turned by a few hundredths of a radian).
// Cut along the seam, each side holds one.
constexpr std::size_t kMaxContinuation = 1024;
constexpr double kHairpinDeg = 60.0;
constexpr double kHairpinFoldDeg = 0.5;
constexpr double kHairpinTurnDeg = 90.0;
std::size_t continue_creases(const TriangleMesh& mesh, const std::vector<Edge>& edges,
                             const std::vector<double>& cos_normals, const FeatureOptions& options,
                             std::vector<std::uint8_t>& kind) {
  const std::size_t nv = mesh.vertices.size();
  const Lists at_vertex = make_lists(nv, [&](auto&& add) {
    for (std::uint32_t e = 0; e < edges.size(); ++e) {
      add(edges[e].lo, e);
      add(edges[e].hi, e);
    }
  });
  const auto other_end = [&](std::uint32_t e, std::uint32_t v) { return edges[e].lo == v ? edges[e].hi : edges[e].lo; };
  const auto sharp = [&](std::uint32_t e) { return kind[e] == static_cast<std::uint8_t>(Kind::Sharp); };
  std::vector<std::uint32_t> degree(nv, 0);  // feature edges at each vertex
  for (std::uint32_t e = 0; e < edges.size(); ++e)
    if (kind[e] != kNoFeature) ++degree[edges[e].lo], ++degree[edges[e].hi];
  const double cos_fold = std::cos(options.continuation_deg / kDegreesPerRadian);
  std::size_t made = 0;
  std::vector<std::uint32_t> path_edges, path_vertices;
  std::vector<char> on_path(nv, 0);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (degree[v] == 0 || degree[v] > 2) continue;
    std::uint32_t in[2]{}, k = 0;
    bool all_sharp = true;
    for (const std::uint32_t* e = at_vertex.begin(v); e != at_vertex.end(v); ++e)
      if (kind[*e] != kNoFeature) {
        all_sharp &= sharp(*e);
        in[k++] = *e;
      }
    if (!all_sharp) continue;
    // The way in: along the one crease; at a sharp turn, none (the fold may leave either way).
    Vec3 way{};
    double cos_path = cos_fold, max_turn = options.corner_turn_deg;
    if (k == 1) {
      way = mesh.vertices[v] - mesh.vertices[other_end(in[0], v)];
    } else {
      const double turn = turn_deg(mesh.vertices[v] - mesh.vertices[other_end(in[0], v)],
                                   mesh.vertices[other_end(in[1], v)] - mesh.vertices[v]);
      if (turn <= options.corner_turn_deg) continue;  // a crease going on: no end
      if (180.0 - turn < kHairpinDeg) {
        cos_path = std::cos(kHairpinFoldDeg / kDegreesPerRadian);
        max_turn = kHairpinTurnDeg;
      }
    }
    path_edges.clear();
    path_vertices.assign(1, v);
    on_path[v] = 1;
    bool reached = false;
    for (std::uint32_t u = v, from = UINT32_MAX;;) {
      std::uint32_t best = UINT32_MAX;
      for (const std::uint32_t* e = at_vertex.begin(u); e != at_vertex.end(u); ++e) {
        if (kind[*e] != kNoFeature || !(cos_normals[*e] < cos_path)) continue;
        const std::uint32_t w = other_end(*e, u);
        if (w == from) continue;
        if (squared_norm(way) > 0.0 && turn_deg(way, mesh.vertices[w] - mesh.vertices[u]) > max_turn)
          continue;
        if (best == UINT32_MAX || cos_normals[*e] < cos_normals[best]) best = *e;
      }
      if (best == UINT32_MAX || path_edges.size() == kMaxContinuation) break;
      const std::uint32_t w = other_end(best, u);
      path_edges.push_back(best);
      if (degree[w] > 0 || on_path[w]) {
        reached = true;
        break;
      }
      on_path[w] = 1;
      path_vertices.push_back(w);
      way = mesh.vertices[w] - mesh.vertices[u];
      from = u;
      u = w;
    }
    for (const std::uint32_t u : path_vertices) on_path[u] = 0;
    if (!reached) continue;
    for (const std::uint32_t e : path_edges) {
      kind[e] = static_cast<std::uint8_t>(Kind::Sharp);
      ++degree[edges[e].lo];
      ++degree[edges[e].hi];
    }
    made += path_edges.size();
  }
  return made;
}

// The patches' V − E + F, border loops and area (see PatchTopology).
void patch_topology(FeatureSet& fs, const std::vector<EdgeUse>& uses,
                    const std::vector<Edge>& edges, std::size_t patch_count) {
  const TriangleMesh& mesh = fs.mesh;
  const auto& patch = fs.triangle_patch;
  fs.patches.assign(patch_count, PatchTopology{});
  std::vector<long long> chi(patch_count, 0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    PatchTopology& p = fs.patches[patch[t]];
    ++p.triangles;
    ++chi[patch[t]];
    const auto& tri = mesh.triangles[t];
    p.area += 0.5 * norm(cross(mesh.vertices[tri[1]] - mesh.vertices[tri[0]],
                               mesh.vertices[tri[2]] - mesh.vertices[tri[0]]));
  }
  // V: the distinct patches of each vertex's triangles.
  const Lists at_vertex = make_lists(mesh.vertices.size(), [&](auto&& add) {
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
      for (const std::uint32_t v : mesh.triangles[t]) add(v, t);
  });
  std::vector<std::uint32_t> stamp(patch_count, UINT32_MAX);
  for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v)
    for (const std::uint32_t* t = at_vertex.begin(v); t != at_vertex.end(v); ++t)
      if (stamp[patch[*t]] != v) {
        stamp[patch[*t]] = v;
        ++chi[patch[*t]];
      }
  // E, and the border loops: corners (3 × triangle + k) at one vertex are joined across the
  // edges the patch has on both sides, so each class is a fan of the patch at the vertex;
  // a border edge of the patch joins its triangle's corners at its two ends, so each class
  // holding a border edge is one loop (its open fans joined by its edges).
  UnionFind corners(3 * mesh.triangles.size());
  std::vector<std::uint32_t> border_use;  // a use of each border edge of a patch
  std::vector<std::pair<std::uint32_t, std::uint32_t>> by_patch;  // (patch, use) of one edge
  for (const Edge& e : edges) {
    by_patch.clear();
    for (std::uint32_t i = e.first; i < e.first + e.count; ++i)
      by_patch.emplace_back(patch[uses[i].triangle], i);
    std::sort(by_patch.begin(), by_patch.end());
    for (std::size_t i = 0; i < by_patch.size();) {
      std::size_t j = i + 1;
      for (; j < by_patch.size() && by_patch[j].first == by_patch[i].first; ++j) {
        const EdgeUse& x = uses[by_patch[j - 1].second];
        const EdgeUse& y = uses[by_patch[j].second];
        corners.unite(x.corner_at(true), y.corner_at(true));
        corners.unite(x.corner_at(false), y.corner_at(false));
      }
      --chi[by_patch[i].first];
      if (j == i + 1) {
        const EdgeUse& x = uses[by_patch[i].second];
        corners.unite(x.corner_at(true), x.corner_at(false));
        border_use.push_back(by_patch[i].second);
      }
      i = j;
    }
  }
  std::vector<char> counted(3 * mesh.triangles.size(), 0);
  for (const std::uint32_t i : border_use) {
    const std::uint32_t root = corners.find(uses[i].corner_at(true));
    if (counted[root]) continue;
    counted[root] = 1;
    ++fs.patches[patch[uses[i].triangle]].border_loops;
  }
  for (std::size_t p = 0; p < patch_count; ++p) {
    PatchTopology& t = fs.patches[p];
    t.euler_characteristic = static_cast<int>(chi[p]);
    t.genus = (2 - t.euler_characteristic - static_cast<int>(t.border_loops)) / 2;
  }
}

// Detection on a mesh whose user edges are known (sorted (lo, hi) pairs).
void detect(FeatureSet& fs, const std::vector<std::array<std::uint32_t, 2>>& user_edges,
            const FeatureOptions& options) {
  const TriangleMesh& mesh = fs.mesh;
  const std::size_t nt = mesh.triangles.size();
  const std::vector<EdgeUse> uses = sorted_edge_uses(mesh.triangles);
  const std::vector<Edge> edges = group_edges(uses);
  std::vector<std::uint32_t> triangle_edges(3 * nt);
  for (std::uint32_t e = 0; e < edges.size(); ++e)
    for (std::uint32_t i = edges[e].first; i < edges[e].first + edges[e].count; ++i)
      triangle_edges[3 * uses[i].triangle + uses[i].corner] = e;

  // Kinds, by priority: the count of triangles first, then the user's, then the angle.
  std::vector<std::uint8_t> kind(edges.size(), kNoFeature);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (edges[e].count == 1) kind[e] = static_cast<std::uint8_t>(Kind::Border);
    if (edges[e].count >= 3) kind[e] = static_cast<std::uint8_t>(Kind::NonManifold);
  }
  {
    std::size_t e = 0;
    for (const auto& [lo, hi] : user_edges) {
      while (e < edges.size() && (edges[e].lo < lo || (edges[e].lo == lo && edges[e].hi < hi)))
        ++e;
      if (e == edges.size() || edges[e].lo != lo || edges[e].hi != hi)
        throw InternalError("detect_features: a polyline edge (" + std::to_string(lo) + ", " +
                            std::to_string(hi) + ") is not an edge of the mesh");
      if (kind[e] == kNoFeature) kind[e] = static_cast<std::uint8_t>(Kind::User);
    }
  }
  if (options.sharp_edges) {
    const Normals normals = triangle_normals(mesh, uses, edges, triangle_edges);
    const double cos_sharp = std::cos(options.angle_deg / kDegreesPerRadian);
    // The cosine of the angle between each two-triangle edge's normals (2: none).
    std::vector<double> cos_normals(edges.size(), 2.0);
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (edges[e].count != 2) continue;
      const EdgeUse& x = uses[edges[e].first];
      const EdgeUse& y = uses[edges[e].first + 1];
      if (!normals.has[x.triangle] || !normals.has[y.triangle]) continue;
      // Triangles running along the edge the same way face against each other: turn one.
      const Vec3 ny = x.forward != y.forward ? normals.n[y.triangle] : -normals.n[y.triangle];
      cos_normals[e] = dot(normals.n[x.triangle], ny);
      if (kind[e] == kNoFeature && cos_normals[e] < cos_sharp) kind[e] = static_cast<std::uint8_t>(Kind::Sharp);
    }
    if (options.continuation_deg > 0.0)
      fs.continued_edges = continue_creases(mesh, edges, cos_normals, options, kind);
  }

  // Patches: triangles joined across the edges of two triangles that are no feature,
  // numbered in order of first triangle.
  std::uint32_t patch_count = 0;
  const auto find_patches = [&] {
    UnionFind joined(nt);
    for (std::size_t e = 0; e < edges.size(); ++e)
      if (kind[e] == kNoFeature && edges[e].count == 2)
        joined.unite(uses[edges[e].first].triangle, uses[edges[e].first + 1].triangle);
    fs.triangle_patch.assign(nt, 0);
    std::vector<std::uint32_t> root_patch(nt, UINT32_MAX);
    patch_count = 0;
    for (std::uint32_t t = 0; t < nt; ++t) {
      const std::uint32_t r = joined.find(t);
      if (root_patch[r] == UINT32_MAX) root_patch[r] = patch_count++;
      fs.triangle_patch[t] = root_patch[r];
    }
  };
  find_patches();
  // Thin islands join the patch around them, until none is left (joining one may make its
  // neighbour an island of another).
  for (bool joined_one = options.min_island_width > 0.0 || options.min_patch_width > 0.0; joined_one;) {
    joined_one = false;
    constexpr std::uint32_t kNone = UINT32_MAX, kMany = UINT32_MAX - 1;
    std::vector<std::uint32_t> around(patch_count, kNone);  // the one patch across, or kMany
    std::vector<double> area(patch_count, 0.0), perimeter(patch_count, 0.0);
    for (std::uint32_t t = 0; t < nt; ++t) {
      const auto& tri = mesh.triangles[t];
      area[fs.triangle_patch[t]] +=
          0.5 * norm(cross(mesh.vertices[tri[1]] - mesh.vertices[tri[0]], mesh.vertices[tri[2]] - mesh.vertices[tri[0]]));
    }
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (kind[e] == kNoFeature) continue;
      const double length = distance(mesh.vertices[edges[e].lo], mesh.vertices[edges[e].hi]);
      const bool sharp = kind[e] == static_cast<std::uint8_t>(Kind::Sharp);
      for (std::uint32_t i = edges[e].first; i < edges[e].first + edges[e].count; ++i) {
        const std::uint32_t p = fs.triangle_patch[uses[i].triangle];
        perimeter[p] += length;
        const std::uint32_t other =
            sharp ? fs.triangle_patch[uses[i == edges[e].first ? i + 1 : edges[e].first].triangle] : kMany;
        if (other == p || around[p] == kMany) around[p] = kMany;
        else if (around[p] == kNone) around[p] = other;
        else if (around[p] != other) around[p] = kMany;
      }
    }
    // A patch thinner than min_patch_width joins the neighbour it shares the longest sharp
    // edges with (ties: the lower id).
    std::vector<std::uint32_t> into(patch_count, kNone);
    if (options.min_patch_width > 0.0) {
      std::vector<std::tuple<std::uint32_t, std::uint32_t, double>> shared;  // (patch, other, length)
      for (std::size_t e = 0; e < edges.size(); ++e) {
        if (kind[e] != static_cast<std::uint8_t>(Kind::Sharp)) continue;
        const std::uint32_t a = fs.triangle_patch[uses[edges[e].first].triangle];
        const std::uint32_t b = fs.triangle_patch[uses[edges[e].first + 1].triangle];
        if (a == b) continue;
        const double length = distance(mesh.vertices[edges[e].lo], mesh.vertices[edges[e].hi]);
        shared.emplace_back(a, b, length);
        shared.emplace_back(b, a, length);
      }
      std::sort(shared.begin(), shared.end());
      std::vector<double> best(patch_count, -1.0);
      for (std::size_t i = 0; i < shared.size();) {
        std::size_t j = i;
        double total = 0.0;
        for (; j < shared.size() && std::get<0>(shared[j]) == std::get<0>(shared[i]) &&
               std::get<1>(shared[j]) == std::get<1>(shared[i]);
             ++j)
          total += std::get<2>(shared[j]);
        const std::uint32_t p = std::get<0>(shared[i]);
        if (total > best[p] && 2.0 * area[p] / perimeter[p] < options.min_patch_width) {
          best[p] = total;
          into[p] = std::get<1>(shared[i]);
        }
        i = j;
      }
    }
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (kind[e] != static_cast<std::uint8_t>(Kind::Sharp)) continue;
      const std::uint32_t a = fs.triangle_patch[uses[edges[e].first].triangle];
      const std::uint32_t b = fs.triangle_patch[uses[edges[e].first + 1].triangle];
      bool join = (into[a] == b) || (into[b] == a);
      for (const std::uint32_t p : {a, b})
        join |= around[p] < kMany && 2.0 * area[p] / perimeter[p] < options.min_island_width;
      if (!join) continue;
      kind[e] = kNoFeature;
      ++fs.island_edges;
      joined_one = true;
    }
    if (joined_one) {
      const std::uint32_t before = patch_count;
      find_patches();
      fs.islands_joined += before - patch_count;
    }
  }
  // Creases inside a patch, when left out: the patches stay as they are (those edges join
  // nothing), only the curves lose them.
  if (!options.inner_creases)
    for (std::size_t e = 0; e < edges.size(); ++e)
      if (kind[e] == static_cast<std::uint8_t>(Kind::Sharp) &&
          fs.triangle_patch[uses[edges[e].first].triangle] == fs.triangle_patch[uses[edges[e].first + 1].triangle]) {
        kind[e] = kNoFeature;
        ++fs.inner_crease_edges;
      }
  patch_topology(fs, uses, edges, patch_count);

  // Feature edges, and each vertex's.
  std::vector<std::uint32_t> feature;  // edge ids
  for (std::uint32_t e = 0; e < edges.size(); ++e) {
    if (kind[e] == kNoFeature) continue;
    feature.push_back(e);
    switch (static_cast<Kind>(kind[e])) {
      case Kind::Sharp: ++fs.sharp_edges; break;
      case Kind::Border: ++fs.border_edges; break;
      case Kind::NonManifold: ++fs.non_manifold_edges; break;
      case Kind::User: ++fs.user_edges; break;
    }
  }
  const Lists at_vertex = make_lists(mesh.vertices.size(), [&](auto&& add) {
    for (std::uint32_t f = 0; f < feature.size(); ++f) {
      add(edges[feature[f]].lo, f);
      add(edges[feature[f]].hi, f);
    }
  });
  const auto other_end = [&](std::uint32_t f, std::uint32_t v) {
    return edges[feature[f]].lo == v ? edges[feature[f]].hi : edges[feature[f]].lo;
  };

  // Corners: ends and branches, a change of kind, a sharp turn.
  std::vector<char> is_corner(mesh.vertices.size(), 0);
  for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v) {
    const std::size_t degree = at_vertex.size(v);
    if (degree == 0) continue;
    bool corner = degree != 2;
    for (const std::uint32_t* f = at_vertex.begin(v); f != at_vertex.end(v) && !corner; ++f)
      corner = kind[feature[*f]] != kind[feature[*at_vertex.begin(v)]];
    if (!corner) {
      const Vec3& p = mesh.vertices[v];
      const Vec3 in = p - mesh.vertices[other_end(at_vertex.begin(v)[0], v)];
      const Vec3 out = mesh.vertices[other_end(at_vertex.begin(v)[1], v)] - p;
      corner = turn_deg(in, out) > options.corner_turn_deg;
    }
    if (corner) {
      is_corner[v] = 1;
      fs.corners.push_back(v);
    }
  }

  // Curves: from every corner along each of its unused feature edges to the next corner;
  // then the loops left, each from the lower end of its first edge.
  std::vector<char> used(feature.size(), 0);
  const auto walk = [&](std::uint32_t start, std::uint32_t f) {
    FeatureCurve c;
    c.kind = static_cast<Kind>(kind[feature[f]]);
    c.vertices.push_back(start);
    std::uint32_t v = start;
    while (true) {
      used[f] = 1;
      const Edge& e = edges[feature[f]];
      for (std::uint32_t i = e.first; i < e.first + e.count; ++i)
        c.patches.push_back(fs.triangle_patch[uses[i].triangle]);
      v = other_end(f, v);
      c.vertices.push_back(v);
      if (is_corner[v] || v == start) break;
      const std::uint32_t* next = at_vertex.begin(v);
      f = next[0] == f ? next[1] : next[0];  // a vertex that is no corner has two
      if (used[f]) break;
    }
    c.closed = c.vertices.front() == c.vertices.back();
    std::sort(c.patches.begin(), c.patches.end());
    c.patches.erase(std::unique(c.patches.begin(), c.patches.end()), c.patches.end());
    fs.curves.push_back(std::move(c));
  };
  for (const std::uint32_t v : fs.corners)
    for (const std::uint32_t* f = at_vertex.begin(v); f != at_vertex.end(v); ++f)
      if (!used[*f]) walk(v, *f);
  for (std::uint32_t f = 0; f < feature.size(); ++f)
    if (!used[f]) walk(edges[feature[f]].lo, f);
}

[[noreturn]] void parse_error(const std::string& path, std::size_t line, const std::string& what) {
  throw InvalidInputError(path + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

FeatureSet detect_features(const TriangleMesh& mesh, const FeatureOptions& options) {
  validate(mesh, options);
  FeatureSet fs;
  std::vector<std::array<std::uint32_t, 2>> user_edges;
  if (options.polylines.empty()) {
    fs.mesh = mesh;
    fs.triangle_origin.resize(mesh.triangles.size());
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) fs.triangle_origin[t] = t;
  } else {
    PolylineEdit edit = insert_polylines(mesh, options);
    fs.mesh = std::move(edit.mesh);
    fs.triangle_origin = std::move(edit.triangle_origin);
    user_edges = std::move(edit.user_edges);
  }
  detect(fs, user_edges, options);
  return fs;
}

std::vector<Polyline> read_polylines(const std::string& path, std::vector<std::size_t>* lines) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open polylines file '" + path + "': " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw IoError("cannot read polylines file '" + path + "'");
  const std::string text = buffer.str();

  std::vector<Polyline> out;
  if (lines) lines->clear();
  std::size_t line_no = 0;
  std::vector<std::string_view> words;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    words.clear();
    for (std::size_t i = 0; i < line.size();) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      std::size_t j = i;
      while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
      if (j > i) words.push_back(line.substr(i, j - i));
      i = j;
    }
    if (words.empty() || words[0].front() == '#') continue;

    std::uint64_t count = 0;
    const auto [end, ec] = std::from_chars(words[0].data(), words[0].data() + words[0].size(), count);
    if (ec != std::errc() || end != words[0].data() + words[0].size() || count == 0)
      parse_error(path, line_no,
                  "the point count '" + std::string(words[0]) + "' is not a positive integer");
    const std::size_t numbers = words.size() - 1;
    if (count > numbers || numbers != 3 * count)  // count ≤ numbers: 3 × count cannot overflow
      parse_error(path, line_no,
                  "the count says " + std::string(words[0]) + " points (" +
                      (count > numbers ? std::string(words[0]) : std::to_string(3 * count)) +
                      (count > numbers ? " × 3" : "") + " coordinates) but the line has " +
                      std::to_string(numbers) +
                      (count > numbers || numbers < 3 * count ? " (too few)" : " (too many)"));
    Polyline poly;
    poly.reserve(count);
    std::array<double, 3> xyz{};
    for (std::size_t k = 0; k < numbers; ++k) {
      std::string_view w = words[1 + k];
      if (w.size() > 1 && w.front() == '+') w.remove_prefix(1);  // from_chars takes no '+'
      double value = 0.0;
      const auto [e, err] = std::from_chars(w.data(), w.data() + w.size(), value);
      if (err == std::errc::result_out_of_range || (err == std::errc() && !std::isfinite(value)))
        parse_error(path, line_no,
                    "coordinate " + std::to_string(k + 1) + " '" + std::string(words[1 + k]) +
                        "' is not a finite number");
      if (err != std::errc() || e != w.data() + w.size())
        parse_error(path, line_no,
                    "coordinate " + std::to_string(k + 1) + " '" + std::string(words[1 + k]) +
                        "' is not a number");
      xyz[k % 3] = value;
      if (k % 3 == 2) poly.push_back({xyz[0], xyz[1], xyz[2]});
    }
    out.push_back(std::move(poly));
    if (lines) lines->push_back(line_no);
  }
  return out;
}

std::vector<TriangleMesh> split_by_label(const TriangleMesh& mesh,
                                         const std::vector<std::uint32_t>& label, std::size_t count) {
  std::vector<TriangleMesh> out(count);
  std::vector<std::vector<std::uint32_t>> of_label(count);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    if (label[t] < count) of_label[label[t]].push_back(t);
  std::vector<std::uint32_t> local(mesh.vertices.size());
  std::vector<std::uint32_t> stamp(mesh.vertices.size(), UINT32_MAX);
  for (std::uint32_t k = 0; k < count; ++k)
    for (const std::uint32_t t : of_label[k]) {
      std::array<std::uint32_t, 3> tri;
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t v = mesh.triangles[t][i];
        if (stamp[v] != k) {
          stamp[v] = k;
          local[v] = static_cast<std::uint32_t>(out[k].vertices.size());
          out[k].vertices.push_back(mesh.vertices[v]);
        }
        tri[i] = local[v];
      }
      out[k].triangles.push_back(tri);
    }
  return out;
}

PatchTopology facets_topology(const TriangleMesh& facets) {
  const MeshTopology t = analyze_topology(facets);
  PatchTopology p;
  p.triangles = t.triangles;
  for (const ComponentTopology& c : t.components) {
    p.euler_characteristic += c.euler_characteristic;
    p.border_loops += c.border_loops;
    p.area += c.area;
  }
  p.genus = (2 * static_cast<int>(t.components.size()) - p.euler_characteristic -
             static_cast<int>(p.border_loops)) / 2;
  return p;
}

}  // namespace rdmesh
