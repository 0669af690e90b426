// What the side-by-side benchmark's modes share (bench_report.h).
#include "bench_report.h"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "rdmesh/certify.h"

namespace rdmesh::bench {

using nlohmann::json;

std::uint64_t mesh_hash(const TriangleMesh& m) {
  std::uint64_t h = 1469598103934665603ull;
  auto eat = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  eat(m.vertices.data(), m.vertices.size() * sizeof(Vec3));
  eat(m.triangles.data(), m.triangles.size() * sizeof(m.triangles[0]));
  return h;
}

std::string hex(std::uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

void put_quality(json& j, const TriangleMesh& mesh, const std::vector<int>& input_genus) {
  const AngleRange angles = angle_range(mesh);
  const MeshTopology topo = analyze_topology(mesh);
  j["vertices"] = mesh.vertices.size();
  j["facets"] = mesh.triangles.size();
  j["min_angle_deg"] = angles.min_deg;
  j["max_angle_deg"] = angles.max_deg;
  j["closed"] = !mesh.triangles.empty() && topo.closed();
  j["manifold"] = topo.manifold();
  j["oriented"] = topo.oriented();
  j["border_edges"] = topo.border_edges;
  j["non_manifold_edges"] = topo.non_manifold_edges;
  j["non_manifold_vertices"] = topo.non_manifold_vertices;
  j["genus"] = topo.sorted_genera();
  j["topology_matches_input"] =
      !mesh.triangles.empty() && topo.closed() && topo.manifold() && topo.sorted_genera() == input_genus;
}

json outcome_json(const ChildOutcome& o) {
  json j = o.result;
  j["ok"] = o.ok;
  if (!o.ok) j["failure"] = o.failure;
  if (o.timed_out) j["timeout"] = true;
  j["child_maxrss_bytes"] = o.child_maxrss_bytes;
  j["child_cpu_s"] = o.child_cpu_s;
  return j;
}

double num(const json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string yes_no(const json& j, const char* key) {
  return j.contains(key) && j[key].is_boolean() ? (j[key].get<bool>() ? "yes" : "no") : "–";
}

void print_table(std::ostream& os, const std::vector<std::string>& header,
                 const std::vector<Row>& rows, bool markdown) {
  if (markdown) {
    os << "|";
    for (const auto& h : header) os << " " << h << " |";
    os << "\n|";
    for (std::size_t i = 0; i < header.size(); ++i) os << (i < 2 ? "---|" : "---:|");
    os << "\n";
    for (const Row& r : rows) {
      os << "|";
      for (const auto& c : r.cells) os << " " << c << " |";
      os << "\n";
    }
    return;
  }
  // Display widths, counting UTF-8 code points.
  auto width = [](const std::string& s) {
    std::size_t w = 0;
    for (unsigned char ch : s) w += (ch & 0xC0) != 0x80;
    return w;
  };
  std::vector<std::size_t> w(header.size(), 0);
  for (std::size_t i = 0; i < header.size(); ++i) w[i] = width(header[i]);
  for (const Row& r : rows)
    for (std::size_t i = 0; i < r.cells.size() && i < w.size(); ++i)
      w[i] = std::max(w[i], width(r.cells[i]));
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::size_t pad = i < w.size() && w[i] > width(cells[i]) ? w[i] - width(cells[i]) : 0;
      if (i + 1 == cells.size()) {
        os << cells[i];
      } else {
        os << cells[i] << std::string(pad + 2, ' ');
      }
    }
    os << "\n";
  };
  line(header);
  for (const Row& r : rows) line(r.cells);
}

double ratio(const json& a, const json& b, const char* key) {
  if (!a.value("ok", false) || !b.value("ok", false)) return std::nan("");
  return num(a, key) / num(b, key);
}

json median_run(const std::vector<json>& runs) {
  std::vector<std::size_t> finished;
  json times = json::array();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const bool ok = runs[k].value("ok", false) && runs[k].contains("time_s") &&
                    runs[k]["time_s"].is_number();
    times.push_back(ok ? runs[k]["time_s"] : json());
    if (ok) finished.push_back(k);
  }
  json chosen = runs.front();
  if (!finished.empty()) {
    std::sort(finished.begin(), finished.end(), [&](std::size_t a, std::size_t b) {
      return runs[a]["time_s"].get<double>() < runs[b]["time_s"].get<double>();
    });
    chosen = runs[finished[(finished.size() - 1) / 2]];
  }
  chosen["repeat_times_s"] = times;
  return chosen;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void write_json(const std::string& path, const json& report) {
  std::ofstream out(path);
  out << report.dump(2) << "\n";
}

}  // namespace rdmesh::bench
