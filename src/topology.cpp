// Combinatorial analysis of triangle meshes: components, Euler characteristic, border and
// non-manifold edges, non-manifold vertices, orientation consistency.
// Sorting-based (no hashing) so the results never depend on memory layout.

#include <algorithm>
#include <numeric>
#include <string>

#include "rdmesh/errors.h"
#include "rdmesh/mesh.h"
#include "union_find.h"

namespace rdmesh {
namespace {

// One directed edge of a triangle: (lo, hi) with `forward` telling whether the triangle
// traverses it lo -> hi.
struct HalfEdge {
  std::uint32_t lo, hi, triangle;
  bool forward;
  bool operator<(const HalfEdge& o) const {
    if (lo != o.lo) return lo < o.lo;
    if (hi != o.hi) return hi < o.hi;
    return triangle < o.triangle;
  }
};

std::vector<HalfEdge> sorted_half_edges(const TriangleMesh& mesh) {
  std::vector<HalfEdge> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tri[k];
      const std::uint32_t b = tri[(k + 1) % 3];
      if (a == b) continue;  // collapsed edge: not an edge
      edges.push_back({std::min(a, b), std::max(a, b), t, a < b});
    }
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

// Labels triangles by edge-connected component, numbered in order of first triangle.
std::vector<std::uint32_t> label_components(const TriangleMesh& mesh,
                                            const std::vector<HalfEdge>& edges) {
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

// Number of vertices whose incident triangles do not form a single fan (edge-connected
// around the vertex), plus interior-looking vertices whose fan does not close.
std::size_t count_non_manifold_vertices(const TriangleMesh& mesh) {
  const std::size_t nv = mesh.vertices.size();
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (const auto& tri : mesh.triangles)
    for (std::uint32_t v : tri) ++start[v + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> incident(start.back());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t]) incident[fill[v]++] = t;

  std::size_t bad = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> spokes;  // (other vertex, local tri)
  for (std::uint32_t v = 0; v < nv; ++v) {
    const std::uint32_t b = start[v];
    const std::uint32_t e = start[v + 1];
    if (b == e) continue;
    spokes.clear();
    for (std::uint32_t i = b; i < e; ++i) {
      const auto& tri = mesh.triangles[incident[i]];
      for (std::uint32_t w : tri)
        if (w != v) spokes.emplace_back(w, i - b);
    }
    std::sort(spokes.begin(), spokes.end());
    UnionFind uf(e - b);
    for (std::size_t k = 0; k + 1 < spokes.size(); ++k)
      if (spokes[k].first == spokes[k + 1].first) uf.unite(spokes[k].second, spokes[k + 1].second);
    std::size_t fans = 0;
    for (std::uint32_t i = 0; i < e - b; ++i)
      if (uf.find(i) == i) ++fans;
    if (fans > 1) ++bad;
  }
  return bad;
}

}  // namespace

std::vector<std::uint32_t> component_ids(const TriangleMesh& mesh) {
  check_indices(mesh);
  return label_components(mesh, sorted_half_edges(mesh));
}

MeshTopology analyze_topology(const TriangleMesh& mesh) {
  check_indices(mesh);
  MeshTopology topo;
  topo.triangles = mesh.triangles.size();
  const std::vector<HalfEdge> edges = sorted_half_edges(mesh);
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
  // shared by two components is a non-manifold vertex and is counted in both).
  std::vector<std::uint32_t> seen(mesh.vertices.size(), UINT32_MAX);
  std::vector<std::vector<std::uint32_t>> comp_vertices(ncomp);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t]) comp_vertices[label[t]].push_back(v);
  std::size_t used = 0;
  for (std::uint32_t k = 0; k < ncomp; ++k) {
    auto& vs = comp_vertices[k];
    std::sort(vs.begin(), vs.end());
    vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
    topo.components[k].vertices = vs.size();
    for (std::uint32_t v : vs) {
      if (seen[v] == UINT32_MAX) ++used;
      seen[v] = k;
    }
  }
  topo.vertices = used;
  topo.isolated_vertices = mesh.vertices.size() - used;
  for (ComponentTopology& c : topo.components)
    c.euler_characteristic = static_cast<int>(c.vertices) - static_cast<int>(c.edges) +
                             static_cast<int>(c.triangles);
  topo.non_manifold_vertices = count_non_manifold_vertices(mesh);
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
