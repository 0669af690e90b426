#pragma once
// What the side-by-side benchmark's modes share: the JSON of one run (quality of an output,
// how its child process ended) and the tables (plain text or Markdown) they print.

#include <cmath>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "measured_child.h"
#include "rdmesh/mesh.h"

namespace rdmesh::bench {

/// The facet distance of the comparisons: 0.1% of the bounding-box diagonal (issue 4).
constexpr double kDistanceFraction = 0.001;

/// FNV-1a over the vertex coordinates and triangle indices: equal outputs, equal hashes.
std::uint64_t mesh_hash(const TriangleMesh& m);
/// `v` as 16 hexadecimal digits.
std::string hex(std::uint64_t v);

/// Vertices, facets, angle range, and analyze_topology's verdict of `mesh` (closed,
/// manifold, oriented, genus, and whether the genus is `input_genus`), into `j`.
void put_quality(nlohmann::json& j, const TriangleMesh& mesh, const std::vector<int>& input_genus);

/// The child's report, with how it ended (`ok`, `failure`, `timeout`) and what wait4 said
/// of it.
nlohmann::json outcome_json(const ChildOutcome& o);

/// j[key] when it is a number, else `fallback`.
double num(const nlohmann::json& j, const char* key, double fallback = std::nan(""));
/// printf of `v` with `f`, or "–" for NaN.
std::string fmt(const char* f, double v);
/// "yes", "no", or "–" when j[key] is not a boolean.
std::string yes_no(const nlohmann::json& j, const char* key);

struct Row {
  std::vector<std::string> cells;
};

/// A table: aligned columns, or Markdown (first two columns left-aligned, the others right).
void print_table(std::ostream& os, const std::vector<std::string>& header,
                 const std::vector<Row>& rows, bool markdown);

/// a[key] / b[key] when both runs succeeded, else NaN.
double ratio(const nlohmann::json& a, const nlohmann::json& b, const char* key);

/// Of several runs of one configuration: the one of median wall time (`time_s`) among those
/// that finished (the lower middle one of an even count), with every run's time added as
/// `repeat_times_s` (null for a failed run); the first run when none finished.
nlohmann::json median_run(const std::vector<nlohmann::json>& runs);

/// The median of the values that are not NaN (NaN when none is).
double median(std::vector<double> v);

/// `report`, indented, into the file `path`.
void write_json(const std::string& path, const nlohmann::json& report);

}  // namespace rdmesh::bench
