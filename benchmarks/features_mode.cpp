// rdmesh_side_by_side --features (features_mode.h): rdmesh without and with features, and
// CGAL Mesh_3 with features, on the CAD parts and open surfaces of the shared meshes.
//
// What each column measures:
//  - engine s: wall clock from the prepared input mesh in memory to the output mesh in
//    memory, one thread. rdmesh: the oracle's build + mesh_surface (MeshJobTimings
//    oracle_build_s + mesh_s; mesh_surface includes rdmesh's own measurement of its output).
//    CGAL: Surface_mesh and Polyhedral_mesh_domain_with_features_3 construction +
//    detect_features + make_mesh_3 + extraction of the facets in the complex.
//  - whole s: rdmesh: the whole run_mesh_job call from the file's path (reading, preparing,
//    the self-intersection refusal, the oracle, meshing, measuring), what `rdmesh mesh` does
//    short of writing files. CGAL: reading and preparing the file (read_polygon_soup +
//    prepare_input) + engine s.
//  - crease mean / max: crease_distance(input, 60°, output, ε/50) over ε; border mean / max
//    (open inputs): curve_distance(border edges of the input, output, ε/50) over ε.
//  - facets < 30°: facets_below_angle(output, 30).
//  - closed / manifold: analyze_topology of the output.

#include "features_mode.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "bench_report.h"
#include "cgal_mesh3.h"
#include "rdmesh/certify.h"
#include "rdmesh/feature_measures.h"
#include "rdmesh/io.h"
#include "rdmesh/pipeline.h"

namespace rdmesh::bench {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The sharpness threshold of both meshers' features: detect_features' default and
// MeshJob::features_angle_deg's.
constexpr double kFeaturesAngleDeg = 60.0;
// Samples along the curves every ε/50: the spacing of FeatureQuality's curve distance
// (features.h), so that these figures and the mesher's report are the same measurement.
constexpr double kSamplesPerEps = 50.0;
// The facet angle of every comparison here (issue 4): the largest at which rdmesh's
// refinement is proved to end, and the bound Mesh_3 with features misses at the corners.
constexpr double kFacetAngleDeg = 30.0;

struct FeatureInput {
  std::string name;
  bool closed = true;
  std::string file() const { return name + ".off"; }
};

// The closed CAD parts (meshes/README.md) and the open surfaces, which only rdmesh is run on.
const std::vector<FeatureInput>& feature_inputs() {
  static const std::vector<FeatureInput> inputs = {
      {"fandisk"}, {"pinion"}, {"cube-meshed"}, {"anchor"}, {"joint"}, {"part"},
      {"dragknob"}, {"spool"}, {"u"},
      {"mesh_with_border", false}, {"mushroom", false}, {"mask_cone", false},
      {"mech-holes-shark", false}, {"blade", false}};
  return inputs;
}

// The input as measured: prepared as the plain mode prepares it; an open input as a run
// with features prepares it (PrepareOptions::features: borders allowed), since the plain
// mode refuses a border.
TriangleMesh load_reference(const std::string& dir, const FeatureInput& in) {
  PrepareOptions options;
  options.features = !in.closed;
  return prepare_input(read_polygon_soup(dir + "/" + in.file()), options).mesh;
}

json point_json(const Vec3& p) { return json::array({p.x, p.y, p.z}); }

void put_curve_distance(json& j, const std::string& prefix, const CurveDistance& d, double eps) {
  j[prefix + "_edges"] = d.segments;
  j[prefix + "_samples"] = d.samples;
  j[prefix + "_length"] = d.length;
  j[prefix + "_mean_over_eps"] = d.mean / eps;
  j[prefix + "_max_over_eps"] = d.max / eps;
  j[prefix + "_max_at"] = point_json(d.max_at);
  j[prefix + "_max_nearest"] = point_json(d.max_nearest);
}

// Untimed: the output against the input's creases (and border), its angles and topology.
void put_feature_measures(json& j, const TriangleMesh& input, const TriangleMesh& output,
                          const FeatureInput& in, double eps) {
  const auto t0 = Clock::now();
  const double spacing = eps / kSamplesPerEps;
  put_quality(j, output, in.closed ? analyze_topology(input).sorted_genera() : std::vector<int>{});
  // A genus per closed component: an open surface's topology is the mesher's per-patch
  // comparison (mesher_features.patches_match), not this one.
  if (!in.closed) j["topology_matches_input"] = nullptr;
  put_curve_distance(j, "crease", crease_distance(input, kFeaturesAngleDeg, output, spacing), eps);
  if (!in.closed) {
    const std::vector<Polyline> border =
        curve_polylines(detect_features(input, {}), FeatureCurve::Kind::Border);
    put_curve_distance(j, "border", curve_distance(border, output, spacing), eps);
  }
  j["facets_below_30"] = facets_below_angle(output, kFacetAngleDeg);
  j["measure_s"] = seconds_since(t0);
}

// What rdmesh's own report says of the features, when the run had any (Result::features,
// Result::labels; unset without features, or for an input that has none).
void put_mesher_features(json& j, const Result& r, double eps) {
  if (!r.features) {
    j["mesher_features"] = nullptr;
    return;
  }
  const FeatureQuality& f = *r.features;
  j["mesher_features"] = {{"curves", f.curves},
                          {"corners", f.corners},
                          {"patches", f.patches},
                          {"curve_vertices", f.curve_vertices},
                          {"curve_splits", f.curve_splits},
                          {"curve_distance_mean_over_eps", f.curve_distance_mean / eps},
                          {"curve_distance_max_over_eps", f.curve_distance_max / eps},
                          {"facets_below_angle_at_features", f.facets_below_angle_at_features},
                          {"patches_match", f.patches_match},
                          {"labelled_curves", r.labels.curves.size()},
                          {"labelled_patches", r.labels.patches}};
}

json run_rdmesh(const FeaturesModeSettings& s, const FeatureInput& in, double eps_rel,
                bool features, const ChildLimits& limits) {
  const ChildOutcome o = run_in_child(
      [&](json& j) {
        MeshJob job;
        job.input_path = s.meshes_dir + "/" + in.file();
        job.size = eps_rel;
        job.relative = true;
        job.angle_deg = kFacetAngleDeg;
        job.distance = kDistanceFraction;
        job.features_angle_deg = features ? std::optional<double>(kFeaturesAngleDeg) : std::nullopt;
        job.options.threads = 1;
        j["features_angle_deg"] = features ? json(kFeaturesAngleDeg) : json(nullptr);
        auto limit = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, 1);
        const double cpu0 = process_cpu_seconds();
        const auto t0 = Clock::now();
        const MeshJobResult run = run_mesh_job(job);
        j["whole_s"] = seconds_since(t0);
        j["cpu_s"] = process_cpu_seconds() - cpu0;
        j["peak_bytes"] = peak_rss_bytes();
        limit.reset();
        j["time_s"] = run.timings.oracle_build_s + run.timings.mesh_s;
        j["load_s"] = run.timings.load_s;
        j["oracle_build_s"] = run.timings.oracle_build_s;
        j["mesh_s"] = run.timings.mesh_s;
        j["status"] = to_string(run.result.status);
        j["reason"] = run.result.reason;
        j["warnings"] = run.warnings;
        const double eps = run.result.criteria.facet_size;
        j["eps"] = eps;
        j["diag"] = run.input.bbox_diagonal;
        j["output_hash"] = hex(mesh_hash(run.result.mesh));
        put_mesher_features(j, run.result, eps);
        put_feature_measures(j, load_reference(s.meshes_dir, in), run.result.mesh, in, eps);
      },
      limits);
  return outcome_json(o);
}

json run_cgal(const FeaturesModeSettings& s, const FeatureInput& in, double eps_rel,
              const ChildLimits& limits) {
  if (!in.closed)
    return {{"ok", false},
            {"not_run", true},
            {"failure", "not run: open input (Polyhedral_mesh_domain_with_features_3 needs a "
                        "closed surface to tell inside from outside)"}};
  const ChildOutcome o = run_in_child(
      [&](json& j) {
        auto t0 = Clock::now();
        const TriangleMesh mesh = load_reference(s.meshes_dir, in);
        const double load_s = seconds_since(t0);
        const double diag = bounding_box(mesh).diagonal();
        const double eps = eps_rel * diag;
        j["input_triangles"] = mesh.triangles.size();
        j["eps"] = eps;
        j["diag"] = diag;
        Mesh3FeaturesOutput out;
        {
          const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
          const double cpu0 = process_cpu_seconds();
          t0 = Clock::now();
          out = run_cgal_mesh3_features(
              mesh, {{kFacetAngleDeg, eps, kDistanceFraction * diag}, eps, kFeaturesAngleDeg});
          j["time_s"] = seconds_since(t0);
          j["cpu_s"] = process_cpu_seconds() - cpu0;
          j["peak_bytes"] = peak_rss_bytes();
        }
        j["load_s"] = load_s;
        j["whole_s"] = load_s + j["time_s"].get<double>();
        j["domain_s"] = out.domain_s;
        j["detect_features_s"] = out.features_s;
        j["mesh_s"] = out.mesh_s;
        j["extract_s"] = out.extract_s;
        j["triangulation_vertices"] = out.triangulation_vertices;
        j["input_curves"] = out.input_curves;
        j["input_corners"] = out.input_corners;
        j["edges_in_complex"] = out.edges_in_complex;
        j["corners_in_complex"] = out.corners_in_complex;
        j["output_hash"] = hex(mesh_hash(out.surface));
        put_feature_measures(j, mesh, out.surface, in, eps);
        j["status"] = j["closed"].get<bool>() && j["manifold"].get<bool>() ? "closed manifold"
                                                                           : "not a closed manifold";
      },
      limits);
  return outcome_json(o);
}

// A run's status for the table: the mesher's, a timeout, a failure cut to its first words.
std::string status_cell(const json& j, unsigned timeout_s) {
  if (j.value("timeout", false)) return "timeout (" + std::to_string(timeout_s) + " s)";
  if (j.value("not_run", false)) return "not run (open input)";
  if (!j.value("ok", false)) {
    std::string why = j.value("failure", std::string("?"));
    constexpr std::size_t kShown = 60;  // the whole message is in the JSON
    if (why.size() > kShown) why = why.substr(0, kShown) + "…";
    return "failed: " + why;
  }
  std::string status = j.value("status", std::string("?"));
  if (j.value("same_output_as_no_features", false)) status += " (= no features)";
  if (j.contains("mesher_features") && j["mesher_features"].is_object())
    status += " [" + fmt("%.0f", num(j["mesher_features"], "labelled_curves")) + " curves]";
  return status;
}

const std::vector<std::string> kHeader = {
    "input", "ε/diag", "mesher", "engine s", "whole s", "vertices", "crease mean/ε",
    "crease max/ε", "border mean/ε", "border max/ε", "facets < 30°", "min ∠°", "closed",
    "manifold", "status"};

Row run_row(const FeatureInput& in, double eps_rel, const std::string& mesher, const json& j,
            unsigned timeout_s) {
  Row r;
  r.cells = {in.name + (in.closed ? "" : " (open)"), fmt("%.3g%%", 100.0 * eps_rel), mesher};
  const bool ok = j.value("ok", false);
  const auto cell = [&](const char* f, const char* key) { return ok ? fmt(f, num(j, key)) : "–"; };
  r.cells.push_back(cell("%.2f", "time_s"));
  r.cells.push_back(cell("%.2f", "whole_s"));
  r.cells.push_back(cell("%.0f", "vertices"));
  r.cells.push_back(cell("%.4f", "crease_mean_over_eps"));
  r.cells.push_back(cell("%.3f", "crease_max_over_eps"));
  r.cells.push_back(cell("%.4f", "border_mean_over_eps"));
  r.cells.push_back(cell("%.3f", "border_max_over_eps"));
  r.cells.push_back(cell("%.0f", "facets_below_30"));
  r.cells.push_back(cell("%.2f", "min_angle_deg"));
  r.cells.push_back(ok ? yes_no(j, "closed") : "–");
  r.cells.push_back(ok ? yes_no(j, "manifold") : "–");
  r.cells.push_back(status_cell(j, timeout_s));
  return r;
}

// The runs of one configuration `repeat` times; a failed one is not run again.
template <class Run>
json repeated(unsigned repeat, Run&& run) {
  std::vector<json> runs;
  for (unsigned k = 0; k < repeat && (runs.empty() || runs.back().value("ok", false)); ++k)
    runs.push_back(run());
  return median_run(runs);
}

}  // namespace

json run_features_mode(const FeaturesModeSettings& s, const ChildLimits& limits, std::ostream& out,
                       std::ostream* markdown) {
  json report = json::object();
  report["mode"] = "features";
  report["criteria"] = {{"facet_angle_deg", kFacetAngleDeg},
                        {"facet_size", "ε"},
                        {"facet_distance_rel_diag", kDistanceFraction},
                        {"edge_size", "ε (CGAL)"},
                        {"features_angle_deg", kFeaturesAngleDeg},
                        {"manifold", true},
                        {"threads", 1},
                        {"cgal_optimisers", "none (no_perturb, no_exude, no_lloyd, no_odt)"}};
  report["curve_sample_spacing_over_eps"] = 1.0 / kSamplesPerEps;
  report["timeout_s"] = limits.timeout_s;
  report["repeat"] = s.repeat;
  json cases = json::array();
  std::vector<Row> rows;
  std::vector<double> cgal_over_rdmesh, crease_r0, crease_r1, crease_c;
  std::vector<std::string> timeouts;
  const auto wanted = [&](const std::string& name) {
    const auto has = [&](const std::vector<std::string>& v) {
      return std::find(v.begin(), v.end(), name) != v.end();
    };
    return (s.only.empty() || has(s.only)) && !has(s.skip);
  };
  // The list, then any other name of --only: a closed input of the meshes folder (parts not
  // in the shared set, for a run on unseen inputs).
  std::vector<FeatureInput> inputs = feature_inputs();
  for (const std::string& name : s.only)
    if (std::none_of(inputs.begin(), inputs.end(), [&](const FeatureInput& in) { return in.name == name; }))
      inputs.push_back({name});
  for (const FeatureInput& in : inputs) {
    if (!wanted(in.name)) continue;
    for (const double eps_rel : s.sizes) {
      std::cerr << in.name << " at " << 100.0 * eps_rel << "%: rdmesh..." << std::flush;
      json r0 = repeated(s.repeat, [&] { return run_rdmesh(s, in, eps_rel, false, limits); });
      std::cerr << " rdmesh features..." << std::flush;
      json r1 = repeated(s.repeat, [&] { return run_rdmesh(s, in, eps_rel, true, limits); });
      if (r0.value("ok", false) && r1.value("ok", false))
        r1["same_output_as_no_features"] = r0["output_hash"] == r1["output_hash"];
      std::cerr << (in.closed ? " CGAL features..." : "") << std::flush;
      const json c = repeated(s.repeat, [&] { return run_cgal(s, in, eps_rel, limits); });
      std::cerr << " done\n";
      rows.push_back(run_row(in, eps_rel, "rdmesh", r0, limits.timeout_s));
      rows.push_back(run_row(in, eps_rel, "rdmesh features", r1, limits.timeout_s));
      rows.push_back(run_row(in, eps_rel, "Mesh_3 features", c, limits.timeout_s));
      const std::string label = in.name + " " + fmt("%.3g%%", 100.0 * eps_rel);
      if (c.value("timeout", false)) timeouts.push_back(label);
      if (const double q = ratio(c, r1, "time_s"); !std::isnan(q)) cgal_over_rdmesh.push_back(q);
      const auto crease_mean = [&](const json& run, std::vector<double>& into) {
        if (in.closed && run.value("ok", false)) into.push_back(num(run, "crease_mean_over_eps"));
      };
      crease_mean(r0, crease_r0);
      crease_mean(r1, crease_r1);
      crease_mean(c, crease_c);
      cases.push_back({{"input", in.name},
                       {"file", in.file()},
                       {"closed", in.closed},
                       {"eps_rel_diag", eps_rel},
                       {"rdmesh_no_features", r0},
                       {"rdmesh_features", r1},
                       {"cgal_features", c}});
      report["cases"] = cases;
      if (!s.json_path.empty()) write_json(s.json_path, report);  // kept if interrupted
    }
  }
  report["cases"] = cases;
  std::ostringstream summary;
  summary << "closed inputs: median engine time Mesh_3 features ÷ rdmesh features "
          << fmt("%.2f", median(cgal_over_rdmesh)) << " (the " << cgal_over_rdmesh.size()
          << " cases where both finished); median crease mean/ε: rdmesh "
          << fmt("%.4f", median(crease_r0)) << ", rdmesh features " << fmt("%.4f", median(crease_r1))
          << ", Mesh_3 features " << fmt("%.4f", median(crease_c)) << "; Mesh_3 timeouts ("
          << limits.timeout_s << " s): " << timeouts.size();
  for (std::size_t k = 0; k < timeouts.size(); ++k) summary << (k ? ", " : ": ") << timeouts[k];
  summary << "\n";
  report["summary"] = {{"median_engine_time_cgal_over_rdmesh_features", median(cgal_over_rdmesh)},
                       {"median_crease_mean_over_eps_rdmesh", median(crease_r0)},
                       {"median_crease_mean_over_eps_rdmesh_features", median(crease_r1)},
                       {"median_crease_mean_over_eps_cgal_features", median(crease_c)},
                       {"cgal_timeouts", timeouts}};
  out << "\nFeatures: rdmesh without and with features, CGAL Mesh_3 with features (one thread "
         "each; curves sampled every ε/50)\n";
  print_table(out, kHeader, rows, false);
  out << summary.str();
  if (markdown) {
    print_table(*markdown, kHeader, rows, true);
    *markdown << "\n" << summary.str();
  }
  if (!s.json_path.empty()) write_json(s.json_path, report);
  return report;
}

}  // namespace rdmesh::bench
