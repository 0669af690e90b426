// The entry point: the budget, the refinement, the measurements of the output.

#include <algorithm>
#include <chrono>
#include <sstream>

#include "rdmesh/certify.h"
#include "rdmesh/errors.h"
#include "rdmesh/mesh_surface.h"
#include "refine/hausdorff_repair.h"
#include "refine/refiner.h"

namespace rdmesh {
namespace {

// The Hausdorff loop's host on one triangulation (hausdorff_repair.h).
class SmoothHausdorffHost final : public refine::HausdorffHost {
 public:
  explicit SmoothHausdorffHost(refine::Refiner& refiner) : refiner_(refiner) {}
  const TriangleMesh& output() override {
    snap_ = refiner_.final_snapshot();
    return snap_.mesh;
  }
  std::optional<Vec3> ball_center(std::uint32_t facet) override {
    const refine::ExtractedFacet& f = snap_.facets[facet];
    const refine::DualResult d = refiner_.examine(f.cell, f.index, refiner_.facets().frame(f.cell, f.index));
    if (!d.restricted) return std::nullopt;
    return d.center;
  }
  bool insert(const Vec3& p, std::uint32_t facet, std::int64_t) override {
    if (!refiner_.budget_left()) return false;
    // A vertex of the facet: vertices outlive the insertions, cells do not.
    const std::uint32_t v = snap_.vertex_ids[snap_.mesh.triangles[facet][0]];
    refiner_.insert(p, refiner_.tri().vertex(v)->cell(), refine::Reason::Hausdorff);
    return true;
  }
  bool refine() override {
    refiner_.refine_more();
    return refiner_.status() == Status::Converged;
  }

 private:
  refine::Refiner& refiner_;
  refine::Snapshot snap_;
};

}  // namespace

Result mesh_surface(const SurfaceOracle& oracle, const Criteria& criteria,
                    const Options& options) {
  validate_criteria(criteria, options.force);
  const Box3 box = oracle.bounding_box();
  if (box.empty() || !(box.diagonal() > 0.0))
    throw InvalidInputError("the surface has an empty or degenerate bounding box");
  const double area = oracle.area();
  // With a size field, its own estimate (each input triangle at its corners' smallest size).
  const std::size_t estimate = criteria.facet_size_field
                                   ? criteria.facet_size_field->estimate_vertex_count()
                                   : estimate_vertex_count(area, criteria.facet_size);
  std::size_t budget = options.max_vertices.value_or(default_vertex_budget(estimate));
  std::vector<std::vector<Vec3>> creases = oracle.protected_creases();
  if (!options.max_vertices && !creases.empty())
    budget = std::min(std::max(budget, kMinProtectedBudget), kMaxDefaultVertices);
  if (estimate > budget) {
    std::ostringstream msg;
    msg << "a facet size of " << criteria.facet_size << " needs at least about " << estimate
        << " vertices (surface area " << area << " / (2.6 × size²)), more than the budget of "
        << budget << "; raise the size or --max-vertices";
    throw CriteriaError(msg.str());
  }

  refine::Refiner refiner(oracle, criteria, options, budget, std::move(creases));
  refiner.run();
  std::optional<refine::HausdorffLoop> hausdorff;
  if (criteria.facet_hausdorff && refiner.status() == Status::Converged) {
    SmoothHausdorffHost host(refiner);
    hausdorff = refine::certify_hausdorff(host, oracle, *criteria.facet_hausdorff, options.threads);
  }
  Result result = refiner.extract();
  result.stats.estimated_vertices = estimate;

  const auto t0 = std::chrono::steady_clock::now();
  Quality& q = result.quality;
  const AngleRange angles = angle_range(result.mesh);
  q.min_angle_deg = angles.min_deg;
  q.max_angle_deg = angles.max_deg;
  const MeshTopology topo = analyze_topology(result.mesh);
  q.closed = !result.mesh.triangles.empty() && topo.closed();
  q.manifold = topo.manifold();
  q.oriented = topo.oriented();
  q.components = topo.components.size();
  q.component_genus = topo.sorted_genera();
  q.components_facing_in = static_cast<std::size_t>(
      std::count_if(topo.components.begin(), topo.components.end(),
                    [](const ComponentTopology& c) { return c.signed_volume < 0.0; }));
  if (const std::optional<SurfaceTopology> input = oracle.topology()) {
    q.input_component_genus = input->component_genus;
    std::sort(q.input_component_genus.begin(), q.input_component_genus.end());
    if (input->component_orientation.size() == input->component_genus.size())
      q.input_components_facing_in = static_cast<std::size_t>(
          std::count(input->component_orientation.begin(), input->component_orientation.end(), -1));
    q.topology_matches_input = q.closed && q.manifold && input->matched_by(topo);
  }
  q.max_vertex_distance = max_vertex_distance(result.mesh, oracle, options.threads);
  if (result.status == Status::Converged && !(q.closed && q.manifold && q.oriented)) {
    result.status = Status::NotManifold;
    std::ostringstream msg;
    msg << "size and angle criteria hold, but " << result.stats.manifold_repairs_abandoned
        << " manifold repairs were abandoned (their balls below size/2^20, or below size/64 once the allowance for such small repairs was spent) (sharp creases, where faces "
           "meet at less than 90 degrees, make them repeat at every scale): the output has "
        << topo.border_edges << " border and " << topo.non_manifold_edges
        << " non-manifold edges, " << topo.non_manifold_vertices
        << " non-manifold vertices; "
        << (result.stats.crease_vertices > 0
                ? "the narrow grooves are protected, and repairs still failed next to them "
                  "(where sheets barely overlap, a groove is nearly tangential)"
                : "an input's own sharp creases are not protected");
    result.reason = msg.str();
  }
  refine::finish_hausdorff(result, hausdorff, oracle, options.threads);
  result.timings.measurement_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace rdmesh
