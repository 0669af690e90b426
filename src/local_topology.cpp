// Patches of a triangle mesh around points: their Euler characteristics and the handles
// they hold or are passed through by (see local_topology.h).

#include "local_topology.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "grid_key.h"

namespace rdmesh {
namespace {

constexpr std::uint32_t kNone = UINT32_MAX;
// The handle count's flood budget: this many triangles per patch triangle, at least the floor.
constexpr std::size_t kFloodPerPatch = 64;
constexpr std::size_t kFloodFloor = 1 << 14;

// The used vertices (those with a triangle: first[v + 1] > first[v]) by grid key, then id.
std::vector<std::pair<std::uint64_t, std::uint32_t>> used_by_cell(
    const std::vector<Vec3>& vertices, const std::vector<std::uint32_t>& first,
    const GridKey& key) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cells;
  for (std::uint32_t v = 0; v < vertices.size(); ++v)
    if (first[v + 1] > first[v]) cells.emplace_back(key(vertices[v]), v);
  std::sort(cells.begin(), cells.end());
  return cells;
}

}  // namespace

MeshPatches::MeshPatches(const TriangleMesh& mesh) : mesh_(mesh) {
  const std::size_t nt = mesh.triangles.size();
  const std::size_t nv = mesh.vertices.size();
  across_.assign(3 * nt, kNone);
  const std::vector<EdgeUse> edges = sorted_edge_uses(mesh.triangles);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    if (j == i + 2) {
      across_[3 * edges[i].triangle + edges[i].corner] = edges[i + 1].triangle;
      across_[3 * edges[i + 1].triangle + edges[i + 1].corner] = edges[i].triangle;
    }
    i = j;
  }
  first_.assign(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (std::uint32_t v : t) ++first_[v + 1];
  std::partial_sum(first_.begin(), first_.end(), first_.begin());
  star_.resize(3 * nt);
  closed_.assign(nv, 1);
  std::vector<std::uint32_t> next(first_.begin(), first_.end() - 1);
  for (std::uint32_t t = 0; t < nt; ++t)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = mesh.triangles[t][c];
      star_[next[v]++] = t;
      if (across_[3 * t + c] == kNone) {
        closed_[v] = 0;
        closed_[mesh.triangles[t][(c + 1) % 3]] = 0;
      }
    }
  in_patch_.assign(nt, 0);
  counted_.assign(nv, 0);
  walked_.assign(3 * nt, 0);
  owner_stamp_.assign(nt, 0);
  owner_.assign(nt, 0);
}

LocalTopology MeshPatches::topology(std::uint32_t start, const Vec3& centre, double radius,
                                    std::vector<std::uint32_t>* triangles) {
  if (++stamp_ == 0) {  // the stamps wrapped: clear them
    for (auto* v : {&in_patch_, &counted_, &walked_, &owner_stamp_})
      std::fill(v->begin(), v->end(), 0);
    stamp_ = 1;
  }
  const std::uint32_t s = stamp_;
  const double sq_radius = radius * radius;
  patch_.clear();
  for (std::uint32_t i = first_[start]; i < first_[start + 1]; ++i) {
    if (in_patch_[star_[i]] == s) continue;
    in_patch_[star_[i]] = s;
    patch_.push_back(star_[i]);
  }
  stack_ = patch_;
  while (!stack_.empty()) {
    const std::uint32_t t = stack_.back();
    stack_.pop_back();
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t n = across_[3 * t + c];
      if (n == kNone || in_patch_[n] == s) continue;
      bool near = false;
      for (std::uint32_t v : mesh_.triangles[n])
        near = near || squared_distance(mesh_.vertices[v], centre) <= sq_radius;
      if (!near) continue;
      in_patch_[n] = s;
      patch_.push_back(n);
      stack_.push_back(n);
    }
  }
  // Counting a vertex once per fan, V - E + F = R - I + F: R vertices whose closed star is
  // all in the patch, I edges with patch triangles on both sides (a fan of k triangles with
  // k - 1 inner edges counts once, a whole closed star once).
  std::int64_t chi = static_cast<std::int64_t>(patch_.size());
  std::int64_t inner_uses = 0;
  for (const std::uint32_t t : patch_)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t n = across_[3 * t + c];
      if (n != kNone && in_patch_[n] == s) ++inner_uses;
      const std::uint32_t v = mesh_.triangles[t][c];
      if (counted_[v] == s) continue;
      counted_[v] = s;
      if (!closed_[v]) continue;
      bool whole = true;
      for (std::uint32_t i = first_[v]; i < first_[v + 1] && whole; ++i)
        whole = in_patch_[star_[i]] == s;
      chi += whole ? 1 : 0;
    }
  chi -= inner_uses / 2;
  if (triangles) *triangles = patch_;
  LocalTopology result;
  result.euler_characteristic = static_cast<int>(chi);
  if (chi <= 0) result.handles = count_handles(result.euler_characteristic, result.border_loops);
  return result;
}

int MeshPatches::count_handles(int euler_characteristic, int& loops) {
  const std::uint32_t s = stamp_;
  const auto& tri = mesh_.triangles;
  const auto inner = [&](std::uint32_t t, int e) {
    const std::uint32_t n = across_[3 * t + e];
    return n != kNone && in_patch_[n] == s;
  };
  const auto at = [&](std::uint32_t t, std::uint32_t v) {
    return tri[t][0] == v ? 0 : tri[t][1] == v ? 1 : 2;
  };
  // The border loops, walked edge by edge: from a border edge's end x, around x through
  // the patch triangles of its fan to the fan's other border edge. The loops' outer
  // triangles start the flood below, each owned by its loop.
  std::vector<std::uint32_t> queue;
  std::vector<std::uint32_t> parent;  // loops' union-find
  std::vector<std::size_t> waiting;   // queued triangles per root loop
  std::vector<std::pair<std::uint32_t, std::uint32_t>> joins;  // loops that share an outer triangle
  const std::size_t step_limit = 6 * patch_.size() + 16;
  std::size_t steps = 0;
  for (const std::uint32_t t0 : patch_)
    for (int k0 = 0; k0 < 3; ++k0) {
      if (inner(t0, k0) || walked_[3 * t0 + k0] == s) continue;
      const auto loop = static_cast<std::uint32_t>(parent.size());
      parent.push_back(loop);
      waiting.push_back(0);
      std::uint32_t u = t0;
      int m = k0;
      std::uint32_t x = tri[u][(m + 1) % 3];
      do {
        walked_[3 * u + m] = s;
        if (const std::uint32_t n = across_[3 * u + m]; n != kNone && owner_stamp_[n] != s) {
          owner_stamp_[n] = s;
          owner_[n] = loop;
          queue.push_back(n);
          ++waiting[loop];
        } else if (n != kNone && owner_[n] != loop) {
          joins.emplace_back(owner_[n], loop);
        }
        int i = at(u, x);
        int e = m == i ? (i + 2) % 3 : i;  // u's other edge at x
        while (inner(u, e)) {
          const std::uint32_t y = tri[u][e] == x ? tri[u][(e + 1) % 3] : tri[u][e];
          u = across_[3 * u + e];
          i = at(u, x);
          const int shared = tri[u][(i + 1) % 3] == y ? i : (i + 2) % 3;
          e = shared == i ? (i + 2) % 3 : i;
          if (++steps > step_limit) return 0;  // not a manifold patch: no count
        }
        m = e;
        x = tri[u][m] == x ? tri[u][(m + 1) % 3] : tri[u][m];
        if (++steps > step_limit) return 0;
      } while (u != t0 || m != k0);
    }
  loops = static_cast<int>(parent.size());
  const auto find = [&](std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::size_t growing = 0;
  for (std::uint32_t l = 0; l < parent.size(); ++l) growing += waiting[l] > 0 ? 1 : 0;
  const auto unite = [&](std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (waiting[a] > 0 && waiting[b] > 0) --growing;
    parent[b] = a;
    waiting[a] += waiting[b];
  };
  for (const auto& [a, b] : joins) unite(a, b);  // an outer triangle next to two loops
  // Flood the rest of the mesh from all loops at once (breadth first), joining loops whose
  // floods meet, until at most one group is still growing: finished groups are whole parts
  // of the rest and meet nothing more. Two floods along a tube narrower than the radius
  // meet only on its far side: past a budget of triangles, the groups still growing are
  // taken to meet (a handle is counted where there may be none, which costs the topology
  // repair a few insertions, never a wrong output).
  const std::size_t budget = std::max<std::size_t>(kFloodFloor, kFloodPerPatch * patch_.size());
  std::size_t head = 0;
  for (; head < queue.size() && growing > 1 && head < budget; ++head) {
    const std::uint32_t t = queue[head];
    std::uint32_t l = find(owner_[t]);
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t n = across_[3 * t + e];
      if (n == kNone || in_patch_[n] == s) continue;
      if (owner_stamp_[n] == s) {
        unite(l, owner_[n]);
        l = find(l);
        continue;
      }
      owner_stamp_[n] = s;
      owner_[n] = l;
      queue.push_back(n);
      ++waiting[l];
    }
    if (--waiting[l] == 0) --growing;
  }
  if (growing > 1) {
    std::uint32_t first = kNone;
    for (std::uint32_t l = 0; l < parent.size(); ++l) {
      if (find(l) != l || waiting[l] == 0) continue;
      if (first == kNone) first = l;
      else unite(first, l);
    }
  }
  std::size_t parts = 0;
  for (std::uint32_t l = 0; l < parent.size(); ++l) parts += find(l) == l ? 1 : 0;
  const int genus_twice = 2 - euler_characteristic - loops;
  return genus_twice / 2 + loops - static_cast<int>(parts);
}

std::vector<std::uint32_t> MeshPatches::spread_vertices(double cell) const {
  const auto cells = used_by_cell(mesh_.vertices, first_, GridKey(bounding_box(mesh_), cell));
  std::vector<std::uint32_t> seeds;
  for (std::size_t k = 0; k < cells.size(); ++k)
    if (k == 0 || cells[k].first != cells[k - 1].first) seeds.push_back(cells[k].second);
  return seeds;
}

std::uint32_t MeshPatches::nearest_vertex(const Vec3& p, double cell) {
  if (cell_ == 0.0) {
    const GridKey built(bounding_box(mesh_), cell);
    cell_ = built.cell;
    origin_ = built.origin;
    cells_ = used_by_cell(mesh_.vertices, first_, built);
  }
  const GridKey key(origin_, cell_);
  std::uint32_t best = kNone;
  double best_sq = 0.0;
  const auto consider = [&](std::uint32_t v) {
    const double d = squared_distance(mesh_.vertices[v], p);
    if (best == kNone || d < best_sq || (d == best_sq && v < best)) {
      best = v;
      best_sq = d;
    }
  };
  // Rings of cells around p's, until the nearest found is nearer than any unseen cell.
  const auto c = key.at(p);
  for (std::int64_t ring = 0; ring < static_cast<std::int64_t>(kGridCells); ++ring) {
    for (std::int64_t x = c[0] - ring; x <= c[0] + ring; ++x)
      for (std::int64_t y = c[1] - ring; y <= c[1] + ring; ++y) {
        if (x < 0 || y < 0 || x >= kGridCells || y >= kGridCells) continue;
        const bool side = x == c[0] - ring || x == c[0] + ring || y == c[1] - ring ||
                          y == c[1] + ring;
        // The column's cells at z in [c - ring, c + ring], or only its two ends inside.
        const auto scan = [&](std::int64_t z0, std::int64_t z1) {
          z0 = std::max<std::int64_t>(z0, 0);
          z1 = std::min<std::int64_t>(z1, static_cast<std::int64_t>(kGridCells) - 1);
          if (z1 < z0) return;
          auto it = std::lower_bound(cells_.begin(), cells_.end(),
                                     std::pair{GridKey::pack(x, y, z0), std::uint32_t{0}});
          for (; it != cells_.end() && it->first <= GridKey::pack(x, y, z1); ++it)
            consider(it->second);
        };
        if (side) {
          scan(c[2] - ring, c[2] + ring);
        } else {
          scan(c[2] - ring, c[2] - ring);
          if (ring > 0) scan(c[2] + ring, c[2] + ring);
        }
      }
    // Every point outside the rings seen so far is farther than ring * cell from p.
    if (best != kNone && std::sqrt(best_sq) <= ring * key.cell) break;
    if (cells_.empty()) break;
  }
  return best;
}

std::vector<NarrowPlace> narrow_places(const TriangleMesh& mesh, double radius) {
  std::vector<NarrowPlace> places;
  if (!(radius > 0.0) || mesh.triangles.empty()) return places;
  MeshPatches patches(mesh);
  std::vector<std::uint32_t> triangles;
  for (const std::uint32_t seed : patches.spread_vertices(radius / 4.0)) {
    const LocalTopology topology = patches.topology(seed, mesh.vertices[seed], radius, &triangles);
    if (topology.handles <= 0) continue;
    NarrowPlace place{seed, topology.handles, {}};
    for (const std::uint32_t t : triangles)
      for (const std::uint32_t v : mesh.triangles[t]) place.vertices.push_back(v);
    std::sort(place.vertices.begin(), place.vertices.end());
    place.vertices.erase(std::unique(place.vertices.begin(), place.vertices.end()),
                         place.vertices.end());
    places.push_back(std::move(place));
  }
  return places;
}

}  // namespace rdmesh
