// Orientation of the input's components for solid mode (see solid.h).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/solid.h"
#include "union_find.h"

namespace rdmesh {

namespace {

// Holes whose cones add more than this to the surface's area are not small gaps: the input
// is an open surface, and it bounds no solid.
constexpr double kMaxHoleAreaFraction = 0.05;

// Turns triangles so that every edge of exactly two triangles is traversed once each way,
// keeping in each patch (triangles joined by such edges) the orientation most of its
// triangles had. Returns the number of triangles turned.
// \throws InvalidInputError when a patch cannot be oriented (a Moebius-like band).
std::size_t orient_consistently(TriangleMesh& mesh) {
  const std::size_t nt = mesh.triangles.size();
  const std::vector<EdgeUse> halves = sorted_edge_uses(mesh.triangles);
  // Neighbours across edges of exactly two triangles, with whether they agree.
  struct Link {
    std::uint32_t other;
    bool agree;  // the two traverse the edge in opposite directions
  };
  std::vector<std::vector<Link>> links(nt);
  for (std::size_t i = 0; i < halves.size();) {
    std::size_t j = i + 1;
    while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi) ++j;
    if (j - i == 2 && halves[i].triangle != halves[i + 1].triangle) {
      const bool agree = halves[i].forward != halves[i + 1].forward;
      links[halves[i].triangle].push_back({halves[i + 1].triangle, agree});
      links[halves[i + 1].triangle].push_back({halves[i].triangle, agree});
    }
    i = j;
  }
  std::vector<signed char> turn(nt, -1);  // -1 unvisited, 0 keep, 1 turn
  std::size_t turned = 0;
  std::vector<std::uint32_t> patch;
  for (std::uint32_t seed = 0; seed < nt; ++seed) {
    if (turn[seed] != -1) continue;
    patch.assign(1, seed);
    turn[seed] = 0;
    for (std::size_t k = 0; k < patch.size(); ++k) {
      const std::uint32_t t = patch[k];
      for (const Link& l : links[t]) {
        const signed char want = static_cast<signed char>(l.agree ? turn[t] : 1 - turn[t]);
        if (turn[l.other] == -1) {
          turn[l.other] = want;
          patch.push_back(l.other);
        } else if (turn[l.other] != want) {
          throw InvalidInputError("the triangles around triangle " + std::to_string(t) +
                                      " cannot be oriented consistently (a one-sided band): "
                                      "they enclose no solid",
                                  static_cast<std::int64_t>(t));
        }
      }
    }
    std::size_t ones = 0;
    for (std::uint32_t t : patch) ones += turn[t] == 1;
    const bool invert = 2 * ones > patch.size();  // most triangles keep their orientation
    for (std::uint32_t t : patch) {
      if (invert) turn[t] = static_cast<signed char>(1 - turn[t]);
      if (turn[t] == 1) {
        std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
        ++turned;
      }
    }
  }
  return turned;
}

// Closes every hole by a cone: the edges where the triangles do not cancel (traversed
// more often one way than the other) form closed loops; each connected loop gets the
// triangles from its edges to the centroid of its vertices, facing so that every edge is
// then traversed as often each way. The winding number of the result is an integer
// everywhere, and the cone of a hole whose border is flat is the flat patch it bounds.
void close_holes(TriangleMesh& mesh, SolidOrientation& out) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> net;  // (lo, hi) -> lo->hi minus hi->lo
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      net[{std::min(a, b), std::max(a, b)}] += a < b ? 1 : -1;
    }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> border;  // a -> b as the triangles run
  for (const auto& [edge, m] : net)
    for (int k = 0; k < std::abs(m); ++k)
      border.push_back(m > 0 ? edge : std::make_pair(edge.second, edge.first));
  if (border.empty()) return;
  // Loops: connected components of the border edges.
  UnionFind loop(mesh.vertices.size());
  std::vector<std::uint32_t> on_border;
  for (const auto& [a, b] : border) {
    loop.unite(a, b);
    on_border.push_back(a);
    on_border.push_back(b);
  }
  std::sort(on_border.begin(), on_border.end());
  on_border.erase(std::unique(on_border.begin(), on_border.end()), on_border.end());
  std::map<std::uint32_t, std::uint32_t> apex;  // loop root -> apex vertex
  std::map<std::uint32_t, std::vector<std::uint32_t>> members;
  for (std::uint32_t v : on_border) members[loop.find(v)].push_back(v);
  for (const auto& [root, vs] : members) {
    Vec3 c{0, 0, 0};
    for (std::uint32_t v : vs) c = c + mesh.vertices[v];
    apex[root] = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(c / static_cast<double>(vs.size()));
  }
  for (const auto& [a, b] : border) {
    const std::uint32_t o = apex[loop.find(a)];
    mesh.triangles.push_back({b, a, o});
    const Vec3 &pa = mesh.vertices[a], &pb = mesh.vertices[b], &po = mesh.vertices[o];
    out.hole_area += 0.5 * norm(cross(pa - po, pb - po));
  }
  out.holes_closed = members.size();
  out.hole_edges = border.size();
}

}  // namespace

SolidOrientation orient_for_solid(TriangleMesh mesh) {
  SolidOrientation out;
  out.reoriented_triangles = orient_consistently(mesh);
  const double area = surface_area(mesh);
  close_holes(mesh, out);
  if (out.hole_area > kMaxHoleAreaFraction * area) {
    std::ostringstream msg;
    msg << "the surface is open: " << out.hole_edges << " border edges in " << out.holes_closed
        << (out.holes_closed == 1 ? " loop" : " loops") << ", whose cones would add "
        << 100.0 * out.hole_area / area << "% to its area; the solid mode closes small holes "
        << "only (cones up to " << 100.0 * kMaxHoleAreaFraction << "% of the area)";
    throw InvalidInputError(msg.str());
  }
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
