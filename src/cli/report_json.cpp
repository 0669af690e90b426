#include "cli/report_json.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace rdmesh {
namespace {

// Slack for comparing a measured value with its bound: measurements are rounded doubles.
constexpr double kRelativeSlack = 1e-9;

// One patch's topology in the input and in the output (the mesh report's and verify's).
nlohmann::json patch_json(const PatchTopology& input, const PatchTopology& output, bool matches) {
  return {{"input", {{"triangles", input.triangles},
                     {"euler_characteristic", input.euler_characteristic},
                     {"border_loops", input.border_loops},
                     {"genus", input.genus}}},
          {"output", {{"facets", output.triangles},
                      {"euler_characteristic", output.euler_characteristic},
                      {"border_loops", output.border_loops},
                      {"genus", output.genus}}},
          {"matches", matches}};
}

nlohmann::json guarantee(bool holds, double measured, double bound) {
  return {{"holds", holds}, {"measured", measured}, {"bound", bound}};
}

// The "solid" section: what solid mode did, the solid's reference boundary, and the input's
// own components next to the solid's (report["input"]["components"]).
nlohmann::json solid_report(const SolidSummary& solid,
                            const std::optional<MeshTopology>& input_topology) {
  using nlohmann::json;
  json reference;
  if (solid.reference) {
    const SolidReferenceSummary& r = *solid.reference;
    reference = {{"method", "input triangles split exactly where they meet, buried pieces removed "
                            "by exact winding numbers"},
                 {"triangles", r.triangles},
                 {"closed_manifold", r.closed_manifold},
                 {"non_manifold_edges", r.non_manifold_edges},
                 {"non_manifold_vertices", r.non_manifold_vertices},
                 {"components", r.components},
                 {"component_genus", r.component_genus},
                 {"seconds", r.seconds}};
  } else {
    reference = {{"error", solid.reference_error}};
  }
  const SolidInputInfo& si = solid.oracle;
  json section = {{"winding_number", ">= 1/2"},
                  {"input_triangles", si.triangles},
                  {"buried_triangles", si.buried_triangles},
                  {"partly_buried_triangles", si.partly_buried_triangles},
                  {"flipped_components", solid.flipped_components},
                  {"reoriented_triangles", solid.reoriented_triangles},
                  {"holes_closed", solid.holes_closed},
                  {"hole_border_edges", solid.hole_border_edges},
                  {"hole_cone_area", solid.hole_cone_area},
                  {"nesting_depth", solid.nesting_depth},
                  {"intersecting_component_pairs", solid.intersecting_components.size()},
                  {"boundary_area", si.boundary_area},
                  {"groove_segments", si.groove_segments},
                  {"reference", reference}};
  if (input_topology) {
    const std::vector<int> genera = input_topology->sorted_genera();
    section["input_components"] = genera.size();
    section["input_component_genus"] = genera;
  }
  return section;
}

}  // namespace

nlohmann::json lfs_json(const LfsFieldSummary& lfs) {
  const LfsEstimate& e = lfs.estimate;
  return {{"factor", lfs.factor},
          {"estimator", "per vertex, per sector between edges sharper than crease_angle_deg: "
                        "the least of the tangent balls through its neighbours and of half its "
                        "normal rays to the surface, then 1-Lipschitz along the edges"},
          {"crease_angle_deg", lfs.crease_angle_deg},
          {"lfs_min", e.min},
          {"lfs_max", e.max},
          {"lfs_cap", e.diagonal},
          {"bounded_by",
           {{"curvature", e.counts.curvature},
            {"thickness", e.counts.thickness},
            {"lipschitz", e.counts.lipschitz},
            {"none", e.counts.unbounded}}},
          {"rays", e.rays},
          {"max_size", lfs.max_size},
          {"min_size", lfs.min_size},
          {"seconds", lfs.seconds}};
}

nlohmann::json make_report(const MeshJob& job, const MeshJobResult& run,
                           const ReportOutput& output) {
  using nlohmann::json;
  const InputSummary& input = run.input;
  const Result& result = run.result;
  const MeshJobTimings& stages = run.timings;
  const Quality& q = result.quality;
  const Criteria& c = result.criteria;
  const double diag = input.bbox_diagonal;

  json in = {{"source", input.source},
             {"description", input.description},
             {"bbox_diagonal", diag},
             {"area", input.area}};
  if (input.mesh_topology) {
    const MeshTopology& t = *input.mesh_topology;
    in["vertices"] = input.vertices;
    in["facets"] = input.facets;
    in["closed"] = t.closed();
    in["manifold"] = t.manifold();
    in["oriented"] = t.oriented();
  }
  in["components"] = input.component_genus.size();
  in["component_genus"] = input.component_genus;
  int genus = 0;
  for (int g : input.component_genus) genus += g;
  in["genus"] = genus;
  if (input.repairs) {
    const InputRepairs& r = *input.repairs;
    in["repairs"] = {{"polygons_triangulated", r.polygons_triangulated},
                     {"duplicate_points_merged", r.duplicate_points_merged},
                     {"collapsed_triangles_removed", r.collapsed_triangles_removed},
                     {"duplicate_triangles_removed", r.duplicate_triangles_removed},
                     {"opposite_triangle_pairs_removed", r.opposite_triangle_pairs_removed},
                     {"border_points_welded", r.border_points_welded},
                     {"pinched_vertices_split", r.pinched_vertices_split},
                     {"zero_area_triangles", r.zero_area_triangles},
                     {"unused_points_removed", r.unused_points_removed}};
  }

  json criteria = {{"facet_size", c.facet_size},
                   {"facet_size_relative", diag > 0 ? c.facet_size / diag : 0.0},
                   {"facet_angle_deg", c.facet_angle_deg},
                   {"facet_distance", c.facet_distance ? json(*c.facet_distance) : json(nullptr)},
                   {"facet_hausdorff", c.facet_hausdorff ? json(*c.facet_hausdorff) : json(nullptr)},
                   {"facet_hausdorff_relative",
                    c.facet_hausdorff && diag > 0 ? json(*c.facet_hausdorff / diag) : json(nullptr)},
                   {"manifold", c.manifold},
                   // The default size is a fraction of the diagonal too.
                   {"given_relative_to_diagonal", job.relative || !job.size}};

  if (const auto& f = c.facet_size_field) {
    criteria["size_field"] = {{"file", job.size_field.empty() ? json(nullptr) : json(job.size_field)},
                              {"min", f->min()},
                              {"max", f->max()},
                              {"min_size", job.min_size ? json(*job.min_size) : json(nullptr)},
                              {"gradation", job.gradation ? json(*job.gradation) : json(nullptr)},
                              {"measured_gradation", measured_gradation(f->mesh(), f->vertex_sizes())},
                              {"estimated_vertices", f->estimate_vertex_count()}};
    criteria["size_field"]["lfs"] = run.lfs ? lfs_json(*run.lfs) : json(nullptr);
  } else {
    criteria["size_field"] = nullptr;
  }
  int out_genus = 0;
  for (int g : q.component_genus) out_genus += g;
  json quality = {{"min_angle_deg", q.min_angle_deg},
                  {"max_angle_deg", q.max_angle_deg},
                  {"max_ball_radius", q.max_ball_radius},
                  {"max_ball_radius_over_size", q.max_ball_radius / c.facet_size},
                  // radius / ε at the ball's centre (ε(c) with a size field): the largest,
                  // and facets per tenth of [0, 1), the last bin 1 and above
                  {"max_ball_radius_over_local_size", q.max_ball_radius_over_size},
                  {"ball_radius_over_local_size_histogram", q.ball_size_ratio_histogram},
                  {"max_center_distance", q.max_center_distance},
                  {"closed", q.closed},
                  {"manifold", q.manifold},
                  {"oriented", q.oriented},
                  {"components", q.components},
                  {"component_genus", q.component_genus},
                  {"components_facing_in", q.components_facing_in},
                  {"genus", out_genus},
                  {"topology_matches_input", q.topology_matches_input
                                                 ? json(*q.topology_matches_input)
                                                 : json(nullptr)},
                  {"max_vertex_surface_distance", q.max_vertex_distance},
                  {"max_vertex_surface_distance_relative", diag > 0 ? q.max_vertex_distance / diag : 0.0}};

  // Each guarantee: the measured value against its bound, never the bound itself.
  json guarantees;
  // With a size field: the largest radius over the field at the ball's centre, against 1.
  guarantees["facet_size"] =
      c.facet_size_field
          ? guarantee(q.max_ball_radius_over_size <= 1 + kRelativeSlack,
                      q.max_ball_radius_over_size, 1.0)
          : guarantee(q.max_ball_radius <= c.facet_size * (1 + kRelativeSlack),
                      q.max_ball_radius, c.facet_size);
  // With features, the angle bound is measured away from the corners where the input's own
  // angle is below it (those facets are counted in the features section).
  const double min_angle =
      result.features && result.features->kept ? result.features->min_angle_deg_elsewhere : q.min_angle_deg;
  if (c.facet_angle_deg > 0.0)
    guarantees["facet_angle"] = guarantee(min_angle >= c.facet_angle_deg - 1e-9, min_angle,
                                          c.facet_angle_deg);
  if (c.facet_distance)
    guarantees["facet_distance"] =
        guarantee(q.max_center_distance <= *c.facet_distance * (1 + kRelativeSlack),
                  q.max_center_distance, *c.facet_distance);
  // The Hausdorff target: the upper end of the bracket measured on the output against H.
  if (result.hausdorff)
    guarantees["hausdorff"] = guarantee(result.hausdorff->met, result.hausdorff->upper,
                                        result.hausdorff->target);
  // An open input (its border kept as feature curves) gives an oriented manifold with that
  // border; a closed one a closed oriented manifold.
  const bool open_input = input.mesh_topology && input.mesh_topology->border_edges > 0 &&
                          result.features && result.features->kept;
  if (open_input)
    guarantees["oriented_manifold_with_border"] = {{"holds", !q.closed && q.manifold && q.oriented}};
  else
    guarantees["closed_oriented_manifold"] = {{"holds", q.closed && q.manifold && q.oriented}};
  if (q.topology_matches_input) {
    guarantees["topology"] = {{"holds", *q.topology_matches_input},
                              {"measured", q.component_genus},
                              {"input", q.input_component_genus},
                              {"measured_facing_in", q.components_facing_in}};
    if (q.input_components_facing_in)
      guarantees["topology"]["input_facing_in"] = *q.input_components_facing_in;
  }
  // Vertices are computed on the input surface in double precision.
  guarantees["vertices_on_surface"] =
      guarantee(q.max_vertex_distance <= 1e-9 * diag, q.max_vertex_distance, 1e-9 * diag);

  const RefinementStats& s = result.stats;
  json refinement = {{"initial_points", s.initial_points},
                     {"insertions", s.insertions},
                     {"by_size", s.by_size},
                     {"by_angle", s.by_angle},
                     {"by_distance", s.by_distance},
                     {"by_manifold", s.by_manifold},
                     {"by_coverage", s.by_coverage},
                     {"by_topology", s.by_topology},
                     {"by_lone", s.by_lone},
                     {"by_feature", s.by_feature},
                     {"manifold_repairs_abandoned", s.manifold_repairs_abandoned},
                     {"shadow_repairs", s.shadow_repairs},
                     {"by_mirror", s.by_mirror},
                     {"split_parts", s.split_parts},
                     {"split_insertions", s.split_insertions},
                     {"lone_points", s.lone_points},
                     {"crease_vertices", s.crease_vertices},
                     {"crease_splits", s.crease_splits},
                     {"protected_points_inserted", s.protected_points_inserted},
                     {"by_curve", s.by_curve},
                     {"by_hausdorff", s.by_hausdorff},
                     {"oracle_queries", s.oracle_queries},
                     {"oracle_queries_skipped", s.oracle_queries_skipped},
                     {"oracle_queries_spared", s.oracle_queries_spared},
                     {"estimated_vertices", s.estimated_vertices},
                     {"vertex_budget", s.vertex_budget}};

  const Timings& t = result.timings;
  json timings = {{"load", stages.load_s},
                  {"read", stages.read_s},
                  {"prepare", stages.prepare_s},
                  {"input_check", stages.input_check_s},
                  {"oracle_build", stages.oracle_build_s},
                  {"initial_sample", t.initial_sample_s},
                  {"refinement", t.refinement_s},
                  {"extraction", t.extraction_s},
                  {"measurement", t.measurement_s},
                  {"write", output.write_s},
                  {"tetgen_ready_check", output.checks_s},
                  {"tetgen", output.tetgen_s},
                  {"total", stages.load_s + stages.oracle_build_s + stages.mesh_s +
                                output.write_s + output.checks_s + output.tetgen_s}};

  json report = {{"rdmesh_version", RDMESH_VERSION},
          {"status", to_string(result.status)},
          {"converged", result.status == Status::Converged},
          {"reason", result.reason},
          {"input", in},
          {"criteria", criteria},
          {"options", {{"seed", job.options.seed}, {"threads", job.options.threads}}},
          {"output",
           {{"path", output.path.empty() ? json(nullptr) : json(output.path)},
            {"vertices", result.mesh.vertices.size()},
            {"facets", result.mesh.triangles.size()}}},
          {"quality", quality},
          {"guarantees", guarantees},
          {"refinement", refinement},
          {"timings_s", timings}};
  if (run.solid) report["solid"] = solid_report(*run.solid, input.mesh_topology);
  if (const auto& h = result.hausdorff) {
    const auto rel = [&](double x) { return diag > 0 ? x / diag : 0.0; };
    report["hausdorff"] = {
        {"target", h->target},
        {"target_relative", rel(h->target)},
        {"met", h->met},
        // The true two-sided distance lies in [lower, upper], both measured on the output.
        {"lower", h->lower},
        {"upper", h->upper},
        {"lower_relative", rel(h->lower)},
        {"upper_relative", rel(h->upper)},
        {"mesh_to_surface_upper", h->forward_upper},
        {"surface_to_mesh_upper", h->backward_upper},
        {"surface_to_mesh_sampled", h->backward_sampled},
        {"measurements", h->rounds},
        {"points_inserted", h->insertions},
        {"seconds", h->seconds}};
  } else {
    report["hausdorff"] = nullptr;
  }
  if (result.features) {
    const FeatureQuality& f = *result.features;
    json patches = json::array();
    for (const FeatureQuality::Patch& p : f.per_patch)
      patches.push_back(patch_json(p.input, p.output, p.matches));
    report["features"] = {{"kept", f.kept},
                          {"not_kept", f.kept ? json(nullptr) : json(f.not_kept)},
                          {"angle_deg", f.angle_deg},
                          {"feature_file", f.feature_file.empty() ? json(nullptr) : json(f.feature_file)},
                          {"corners", f.corners},
                          {"curves", f.curves},
                          {"patches", f.patches},
                          {"input_edges", {{"sharp", f.sharp_edges},
                                           {"border", f.border_edges},
                                           {"non_manifold", f.non_manifold_edges},
                                           {"user", f.user_edges},
                                           {"continued", f.continued_edges}}},
                          {"curve_vertices", f.curve_vertices},
                          {"curve_splits", f.curve_splits},
                          {"curve_distance_mean", f.curve_distance_mean},
                          {"curve_distance_max", f.curve_distance_max},
                          {"curve_distance_mean_over_size", f.curve_distance_mean / c.facet_size},
                          {"curve_distance_max_over_size", f.curve_distance_max / c.facet_size},
                          {"small_corners", f.small_corners},
                          {"patches_match", f.patches_match},
                          {"per_patch", patches}};
    if (f.kept) {
      report["quality"]["facets_below_angle_at_features"] = f.facets_below_angle_at_features;
      report["quality"]["min_angle_deg_elsewhere"] = f.min_angle_deg_elsewhere;
      report["guarantees"]["patches"] = {{"holds", f.patches_match}};
    }
  } else {
    report["features"] = nullptr;
  }
  return report;
}

nlohmann::json verify_json(const VerifyReport& v) {
  using nlohmann::json;
  json checks = json::object();
  json failed = json::array();
  for (const CheckVerdict& c : v.checks) {
    json j = {{"passed", c.passed}, {"skipped", c.skipped}, {"detail", c.detail}};
    if (!c.passed) {
      j["failures"] = c.failures;
      failed.push_back(c.name);
    }
    if (c.where) j["where"] = {c.where->x, c.where->y, c.where->z};
    if (c.facet >= 0) j["facet"] = c.facet;
    if (c.vertex >= 0) j["vertex"] = c.vertex;
    checks[c.name] = j;
  }
  json out = {{"passed", v.passed()},
              {"failed", failed},
              {"checks", checks},
              {"min_angle_deg", v.min_angle_deg},
              {"max_angle_deg", v.max_angle_deg},
              {"max_ball_radius", v.max_ball_radius},
              {"max_vertex_distance", v.max_vertex_distance},
              {"max_vertex_distance_relative", v.diagonal > 0 ? v.max_vertex_distance / v.diagonal : 0.0},
              {"hausdorff", std::max(v.hausdorff_forward, v.hausdorff_backward)},
              {"hausdorff_relative",
               v.diagonal > 0 ? std::max(v.hausdorff_forward, v.hausdorff_backward) / v.diagonal : 0.0},
              {"hausdorff_mesh_to_surface", v.hausdorff_forward},
              {"hausdorff_surface_to_mesh", v.hausdorff_backward},
              {"mesh_component_genus", v.mesh_genera},
              {"surface_component_genus", v.reference_genera},
              {"restricted_facets", v.restricted_facets},
              {"missing_restricted_facets", v.missing_restricted_facets},
              {"seconds", v.seconds}};
  if (v.features) {
    const FeatureVerifyReport& f = *v.features;
    json patches = json::array();
    for (const FeatureVerifyReport::Patch& p : f.per_patch) {
      patches.push_back(patch_json(p.input, p.output, p.matches));
      patches.back()["vertices"] = p.vertices;
    }
    out["features"] = {{"curves", f.curves},
                       {"corners", f.corners},
                       {"patches", f.patches},
                       {"curve_vertices", f.curve_vertices},
                       {"curves_broken", f.curves_broken},
                       {"corners_missing", f.corners_missing},
                       {"curve_distance_mean", f.curve_distance_mean},
                       {"curve_distance_max", f.curve_distance_max},
                       {"straddling_facets", f.straddling_facets},
                       {"small_corners", f.small_corners},
                       {"facets_below_angle_at_small_corners", f.facets_below_angle_at_small_corners},
                       {"min_angle_deg_elsewhere", f.min_angle_deg_elsewhere},
                       {"per_patch", patches}};
  }
  return out;
}

namespace {

nlohmann::json optional_pair(const std::optional<std::pair<std::uint32_t, std::uint32_t>>& p) {
  return p ? nlohmann::json::array({p->first, p->second}) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json readiness_report(const TetgenReadiness& r) {
  using nlohmann::json;
  return {{"all", r.ready()},
          {"closed_manifold",
           {{"holds", r.closed_manifold},
            {"border_edges", r.border_edges},
            {"non_manifold_edges", r.non_manifold_edges},
            {"non_manifold_vertices", r.non_manifold_vertices}}},
          {"oriented_positive_volume",
           {{"holds", r.oriented_positive_volume},
            {"inconsistently_oriented_edges", r.inconsistently_oriented_edges},
            {"components_with_nonpositive_volume", r.components_with_nonpositive_volume},
            {"signed_volume", r.signed_volume}}},
          {"no_self_intersection",
           {{"holds", r.no_self_intersection},
            {"intersecting_facets", optional_pair(r.intersecting_pair)}}},
          {"no_duplicates",
           {{"holds", r.no_duplicates},
            {"coincident_vertices", r.coincident_vertices},
            {"duplicate_facets", r.duplicate_facets},
            {"collapsed_facets", r.collapsed_facets}}},
          {"no_folded_facets",
           {{"holds", r.no_folded_facets},
            {"tolerance_deg", kFoldedFacetAngleDeg},
            {"folded_edges", r.folded_edges},
            {"min_facet_pair_angle_deg", r.min_facet_pair_angle_deg},
            {"nearly_flat_edges", r.nearly_flat_edges}}},
          {"components_disjoint",
           {{"holds", r.components_disjoint},
            {"components", r.components},
            {"vertices_shared_by_components", r.vertices_shared_by_components},
            {"intersecting_components", optional_pair(r.intersecting_components_pair)}}}};
}

std::string failed_readiness_items(const TetgenReadiness& ready) {
  std::string list;
  const nlohmann::json report = readiness_report(ready);
  for (const auto& [name, item] : report.items())
    if (item.is_object() && !item["holds"].get<bool>()) list += (list.empty() ? "" : ", ") + name;
  return list;
}

nlohmann::json tetgen_report(const TetgenRun& run) {
  using nlohmann::json;
  json j = {{"switches", run.switches},
            {"succeeded", run.mesh.has_value() && run.error.empty()},
            {"error", run.error.empty() ? json(nullptr) : json(run.error)},
            {"error_code", run.error_code == 0 ? json(nullptr) : json(run.error_code)}};
  if (run.mesh) {
    j["vertices"] = run.mesh->vertices.size();
    j["boundary_faces"] = run.mesh->boundary_faces.size();
  }
  if (run.quality) {
    const TetQuality& q = *run.quality;
    j["tetrahedra"] = q.tetrahedra;
    j["volume"] = q.volume;
    j["radius_edge_ratio"] = {{"min", q.min_radius_edge_ratio},
                              {"max", q.max_radius_edge_ratio},
                              {"mean", q.mean_radius_edge_ratio}};
    j["dihedral_angle_deg"] = {{"min", q.min_dihedral_deg},
                               {"max", q.max_dihedral_deg},
                               {"histogram_bin_deg", 10},
                               {"histogram", q.dihedral_histogram}};
  }
  if (run.boundary) {
    const BoundaryComparison& b = *run.boundary;
    j["boundary_preserved"] = b.preserved();
    j["boundary"] = {{"vertices_preserved", b.vertices_preserved()},
                     {"facets_preserved", b.facets_preserved()},
                     {"surface_vertices_missing", b.surface_vertices_missing},
                     {"extra_boundary_vertices", b.extra_boundary_vertices},
                     {"surface_facets_missing", b.surface_facets_missing},
                     {"extra_boundary_faces", b.extra_boundary_faces}};
  }
  return j;
}

std::string summary_line(const nlohmann::json& r) {
  const auto& q = r["quality"];
  const auto& g = r["guarantees"];
  bool all = true;
  std::ostringstream failed;
  for (const auto& [name, v] : g.items())
    if (!v["holds"].get<bool>()) {
      all = false;
      failed << " " << name;
    }
  const bool bordered = g.contains("oriented_manifold_with_border");
  const char* shape = q["manifold"].get<bool>()
                          ? (q["closed"].get<bool>() ? "closed manifold"
                                                     : (bordered ? "manifold with border" : "NOT a closed manifold"))
                          : (bordered ? "NOT a manifold" : "NOT a closed manifold");
  std::string features;
  if (r.contains("features") && r["features"].is_object() && r["features"]["kept"].get<bool>()) {
    const auto& f = r["features"];
    char fb[256];
    std::snprintf(fb, sizeof fb, "; %zu patches, %zu curves, %zu corners kept",
                  f["patches"].get<std::size_t>(), f["curves"].get<std::size_t>(),
                  f["corners"].get<std::size_t>());
    features = fb;
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "rdmesh: %s: %zu vertices, %zu facets in %.2f s; min angle %.2f deg, max ball "
                "radius %.4g (%.3f of size), %s, genus %d",
                r["status"].get<std::string>().c_str(),
                r["output"]["vertices"].get<std::size_t>(),
                r["output"]["facets"].get<std::size_t>(),
                r["timings_s"]["total"].get<double>(), q["min_angle_deg"].get<double>(),
                q["max_ball_radius"].get<double>(), q["max_ball_radius_over_size"].get<double>(),
                shape, q["genus"].get<int>());
  std::string line = buf + features;
  // With --lfs, what the estimate found: its range and the field's, of the diagonal.
  const auto& field = r["criteria"]["size_field"];
  if (field.is_object() && field.contains("lfs") && field["lfs"].is_object()) {
    const double d = r["input"]["bbox_diagonal"].get<double>();
    char lb[256];
    std::snprintf(lb, sizeof lb, "; lfs %.3g-%.3g%% of the diagonal, sizes %.3g-%.3g%%",
                  100 * field["lfs"]["lfs_min"].get<double>() / d,
                  100 * field["lfs"]["lfs_max"].get<double>() / d,
                  100 * field["min"].get<double>() / d, 100 * field["max"].get<double>() / d);
    line += lb;
  }
  if (r.contains("hausdorff") && r["hausdorff"].is_object()) {
    const auto& h = r["hausdorff"];
    char hb[256];
    std::snprintf(hb, sizeof hb, "; Hausdorff in [%.4g, %.4g] (target %.4g %s)",
                  h["lower"].get<double>(), h["upper"].get<double>(), h["target"].get<double>(),
                  h["met"].get<bool>() ? "met" : "NOT met");
    line += hb;
  }
  line += all ? "; all guarantees hold" : "; guarantees FAILED:" + failed.str();
  if (!r["output"]["path"].is_null()) line += "; wrote " + r["output"]["path"].get<std::string>();
  return line;
}

std::string why_not_converged(const nlohmann::json& r) {
  const std::string reason = r.value("reason", std::string());
  return r.value("converged", true) || reason.empty() ? std::string() : "rdmesh: " + reason;
}

}  // namespace rdmesh
