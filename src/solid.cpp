// Orientation of the input's components for solid mode (see solid.h).

#include <algorithm>
#include <cstdint>
#include <utility>

#include "rdmesh/exact_checks.h"
#include "rdmesh/solid.h"

namespace rdmesh {

SolidOrientation orient_for_solid(TriangleMesh mesh) {
  SolidOrientation out;
  const std::vector<std::uint32_t> component = component_ids(mesh);
  const MeshTopology topo = analyze_topology(mesh);
  const std::size_t n = topo.components.size();
  std::vector<std::vector<std::uint32_t>> triangles(n);
  std::vector<Box3> box(n);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    triangles[component[t]].push_back(t);
    for (std::uint32_t v : mesh.triangles[t]) box[component[t]].extend(mesh.vertices[v]);
  }
  out.intersecting_components = intersecting_group_pairs(mesh, component);
  auto touch = [&](std::uint32_t a, std::uint32_t b) {
    const std::pair<std::uint32_t, std::uint32_t> key{std::min(a, b), std::max(a, b)};
    return std::binary_search(out.intersecting_components.begin(),
                              out.intersecting_components.end(), key);
  };
  auto box_inside = [](const Box3& a, const Box3& b) {
    return b.min.x <= a.min.x && b.min.y <= a.min.y && b.min.z <= a.min.z &&
           a.max.x <= b.max.x && a.max.y <= b.max.y && a.max.z <= b.max.z;
  };
  // A vertex of each component that no other component uses (touching components can share
  // one), to test its nesting; -1 when there is none.
  std::vector<std::int64_t> owner(mesh.vertices.size(), -1);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      owner[v] = owner[v] == -1 || owner[v] == component[t] ? component[t] : -2;
  std::vector<std::int64_t> probe(n, -1);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      if (probe[component[t]] == -1 && owner[v] >= 0) probe[component[t]] = v;
  out.nesting_depth.assign(n, 0);
  for (std::uint32_t c = 0; c < n; ++c)
    for (std::uint32_t d = 0; d < n; ++d) {
      if (c == d || probe[c] < 0 || touch(c, d) || !box_inside(box[c], box[d])) continue;
      // Disjoint from d (no contact), so its vertices are all inside d or all outside.
      const bool inside =
          is_inside_closed_surface(mesh, triangles[d], mesh.vertices[static_cast<std::size_t>(probe[c])]);
      if (inside) ++out.nesting_depth[c];
    }
  out.flipped.assign(n, false);
  for (std::uint32_t c = 0; c < n; ++c) {
    const bool want_positive = out.nesting_depth[c] % 2 == 0;
    const bool positive = topo.components[c].signed_volume > 0;
    if (want_positive == positive) continue;
    out.flipped[c] = true;
    ++out.flipped_components;
    for (std::uint32_t t : triangles[c]) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
  }
  out.mesh = std::move(mesh);
  return out;
}

}  // namespace rdmesh
