// The topology repair (see topology_repair.h).

#include "refine/topology_repair.h"

#include <algorithm>
#include <cmath>

#include "refine/refiner.h"

namespace rdmesh::refine {

// Round k refines only balls of radius ≥ ε/2^k, so the work is bounded and sharp edges
// (where these tests never settle) cannot run away: facets whose dual crosses S more than
// once, facets turned more than 60° away from S's normal at their ball centre, and all
// facets of a component that encloses negative volume; then the samples the facets do not
// follow.
bool TopologyRepair::step() {
  const Criteria& criteria = host_.criteria();
  if (!criteria.manifold || !input_ || round_ >= kMaxTopologyRounds) return false;
  // An abandoned manifold repair leaves a violation no topology repair can remove.
  if (host_.stats().manifold_repairs_abandoned > 0) return false;
  Snapshot snap = host_.snapshot();
  const MeshTopology topo = analyze_topology(snap.mesh);
  // A patch of a piecewise-smooth surface has its border along its curves (patch.h): its
  // border loops are compared with the input patch's, not required to be none.
  const bool patch = host_.patch() != nullptr;
  if ((patch || topo.closed()) && topo.manifold() && input_->matched_by(topo)) {
    // Refinement is over: this is the output, unless something is inserted after all.
    final_ = std::move(snap);
    final_insertions_ = host_.stats().insertions;
    return false;
  }
  // S's narrow places first (tunnels and tubes narrower than ε, holes through thin
  // walls), where the restricted facets are likeliest to skip a handle: inserting there
  // changes the mesh in a few places, where refining every ball and sample of a round
  // changes it everywhere.
  if (!patch && follow_narrow_places(snap)) return true;
  ++round_;
  const double sq_size = host_.rules().size().sq_size();
  const double sq_floor = sq_size / std::pow(4.0, round_);
  const std::vector<std::uint32_t> component = component_ids(snap.mesh);
  std::size_t queued = 0;
  for (std::size_t k = 0; k < snap.facets.size(); ++k) {
    const ExtractedFacet& e = snap.facets[k];
    const double sq_radius = e.cell->ball_sq_radius[e.index];
    if (sq_radius < sq_floor) continue;
    const auto& t = snap.mesh.triangles[k];
    const Vec3& a = snap.mesh.vertices[t[0]];
    const Vec3 n = normalized(cross(snap.mesh.vertices[t[1]] - a, snap.mesh.vertices[t[2]] - a));
    const bool suspicious = e.hits >= 2 || dot(n, e.surface_normal) < 0.5 ||
                            (!patch && topo.components[component[k]].signed_volume < 0.0);
    if (!suspicious) continue;
    const FacetFrame f = host_.facets().frame(e.cell, e.index);
    host_.enqueue(e.cell, e.index, std::sqrt(sq_radius / sq_size), f.ids, sq_radius, true);
    ++queued;
  }
  const std::vector<Vec3>& samples = host_.coverage().samples();
  const double tolerance = criteria.facet_size / std::pow(2.0, round_);
  return host_.follower().follow(samples, tolerance, Reason::Topology) || queued > 0;
}

// Inserts the input's vertices at its narrow places (narrow_places at scale ε) where the
// restricted facets' patch around the same point holds another number of handles than the
// input's, when they lie farther than ε/kNarrowTolerance from the facets. True when
// something was inserted; at most kNarrowPasses calls insert.
bool TopologyRepair::follow_narrow_places(const Snapshot& snap) {
  const TriangleMesh* mesh = host_.oracle().triangle_mesh();
  if (!mesh || narrow_passes_ >= kNarrowPasses) return false;
  const double size = host_.criteria().facet_size;
  if (!narrow_) narrow_ = narrow_places(*mesh, size);
  if (narrow_->empty()) return false;
  MeshPatches facets(snap.mesh);
  std::vector<std::uint32_t> ids;
  for (const NarrowPlace& place : *narrow_) {
    const Vec3& p = mesh->vertices[place.seed];
    const std::uint32_t start = facets.nearest_vertex(p, size);
    if (start == UINT32_MAX || facets.topology(start, p, size).handles == place.handles) continue;
    ids.insert(ids.end(), place.vertices.begin(), place.vertices.end());
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<Vec3> points;
  for (const std::uint32_t v : ids) points.push_back(mesh->vertices[v]);
  if (points.empty() || !host_.follower().follow(points, size / kNarrowTolerance, Reason::Topology))
    return false;
  ++narrow_passes_;
  return true;
}

}  // namespace rdmesh::refine
