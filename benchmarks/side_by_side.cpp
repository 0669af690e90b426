// rdmesh_side_by_side: rdmesh and CGAL Mesh_3 on the same inputs and criteria, in one run.
//
// For every input and facet size ε it runs, each in its own forked child process (so that
// each run's peak memory is its own, see measured_child.h), interleaved in this order:
//   rdmesh 1 thread, CGAL Mesh_3 Sequential_tag, rdmesh 2 threads, CGAL Mesh_3 Parallel_tag
//   on 2 threads;
// and prints one row per run plus the ratios. With --repeat N the four runs of a case are
// made N times in that interleaved order, and each mesher's row is its run of median wall
// time (all N times in the JSON, `repeat_times_s`): on a virtual machine whose speed drifts
// within the hour, one run each gave ratios 10-20% apart from one run of the tool to the
// next. A configuration that failed (time limit, memory) is not run again.
// Criteria, identical for both meshers:
// facet angle 30°, facet size ε, facet distance 0.1% of the bounding-box diagonal,
// manifold; CGAL gets no cell criteria and no optimiser.
//
// What each column measures:
//  - time: wall-clock time from the prepared input mesh in memory to the output mesh in
//    memory. rdmesh: make_embree_oracle + mesh_surface (which includes rdmesh's own
//    measurement of its output, reported apart as `self_check_s`). CGAL: Surface_mesh and
//    Polyhedral_mesh_domain_3 construction + make_mesh_3 + extraction of the facets in the
//    complex. Reading and preparing the file is not timed for either.
//  - peak memory: the child's VmHWM read as soon as meshing ends.
//  - min angle: over the output triangles (certify.h angle_range).
//  - max ball radius / ε: rdmesh's from Result::quality (its facets' dual Voronoi edges in
//    its final triangulation, intersected with S). CGAL's measured here the same way: the
//    dual of each facet in CGAL's final triangulation (Voronoi edge or clipped ray; the
//    weights are all zero without features) intersected with the input surface by rdmesh's
//    AABB oracle (CGAL AABB tree, exact predicates); over all crossings, the largest
//    distance from a crossing to the facet's vertices.
//  - independent r/ε (rdmesh 1-thread runs): rdmesh's balls recomputed without rdmesh:
//    CGAL's Delaunay triangulation of rdmesh's output vertices, each output facet found in
//    it (or counted as not Delaunay), its dual met with the AABB oracle (or counted as
//    unrestricted), radius as above.
//  - Hausdorff: two-sided, certify.h hausdorff_distance between the output and the input
//    (Embree oracles), an upper bound within ε/20 (--hausdorff-spacing) of the largest
//    distance measured at a point (the lower bound; both in the JSON); in % of the
//    diagonal. The ratio table compares the brackets: "≤" when rdmesh's upper bound is at
//    most CGAL's lower bound, "≥" when its lower bound exceeds CGAL's upper bound, "≈" when
//    they overlap (equal within the measurement's tolerance).
//  - closed / manifold: analyze_topology of the output.
//  - floor (rdmesh 1-thread runs): a bulk spatially sorted CGAL Delaunay_triangulation_3
//    build (range insert) of rdmesh's output vertices, plus as many Embree all_hits
//    queries as rdmesh made (stats.oracle_queries) on segments like the dual edges of
//    restricted facets: for each output facet in turn, the segment through its
//    circumcentre along its normal, of half-length its circumradius. Timed in the same
//    child, after meshing; the Embree BVH build is not part of the floor. The segments
//    rdmesh's voxel grid showed to miss S (stats.oracle_queries_skipped) are not queries
//    and not in the floor.
//
// --features: rdmesh without and with features, and CGAL Mesh_3 with features, on CAD
// parts and open surfaces, instead of the comparison above (features_mode.h).
//
// --scale: rdmesh alone (1 thread) on an implicit torus at sizes giving about 10k, 100k and
// 1M output vertices, with time and peak memory per output vertex, and fits of the times
// to c·n·log n and to c·n^k.

#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench_report.h"
#include "cgal_mesh3.h"
#include "delaunay_build.h"
#include "dual_like_segments.h"
#include "features_mode.h"
#include "measured_child.h"
#include "rdmesh/certify.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/mesh_surface.h"

namespace {

using namespace rdmesh;
using namespace rdmesh::bench;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kMiB = 1024.0 * 1024.0;


struct Input {
  std::string name;
  std::string file;         // in the meshes folder
  int subdivisions = 0;     // midpoint subdivisions (each splits a triangle in four)
  std::string note;         // printed with the rows
};

// Each triangle split in four at its edge midpoints; shared edges share their midpoint, so a
// closed manifold stays one, with the same geometry.
TriangleMesh subdivide_midpoints(const TriangleMesh& in) {
  TriangleMesh out;
  out.vertices = in.vertices;
  out.triangles.reserve(4 * in.triangles.size());
  std::unordered_map<std::uint64_t, std::uint32_t> midpoint;
  midpoint.reserve(2 * in.triangles.size());
  auto mid = [&](std::uint32_t a, std::uint32_t b) {
    const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    auto [it, inserted] = midpoint.try_emplace(key, static_cast<std::uint32_t>(out.vertices.size()));
    if (inserted) out.vertices.push_back(0.5 * (in.vertices[a] + in.vertices[b]));
    return it->second;
  };
  for (const auto& t : in.triangles) {
    const std::uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

TriangleMesh load_input(const std::string& dir, const Input& input) {
  TriangleMesh mesh = prepare_input(read_polygon_soup(dir + "/" + input.file)).mesh;
  for (int i = 0; i < input.subdivisions; ++i) mesh = subdivide_midpoints(mesh);
  return mesh;
}

void put_hausdorff(json& j, const TriangleMesh& out, const SurfaceOracle& input_oracle,
                   double spacing, double diag) {
  if (out.triangles.empty()) return;
  const auto out_oracle = make_embree_oracle(out);
  const auto t0 = Clock::now();
  const HausdorffDistance hd = hausdorff_distance(out, *out_oracle, input_oracle, spacing, 0);
  j["hausdorff"] = hd.value();
  j["hausdorff_lower"] = hd.lower;
  j["hausdorff_within_tolerance"] = hd.within_tolerance;
  j["hausdorff_forward"] = hd.forward;
  j["hausdorff_backward"] = hd.backward;
  j["hausdorff_rel_diag"] = hd.value() / diag;
  j["hausdorff_spacing"] = spacing;
  j["hausdorff_s"] = seconds_since(t0);
}

// rdmesh's Hausdorff bracket [lower, upper] against CGAL's: "≤" (rdmesh's upper bound at
// most CGAL's lower), "≥" (rdmesh's lower bound above CGAL's upper), "≈" (they overlap), or
// "–" when either was not measured.
std::string hausdorff_verdict(const json& rdmesh, const json& cgal) {
  const auto bound = [](const json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
  };
  const double r_lo = bound(rdmesh, "hausdorff_lower"), r_hi = bound(rdmesh, "hausdorff");
  const double c_lo = bound(cgal, "hausdorff_lower"), c_hi = bound(cgal, "hausdorff");
  if (std::isnan(r_lo) || std::isnan(r_hi) || std::isnan(c_lo) || std::isnan(c_hi)) return "–";
  if (r_hi <= c_lo) return "≤";
  if (r_lo > c_hi) return "≥";
  return "≈";
}

struct RunSettings {
  std::string meshes_dir;
  double hausdorff_spacing = 1.0 / 20.0;  // × ε
  bool hausdorff = true;
  bool floor = true;
};

// --- rdmesh -------------------------------------------------------------------------------

void put_rdmesh_result(json& j, const Result& r, double eps) {
  j["status"] = to_string(r.status);
  j["reason"] = r.reason;
  j["max_ball_radius_over_eps"] = r.quality.max_ball_radius / eps;
  j["max_center_distance"] = r.quality.max_center_distance;
  j["insertions"] = r.stats.insertions;
  j["oracle_queries"] = r.stats.oracle_queries;
  j["oracle_queries_skipped"] = r.stats.oracle_queries_skipped;
  j["oracle_queries_spared"] = r.stats.oracle_queries_spared;
  j["refinement_s"] = r.timings.refinement_s;
  j["initial_sample_s"] = r.timings.initial_sample_s;
  j["extraction_s"] = r.timings.extraction_s;
  j["self_check_s"] = r.timings.measurement_s;
  j["output_hash"] = hex(mesh_hash(r.mesh));
}

// Floor: bulk Delaunay build of the output's vertices + `queries` all_hits calls.
void put_floor(json& j, const TriangleMesh& out, const SurfaceOracle& oracle,
               std::size_t queries) {
  const double cpu0 = process_cpu_seconds();
  auto t0 = Clock::now();
  const std::size_t n = build_delaunay(out.vertices, InsertionOrder::BulkRange);
  const double dt_s = seconds_since(t0);
  const std::vector<Segment3> segs = dual_like_segments(out);
  std::vector<SurfaceHit> hits;
  std::size_t total_hits = 0;
  t0 = Clock::now();
  if (!segs.empty()) {
    for (std::size_t q = 0; q < queries; ++q) {
      oracle.all_hits(segs[q % segs.size()], hits);
      total_hits += hits.size();
    }
  }
  const double q_s = seconds_since(t0);
  j["floor_delaunay_s"] = dt_s;
  j["floor_delaunay_vertices"] = n;
  j["floor_queries"] = queries;
  j["floor_queries_s"] = q_s;
  j["floor_hits_per_query"] = queries ? static_cast<double>(total_hits) / queries : 0.0;
  j["floor_s"] = dt_s + q_s;
  j["floor_cpu_s"] = process_cpu_seconds() - cpu0;
}

json run_rdmesh(const RunSettings& s, const Input& input, double eps_rel, int threads,
                const std::string& compare_hash, const ChildLimits& limits) {
  const ChildOutcome o = run_in_child(
      [&](json& j) {
        const TriangleMesh mesh = load_input(s.meshes_dir, input);
        const std::vector<int> input_genus = analyze_topology(mesh).sorted_genera();
        const double diag = bounding_box(mesh).diagonal();
        const double eps = eps_rel * diag;
        Criteria criteria;
        criteria.facet_size = eps;
        criteria.facet_angle_deg = 30.0;
        criteria.facet_distance = kDistanceFraction * diag;
        criteria.manifold = true;
        Options options;
        options.threads = threads;
        j["input_triangles"] = mesh.triangles.size();
        j["eps"] = eps;
        j["diag"] = diag;
        j["rss_before_bytes"] = current_rss_bytes();

        auto limit = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, threads);
        const double cpu0 = process_cpu_seconds();
        const auto t0 = Clock::now();
        const auto oracle = make_embree_oracle(mesh, {.threads = threads});
        const double build_s = seconds_since(t0);
        const Result r = mesh_surface(*oracle, criteria, options);
        j["time_s"] = seconds_since(t0);
        j["cpu_s"] = process_cpu_seconds() - cpu0;
        j["peak_bytes"] = peak_rss_bytes();
        limit.reset();
        j["oracle_build_s"] = build_s;
        put_rdmesh_result(j, r, eps);
        put_quality(j, r.mesh, input_genus);
        const bool same = !compare_hash.empty() && compare_hash == j["output_hash"];
        j["same_output_as_1_thread"] = compare_hash.empty() ? json(nullptr) : json(same);
        if (s.hausdorff && !same) put_hausdorff(j, r.mesh, *oracle, s.hausdorff_spacing * eps, diag);
        if (s.floor && threads == 1) {
          auto one = std::make_unique<tbb::global_control>(
              tbb::global_control::max_allowed_parallelism, 1);
          put_floor(j, r.mesh, *oracle, r.stats.oracle_queries);
        }
        if (threads == 1 && !r.mesh.triangles.empty()) {
          // Independent of rdmesh's own figure: its facets found again in CGAL's Delaunay
          // triangulation of its vertices, their duals met with the AABB oracle.
          const auto aabb = make_aabb_oracle(mesh);
          const RestrictedDelaunayCheck chk =
              check_restricted_delaunay(r.mesh, *aabb, bounding_box(mesh).inflated(0.5 * diag));
          j["independent_max_ball_radius_over_eps"] = chk.max_ball_radius / eps;
          j["independent_facets_not_delaunay"] = chk.not_delaunay;
          j["independent_facets_dual_misses_surface"] = chk.dual_misses_surface;
          j["independent_max_smallest_ball_radius_over_eps"] = chk.max_smallest_ball_radius / eps;
          j["independent_facets_multiple_crossings"] = chk.multiple_crossings;
        }
      },
      limits);
  return outcome_json(o);
}

// --- CGAL Mesh_3 ------------------------------------------------------------------------

json run_cgal(const RunSettings& s, const Input& input, double eps_rel, int threads,
              const ChildLimits& limits) {
  const ChildOutcome o = run_in_child(
      [&](json& j) {
        const TriangleMesh mesh = load_input(s.meshes_dir, input);
        const std::vector<int> input_genus = analyze_topology(mesh).sorted_genera();
        const Box3 box = bounding_box(mesh);
        const double diag = box.diagonal();
        const double eps = eps_rel * diag;
        j["input_triangles"] = mesh.triangles.size();
        j["eps"] = eps;
        j["diag"] = diag;
        j["rss_before_bytes"] = current_rss_bytes();
        Mesh3Output out;
        {
          const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
          const double cpu0 = process_cpu_seconds();
          const auto t0 = Clock::now();
          out = run_cgal_mesh3(mesh, {30.0, eps, kDistanceFraction * diag}, threads > 1,
                               box.inflated(0.5 * diag));
          j["time_s"] = seconds_since(t0);
          j["cpu_s"] = process_cpu_seconds() - cpu0;
          j["peak_bytes"] = peak_rss_bytes();
        }
        j["domain_s"] = out.domain_s;
        j["mesh_s"] = out.mesh_s;
        j["extract_s"] = out.extract_s;
        j["triangulation_vertices"] = out.triangulation_vertices;
        j["output_hash"] = hex(mesh_hash(out.surface));
        put_quality(j, out.surface, input_genus);
        j["status"] = j["closed"].get<bool>() && j["manifold"].get<bool>() ? "closed manifold"
                                                                           : "not a closed manifold";
        // Surface Delaunay balls of CGAL's facets, from its own duals (see the file comment).
        const auto aabb = make_aabb_oracle(mesh);
        std::vector<SurfaceHit> hits;
        double max_r = 0.0;
        std::size_t missing = 0;
        for (std::size_t f = 0; f < out.surface.triangles.size(); ++f) {
          if (!out.has_dual[f]) {
            ++missing;
            continue;
          }
          aabb->all_hits(out.duals[f], hits);
          if (hits.empty()) ++missing;
          for (const SurfaceHit& h : hits)
            for (std::uint32_t v : out.surface.triangles[f])
              max_r = std::max(max_r, distance(h.point, out.surface.vertices[v]));
        }
        j["max_ball_radius_over_eps"] = max_r / eps;
        j["facets_whose_dual_misses_surface"] = missing;
        if (s.hausdorff) {
          const auto embree = make_embree_oracle(mesh);
          put_hausdorff(j, out.surface, *embree, s.hausdorff_spacing * eps, diag);
        }
      },
      limits);
  return outcome_json(o);
}

// --- printing -----------------------------------------------------------------------------

const std::vector<std::string> kRunHeader = {
    "input", "ε/diag", "mesher", "thr", "vertices", "facets", "time s", "cpu s", "peak MiB",
    "min ∠°", "max r/ε", "indep. r/ε", "Hausdorff %diag", "closed", "manifold", "status"};

Row run_row(const std::string& input, double eps_rel, const std::string& mesher, int threads,
            const json& j) {
  Row r;
  r.cells = {input, fmt("%.3g%%", 100.0 * eps_rel), mesher, std::to_string(threads)};
  if (!j.value("ok", false)) {
    r.cells.insert(r.cells.end(), {"–", "–", "–", "–", "–", "–", "–", "–", "–", "–", "–",
                                   "failed: " + j.value("failure", std::string("?"))});
    return r;
  }
  r.cells.push_back(fmt("%.0f", num(j, "vertices")));
  r.cells.push_back(fmt("%.0f", num(j, "facets")));
  r.cells.push_back(fmt("%.3f", num(j, "time_s")));
  r.cells.push_back(fmt("%.3f", num(j, "cpu_s")));
  r.cells.push_back(fmt("%.1f", num(j, "peak_bytes") / kMiB));
  r.cells.push_back(fmt("%.2f", num(j, "min_angle_deg")));
  r.cells.push_back(fmt("%.3f", num(j, "max_ball_radius_over_eps")));
  // rdmesh 1-thread runs: rdmesh's balls recomputed here (CGAL's column is already so).
  std::string indep = fmt("%.3f", num(j, "independent_max_ball_radius_over_eps"));
  const double not_delaunay = num(j, "independent_facets_not_delaunay", 0.0);
  const double misses = num(j, "independent_facets_dual_misses_surface", 0.0);
  if (not_delaunay > 0 || misses > 0)
    indep += " (" + fmt("%.0f", not_delaunay) + " not Delaunay, " + fmt("%.0f", misses) + " unrestricted)";
  const double multiple = num(j, "independent_facets_multiple_crossings", 0.0);
  if (multiple > 0)
    indep += " [" + fmt("%.0f", multiple) + " cross twice; nearest " +
             fmt("%.3f", num(j, "independent_max_smallest_ball_radius_over_eps")) + "]";
  r.cells.push_back(indep);
  const double hd = num(j, "hausdorff_rel_diag");
  const bool same = j.contains("same_output_as_1_thread") &&
                    j["same_output_as_1_thread"].is_boolean() &&
                    j["same_output_as_1_thread"].get<bool>();
  r.cells.push_back(std::isnan(hd) ? (same ? "= 1 thr" : "–") : fmt("%.4f", 100.0 * hd));
  r.cells.push_back(yes_no(j, "closed"));
  r.cells.push_back(yes_no(j, "manifold"));
  r.cells.push_back(j.value("status", std::string("?")));
  return r;
}

// --- scale --------------------------------------------------------------------------------

json run_scale_point(double eps, const ChildLimits& limits, bool floor) {
  const ChildOutcome o = run_in_child(
      [&](json& j) {
        const auto oracle = make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
        Criteria criteria;
        criteria.facet_size = eps;
        criteria.facet_angle_deg = 30.0;
        criteria.manifold = true;
        Options options;
        options.threads = 1;
        j["eps"] = eps;
        j["rss_before_bytes"] = current_rss_bytes();
        auto limit = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, 1);
        const double cpu0 = process_cpu_seconds();
        const auto t0 = Clock::now();
        const Result r = mesh_surface(*oracle, criteria, options);
        j["time_s"] = seconds_since(t0);
        j["cpu_s"] = process_cpu_seconds() - cpu0;
        j["peak_bytes"] = peak_rss_bytes();
        put_rdmesh_result(j, r, eps);
        j["vertices"] = r.mesh.vertices.size();
        j["facets"] = r.mesh.triangles.size();
        j["min_angle_deg"] = r.quality.min_angle_deg;
        j["closed"] = r.quality.closed;
        j["manifold"] = r.quality.manifold;
        if (floor) put_floor(j, r.mesh, *oracle, r.stats.oracle_queries);
      },
      limits);
  return outcome_json(o);
}

json run_scale(const std::vector<double>& targets, const ChildLimits& limits, bool floor,
               std::ostream* markdown) {
  json out = json::array();
  // Torus R = 1, r = 0.4: area 4π²Rr. The vertex count is about `factor` × the ideal
  // estimate; start from 2 and correct from each measured run.
  const double area = 4.0 * std::numbers::pi * std::numbers::pi * 1.0 * 0.4;
  double factor = 2.0;
  std::vector<Row> rows;
  std::vector<double> ns, ts;
  for (const double target : targets) {
    const double eps = std::sqrt(factor * area / (1.5 * std::sqrt(3.0) * target));
    std::cerr << "scale: torus at ε = " << eps << " (aiming at " << target << " vertices)\n";
    json j = run_scale_point(eps, limits, floor);
    if (j.value("ok", false)) {
      const double n = num(j, "vertices");
      factor *= n / target;
      ns.push_back(n);
      ts.push_back(num(j, "cpu_s"));
      j["time_per_vertex_us"] = 1e6 * num(j, "time_s") / n;
      j["cpu_per_vertex_us"] = 1e6 * num(j, "cpu_s") / n;
      j["peak_bytes_per_vertex"] = num(j, "peak_bytes") / n;
    }
    Row r;
    r.cells = {fmt("%.0f", target), fmt("%.5f", eps), fmt("%.0f", num(j, "vertices")),
               fmt("%.2f", num(j, "time_s")), fmt("%.2f", num(j, "cpu_s")),
               fmt("%.2f", num(j, "cpu_per_vertex_us")),
               fmt("%.1f", num(j, "peak_bytes") / kMiB), fmt("%.0f", num(j, "peak_bytes_per_vertex")),
               fmt("%.2f", num(j, "floor_cpu_s")),
               fmt("%.2f", num(j, "cpu_s") / num(j, "floor_cpu_s")),
               j.value("ok", false) ? j.value("status", std::string("?"))
                                    : "failed: " + j.value("failure", std::string("?"))};
    rows.push_back(r);
    out.push_back(j);
  }
  const std::vector<std::string> header = {"target", "ε", "vertices", "time s", "cpu s",
                                          "cpu µs/vertex", "peak MiB", "peak B/vertex",
                                          "floor cpu s", "cpu × floor", "status"};
  std::cout << "\nScale: rdmesh, 1 thread, implicit torus (R = 1, r = 0.4), angle 30°, no distance criterion\n";
  print_table(std::cout, header, rows, false);
  if (markdown) print_table(*markdown, header, rows, true);
  std::ostringstream fit_text;
  json fit = json::object();
  if (ns.size() >= 2) {
    // Least squares of t = c · n log n (through the origin) and of log t = log c + k log n,
    // on CPU times (steadier than wall clock on a shared machine; the runs are 1-thread).
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < ns.size(); ++i) {
      const double x = ns[i] * std::log(ns[i]);
      sxy += x * ts[i];
      sxx += x * x;
    }
    const double c = sxy / sxx;
    double lx = 0, ly = 0, lxx = 0, lxy = 0;
    const double m = static_cast<double>(ns.size());
    for (std::size_t i = 0; i < ns.size(); ++i) {
      const double x = std::log(ns[i]), y = std::log(ts[i]);
      lx += x;
      ly += y;
      lxx += x * x;
      lxy += x * y;
    }
    const double k = (m * lxy - lx * ly) / (m * lxx - lx * lx);
    fit["nlogn_c_s"] = c;
    fit["power_k"] = k;
    json residuals = json::array();
    fit_text << "fit cpu t = c·n·ln n: c = " << fmt("%.4f", c * 1e6) << " µs; measured / fit:";
    for (std::size_t i = 0; i < ns.size(); ++i) {
      const double rel = ts[i] / (c * ns[i] * std::log(ns[i]));
      residuals.push_back(rel);
      fit_text << " " << fmt("%.2f", rel);
    }
    // d log(n log n) / d log n = 1 + 1/ln n, at the geometric middle of the range.
    fit_text << "\nfit cpu t = c·n^k: k = " << fmt("%.3f", k) << " (n log n over this range ≈ k "
             << fmt("%.2f", 1.0 + 1.0 / std::log(std::sqrt(ns.front() * ns.back()))) << ")\n";
    std::cout << fit_text.str();
    if (markdown) *markdown << "\n" << fit_text.str();
    fit["measured_over_nlogn_fit"] = residuals;
  }
  return {{"runs", out}, {"fit", fit}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rdmesh side by side with CGAL Mesh_3 (same inputs, same criteria, one run)"};
  RunSettings settings;
  settings.meshes_dir = RDMESH_MESHES_DIR;
  bool quick = false, scale = false, no_large = false, no_compare = false, no_hausdorff = false;
  std::string json_path = "side_by_side.json";
  std::string markdown_path;
  std::vector<std::string> only, skip;
  std::vector<double> sizes = {0.01, 0.005};
  std::vector<double> scale_targets = {1e4, 1e5, 1e6};
  ChildLimits limits;
  double memory_limit_gib = 12.0;
  unsigned repeat = 1;
  app.add_option("--meshes", settings.meshes_dir, "folder of the shared meshes");
  app.add_flag("--quick", quick, "a subset: sphere966, elephant, fandisk at 1% only, no large input");
  app.add_flag("--scale", scale, "also the scale series on an implicit torus (10k, 100k, 1M vertices)");
  app.add_option("--scale-targets", scale_targets, "vertex counts of the scale series");
  app.add_flag("--no-large", no_large, "skip the large (subdivided) input");
  app.add_flag("--no-compare", no_compare, "skip the side-by-side runs (with --scale: only the series)");
  app.add_flag("--no-hausdorff", no_hausdorff, "skip the Hausdorff measurements");
  app.add_option("--hausdorff-spacing", settings.hausdorff_spacing,
                 "tolerance of the Hausdorff upper bound, × ε");
  app.add_option("--only", only, "inputs to run (names without .off); with --features, a name not in its list is run as a closed input of --meshes");
  app.add_option("--skip", skip, "inputs not to run");
  app.add_option("--sizes", sizes, "ε as fractions of the diagonal");
  app.add_option("--json", json_path, "JSON output file");
  app.add_option("--markdown", markdown_path, "also write the tables as Markdown to this file");
  app.add_option("--timeout", limits.timeout_s, "wall-clock seconds allowed to each run");
  app.add_option("--repeat", repeat,
                 "runs of each configuration per case, interleaved; the run of median time is "
                 "reported")
      ->check(CLI::Range(1u, 15u));
  app.add_option("--memory-limit-gib", memory_limit_gib,
                 "RLIMIT_DATA of each run, GiB (0 = none): a run past it fails");
  bool features = false;
  app.add_flag("--features", features,
               "instead of the comparison: rdmesh without and with features and CGAL Mesh_3 "
               "with features on the CAD parts and open surfaces (--only, --skip, --sizes, "
               "--repeat, --timeout, --memory-limit-gib, --json, --markdown apply)");
  CLI11_PARSE(app, argc, argv);
  settings.hausdorff = !no_hausdorff;
  limits.memory_bytes = memory_limit_gib * 1024.0 * kMiB;
  if (features) {
    FeaturesModeSettings fs;
    fs.meshes_dir = settings.meshes_dir;
    fs.sizes = sizes;
    fs.only = only;
    fs.skip = skip;
    fs.repeat = repeat;
    fs.json_path = json_path;
    std::ofstream md;
    if (!markdown_path.empty()) md.open(markdown_path);
    run_features_mode(fs, limits, std::cout, markdown_path.empty() ? nullptr : &md);
    std::cerr << "wrote " << json_path << "\n";
    return 0;
  }
  // A million-vertex run takes minutes on this kind of machine.
  ChildLimits scale_limits = limits;
  scale_limits.timeout_s = std::max(limits.timeout_s, 1800u);

  std::vector<Input> inputs = {
      {"anchor", "anchor.off", 0, ""},       {"pinion", "pinion.off", 0, ""},
      {"cube-meshed", "cube-meshed.off", 0, ""}, {"sphere966", "sphere966.off", 0, ""},
      {"handle", "handle.off", 0, ""},       {"hand", "hand.off", 0, ""},
      {"blobby", "blobby.off", 0, ""},       {"elephant", "elephant.off", 0, ""},
      {"knot1", "knot1.off", 0, ""},
      {"femur", "femur.off", 0, "rdmesh stops NotManifold on femur (coarse, folded input)"},
      {"fandisk", "fandisk.off", 0, ""},     {"cheese", "cheese.off", 0, ""},
  };
  if (quick) {
    inputs = {{"sphere966", "sphere966.off", 0, ""}, {"elephant", "elephant.off", 0, ""},
              {"fandisk", "fandisk.off", 0, ""}};
    sizes = {0.01};
    no_large = true;
  }
  struct Case {
    Input input;
    double eps_rel;
  };
  std::vector<Case> cases;
  for (const Input& in : inputs)
    if ((only.empty() || std::find(only.begin(), only.end(), in.name) != only.end()) &&
        std::find(skip.begin(), skip.end(), in.name) == skip.end())
      for (double e : sizes) cases.push_back({in, e});
  if (!no_large && only.empty())
    cases.push_back({{"elephant×256", "elephant.off", 4,
                      "elephant, 4 midpoint subdivisions: 1.42M input triangles, same geometry"},
                     0.005});
  if (no_compare) cases.clear();

  json report = json::object();
  report["criteria"] = {{"facet_angle_deg", 30.0},
                        {"facet_distance_rel_diag", kDistanceFraction},
                        {"manifold", true},
                        {"cell_criteria", "none"},
                        {"cgal_optimisers", "none (no_perturb, no_exude, no_lloyd, no_odt)"}};
  report["hausdorff_spacing_over_eps"] = settings.hausdorff_spacing;
  report["repeat"] = repeat;
  json cases_json = json::array();
  std::vector<Row> rows, ratio_rows;
  std::vector<double> time_ratio_1, time_ratio_2, cpu_ratio_1, floor_multiple, floor_multiple_cpu,
      mem_ratio;
  std::vector<std::string> hausdorff_worse;  // cases whose brackets put rdmesh above CGAL
  for (const Case& c : cases) {
    std::cerr << c.input.name << " at " << 100.0 * c.eps_rel << "%:" << std::flush;
    // The four configurations in turn, `repeat` times; a failed one is not run again.
    std::array<std::vector<json>, 4> runs;
    const auto again = [&](std::size_t k) { return runs[k].empty() || runs[k].back().value("ok", false); };
    for (unsigned round = 0; round < repeat; ++round) {
      if (repeat > 1) std::cerr << " [" << round + 1 << "/" << repeat << "]" << std::flush;
      std::cerr << " rdmesh 1 thread..." << std::flush;
      if (again(0)) runs[0].push_back(run_rdmesh(settings, c.input, c.eps_rel, 1, "", limits));
      std::cerr << " CGAL sequential..." << std::flush;
      if (again(1)) runs[1].push_back(run_cgal(settings, c.input, c.eps_rel, 1, limits));
      std::cerr << " rdmesh 2 threads..." << std::flush;
      if (again(2))
        runs[2].push_back(run_rdmesh(settings, c.input, c.eps_rel, 2,
                                     runs[0].front().value("output_hash", ""), limits));
      std::cerr << " CGAL parallel..." << std::flush;
      if (again(3)) runs[3].push_back(run_cgal(settings, c.input, c.eps_rel, 2, limits));
    }
    std::cerr << " done\n";
    const json r1 = median_run(runs[0]);
    const json c1 = median_run(runs[1]);
    const json r2 = median_run(runs[2]);
    const json c2 = median_run(runs[3]);
    rows.push_back(run_row(c.input.name, c.eps_rel, "rdmesh", 1, r1));
    rows.push_back(run_row(c.input.name, c.eps_rel, "CGAL", 1, c1));
    rows.push_back(run_row(c.input.name, c.eps_rel, "rdmesh", 2, r2));
    rows.push_back(run_row(c.input.name, c.eps_rel, "CGAL", 2, c2));

    json ratios;
    ratios["time_1_thread"] = ratio(r1, c1, "time_s");
    ratios["time_2_threads"] = ratio(r2, c2, "time_s");
    ratios["cpu_1_thread"] = ratio(r1, c1, "cpu_s");
    ratios["peak_memory_1_thread"] = ratio(r1, c1, "peak_bytes");
    ratios["vertices_1_thread"] = ratio(r1, c1, "vertices");
    ratios["hausdorff_1_thread"] = ratio(r1, c1, "hausdorff");
    const std::string hausdorff = hausdorff_verdict(r1, c1);
    ratios["hausdorff_verdict_1_thread"] = hausdorff;
    if (hausdorff == "≥") hausdorff_worse.push_back(c.input.name + " " + fmt("%.3g%%", 100.0 * c.eps_rel));
    ratios["rdmesh_speedup_2_threads"] = ratio(r1, r2, "time_s");
    ratios["cgal_speedup_2_threads"] = ratio(c1, c2, "time_s");
    ratios["rdmesh_over_floor"] = r1.value("ok", false) ? num(r1, "time_s") / num(r1, "floor_s")
                                                        : std::nan("");
    ratios["rdmesh_over_floor_cpu"] =
        r1.value("ok", false) ? num(r1, "cpu_s") / num(r1, "floor_cpu_s") : std::nan("");
    const bool rdmesh_ok = r1.value("status", std::string()) == "converged";
    // Medians over the inputs rdmesh meshes (a NotManifold run is marked, not counted).
    if (rdmesh_ok) {
      time_ratio_1.push_back(ratios["time_1_thread"]);
      time_ratio_2.push_back(ratios["time_2_threads"]);
      cpu_ratio_1.push_back(ratios["cpu_1_thread"]);
      floor_multiple.push_back(ratios["rdmesh_over_floor"]);
      floor_multiple_cpu.push_back(ratios["rdmesh_over_floor_cpu"]);
      mem_ratio.push_back(ratios["peak_memory_1_thread"]);
    }
    Row rr;
    rr.cells = {c.input.name + (rdmesh_ok ? "" : " (*)"), fmt("%.3g%%", 100.0 * c.eps_rel),
                fmt("%.2f", ratios["time_1_thread"].get<double>()),
                fmt("%.2f", ratios["time_2_threads"].get<double>()),
                fmt("%.2f", ratios["cpu_1_thread"].get<double>()),
                fmt("%.2f", ratios["peak_memory_1_thread"].get<double>()),
                fmt("%.2f", ratios["vertices_1_thread"].get<double>()),
                fmt("%.2f", ratios["hausdorff_1_thread"].get<double>()) + " " + hausdorff,
                fmt("%.2f", ratios["rdmesh_speedup_2_threads"].get<double>()),
                fmt("%.2f", ratios["cgal_speedup_2_threads"].get<double>()),
                fmt("%.3f", num(r1, "floor_s")),
                fmt("%.2f", ratios["rdmesh_over_floor"].get<double>()),
                fmt("%.2f", ratios["rdmesh_over_floor_cpu"].get<double>()),
                r2.contains("same_output_as_1_thread") && r2["same_output_as_1_thread"].is_boolean()
                    ? (r2["same_output_as_1_thread"].get<bool>() ? "yes" : "no")
                    : "–"};
    ratio_rows.push_back(rr);
    cases_json.push_back({{"input", c.input.name},
                          {"file", c.input.file},
                          {"subdivisions", c.input.subdivisions},
                          {"note", c.input.note},
                          {"eps_rel_diag", c.eps_rel},
                          {"rdmesh_1_thread", r1},
                          {"cgal_sequential", c1},
                          {"rdmesh_2_threads", r2},
                          {"cgal_parallel_2_threads", c2},
                          {"ratios", ratios}});
    // Written after every case, so an interrupted run keeps what it measured.
    report["cases"] = cases_json;
    write_json(json_path, report);
  }
  report["cases"] = cases_json;

  const std::vector<std::string> ratio_header = {
      "input", "ε/diag", "time r/C 1 thr", "time r/C 2 thr", "cpu r/C 1 thr", "peak mem r/C",
      "vertices r/C", "Hausdorff r/C", "rdmesh 2-thr speedup", "CGAL 2-thr speedup", "floor s",
      "rdmesh × floor", "rdmesh × floor (cpu)", "rdmesh 2 thr = 1 thr"};
  std::ostringstream summary;
  if (!cases.empty()) {
    summary << "medians over converged rdmesh runs (" << time_ratio_1.size()
            << "): time rdmesh/CGAL 1 thread " << fmt("%.3f", median(time_ratio_1))
            << " (CGAL/rdmesh " << fmt("%.2f", 1.0 / median(time_ratio_1)) << "×), 2 threads "
            << fmt("%.3f", median(time_ratio_2)) << ", cpu 1 thread " << fmt("%.3f", median(cpu_ratio_1))
            << "; rdmesh × floor " << fmt("%.2f", median(floor_multiple)) << " (cpu "
            << fmt("%.2f", median(floor_multiple_cpu)) << "); peak memory rdmesh/CGAL "
            << fmt("%.2f", median(mem_ratio)) << "; Hausdorff surely above CGAL's on "
            << hausdorff_worse.size() << " case(s)";
    for (std::size_t k = 0; k < hausdorff_worse.size(); ++k)
      summary << (k == 0 ? ": " : ", ") << hausdorff_worse[k];
    summary << "\n";
    std::cout << "\nRuns (each in its own process; time from the prepared mesh in memory to the output mesh)\n";
    print_table(std::cout, kRunHeader, rows, false);
    std::cout << "\nRatios rdmesh/CGAL (r/C < 1: rdmesh faster or smaller); (*) rdmesh did not converge\n";
    print_table(std::cout, ratio_header, ratio_rows, false);
    std::cout << summary.str();
    report["summary"] = {{"median_time_ratio_1_thread", median(time_ratio_1)},
                         {"median_time_ratio_2_threads", median(time_ratio_2)},
                         {"median_cpu_ratio_1_thread", median(cpu_ratio_1)},
                         {"median_rdmesh_over_floor_cpu", median(floor_multiple_cpu)},
                         {"median_rdmesh_over_floor", median(floor_multiple)},
                         {"median_peak_memory_ratio", median(mem_ratio)},
                         {"hausdorff_surely_above_cgal", hausdorff_worse}};
  }
  std::ostringstream scale_md;
  if (scale) report["scale"] = run_scale(scale_targets, scale_limits, true, &scale_md);

  write_json(json_path, report);
  std::cerr << "wrote " << json_path << "\n";
  if (!markdown_path.empty()) {
    std::ofstream md(markdown_path);
    if (!cases.empty()) {
      print_table(md, kRunHeader, rows, true);
      md << "\n";
      print_table(md, ratio_header, ratio_rows, true);
      md << "\n" << summary.str();
    }
    if (scale) md << "\n" << scale_md.str();
  }
  return 0;
}
