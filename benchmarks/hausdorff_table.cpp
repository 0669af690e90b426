// rdmesh_hausdorff_table: what a Hausdorff target costs, in vertices, by five routes
// (issue 32, point 2). For each input and each target H (fractions of the bounding-box
// diagonal; default 0.25% and 0.1%):
//   uniform    rdmesh --size ε (no distance): the largest ε found that meets H;
//   distance   rdmesh --size 0.03 --distance δ: the largest δ found that meets H;
//   hausdorff  rdmesh --hausdorff H alone (its default size, 0.03);
//   lfs        rdmesh --lfs F --size 0.03 (the floor its default, 1/20 of that): the largest
//              F found that meets H;
//   mesh3      CGAL Mesh_3 (no features: see run_mesh3), facet size 0.03, angle 30°,
//              facet distance δ: the largest δ found that meets H.
// rdmesh runs as the tool does (run_mesh_job: features kept, 60°), on one thread.
//
// "Meets" is decided the same way for all five, independently of the meshers: the
// two-sided Hausdorff distance between the output and the prepared input, by certify.h's
// hausdorff_distance over the exact AABB oracles (upper bounds within H/20), upper ≤ H.
// The searches are geometric: from a first guess, ×/÷ kStep until the target is bracketed,
// then kBisections bisections of the bracket (in log); each row is the best run that met H
// (its parameter within a factor kStep^(1/2^kBisections) of the largest that does).
// Rows also give the smallest facet angle (rdmesh with features: away from the small
// corners, as its guarantee has it) and the wall time of the run (meshing only).
// --routes picks which of the five to run (the others' columns then say "-").
//
// Run: build/benchmarks/rdmesh_hausdorff_table [--targets 0.0025,0.001] [--json out.json]
//      MESH.off...

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "cgal_mesh3.h"
#include "rdmesh/certify.h"
#include "rdmesh/mesh_oracles.h"
#include "rdmesh/pipeline.h"

namespace {

using rdmesh::TriangleMesh;
using Clock = std::chrono::steady_clock;

constexpr double kStep = 1.5;   // the search's factor before it brackets
constexpr int kBisections = 2;  // then: a factor 1.5^(1/4) ≈ 1.11 at the end
constexpr int kMaxSteps = 6;

struct Run {
  bool ok = false;  // the mesher finished (rdmesh: converged)
  std::size_t vertices = 0;
  double hausdorff_lower = 0.0, hausdorff_upper = 0.0;  // relative to the diagonal
  double min_angle_deg = 0.0;
  double seconds = 0.0;
  bool meets = false;
  double param = 0.0;  // ε or δ, relative
};

struct Input {
  std::string path;
  TriangleMesh mesh;  // prepared
  std::unique_ptr<rdmesh::SurfaceOracle> aabb;
  double diagonal = 0.0;
};

// The independent measurement: output against the prepared input, both ways.
void measure(const Input& in, const TriangleMesh& out, double target, Run& r) {
  r.vertices = out.vertices.size();
  if (out.triangles.empty()) return;
  const auto out_oracle = rdmesh::make_aabb_oracle(out);
  const rdmesh::HausdorffDistance h = rdmesh::hausdorff_distance(
      out, *out_oracle, *in.aabb, target * in.diagonal / 20.0, 1);
  r.hausdorff_lower = h.lower / in.diagonal;
  r.hausdorff_upper = h.value() / in.diagonal;
  r.min_angle_deg = rdmesh::angle_range(out).min_deg;
  r.meets = r.ok && r.hausdorff_upper <= target;
}

Run run_rdmesh(const Input& in, double target, std::optional<double> size,
               std::optional<double> distance, std::optional<double> hausdorff,
               std::optional<double> lfs = {}) {
  rdmesh::MeshJob job;
  job.input_path = in.path;
  job.relative = true;
  job.size = size;
  job.distance = distance;
  job.hausdorff = hausdorff;
  job.lfs = lfs;
  job.options.threads = 1;
  Run r;
  const auto t = Clock::now();
  try {
    const rdmesh::MeshJobResult run = rdmesh::run_mesh_job(job);
    r.seconds = std::chrono::duration<double>(Clock::now() - t).count();
    r.ok = run.result.status == rdmesh::Status::Converged;
    measure(in, run.result.mesh, target, r);
    if (run.result.features && run.result.features->kept)
      r.min_angle_deg = run.result.features->min_angle_deg_elsewhere;
  } catch (const std::exception& e) {
    std::cerr << "  rdmesh failed: " << e.what() << "\n";
  }
  return r;
}

// Mesh_3 as the side-by-side runs it without features (with features, edge size = facet
// size, it missed 0.25% on elephant and fandisk down to δ = 0.011%: its curve edges at 3%
// stray from the curves by more than H whatever δ).
Run run_mesh3(const Input& in, double target, double size, double distance) {
  const rdmesh::bench::Mesh3Criteria c{30.0, size * in.diagonal, distance * in.diagonal};
  Run r;
  const auto t = Clock::now();
  try {
    const rdmesh::bench::Mesh3Output out = rdmesh::bench::run_cgal_mesh3(
        in.mesh, c, false, rdmesh::bounding_box(in.mesh).inflated(0.5 * in.diagonal));
    r.seconds = std::chrono::duration<double>(Clock::now() - t).count();
    r.ok = !out.surface.triangles.empty();
    measure(in, out.surface, target, r);
  } catch (const std::exception& e) {
    std::cerr << "  Mesh_3 failed: " << e.what() << "\n";
  }
  return r;
}

// The largest parameter (larger = coarser) whose run meets the target, searched from
// `guess`; the best run that met it, or the last one when none did.
Run search(const std::function<Run(double)>& f, double guess, const char* name) {
  std::optional<Run> best, fail;
  const auto attempt = [&](double p) {
    Run r = f(p);
    r.param = p;
    std::fprintf(stderr, "  %-9s %.5f: %zu vertices, Hausdorff %.5f%% %s\n", name, p, r.vertices,
                 100 * r.hausdorff_upper, r.meets ? "meets" : "misses");
    if (r.meets && (!best || p > best->param)) best = r;
    if (!r.meets && (!fail || p < fail->param)) fail = r;
    return r.meets;
  };
  double p = guess;
  if (attempt(p)) {
    for (int s = 0; s < kMaxSteps && attempt(p *= kStep);) ++s;
  } else {
    for (int s = 0; s < kMaxSteps && !attempt(p /= kStep);) ++s;
  }
  for (int b = 0; b < kBisections && best && fail; ++b) attempt(std::sqrt(best->param * fail->param));
  return best ? *best : *fail;
}

nlohmann::json row_json(const Run& r) {
  return {{"param", r.param},           {"vertices", r.vertices},
          {"meets", r.meets},           {"hausdorff_lower", r.hausdorff_lower},
          {"hausdorff_upper", r.hausdorff_upper}, {"min_angle_deg", r.min_angle_deg},
          {"seconds", r.seconds},       {"converged", r.ok}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rdmesh --hausdorff against uniform size, --distance and Mesh_3's facet distance"};
  std::vector<std::string> paths;
  std::vector<double> targets = {0.0025, 0.001};
  std::string json_path;
  app.add_option("meshes", paths, "Closed input meshes")->required();
  app.add_option("--targets", targets, "Hausdorff targets, fractions of the diagonal")->delimiter(',');
  app.add_option("--json", json_path, "Write the rows as JSON here");
  std::vector<std::string> routes = {"uniform", "distance", "hausdorff", "lfs", "mesh3"};
  app.add_option("--routes", routes, "Which routes to run")->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);

  nlohmann::json all = nlohmann::json::array();
  std::printf("| input | H | uniform ε: ε, vertices | --size 0.03 --distance δ: δ, vertices | --hausdorff H: vertices (vs best) | --lfs F --size 0.03: F, vertices | Mesh_3 (size 0.03): δ, vertices | --hausdorff bracket, min angle, s |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const std::string& path : paths) {
    Input in;
    in.path = path;
    rdmesh::MeshJob job;
    job.input_path = path;
    in.aabb = rdmesh::make_reference_oracle(job);
    in.mesh = *in.aabb->triangle_mesh();
    in.diagonal = in.aabb->bounding_box().diagonal();
    const std::string name = path.substr(path.find_last_of('/') + 1);
    for (const double h : targets) {
      std::fprintf(stderr, "%s, H = %.4f%%\n", name.c_str(), 100 * h);
      const auto on = [&](const char* route) { return std::count(routes.begin(), routes.end(), route) > 0; };
      const Run uniform = on("uniform") ? search([&](double e) { return run_rdmesh(in, h, e, {}, {}); }, 1.6 * h, "uniform") : Run{};
      const Run distance = on("distance") ? search([&](double d) { return run_rdmesh(in, h, 0.03, d, {}); }, 0.35 * h, "distance") : Run{};
      Run hausdorff;
      if (on("hausdorff")) {
        hausdorff = run_rdmesh(in, h, {}, {}, h);
        hausdorff.param = h;
        std::fprintf(stderr, "  hausdorff: %zu vertices, Hausdorff %.5f%% %s\n", hausdorff.vertices,
                     100 * hausdorff.hausdorff_upper, hausdorff.meets ? "meets" : "misses");
      }
      const Run lfs = on("lfs") ? search([&](double f) { return run_rdmesh(in, h, 0.03, {}, {}, f); }, 0.3, "lfs") : Run{};
      const Run mesh3 = on("mesh3") ? search([&](double d) { return run_mesh3(in, h, 0.03, d); }, 0.5 * h, "mesh3") : Run{};
      std::size_t best = SIZE_MAX;
      for (const Run* r : {&uniform, &distance, &lfs, &mesh3})
        if (r->meets) best = std::min(best, r->vertices);
      char ratio[64] = "";
      if (best != SIZE_MAX) std::snprintf(ratio, sizeof ratio, " (%.0f%%)", 100.0 * hausdorff.vertices / best);
      std::printf("| %s | %.2f%% | %.3f%%, %zu%s | %.4f%%, %zu%s | %zu%s%s | %.3f, %zu%s | %.4f%%, %zu%s | [%.4f%%, %.4f%%], %.2f°, %.1f |\n",
                  name.c_str(), 100 * h, 100 * uniform.param, uniform.vertices, uniform.meets ? "" : " (misses)",
                  100 * distance.param, distance.vertices, distance.meets ? "" : " (misses)",
                  hausdorff.vertices, ratio, hausdorff.meets ? "" : " (misses)", lfs.param,
                  lfs.vertices, lfs.meets ? "" : " (misses)", 100 * mesh3.param,
                  mesh3.vertices, mesh3.meets ? "" : " (misses)", 100 * hausdorff.hausdorff_lower,
                  100 * hausdorff.hausdorff_upper, hausdorff.min_angle_deg, hausdorff.seconds);
      std::fflush(stdout);
      all.push_back({{"input", name}, {"target", h}, {"uniform", row_json(uniform)},
                     {"distance", row_json(distance)}, {"hausdorff", row_json(hausdorff)},
                     {"lfs", row_json(lfs)},
                     {"mesh3", row_json(mesh3)}});
    }
  }
  if (!json_path.empty()) std::ofstream(json_path) << all.dump(2) << "\n";
  return 0;
}
