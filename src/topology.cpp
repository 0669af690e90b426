// Combinatorial analysis of triangle meshes: components, Euler characteristic, border and
// non-manifold edges, non-manifold vertices, orientation consistency.
// Sorting-based (no hashing) so the results never depend on memory layout.

#include <algorithm>
#include <numeric>
#include <span>
#include <string>

#include "edge_uses.h"
#include "rdmesh/errors.h"
#include "rdmesh/mesh.h"
#include "union_find.h"

namespace rdmesh {
namespace {

// Labels triangles by edge-connected component, numbered in order of first triangle.
std::vector<std::uint32_t> label_components(const TriangleMesh& mesh,
                                            std::span<const EdgeUse> edges) {
  UnionFind uf(mesh.triangles.size());
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
    if (edges[i].lo == edges[i + 1].lo && edges[i].hi == edges[i + 1].hi)
      uf.unite(edges[i].triangle, edges[i + 1].triangle);
  }
  std::vector<std::uint32_t> label(mesh.triangles.size());
  std::vector<std::uint32_t> root_label(mesh.triangles.size(), UINT32_MAX);
  std::uint32_t next = 0;
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const std::uint32_t r = uf.find(t);
    if (root_label[r] == UINT32_MAX) root_label[r] = next++;
    label[t] = root_label[r];
  }
  return label;
}

void check_indices(const TriangleMesh& mesh) {
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      if (v >= mesh.vertices.size())
        throw InvalidInputError("triangle " + std::to_string(t) + " uses vertex " +
                                    std::to_string(v) + ", but the mesh has " +
                                    std::to_string(mesh.vertices.size()) +
                                    " vertices (index out of range)",
                                static_cast<std::int64_t>(t), v);
}

// Number of vertices whose incident triangles do not form a single fan: the corners at a
// vertex are joined across every edge whose uses they bound (all the uses of an edge, so an
// edge of three or more triangles joins them all), and a vertex with more than one class of
// corners is counted. Collapsed edges join nothing.
std::size_t count_non_manifold_vertices(const TriangleMesh& mesh, std::span<const EdgeUse> edges) {
  UnionFind fan(3 * mesh.triangles.size());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    for (; j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi; ++j) {
      fan.unite(edges[i].corner_at(true), edges[j].corner_at(true));
      fan.unite(edges[i].corner_at(false), edges[j].corner_at(false));
    }
    i = j;
  }
  std::vector<std::uint32_t> fans(mesh.vertices.size(), 0);
  std::size_t bad = 0;
  for (std::uint32_t c = 0; c < fan.parent.size(); ++c)
    if (fan.find(c) == c && ++fans[mesh.triangles[c / 3][c % 3]] == 2) ++bad;
  return bad;
}

// sorted_edge_uses into `uses` (any vector of EdgeUse).
template <class Uses>
void fill_sorted_edge_uses(std::span<const std::array<std::uint32_t, 3>> triangles, Uses& uses) {
  std::uint32_t top = 0;
  for (const auto& tri : triangles) top = std::max({top, tri[0], tri[1], tri[2]});
  // Counting sort by the lower vertex; each bucket is filled in (triangle, corner) order, so
  // a stable sort by the higher vertex inside it gives the full order.
  std::vector<std::uint32_t> start(triangles.empty() ? 1 : std::size_t{top} + 2, 0);
  for (const auto& tri : triangles)
    for (int k = 0; k < 3; ++k)
      if (tri[k] != tri[(k + 1) % 3]) ++start[std::min(tri[k], tri[(k + 1) % 3]) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  uses.assign(start.back(), EdgeUse{});
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      if (a == b) continue;  // collapsed edge: not an edge
      uses[fill[std::min(a, b)]++] = {std::min(a, b), std::max(a, b), t, k, a < b};
    }
  auto by_hi = [](const EdgeUse& x, const EdgeUse& y) { return x.hi < y.hi; };
  for (std::size_t v = 0; v + 1 < start.size(); ++v) {
    EdgeUse* b = uses.data() + start[v];
    EdgeUse* e = uses.data() + start[v + 1];
    if (e - b > 32) {
      std::stable_sort(b, e, by_hi);
      continue;
    }
    for (EdgeUse* i = b + 1; i < e; ++i) {  // insertion sort: stable, fast on a vertex's few edges
      if (!by_hi(*i, *(i - 1))) continue;
      const EdgeUse moving = *i;
      EdgeUse* j = i;
      for (; j > b && by_hi(moving, *(j - 1)); --j) *j = *(j - 1);
      *j = moving;
    }
  }
}

}  // namespace

std::vector<EdgeUse> sorted_edge_uses(const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  std::vector<EdgeUse> uses;
  fill_sorted_edge_uses(triangles, uses);
  return uses;
}

HugeVector<EdgeUse> sorted_edge_uses_on_huge_pages(
    std::span<const std::array<std::uint32_t, 3>> triangles) {
  HugeVector<EdgeUse> uses;
  fill_sorted_edge_uses(triangles, uses);
  return uses;
}

std::vector<std::uint32_t> component_ids(const TriangleMesh& mesh) {
  check_indices(mesh);
  return label_components(mesh, sorted_edge_uses_on_huge_pages(mesh.triangles));
}

MeshTopology analyze_topology(const TriangleMesh& mesh) {
  check_indices(mesh);
  MeshTopology topo;
  topo.triangles = mesh.triangles.size();
  const HugeVector<EdgeUse> edges = sorted_edge_uses_on_huge_pages(mesh.triangles);
  const std::vector<std::uint32_t> label = label_components(mesh, edges);
  const std::uint32_t ncomp =
      label.empty() ? 0 : *std::max_element(label.begin(), label.end()) + 1;
  topo.components.resize(ncomp);

  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    ComponentTopology& c = topo.components[label[t]];
    ++c.triangles;
    const auto& tri = mesh.triangles[t];
    const Vec3& a = mesh.vertices[tri[0]];
    const Vec3& b = mesh.vertices[tri[1]];
    const Vec3& d = mesh.vertices[tri[2]];
    c.signed_volume += dot(a, cross(b, d)) / 6.0;
    c.area += 0.5 * norm(cross(b - a, d - a));
  }

  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const std::size_t count = j - i;
    ComponentTopology& c = topo.components[label[edges[i].triangle]];
    ++topo.edges;
    ++c.edges;
    if (count == 1) {
      ++topo.border_edges;
      ++c.border_edges;
    } else if (count >= 3) {
      ++topo.non_manifold_edges;
      ++c.non_manifold_edges;
    } else if (edges[i].forward == edges[i + 1].forward) {
      ++topo.inconsistently_oriented_edges;
    }
    i = j;
  }

  // Vertices per component: a vertex belongs to the component of its triangles (a vertex
  // shared by two components is a non-manifold vertex and is counted in both). Triangles are
  // visited component by component (counting sort by label), a vertex stamped with the last
  // component that counted it.
  std::vector<std::uint32_t> first(ncomp + 1, 0);
  for (std::uint32_t l : label) ++first[l + 1];
  std::partial_sum(first.begin(), first.end(), first.begin());
  std::vector<std::uint32_t> by_component(mesh.triangles.size());
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) by_component[first[label[t]]++] = t;
  // Border loops per component: the components of the graph of its border edges (looked
  // at only when there are border edges).
  if (topo.border_edges > 0) {
    UnionFind loops(mesh.vertices.size());
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const bool alone = (i == 0 || edges[i - 1].lo != edges[i].lo || edges[i - 1].hi != edges[i].hi) &&
                         (i + 1 == edges.size() || edges[i + 1].lo != edges[i].lo || edges[i + 1].hi != edges[i].hi);
      if (alone) loops.unite(edges[i].lo, edges[i].hi);
    }
    std::vector<std::uint32_t> counted(mesh.vertices.size(), UINT32_MAX);
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const bool alone = (i == 0 || edges[i - 1].lo != edges[i].lo || edges[i - 1].hi != edges[i].hi) &&
                         (i + 1 == edges.size() || edges[i + 1].lo != edges[i].lo || edges[i + 1].hi != edges[i].hi);
      if (!alone) continue;
      const std::uint32_t root = loops.find(edges[i].lo);
      const std::uint32_t k = label[edges[i].triangle];
      if (counted[root] == k) continue;
      counted[root] = k;
      ++topo.components[k].border_loops;
    }
  }

  std::vector<std::uint32_t> seen(mesh.vertices.size(), UINT32_MAX);
  std::size_t used = 0;
  for (std::uint32_t t : by_component) {
    const std::uint32_t k = label[t];
    for (std::uint32_t v : mesh.triangles[t]) {
      if (seen[v] == k) continue;
      if (seen[v] == UINT32_MAX) ++used;
      seen[v] = k;
      ++topo.components[k].vertices;
    }
  }
  topo.vertices = used;
  topo.isolated_vertices = mesh.vertices.size() - used;
  for (ComponentTopology& c : topo.components)
    c.euler_characteristic = static_cast<int>(c.vertices) - static_cast<int>(c.edges) +
                             static_cast<int>(c.triangles);
  topo.non_manifold_vertices = count_non_manifold_vertices(mesh, edges);
  return topo;
}

int MeshTopology::total_genus() const {
  int g = 0;
  for (const ComponentTopology& c : components) g += c.genus();
  return g;
}

std::vector<int> MeshTopology::sorted_genera() const {
  std::vector<int> g;
  g.reserve(components.size());
  for (const ComponentTopology& c : components) g.push_back(c.genus());
  std::sort(g.begin(), g.end());
  return g;
}

double surface_area(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const auto& tri : mesh.triangles) {
    const Vec3& a = mesh.vertices[tri[0]];
    area += 0.5 * norm(cross(mesh.vertices[tri[1]] - a, mesh.vertices[tri[2]] - a));
  }
  return area;
}

Box3 bounding_box(const TriangleMesh& mesh) {
  Box3 box;
  for (const Vec3& p : mesh.vertices) box.extend(p);
  return box;
}

}  // namespace rdmesh
