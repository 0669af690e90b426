// The whole process as a user runs it, file in and file out, for rdmesh and for CGAL Mesh_3:
// `rdmesh mesh IN -o OUT` started as its own process (its report's `timings_s` give the
// stages), and CGAL's whole run in a forked child (CGAL::IO::read_polygon_mesh, the
// polyhedral domain, make_mesh_3, the complex's facets written as OFF). Both on the shared
// closed meshes and on a scale series: a real mesh split regularly (each triangle into n²,
// the same geometry) to about 0.3M, 1M, 3M and 10M triangles, written as binary PLY
// (float32 coordinates, as scanners write them) into a temporary folder removed at exit.
//
// Run: build/benchmarks/rdmesh_whole_process --json whole.json --markdown whole.md [--scale]

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_report.h"
#include "cgal_mesh3.h"
#include "measured_child.h"
#include "rdmesh/io.h"

namespace rdmesh::bench {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr double kMiB = 1024.0 * 1024.0;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Each triangle split into n² by the lines parallel to its sides through the points that cut
// its edges into n equal parts; a shared edge's points are computed once, from its smaller
// vertex, so neighbours share them and a closed manifold stays one, with the same geometry
// and the same triangle shapes.
TriangleMesh subdivide_regular(const TriangleMesh& in, std::uint32_t n) {
  TriangleMesh out;
  out.vertices = in.vertices;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_start;  // n-1 points
  auto edge_point = [&](std::uint32_t u, std::uint32_t v, std::uint32_t k) {  // k-th from u
    if (k == 0) return u;
    if (k == n) return v;
    const bool forward = u < v;
    const std::pair<std::uint32_t, std::uint32_t> key{std::min(u, v), std::max(u, v)};
    auto [it, inserted] = edge_start.try_emplace(key, static_cast<std::uint32_t>(out.vertices.size()));
    if (inserted)
      for (std::uint32_t i = 1; i < n; ++i)
        out.vertices.push_back(in.vertices[key.first] +
                               (static_cast<double>(i) / n) *
                                   (in.vertices[key.second] - in.vertices[key.first]));
    return it->second + (forward ? k : n - k) - 1;
  };
  out.triangles.reserve(in.triangles.size() * n * n);
  std::vector<std::uint32_t> grid((n + 1) * (n + 1));
  for (const auto& t : in.triangles) {
    const Vec3 &a = in.vertices[t[0]], &b = in.vertices[t[1]], &c = in.vertices[t[2]];
    auto at = [&](std::uint32_t i, std::uint32_t j) -> std::uint32_t& { return grid[i * (n + 1) + j]; };
    for (std::uint32_t i = 0; i <= n; ++i)
      for (std::uint32_t j = 0; i + j <= n; ++j) {
        if (j == 0) {
          at(i, j) = edge_point(t[0], t[1], i);
        } else if (i == 0) {
          at(i, j) = edge_point(t[0], t[2], j);
        } else if (i + j == n) {
          at(i, j) = edge_point(t[1], t[2], j);
        } else {
          at(i, j) = static_cast<std::uint32_t>(out.vertices.size());
          out.vertices.push_back(a + (static_cast<double>(i) / n) * (b - a) +
                                 (static_cast<double>(j) / n) * (c - a));
        }
      }
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = 0; i + j < n; ++j) {
        out.triangles.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
        if (i + j + 1 < n) out.triangles.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
  }
  return out;
}

// Binary little-endian PLY, float32 coordinates, `list uchar int` faces.
void write_binary_ply(const TriangleMesh& m, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
      << m.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<char> buf;
  buf.reserve(m.vertices.size() * 12);
  for (const Vec3& v : m.vertices)
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(v[k]);
      const char* p = reinterpret_cast<const char*>(&f);
      buf.insert(buf.end(), p, p + 4);
    }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  buf.clear();
  buf.reserve(m.triangles.size() * 13);
  for (const auto& t : m.triangles) {
    buf.push_back(3);
    for (std::uint32_t v : t) {
      const std::int32_t i = static_cast<std::int32_t>(v);
      const char* p = reinterpret_cast<const char*>(&i);
      buf.insert(buf.end(), p, p + 4);
    }
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  if (!out) throw std::runtime_error("could not write " + path);
}

struct Case {
  std::string name;
  std::string path;
  std::size_t triangles = 0;
  bool scale = false;  // a member of the scale series
};

struct Settings {
  std::string rdmesh;
  double size = 0.005;
  double distance = 0.001;
  unsigned timeout_s = 900;
  std::string work;
};

// `rdmesh mesh` on the case in its own process: wall clock from fork to reaping, CPU time
// and peak resident memory of the process (wait4), and the report.
json run_rdmesh(const Case& c, int threads, const Settings& s) {
  const std::string out = s.work + "/rdmesh_out.off";
  const std::string report = s.work + "/rdmesh_report.json";
  std::filesystem::remove(out);
  std::filesystem::remove(report);
  std::vector<std::string> args = {s.rdmesh, "mesh", c.path, "-o", out, "--size",
                                   std::to_string(s.size), "--relative", "--distance",
                                   std::to_string(s.distance), "--no-features", "--threads",
                                   std::to_string(threads), "--report", report, "--quiet"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  json j = {{"mesher", "rdmesh"}, {"threads", threads}};
  std::fflush(stdout);
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return j.update({{"error", "fork failed"}}), j;
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, 1);
      ::dup2(null, 2);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage usage {};
  for (;;) {
    const pid_t r = ::wait4(pid, &status, WNOHANG, &usage);
    if (r == pid) break;
    if (seconds_since(t0) > s.timeout_s) {
      ::kill(pid, SIGKILL);
      ::wait4(pid, &status, 0, &usage);
      j["error"] = "timed out after " + std::to_string(s.timeout_s) + " s";
      return j;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  j["wall_s"] = j["time_s"] = seconds_since(t0);
  j["cpu_s"] = usage.ru_utime.tv_sec + 1e-6 * usage.ru_utime.tv_usec + usage.ru_stime.tv_sec +
               1e-6 * usage.ru_stime.tv_usec;
  j["peak_mib"] = static_cast<double>(usage.ru_maxrss) * 1024.0 / kMiB;
  j["exit_code"] = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  try {
    std::ifstream in(report);
    const json r = json::parse(in);
    j["timings_s"] = r["timings_s"];
    j["vertices"] = r["output"]["vertices"];
    j["facets"] = r["output"]["facets"];
    j["status"] = r["status"];
    j["input_triangles"] = r["input"]["facets"];
    j["ok"] = j["exit_code"] == 0;
    if (!j["ok"].get<bool>()) j["error"] = "exit code " + j["exit_code"].dump();
  } catch (const std::exception& e) {
    j["error"] = std::string("no report: ") + e.what();
  }
  return j;
}

// CGAL's whole run in a forked child (its allocations and TBB threads its own).
json run_cgal(const Case& c, int threads, const Settings& s) {
  const std::string out = s.work + "/cgal_out.off";
  ChildLimits limits;
  limits.timeout_s = s.timeout_s;
  const auto t0 = Clock::now();
  const ChildOutcome o = run_in_child(
      [&](json& j) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        const Mesh3FileRun r = run_cgal_mesh3_file(c.path, out, s.size, s.distance, threads > 1);
        j = {{"read_s", r.read_s},   {"domain_s", r.domain_s},   {"mesh_s", r.mesh_s},
             {"write_s", r.write_s}, {"vertices", r.vertices},   {"facets", r.facets},
             {"input_triangles", r.input_triangles}};
      },
      limits);
  json j = {{"mesher", "CGAL"}, {"threads", threads}};
  if (!o.ok) return j.update({{"error", o.failure}}), j;
  j.update(o.result);
  j["wall_s"] = j["time_s"] = seconds_since(t0);
  j["ok"] = true;
  j["cpu_s"] = o.child_cpu_s;
  j["peak_mib"] = o.child_maxrss_bytes / kMiB;
  return j;
}

double t(const json& r, const char* key) {
  return r.contains("timings_s") ? r["timings_s"].value(key, 0.0) : 0.0;
}

// rdmesh's engine, as the in-memory benchmark times it: the oracle and mesh_surface.
double rdmesh_engine_s(const json& r) {
  return t(r, "oracle_build") + t(r, "initial_sample") + t(r, "refinement") + t(r, "extraction") +
         t(r, "measurement");
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string line;
  std::getline(in, line);
  return line;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string tables(const json& rows, const std::vector<int>& threads) {
  std::ostringstream md;
  md << "| input | triangles | mesher | thr | whole s | cpu s | peak MiB | vertices | engine s | "
        "stages s |\n|---|---:|---|---:|---:|---:|---:|---:|---:|---|\n";
  for (const json& row : rows)
    for (const json& r : row["runs"]) {
      md << "| " << row["input"].get<std::string>() << " | " << row["triangles"].get<std::size_t>()
         << " | " << r["mesher"].get<std::string>() << " | " << r["threads"].get<int>() << " | ";
      if (r.contains("error")) {
        md << r["error"].get<std::string>() << " | | | | | |\n";
        continue;
      }
      const bool ours = r["mesher"] == "rdmesh";
      const double engine = ours ? rdmesh_engine_s(r)
                                 : r["domain_s"].get<double>() + r["mesh_s"].get<double>();
      md << fixed(r["wall_s"].get<double>(), 2) << " | " << fixed(r["cpu_s"].get<double>(), 2)
         << " | " << fixed(r["peak_mib"].get<double>(), 0) << " | "
         << r["vertices"].get<std::size_t>() << " | " << fixed(engine, 2) << " | ";
      if (ours)
        md << "read " << fixed(t(r, "read"), 2) << ", prepare " << fixed(t(r, "prepare"), 2)
           << ", input check " << fixed(t(r, "input_check"), 2) << ", oracle " << fixed(t(r, "oracle_build"), 2)
           << ", sample " << fixed(t(r, "initial_sample"), 2) << ", refine "
           << fixed(t(r, "refinement"), 2) << ", measure "
           << fixed(t(r, "extraction") + t(r, "measurement"), 2) << ", write "
           << fixed(t(r, "write"), 2) << ", TetGen-ready check "
           << fixed(t(r, "tetgen_ready_check"), 2);
      else
        md << "read " << fixed(r["read_s"].get<double>(), 2) << ", domain "
           << fixed(r["domain_s"].get<double>(), 2) << ", mesh "
           << fixed(r["mesh_s"].get<double>(), 2) << ", write "
           << fixed(r["write_s"].get<double>(), 2);
      md << " |\n";
    }
  md << "\nRatios CGAL ÷ rdmesh (above 1: rdmesh faster)\n\n| input | triangles |";
  for (int th : threads) md << " whole, " << th << " thr | engine, " << th << " thr |";
  md << "\n|---|---:|";
  for (std::size_t i = 0; i < threads.size(); ++i) md << "---:|---:|";
  md << "\n";
  std::map<int, std::vector<double>> whole_real, engine_real;
  for (const json& row : rows) {
    md << "| " << row["input"].get<std::string>() << " | " << row["triangles"].get<std::size_t>()
       << " |";
    for (int th : threads) {
      const json* ours = nullptr;
      const json* theirs = nullptr;
      for (const json& r : row["runs"])
        if (r["threads"] == th && !r.contains("error"))
          (r["mesher"] == "rdmesh" ? ours : theirs) = &r;
      if (!ours || !theirs) {
        md << " – | – |";
        continue;
      }
      const double whole = (*theirs)["wall_s"].get<double>() / (*ours)["wall_s"].get<double>();
      const double engine =
          ((*theirs)["domain_s"].get<double>() + (*theirs)["mesh_s"].get<double>()) /
          rdmesh_engine_s(*ours);
      md << " " << fixed(whole, 2) << " | " << fixed(engine, 2) << " |";
      if (!row["scale"].get<bool>()) {
        whole_real[th].push_back(whole);
        engine_real[th].push_back(engine);
      }
    }
    md << "\n";
  }
  for (int th : threads)
    if (!whole_real[th].empty())
      md << "\nmedian over the shared meshes, " << th << " thread(s): whole process "
         << fixed(median(whole_real[th]), 2) << " (lowest "
         << fixed(*std::min_element(whole_real[th].begin(), whole_real[th].end()), 2)
         << "), engine " << fixed(median(engine_real[th]), 2) << "\n";
  return md.str();
}

}  // namespace
}  // namespace rdmesh::bench

int main(int argc, char** argv) {
  using namespace rdmesh;
  using namespace rdmesh::bench;
  CLI::App app{"rdmesh and CGAL Mesh_3, the whole process as a user runs it: file in, file out"};
  Settings s;
  std::string meshes = RDMESH_MESHES_DIR;
  std::vector<std::string> only;
  std::vector<std::string> names = {"anchor", "pinion", "cube-meshed", "sphere966", "handle",
                                    "hand",   "blobby", "elephant",    "knot1",     "femur",
                                    "fandisk"};
  std::vector<int> threads = {1, 2};
  int repeat = 1;
  bool scale = false;
  bool scale_only = false;
  bool no_cgal = false;
  std::string scale_base = "elephant";
  std::vector<unsigned> splits = {7, 13, 23, 42};
  std::string json_path = "whole_process.json";
  std::string markdown_path;
  s.rdmesh = (std::filesystem::path(argv[0]).parent_path() / ".." / "rdmesh").string();
  app.add_option("--rdmesh", s.rdmesh, "the rdmesh executable");
  app.add_option("--meshes", meshes, "folder of the shared meshes");
  app.add_option("--only", only, "inputs to run (names without .off)");
  app.add_option("--size", s.size, "ε as a fraction of the diagonal");
  app.add_option("--distance", s.distance, "facet distance as a fraction of the diagonal");
  app.add_option("--threads", threads, "thread counts to run");
  app.add_option("--repeat", repeat, "runs of each configuration (the median is shown)");
  app.add_flag("--scale", scale, "also the scale series");
  app.add_flag("--scale-only", scale_only, "the scale series alone");
  app.add_option("--scale-base", scale_base, "the mesh the scale series splits");
  app.add_option("--scale-splits", splits, "n of each member of the series (n² triangles each)");
  app.add_flag("--no-cgal", no_cgal, "rdmesh alone");
  app.add_option("--timeout", s.timeout_s, "seconds allowed to each run");
  std::string keep;
  app.add_option("--keep", keep, "write the generated inputs and the outputs into this folder and keep them");
  app.add_option("--json", json_path, "where the results go");
  app.add_option("--markdown", markdown_path, "also write the tables as Markdown here");
  CLI11_PARSE(app, argc, argv);
  if (!std::filesystem::exists(s.rdmesh)) {
    std::cerr << "no rdmesh executable at " << s.rdmesh << " (use --rdmesh)\n";
    return 1;
  }
  char pattern[] = "/tmp/rdmesh_whole_XXXXXX";
  if (keep.empty() && !::mkdtemp(pattern)) {
    std::cerr << "cannot make a temporary folder\n";
    return 1;
  }
  s.work = keep.empty() ? std::string(pattern) : keep;
  std::filesystem::create_directories(s.work);
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      if (!dir.empty()) std::filesystem::remove_all(dir);
    }
  } cleanup{keep.empty() ? s.work : std::string()};

  std::vector<Case> cases;
  if (!scale_only)
    for (const std::string& n : names)
      if (only.empty() || std::find(only.begin(), only.end(), n) != only.end()) {
        Case c{n, meshes + "/" + n + ".off"};
        c.triangles = read_polygon_soup(c.path).faces.size();
        cases.push_back(c);
      }
  if (scale || scale_only) {
    const TriangleMesh base =
        prepare_input(read_polygon_soup(meshes + "/" + scale_base + ".off")).mesh;
    for (unsigned n : splits) {
      const auto t0 = Clock::now();
      const TriangleMesh m = subdivide_regular(base, n);
      Case c{scale_base + "/" + std::to_string(n) + "²",
             s.work + "/" + scale_base + "_" + std::to_string(n) + ".ply", m.triangles.size(), true};
      write_binary_ply(m, c.path);
      std::cout << "generated " << c.name << ": " << c.triangles << " triangles in "
                << fixed(seconds_since(t0), 1) << " s\n";
      cases.push_back(c);
    }
  }

  json rows = json::array();
  for (const Case& c : cases) {
    json row = {{"input", c.name}, {"triangles", c.triangles}, {"scale", c.scale},
                {"runs", json::array()}};
    for (int th : threads) {
      std::vector<json> ours, theirs;
      for (int k = 0; k < repeat; ++k) {
        std::cout << c.name << " " << th << " thr: rdmesh" << std::flush;
        ours.push_back(run_rdmesh(c, th, s));
        std::cout << " " << fixed(ours.back().value("wall_s", -1.0), 2) << " s";
        if (!no_cgal) {
          std::cout << ", CGAL" << std::flush;
          theirs.push_back(run_cgal(c, th, s));
          std::cout << " " << fixed(theirs.back().value("wall_s", -1.0), 2) << " s";
        }
        std::cout << "\n";
      }
      row["runs"].push_back(median_run(ours));
      if (!no_cgal) row["runs"].push_back(median_run(theirs));
    }
    rows.push_back(row);
  }
  const std::string md = tables(rows, threads);
  std::cout << "\n" << md;
  json report = {{"settings",
                  {{"size_relative", s.size},
                   {"distance_relative", s.distance},
                   {"repeat", repeat},
                   {"threads", threads},
                   {"rdmesh", s.rdmesh}}},
                 {"machine",
                  {{"hardware_threads", std::thread::hardware_concurrency()},
                   {"load_average_at_end", load_average()}}},
                 {"rows", rows}};
  write_json(json_path, report);
  if (!markdown_path.empty()) std::ofstream(markdown_path) << md;
  return 0;
}
