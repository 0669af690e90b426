// The rdmesh command-line tool.
//
// Exit codes (also in `rdmesh --help` and README.md):
//   0  converged: every criterion holds, output written
//   1  bad command line
//   2  the input file cannot be read (missing, unreadable, unknown format, corrupt)
//   3  the input cannot be meshed (empty, open, non-manifold, NaN coordinates, ...)
//   4  criteria out of range (size <= 0, angle > 30 without --force, over budget, ...)
//   5  not converged (vertex budget reached, interrupted): the mesh so far is written
//   6  the output or the report cannot be written
//   7  internal error (a bug: please report the message)
//   8  mesh --verify: the mesh was written but a check of `verify` failed
//   9  rdmesh tet: TetGen failed (its code and meaning are printed) or changed the boundary,
//      or the surface is not TetGen-ready so TetGen was not run; no tetrahedral mesh is
//      written
//   130, 143  interrupted by SIGINT, SIGTERM: nothing written
// rdmesh verify: 0 every check passes, 1 a check failed (or a bad command line), 2 a file
// cannot be read, 3 the surface file cannot be meshed (open, non-manifold, ...).

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "cli/report_json.h"
#include "cli/run_checks.h"
#include "threads.h"
#include "rdmesh/errors.h"
#include "rdmesh/export.h"
#include "rdmesh/features.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/pipeline.h"
#include "rdmesh/random_surface.h"
#include "rdmesh/verify.h"
#include "rdmesh/tetgen_bridge.h"
#include "rdmesh/tetgen_ready.h"

namespace {

enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,
  kExitUnreadable = 2,
  kExitInvalidInput = 3,
  kExitInvalidCriteria = 4,
  kExitNotConverged = 5,
  kExitWriteFailed = 6,
  kExitInternal = 7,
  kExitVerifyFailed = 8,
  kExitTetgenFailed = 9,
  // `rdmesh verify`: 0 all checks pass, 1 a check failed, 2 a file cannot be read.
  kExitChecksFailed = 1,
};

constexpr const char* kExitCodesHelp =
    "Exit codes:\n"
    "  0  converged: every criterion holds, output written\n"
    "  1  bad command line\n"
    "  2  the input file cannot be read (missing, unreadable, unknown format, corrupt)\n"
    "  3  the input cannot be meshed (empty, open, non-manifold, NaN coordinates, ...)\n"
    "  4  criteria out of range (size <= 0, angle above 30 without --force, over budget)\n"
    "  5  not converged (vertex budget reached): the mesh so far is written\n"
    "  6  the output or the report cannot be written\n"
    "  7  internal error (a bug: please report the message)\n"
    "  8  mesh --verify: the mesh was written, but an independent check failed\n"
    "  9  rdmesh tet: TetGen failed (its code and meaning are printed) or changed the\n"
    "     boundary, or the surface is not TetGen-ready so TetGen was not run; no tetrahedral\n"
    "     mesh is written\n"
    "  130, 143  interrupted (SIGINT, SIGTERM), or 5 over --max-memory: nothing written\n"
    "rdmesh verify: 0 every check passes, 1 a check failed, 2 a file cannot be read.\n";

// Dry run (the fuzz target of the argument handling): parse and check the command line,
// touch no file, mesh nothing.
bool g_dry_run = false;

// SIGINT and SIGTERM only raise this flag; the refinement polls it and stops cleanly, and
// nothing is written.
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// Resident memory of this process, bytes (0 when unknown).
std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct MeshArgs {
  // The input, the criteria and the run's options (seed, threads, budget, force), as given;
  // the progress and cancel callbacks are set by mesh_input.
  rdmesh::MeshJob job;
  double features_deg = 60.0;  // --features; job.features_angle_deg unless --no-features
  bool no_features = false;
  std::string output;
  std::optional<double> max_memory_mib;
  bool quiet = false;
  bool verify = false;
  std::string report;
};

struct VerifyArgs {
  std::string input;
  std::string implicit;
  std::string mesh;
  std::optional<double> size;
  bool relative = false;
  double angle = 30.0;
  std::optional<double> max_hausdorff;
  std::optional<double> hausdorff;  // --hausdorff: as mesh's (the default size too)
  std::string size_field;
  std::optional<double> min_size;
  std::optional<double> gradation;
  std::optional<double> lfs;
  bool no_hausdorff = false;
  bool quiet = false;
  bool solid = false;
  std::optional<double> features_deg;  // --features: the piecewise certificate
  std::string feature_file;
  std::string report;
};

struct TetArgs {
  std::string switches = "q1.414";
  bool verbose = false;
};

// A failure the CLI reports with its exit code (caught in main).
struct ExitError {
  int code;
  std::string message;
};

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec))
    return std::filesystem::equivalent(a, b, ec);
  return std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec);
}

class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled && isatty(fileno(stderr))) {}
  void update(const rdmesh::Progress& p) {
    if (!enabled_) return;
    std::fprintf(stderr, "\rrdmesh: %zu vertices inserted, %zu bad facets queued, %.1f s   ",
                 p.vertices, p.bad_facets, p.elapsed_s);
    std::fflush(stderr);
    shown_ = true;
  }
  void clear() {
    if (shown_) std::fprintf(stderr, "\r%80s\r", "");
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
};

int fail(int code, const std::string& message) {
  std::cerr << "rdmesh: error: " << message << "\n";
  return code;
}

// Writes the report to a file, or to standard output for "-". False (after saying why) when
// it cannot be written.
bool write_report(const std::string& where, const nlohmann::json& report) {
  if (where.empty()) return true;
  const std::string text = report.dump(2) + "\n";
  if (where == "-") {
    std::cout << text << std::flush;
    return true;
  }
  try {
    rdmesh::write_text_file_atomically(where, text);
  } catch (const rdmesh::IoError& e) {
    fail(kExitWriteFailed, e.what());
    return false;
  }
  return true;
}

// A run of the mesher and what the CLI did after it, for the report.
struct SurfaceRun {
  rdmesh::MeshJob job;
  rdmesh::MeshJobResult meshed;
  rdmesh::ReportOutput output;
  const rdmesh::TriangleMesh& mesh() const { return meshed.result.mesh; }
};

void check_output_path(const MeshArgs& args) {
  const rdmesh::MeshJob& job = args.job;
  if (!args.output.empty() && !job.input_path.empty() && same_file(job.input_path, args.output) &&
      !job.options.force)
    throw ExitError{kExitUsage, "the output '" + args.output +
                                    "' is the input file; choose another path (or --force)"};
  if (!job.input_path.empty() && !job.implicit.empty())
    throw ExitError{kExitUsage, "give either an input file or --implicit, not both"};
  if (job.solid && job.input_path.empty())
    throw ExitError{kExitUsage, "--solid needs an input file (the analytic surfaces are "
                                "already the boundaries of their solids)"};
}

// The dry run's check of the criteria (no input is read, so --relative is not applied).
int check_criteria_only(const MeshArgs& args) {
  const rdmesh::MeshJob& job = args.job;
  if (job.size && !(*job.size > 0 && std::isfinite(*job.size)))
    return fail(kExitInvalidCriteria, "the size must be positive and finite");
  if (job.min_size && !(*job.min_size > 0 && std::isfinite(*job.min_size)))
    return fail(kExitInvalidCriteria, "the minimum size must be positive and finite");
  if (job.min_size && job.size && *job.min_size > *job.size)
    return fail(kExitInvalidCriteria, "the minimum size is above the size");
  if (job.lfs && !(*job.lfs > 0 && std::isfinite(*job.lfs)))
    return fail(kExitInvalidCriteria, "the local feature size factor F (--lfs) must be positive "
                                      "and finite");
  if (job.hausdorff && !(*job.hausdorff > 0 && std::isfinite(*job.hausdorff)))
    return fail(kExitInvalidCriteria, "the Hausdorff target must be positive and finite");
  if (job.hausdorff && job.solid)
    return fail(kExitInvalidCriteria, "a Hausdorff target is not offered in solid mode");
  rdmesh::Criteria c;
  c.facet_size = job.size.value_or(1.0);
  c.facet_angle_deg = job.angle_deg;
  if (job.distance) c.facet_distance = *job.distance;
  rdmesh::validate_criteria(c, job.options.force);
  return kExitOk;
}

bool is_implicit_name(const std::string& name) {
  return std::ranges::count(rdmesh::implicit_surface_names(), name) > 0;
}

// The analytic surface named by --implicit, refused before anything is done when unknown.
void check_implicit_name(const std::string& name) {
  if (!is_implicit_name(name))
    throw ExitError{kExitUsage, "unknown --implicit surface '" + name +
                                    "' (choose torus, sphere, ellipsoid or two-spheres)"};
}

// Meshes the input the arguments name, with a progress line, and stops on a signal or
// over --max-memory.
SurfaceRun mesh_input(const MeshArgs& args) {
  if (args.job.input_path.empty())
    check_implicit_name(args.job.implicit.empty() ? "torus" : args.job.implicit);
  SurfaceRun run;
  run.job = args.job;
  run.job.keep_reference = args.verify;
  ProgressLine progress(!args.quiet);
  rdmesh::Options& options = run.job.options;
  options.progress = [&](const rdmesh::Progress& p) { progress.update(p); };
  std::string stopped_because;
  options.cancel = [&] {
    if (g_signal) {
      stopped_because = std::string("interrupted by ") + (g_signal == SIGINT ? "SIGINT" : "SIGTERM");
      return true;
    }
    if (args.max_memory_mib) {
      const double mib = static_cast<double>(resident_bytes()) / (1024.0 * 1024.0);
      if (mib > *args.max_memory_mib) {
        std::ostringstream msg;
        msg << "stopped: resident memory " << static_cast<long>(mib) << " MiB is over --max-memory "
            << *args.max_memory_mib << " MiB";
        stopped_because = msg.str();
        return true;
      }
    }
    return false;
  };
  run.meshed = rdmesh::run_mesh_job(run.job);
  // The callbacks refer to this frame.
  options.progress = nullptr;
  options.cancel = nullptr;
  progress.clear();
  if (g_signal && stopped_because.empty())  // a signal after the refinement's last poll
    stopped_because = std::string("interrupted by ") + (g_signal == SIGINT ? "SIGINT" : "SIGTERM");
  if (!stopped_because.empty()) {
    // Interrupted or over the memory budget: nothing is written, not even the report.
    throw ExitError{g_signal ? 128 + static_cast<int>(g_signal) : kExitNotConverged,
                    stopped_because + " after " + std::to_string(run.mesh().vertices.size()) +
                        " vertices; no output written"};
  }
  return run;
}

struct SampleArgs {
  int genus = 0;
  int components = 1;
  double size = 0.25;
  double scale = 1.0;
  std::uint64_t seed = 0;
  std::string output;
  std::string report;
  bool quiet = false;
};

const char* shape_name(rdmesh::ShapeKind k) {
  switch (k) {
    case rdmesh::ShapeKind::Sphere: return "sphere";
    case rdmesh::ShapeKind::Ellipsoid: return "ellipsoid";
    case rdmesh::ShapeKind::Torus: return "torus";
  }
  return "?";
}

// A random certified mesh with known properties (random_surface.h), for other people's
// tests.
int run_sample(const SampleArgs& args) {
  if (g_dry_run) return kExitOk;
  rdmesh::SurfaceRequest request;
  request.genus = args.genus;
  request.components = args.components;
  request.size_over_lfs = args.size;
  request.min_log10_scale = request.max_log10_scale = std::log10(args.scale);
  const rdmesh::SampleMesh sample = rdmesh::mesh_random_sample(request, args.seed);
  const rdmesh::RandomSurface& s = sample.surface;
  const rdmesh::Result& result = sample.result;
  if (result.status != rdmesh::Status::Converged)
    return fail(kExitNotConverged, "the sample did not converge: " + result.reason);
  const rdmesh::VerifyReport& verdict = *sample.verdict;
  if (!verdict.passed())
    return fail(kExitInternal, "the sample failed verification: " + verdict.failed_names());
  try {
    rdmesh::write_mesh(args.output, result.mesh);
  } catch (const rdmesh::IoError& e) {
    return fail(kExitWriteFailed, e.what());
  }
  nlohmann::json shapes = nlohmann::json::array();
  for (const rdmesh::ImplicitShape& sh : s.shapes)
    shapes.push_back({{"kind", shape_name(sh.kind)},
                      {"a", sh.a},
                      {"b", sh.b},
                      {"c", sh.c},
                      {"rotation", sh.placement.rotation},
                      {"translation", {sh.placement.translation.x, sh.placement.translation.y,
                                       sh.placement.translation.z}},
                      {"scale", sh.placement.scale}});
  double volume = 0.0;
  for (const auto& c : rdmesh::analyze_topology(result.mesh).components) volume += c.signed_volume;
  const nlohmann::json report = {
      {"output", args.output},
      {"seed", args.seed},
      {"known",
       {{"components", s.genera.size()},
        {"component_genus", s.genera},
        {"genus", args.genus},
        {"min_angle_deg", result.criteria.facet_angle_deg},
        {"max_ball_radius", s.size},
        {"local_feature_size", s.local_feature_size},
        {"volume", s.volume},
        {"volume_tolerance", s.area * 2 * s.size * s.size / s.local_feature_size},
        {"area", s.area}}},
      {"shapes", shapes},
      {"mesh",
       {{"vertices", result.mesh.vertices.size()},
        {"facets", result.mesh.triangles.size()},
        {"volume", volume}}},
      {"verify", rdmesh::verify_json(verdict)}};
  if (!write_report(args.report, report)) return kExitWriteFailed;
  if (!args.quiet)
    std::cerr << "rdmesh sample: " << result.mesh.vertices.size() << " vertices, "
              << s.genera.size() << " components, genus " << args.genus
              << ", every check of verify passes; wrote " << args.output << "\n";
  return kExitOk;
}

int run_verify(const VerifyArgs& args) {
  if (g_dry_run) return kExitOk;
  if (!args.input.empty() && !args.implicit.empty())
    return fail(kExitUsage, "give either an input file or --implicit, not both");
  const auto t = Clock::now();
  if (args.solid && args.input.empty())
    return fail(kExitUsage, "--solid needs the input file");
  if (!args.implicit.empty() && !is_implicit_name(args.implicit))
    return fail(kExitUsage, "unknown --implicit surface '" + args.implicit + "'");
  if (!args.feature_file.empty() && !args.features_deg)
    return fail(kExitUsage, "--feature-file needs --features DEG (the piecewise checks)");
  if (args.hausdorff && args.max_hausdorff && *args.hausdorff != *args.max_hausdorff)
    return fail(kExitUsage, "--hausdorff and --max-hausdorff are one bound: give one of them");
  if (args.hausdorff && args.no_hausdorff)
    return fail(kExitUsage, "--hausdorff needs the Hausdorff measurement (not --no-hausdorff)");
  if (args.features_deg && args.input.empty())
    return fail(kExitUsage, "--features needs the input file (an analytic surface has no features)");
  if (args.features_deg && args.solid)
    return fail(kExitUsage, "--features cannot go with --solid (features are kept on the input's "
                            "own surface)");
  rdmesh::MeshJob job;
  job.input_path = args.input;
  job.implicit = args.implicit;
  job.solid = args.solid;
  job.size = args.size;
  job.relative = args.relative;
  job.angle_deg = args.angle;
  job.size_field = args.size_field;
  job.min_size = args.min_size;
  job.gradation = args.gradation;
  job.lfs = args.lfs;
  job.hausdorff = args.hausdorff;
  if (args.features_deg) {
    job.features_angle_deg = *args.features_deg;
    job.feature_file = args.feature_file;
  }
  const auto reference = rdmesh::make_reference_oracle(job);
  const rdmesh::PolygonSoup soup = rdmesh::read_polygon_soup(args.mesh);
  rdmesh::TriangleMesh mesh;
  mesh.vertices = soup.points;
  for (std::size_t f = 0; f < soup.faces.size(); ++f) {
    const auto& face = soup.faces[f];
    if (face.size() != 3) {
      std::cerr << "FAIL closed_oriented_manifold: face " << f << " of '" << args.mesh
                << "' has " << face.size() << " corners; a triangle mesh is expected\n";
      return kExitChecksFailed;
    }
    mesh.triangles.push_back({static_cast<std::uint32_t>(face[0]),
                              static_cast<std::uint32_t>(face[1]),
                              static_cast<std::uint32_t>(face[2])});
  }
  rdmesh::VerifyOptions vo;
  rdmesh::LfsFieldSummary lfs;
  const rdmesh::VerifyReport verdict = rdmesh::verify_job_mesh(
      job, *reference, mesh, args.features_deg.has_value(), !args.no_hausdorff,
      args.hausdorff ? args.hausdorff : args.max_hausdorff, &vo, &lfs);
  nlohmann::json report = {{"surface", args.input.empty() ? "implicit:" + (args.implicit.empty() ? std::string("torus") : args.implicit) : args.input},
                           {"mesh", args.mesh},
                           {"size", vo.size},
                           {"size_field", args.size_field.empty() ? nlohmann::json(nullptr)
                                                                  : nlohmann::json(args.size_field)},
                           {"angle_deg", vo.angle_deg},
                           {"seconds", seconds_since(t)}};
  if (args.lfs) report["lfs"] = rdmesh::lfs_json(lfs);
  if (args.features_deg) {
    report["features_angle_deg"] = *args.features_deg;
    report["feature_file"] = args.feature_file.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.feature_file);
  }
  report["verify"] = rdmesh::verify_json(verdict);
  if (!write_report(args.report, report)) return kExitWriteFailed;
  if (!args.quiet || !verdict.passed()) {
    std::cerr << rdmesh::format_verdicts(verdict);
    std::cerr << "rdmesh verify: " << (verdict.passed() ? "all checks pass" : "FAILED: " + verdict.failed_names())
              << "\n";
  }
  return verdict.passed() ? kExitOk : kExitChecksFailed;
}

rdmesh::TetgenReadiness check_readiness(SurfaceRun& run) {
  const auto t = Clock::now();
  // The surface's facets are faces of one Delaunay triangulation, or of their patch's with
  // features (the labels): only facets of different triangulations can cross.
  rdmesh::TetgenReadiness ready =
      rdmesh::check_tetgen_ready(run.mesh(), run.meshed.result.labels.facet_patch);
  run.output.checks_s = seconds_since(t);
  return ready;
}

void write_or_fail(const std::function<void()>& write) {
  try {
    write();
  } catch (const rdmesh::IoError& e) {
    throw ExitError{kExitWriteFailed, e.what()};
  }
}

// Writes the report (if asked) and the summary line, with the reason when the run did not
// converge (unless quiet); returns the exit code.
int finish(const MeshArgs& args, const nlohmann::json& report, const std::string& summary_tail,
           int code) {
  if (!write_report(args.report, report)) return kExitWriteFailed;
  if (!args.quiet) {
    std::cerr << rdmesh::summary_line(report) << summary_tail << "\n";
    if (const std::string why = rdmesh::why_not_converged(report); !why.empty())
      std::cerr << why << "\n";
  }
  return code;
}

// The input's warnings, in the report and (unless quiet) on standard error.
void add_warnings(const MeshArgs& args, const SurfaceRun& run, nlohmann::json& report) {
  report["warnings"] = run.meshed.warnings;
  if (!args.quiet)
    for (const std::string& w : run.meshed.warnings) std::cerr << "rdmesh: warning: " << w << "\n";
}

int surface_exit_code(const rdmesh::Result& result) {
  return result.status == rdmesh::Status::Converged ? kExitOk : kExitNotConverged;
}

int run_mesh(const MeshArgs& args) {
  if (!args.output.empty() && !rdmesh::is_supported_mesh_extension(args.output) &&
      !rdmesh::is_export_surface_extension(args.output))
    return fail(kExitUsage, "cannot write '" + args.output +
                                "': unsupported extension (use .off, .obj, .ply, .stl, .poly, "
                                ".smesh, .mesh, .vtp or .msh)");
  check_output_path(args);
  if (g_dry_run) return check_criteria_only(args);
  SurfaceRun run = mesh_input(args);

  std::optional<rdmesh::TetgenReadiness> ready;
  const auto t = Clock::now();
  if (!args.output.empty()) {
    write_or_fail(
        [&] { rdmesh::write_surface_mesh(args.output, run.mesh(), run.meshed.result.labels); });
    run.output.path = args.output;
  }
  run.output.write_s = seconds_since(t);
  if (!args.output.empty()) ready = check_readiness(run);

  nlohmann::json report = rdmesh::make_report(run.job, run.meshed, run.output);
  add_warnings(args, run, report);
  std::string tail;
  if (ready) {
    report["tetgen_ready"] = rdmesh::readiness_report(*ready);
    if (!ready->ready()) tail = "; NOT TetGen-ready: " + rdmesh::failed_readiness_items(*ready);
  }
  int code = surface_exit_code(run.meshed.result);
  if (args.verify) {
    const auto t_verify = Clock::now();
    std::optional<rdmesh::VerifyReport> checked;
    try {
      checked = rdmesh::verify_run(run.job, run.meshed);
    } catch (const rdmesh::InvalidInputError&) {
      // Only a solid whose boundary could not be computed has no reference; a warning said why.
      throw ExitError{kExitInvalidInput, "--verify: there is no reference surface to check "
                                         "against (see the warnings)"};
    }
    const rdmesh::VerifyReport& verdict = *checked;
    report["verify"] = rdmesh::verify_json(verdict);
    report["timings_s"]["verify"] = seconds_since(t_verify);
    if (!args.quiet) std::cerr << rdmesh::format_verdicts(verdict);
    if (!verdict.passed()) {
      tail += "; verify FAILED: " + verdict.failed_names();
      if (code == kExitOk) code = kExitVerifyFailed;
    }
  }
  return finish(args, report, tail, code);
}

// TetGen prints with printf; while it runs its output goes to standard error so that a report
// on standard output stays valid JSON.
class StdoutToStderr {
 public:
  StdoutToStderr() {
    std::fflush(stdout);
    saved_ = ::dup(1);
    if (saved_ >= 0) ::dup2(2, 1);
  }
  StdoutToStderr(const StdoutToStderr&) = delete;
  StdoutToStderr& operator=(const StdoutToStderr&) = delete;
  ~StdoutToStderr() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, 1);
      ::close(saved_);
    }
  }

 private:
  int saved_ = -1;
};

int run_tet(const MeshArgs& args, const TetArgs& tet) {
  if (args.output.empty())
    return fail(kExitUsage, "rdmesh tet needs -o/--output (.mesh, .vtu, .node or .ele)");
  if (!rdmesh::is_tet_mesh_extension(args.output))
    return fail(kExitUsage, "cannot write '" + args.output +
                                "': unsupported extension for a tetrahedral mesh (use .mesh, "
                                ".vtu, .node or .ele)");
  if (const auto problem = rdmesh::check_tetgen_switches(tet.switches))
    return fail(kExitUsage, "--tetgen: " + *problem);
  check_output_path(args);
  if (g_dry_run) return check_criteria_only(args);
  SurfaceRun run = mesh_input(args);
  const rdmesh::TetgenReadiness ready = check_readiness(run);

  rdmesh::TetgenOptions options;
  options.switches = tet.switches;
  options.quiet = !tet.verbose;
  int code = surface_exit_code(run.meshed.result);
  std::string tail;
  rdmesh::TetgenRun tetgen = rdmesh::tetrahedralize_run(
      run.mesh(), run.meshed.result.labels, ready, options,
      [](const std::function<void()>& call) {
        StdoutToStderr redirect;
        call();
      });
  run.output.tetgen_s = tetgen.seconds;
  if (tetgen.mesh && tetgen.error.empty()) {
    const auto t = Clock::now();
    write_or_fail([&] { rdmesh::write_tet_mesh(args.output, *tetgen.mesh); });
    run.output.write_s = seconds_since(t);
    run.output.path = args.output;
    tail = "; " + std::to_string(tetgen.quality->tetrahedra) + " tetrahedra, boundary preserved";
  }
  nlohmann::json report = rdmesh::make_report(run.job, run.meshed, run.output);
  add_warnings(args, run, report);
  report["tetgen_ready"] = rdmesh::readiness_report(ready);
  report["tetgen"] = rdmesh::tetgen_report(tetgen);
  if (!tetgen.error.empty()) {
    std::cerr << "rdmesh: error: " << tetgen.error << "\n";
    code = kExitTetgenFailed;
  }
  return finish(args, report, tail, code);
}

// --features DEG, of `mesh`, `tet` and `verify`: a sharpness angle strictly between 0 and 180.
CLI::Validator feature_angle_check() {
  return CLI::Validator(
      [](std::string& text) {
        double v = 0.0;
        try {
          v = std::stod(text);
        } catch (const std::exception&) {
          return std::string("not a number: ") + text;
        }
        return v > 0.0 && v < 180.0
                   ? std::string()
                   : std::string("the feature angle must lie strictly between 0 and 180 degrees");
      },
      "DEG in (0, 180)");
}

// The options `mesh` and `tet` share: the input, the criteria, the run.
void add_surface_options(CLI::App* cmd, MeshArgs& args, const std::string& output_help) {
  cmd->footer(kExitCodesHelp);
  cmd->add_option("input", args.job.input_path,
                  "Triangle mesh to remesh: .off, .obj, .ply or .stl (ASCII or binary); closed, or "
                  "open with its border kept as a feature curve (not with --no-features). Faces "
                  "with more than 3 corners are triangulated. Without it, the built-in "
                  "torus (major radius 1, minor 0.4) is meshed.");
  cmd->add_option("--implicit", args.job.implicit,
                  "Mesh an analytic surface instead of a file: torus, sphere (radius 1), "
                  "ellipsoid (semi-axes 1, 0.6, 0.4) or two-spheres (radii 1 and 0.7).");
  cmd->add_option("-o,--output", args.output, output_help);
  cmd->add_option("--size", args.job.size,
                  "Largest surface Delaunay ball radius (epsilon), a length in the input's "
                  "units; a fraction of the bounding-box diagonal with --relative. "
                  "Default: 0.01 of the diagonal.");
  cmd->add_flag("--relative", args.job.relative,
                "Read --size, --min-size, --distance and --hausdorff as fractions of the "
                "bounding-box diagonal.");
  cmd->add_option("--angle", args.job.angle_deg,
                  "Smallest facet angle, degrees, in [0, 30] (0 turns it off); above 30 "
                  "termination is not guaranteed and --force is required.")
      ->capture_default_str();
  cmd->add_option("--size-field", args.job.size_field,
                  "Sizes at the input file's vertices, lengths in its units (Medit .sol with "
                  "SolAtVertices, or any other name: one number a line), interpolated on its "
                  "triangles: every ball's radius is bounded by the field at its centre. "
                  "--size is then the upper bound (default: none).");
  cmd->add_option("--lfs", args.job.lfs,
                  "Grade the size by the local feature size: every ball's radius is bounded by "
                  "F times the lfs at its centre, the lfs estimated from the input at its "
                  "vertices (tangent balls through neighbours, half the normal rays to the "
                  "surface, per side of the sharp edges; see docs/graded-meshes.md). Suggested "
                  "F: 0.2-0.5. --size is the upper bound (default 0.01 of the diagonal), "
                  "--min-size the lower (default 1/20 of the upper); --gradation applies.");
  cmd->add_option("--min-size", args.job.min_size,
                  "Lower bound on the size field, a length (a fraction of the diagonal with "
                  "--relative). Default: none (with --lfs, 1/20 of the upper bound).");
  cmd->add_option("--gradation", args.job.gradation,
                  "Limit the size field so that sizes grow by at most G per unit length along "
                  "the input's edges (MMG's -hgrad 1+G). Default: off.");
  cmd->add_option("--distance", args.job.distance,
                  "Largest distance between a facet's circumcentre and its surface Delaunay "
                  "ball centre, a length (a fraction of the diagonal with --relative); with "
                  "it, the input's creases and corners (edges turning by more than 30 "
                  "degrees) are also kept within 2.5 times this of the facets. Default: off.");
  cmd->add_option("--hausdorff", args.job.hausdorff,
                  "Target on the two-sided Hausdorff distance between the output and the "
                  "input, a length (a fraction of the diagonal with --relative): refined until "
                  "the distance measured on the output (branch and bound, both ways) is at "
                  "most this, with the size and angle bounds still held; the report gives the "
                  "measured bracket, and a target not met exits 5. Without --size, the size "
                  "is 0.03 of the diagonal. Not with --solid. Default: off.");
  cmd->add_flag("--force", args.job.options.force,
                "Allow an angle above 30 degrees, and an output path equal to the input.");
  cmd->add_option("--max-vertices", args.job.options.max_vertices,
                  "Vertex budget: stop there and write the mesh so far (exit 5). Default: 20 "
                  "times the estimate area / (2.6 size^2), at least 50000 (500000 for --solid "
                  "on an input whose sheets cross in narrow grooves), at most 15 million. "
                  "A size whose estimate exceeds the budget is refused before starting.");
  cmd->add_option("--max-memory", args.max_memory_mib,
                  "Memory budget, MiB of resident memory: above it the run stops, writes "
                  "nothing and exits 5. Default: none.")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args.job.options.threads,
                  "Threads for the parallel phases (0 = all cores). The output is the same "
                  "for any value.")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", args.job.options.seed,
                  "Seed of the initial sample: the same seed gives the same output, byte for "
                  "byte.")
      ->capture_default_str();
  cmd->add_flag("--dense-first-sample", args.job.options.dense_first_sample,
                "Start from a dense sample (surface points 1.1 times the size apart, inserted "
                "and examined at once) instead of a few points per component, on a smooth "
                "surface (no effect on feature patches or --solid's creases). The output "
                "differs, with the same guarantees.");
  cmd->add_option("--report", args.report,
                  "Write a JSON report (input, criteria, output, quality measured on the "
                  "output, the TetGen-ready checklist, timings) to this file, or to standard "
                  "output with '-'.");
  cmd->add_flag("-q,--quiet", args.quiet,
                "No progress line and no summary on standard error (errors still are).");
  cmd->add_option("--features", args.features_deg,
                  "Keep the input's sharp edges (their two triangles' normals more than this "
                  "many degrees apart), its border and its non-manifold edges as feature "
                  "curves: every corner becomes an output vertex, every curve a chain of output "
                  "edges, and each smooth patch between them is meshed on its own (an input "
                  "without any is meshed as with --no-features). In (0, 180).")
      ->capture_default_str()
      ->check(feature_angle_check());
  cmd->add_flag("--no-features", args.no_features,
                "Mesh the input as one smooth closed surface: its creases are cut, an open or "
                "non-manifold input is refused.");
  cmd->add_option("--feature-file", args.job.feature_file,
                  "Feature polylines to keep too, in CGAL's format (one a line: n x1 y1 z1 ... "
                  "xn yn zn), each point on the input within rounding.");
  cmd->add_flag("--solid", args.job.solid,
                "Mesh the boundary of the solid the input encloses (winding number >= 1/2) "
                "instead of the input surface itself: for inputs whose components overlap "
                "or whose sheets pass through each other. Triangles facing against their "
                "neighbours are turned, opposite copies of a triangle (an inner wall) removed, "
                "small holes closed by cones; each component is then oriented by its nesting "
                "depth (outward at even depth, inward at odd: a cavity).");
}

}  // namespace

/// The whole command line tool; with `dry_run`, parses and checks the arguments only.
int rdmesh_cli_main(int argc, char** argv, bool dry_run) {
  g_dry_run = dry_run;
  CLI::App app{
      "rdmesh: restricted Delaunay surface mesher. It turns a closed triangle mesh into a\n"
      "surface mesh whose every surface Delaunay ball has radius <= the size, whose every\n"
      "facet angle is >= the angle bound, closed and manifold with the input's topology;\n"
      "each of these is measured on the output and reported.",
      "rdmesh"};
  app.set_version_flag("--version", std::string("rdmesh ") + RDMESH_VERSION);
  app.require_subcommand(1);
  app.footer(kExitCodesHelp);

  MeshArgs args;
  CLI::App* mesh = app.add_subcommand(
      "mesh",
      "Mesh a surface, closed or open, keeping its sharp edges, corners and borders (a file, "
      "or an analytic surface with --implicit).");
  add_surface_options(
      mesh, args,
      "Where to write the mesh: .off, .obj, .ply or .stl (17 significant digits, through "
      "CGAL), or for other tools TetGen .poly or .smesh (regions and holes included), Medit "
      ".mesh, VTK XML .vtp or Gmsh .msh 4.1. Written through a temporary file and a rename. "
      "Default: not written.");

  TetArgs tet_args;
  CLI::App* tet = app.add_subcommand(
      "tet",
      "Mesh a closed surface, then fill the solid it bounds with tetrahedra by TetGen 1.5 "
      "(switches pY: the surface is kept exactly as meshed).");
  add_surface_options(
      tet, args,
      "Where to write the tetrahedral mesh (required): Medit .mesh, VTK XML .vtu, or TetGen "
      ".node / .ele (writes <base>.node, <base>.ele and <base>.face). Written through temporary "
      "files and renames; nothing is written when TetGen fails.");
  tet->add_option("--tetgen", tet_args.switches,
                  "TetGen quality switches added to pY, without the dash (q = radius-edge "
                  "ratio bound, a = volume bound, T = tolerance, O = optimisation, ...).")
      ->capture_default_str();
  tet->add_flag("-v,--verbose", tet_args.verbose,
                "Let TetGen print its progress (on standard error); otherwise it runs with Q.");

  mesh->add_flag("--verify", args.verify,
                 "Check the result as `rdmesh verify` does (exact AABB oracle, never the one "
                 "that built it) and add the verdict to the report; exit 8 if a check fails.");

  VerifyArgs vargs;
  CLI::App* verify = app.add_subcommand(
      "verify",
      "Check a mesh against the surface it should represent, trusting nothing else: closed "
      "oriented manifold, no self-intersection, angles, restricted Delaunay facets with empty "
      "balls of radius <= size, completeness, vertices on the surface, components and genus, "
      "Hausdorff distance.");
  verify->footer(kExitCodesHelp);
  verify->add_option("input", vargs.input,
                     "The surface: the closed triangle mesh that was meshed (.off, .obj, .ply, "
                     ".stl), queried through an exact CGAL AABB tree.");
  verify->add_option("output", vargs.mesh, "The mesh to check (.off, .obj, .ply, .stl).");
  verify->add_option("--implicit", vargs.implicit,
                     "The surface is one of `mesh --implicit`'s analytic surfaces instead of a "
                     "file (give only the mesh to check then).");
  verify->add_option("--size", vargs.size,
                     "Bound on every facet's smallest surface Delaunay ball radius, a length "
                     "(a fraction of the surface's bounding-box diagonal with --relative). "
                     "Default: 0.01 of the diagonal.");
  verify->add_flag("--relative", vargs.relative,
                   "Read --size, --min-size and --max-hausdorff as fractions of the diagonal.");
  verify->add_option("--size-field", vargs.size_field,
                     "Check every ball against this size field at its centre (as `mesh "
                     "--size-field`, with the same --size, --min-size and --gradation).");
  verify->add_option("--lfs", vargs.lfs,
                     "Check every ball against F times the local feature size at its centre, "
                     "the lfs estimated afresh from the input as `mesh --lfs` does (with the "
                     "same --size, --min-size, --gradation, --relative and --features).");
  verify->add_option("--min-size", vargs.min_size, "The size field's lower bound (as `mesh`).");
  verify->add_option("--gradation", vargs.gradation, "The size field's gradation (as `mesh`).");
  verify->add_option("--angle", vargs.angle, "Bound on the smallest facet angle, degrees.")
      ->capture_default_str();
  verify->add_option("--max-hausdorff", vargs.max_hausdorff,
                     "Fail when the two-sided Hausdorff distance exceeds this length (a "
                     "fraction of the diagonal with --relative), measured to within a "
                     "twentieth of it. Default: measured and reported only.");
  verify->add_option("--hausdorff", vargs.hausdorff,
                     "As `mesh --hausdorff`: --max-hausdorff with this bound, and without "
                     "--size the size that `mesh --hausdorff` defaults to (0.03 of the "
                     "diagonal), so that the mesh's command line checks it.");
  verify->add_flag("--solid", vargs.solid,
                   "The mesh represents the boundary of the solid the input encloses (as "
                   "`mesh --solid` makes): it is checked against that boundary, computed by "
                   "splitting the input's triangles exactly where they meet.");
  verify->add_option("--features", vargs.features_deg,
                     "Check the mesh as `mesh --features DEG` makes it (piecewise smooth): the "
                     "input's feature curves (sharp edges at this angle, borders, non-manifold "
                     "edges), found afresh from the input, are chains of output edges and its "
                     "corners output vertices; every facet lies on one patch; each patch has "
                     "its input topology and is the restricted Delaunay triangulation of its "
                     "own vertices against its own triangles. Default: the smooth checks.")
      ->check(feature_angle_check());
  verify->add_option("--feature-file", vargs.feature_file,
                     "The feature polylines the mesh was made with (`mesh --feature-file`); "
                     "needs --features.");
  verify->add_flag("--no-hausdorff", vargs.no_hausdorff,
                   "Skip the Hausdorff measurement (the slowest check).");
  verify->add_option("--report", vargs.report,
                     "Write the verdicts as JSON to this file, or to standard output with '-'.");
  verify->add_flag("-q,--quiet", vargs.quiet, "Print the verdicts only when a check fails.");

  SampleArgs sargs;
  CLI::App* sample = app.add_subcommand(
      "sample",
      "Write a random certified mesh with known properties (components, genus, angles, ball "
      "radius bound, volume), for testing geometry code: spheres, ellipsoids and tori, "
      "randomly shaped, rotated and placed, meshed and verified.");
  sample->footer(kExitCodesHelp);
  sample->add_option("--genus", sargs.genus, "Total genus (each torus adds one), <= --components.")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sample->add_option("--components", sargs.components, "Number of disjoint closed components.")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  sample->add_option("--size", sargs.size,
                     "Ball radius bound as a fraction of the surface's local feature size, in "
                     "(0, 0.5] (where the theory applies).")
      ->capture_default_str();
  sample->add_option("--scale", sargs.scale, "Overall scale of the surface.")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sample->add_option("--seed", sargs.seed, "Seed: the same seed gives the same mesh.")
      ->capture_default_str();
  sample->add_option("-o,--output", sargs.output, "Where to write the mesh (.off .obj .ply .stl).")
      ->required();
  sample->add_option("--report", sargs.report,
                     "JSON with the known properties, the shapes and the verify verdict (file, "
                     "or '-').");
  sample->add_flag("-q,--quiet", sargs.quiet, "No summary line.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (args.no_features) {
    if (!args.job.feature_file.empty())
      return fail(kExitUsage, "--feature-file needs features: it cannot go with --no-features");
    args.job.features_angle_deg.reset();
  } else {
    args.job.features_angle_deg = args.features_deg;
  }

  if (!dry_run) install_signal_handlers();
  std::unique_ptr<tbb::global_control> limit;
  if (args.job.options.threads > 0)
    limit = std::make_unique<tbb::global_control>(
        tbb::global_control::max_allowed_parallelism,
        static_cast<std::size_t>(rdmesh::capped_threads(args.job.options.threads)));
  try {
    if (mesh->parsed()) return run_mesh(args);
    if (sample->parsed()) {
      if (!rdmesh::is_supported_mesh_extension(sargs.output))
        return fail(kExitUsage, "cannot write '" + sargs.output +
                                    "': unsupported extension (use .off, .obj, .ply or .stl)");
      return run_sample(sargs);
    }
    if (verify->parsed()) {
      // With --implicit, the one positional is the mesh to check.
      if (!vargs.implicit.empty() && vargs.mesh.empty()) std::swap(vargs.input, vargs.mesh);
      if (vargs.mesh.empty() || (vargs.implicit.empty() && vargs.input.empty()))
        return fail(kExitUsage, "verify needs the surface and the mesh: rdmesh verify INPUT OUTPUT");
      return run_verify(vargs);
    }
    if (tet->parsed()) return run_tet(args, tet_args);
  } catch (const ExitError& e) {
    return fail(e.code, e.message);
  } catch (const rdmesh::IoError& e) {
    return fail(kExitUnreadable, e.what());
  } catch (const rdmesh::InvalidInputError& e) {
    return fail(kExitInvalidInput, e.what());
  } catch (const rdmesh::CriteriaError& e) {
    return fail(kExitInvalidCriteria, e.what());
  } catch (const rdmesh::OracleError& e) {
    return fail(kExitInternal, std::string("surface oracle: ") + e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitInternal, "out of memory");
  } catch (const std::exception& e) {
    return fail(kExitInternal, std::string("internal error: ") + e.what());
  }
  return kExitUsage;
}

#ifndef RDMESH_CLI_NO_MAIN
int main(int argc, char** argv) { return rdmesh_cli_main(argc, argv, false); }
#endif
