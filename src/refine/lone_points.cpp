// Lone points (see lone_points.h).

#include "refine/lone_points.h"

#include <algorithm>

#include "refine/refiner.h"

namespace rdmesh::refine {

bool LonePointRepair::step() {
  if (rounds_ >= kLoneRounds) return false;
  Triangulation& tri = host_.tri();
  // The topology check's snapshot, when it is current, has counted them.
  if (const Snapshot* last = host_.topology().current(host_.stats().insertions); last && last->lone == 0)
    return false;
  std::vector<char> in_facet(tri.named(), 0);
  host_.facets().for_each([&](Cell_handle c, int i) {
    for (int j = 0; j < 4; ++j)
      if (j != i) in_facet[c->vertex(j)->info().id] = 1;
  });
  std::vector<Vec3> lone;
  const PatchState* patch = host_.patch();  // a flat patch's far vertices are never in a facet
  for (std::uint32_t id = 0; id < tri.named(); ++id)
    if (!in_facet[id] && !(patch && patch->is_far(id))) lone.push_back(to_vec(tri.vertex(id)->point()));
  if (lone.empty()) return false;
  const std::vector<Vec3>& samples = host_.coverage().samples();
  // A sample's nearest vertex is within 1.3ε of it (the coverage pass), so only samples
  // within 2ε of a lone vertex can have one for nearest vertex. Lone vertices are few
  // (at most 15 on the shared meshes); with many, every sample is looked at.
  const bool few = lone.size() <= kFewLone;
  const double sq_reach = 4.0 * host_.rules().size().sq_size();
  std::vector<Vec3> points;
  Delaunay& dt = tri.dt();
  Cell_handle hint;
  for (const Vec3& sample : samples) {
    if (few && std::none_of(lone.begin(), lone.end(), [&](const Vec3& v) {
          return squared_distance(v, sample) <= sq_reach;
        }))
      continue;
    const Point p = to_point(sample);
    hint = dt.locate(p, hint);
    const Vertex_handle nearest = dt.nearest_vertex(p, hint);
    if (!in_facet[nearest->info().id]) points.push_back(sample);
  }
  ++rounds_;
  return host_.follower().follow(points, host_.criteria().facet_size / 2, Reason::Lone);
}

}  // namespace rdmesh::refine
