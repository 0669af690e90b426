// Sizing fields (size_field.h): reading the sizes, limiting and grading them, and ε(x).

#include "rdmesh/size_field.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <queue>
#include <sstream>
#include <utility>

#include "rdmesh/errors.h"

namespace rdmesh {
namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() &&
         std::equal(tail.rbegin(), tail.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

[[noreturn]] void bad_line(const std::string& path, std::size_t line, const std::string& what) {
  throw CriteriaError("size field '" + path + "', line " + std::to_string(line) + ": " + what);
}

// One whitespace-separated word with the line it is on.
struct Word {
  std::string text;
  std::size_t line = 0;
};

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read size field '" + path + "': cannot open it");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// A size: a number, positive and finite.
double parse_size(const std::string& text, const std::string& path, std::size_t line) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0')
    bad_line(path, line, "'" + text + "' is not a number");
  if (!std::isfinite(v)) bad_line(path, line, "the size " + text + " is not finite");
  if (!(v > 0.0)) bad_line(path, line, "the size " + text + " is not positive");
  return v;
}

std::vector<double> read_plain(const std::string& path) {
  const std::vector<std::string> lines = lines_of(path);
  std::vector<double> sizes;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    std::istringstream words(lines[k]);
    std::string w, extra;
    if (!(words >> w) || w[0] == '#') continue;
    if (words >> extra)
      bad_line(path, k + 1, "one number a line is expected, found '" + lines[k] + "'");
    sizes.push_back(parse_size(w, path, k + 1));
  }
  return sizes;
}

// Medit's .sol: keywords, each followed by its numbers, comments from '#' to the end of
// the line. SolAtVertices is followed by the count, the number of solutions and their
// types (1: a scalar), then one solution per vertex.
std::vector<double> read_sol(const std::string& path) {
  const std::vector<std::string> lines = lines_of(path);
  std::vector<Word> words;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    std::istringstream in(lines[k].substr(0, lines[k].find('#')));
    for (std::string w; in >> w;) words.push_back({w, k + 1});
  }
  std::size_t at = 0;
  const std::size_t last_line = lines.size();
  const auto next = [&](const char* what) -> const Word& {
    if (at >= words.size()) bad_line(path, last_line, std::string("the file ends before ") + what);
    return words[at++];
  };
  const auto integer = [&](const char* what) {
    const Word& w = next(what);
    char* end = nullptr;
    const long v = std::strtol(w.text.c_str(), &end, 10);
    if (end == w.text.c_str() || *end != '\0' || v < 0)
      bad_line(path, w.line, "'" + w.text + "' is not " + what);
    return static_cast<std::size_t>(v);
  };
  bool dimension = false;
  std::optional<std::vector<double>> sizes;
  while (at < words.size()) {
    const Word& key = words[at++];
    if (key.text == "MeshVersionFormatted") {
      integer("a version number");
    } else if (key.text == "Dimension") {
      const Word& w = words.size() > at ? words[at] : key;
      if (integer("a dimension") != 3) bad_line(path, w.line, "the dimension must be 3");
      dimension = true;
    } else if (key.text == "SolAtVertices") {
      if (sizes) bad_line(path, key.line, "a second SolAtVertices");
      const std::size_t n = integer("the number of vertices");
      const std::size_t types = integer("the number of solutions");
      for (std::size_t k = 0; k < types; ++k) {
        const Word& w = at < words.size() ? words[at] : key;
        if (integer("a solution type") != 1 || types != 1)
          bad_line(path, w.line, "one scalar solution per vertex is expected (\"1 1\")");
      }
      sizes.emplace().reserve(std::min(n, words.size() - at));  // n is the file's word, not a promise
      for (std::size_t k = 0; k < n; ++k) {
        const Word& w = next("the last size");
        sizes->push_back(parse_size(w.text, path, w.line));
      }
    } else if (key.text == "End") {
      break;
    } else {
      bad_line(path, key.line, "unexpected '" + key.text + "' (a .sol file of sizes at vertices "
                               "is expected: MeshVersionFormatted, Dimension 3, SolAtVertices)");
    }
  }
  if (!dimension) bad_line(path, last_line, "no 'Dimension 3'");
  if (!sizes) bad_line(path, last_line, "no SolAtVertices section");
  return *sizes;
}

void check_bound(const std::optional<double>& v, const char* name) {
  if (v && !(*v > 0.0 && std::isfinite(*v)))
    throw CriteriaError(std::string("the ") + name + " must be positive and finite");
}

// Each edge of the mesh once, as (lo, hi).
std::vector<std::pair<std::uint32_t, std::uint32_t>> edges_of(const TriangleMesh& mesh) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

}  // namespace

std::vector<double> read_size_field(const std::string& path, std::size_t expected_count) {
  std::vector<double> sizes = ends_with(path, ".sol") ? read_sol(path) : read_plain(path);
  if (sizes.size() != expected_count)
    throw CriteriaError("size field '" + path + "' has " + std::to_string(sizes.size()) +
                        " sizes, but the input has " + std::to_string(expected_count) +
                        " vertices (one size per input vertex is expected)");
  return sizes;
}

std::vector<double> limit_sizes(const TriangleMesh& mesh, std::vector<double> sizes,
                                const SizeFieldLimits& limits) {
  check_bound(limits.max_size, "size");
  check_bound(limits.min_size, "minimum size");
  if (limits.min_size && limits.max_size && *limits.min_size > *limits.max_size) {
    std::ostringstream s;
    s << "the minimum size " << *limits.min_size << " is above the size " << *limits.max_size;
    throw CriteriaError(s.str());
  }
  if (limits.gradation && !(*limits.gradation >= 0.0 && std::isfinite(*limits.gradation)))
    throw CriteriaError("the gradation must be non-negative and finite");
  for (double& h : sizes) {
    if (limits.max_size) h = std::min(h, *limits.max_size);
    if (limits.min_size) h = std::max(h, *limits.min_size);
  }
  if (!limits.gradation) return sizes;
  /* Gradation (Borouchaki, Hecht, Frey 1998, in its isotropic form): the largest field
     below h with |h_i − h_j| ≤ G·|x_i − x_j| on every edge is
         h'_j = min_i (h_i + G·d(i, j)),
     d the shortest path along the edges; Dijkstra from every vertex at once, smallest size
     first, finds it in O(E log V). It only lowers sizes, so the bounds above still hold. */
  const double g = *limits.gradation;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> next(mesh.vertices.size());
  for (const auto& [a, b] : edges_of(mesh)) {
    const double l = distance(mesh.vertices[a], mesh.vertices[b]);
    next[a].emplace_back(b, l);
    next[b].emplace_back(a, l);
  }
  using Entry = std::pair<double, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (std::uint32_t i = 0; i < sizes.size(); ++i) queue.emplace(sizes[i], i);
  while (!queue.empty()) {
    const auto [h, i] = queue.top();
    queue.pop();
    if (h > sizes[i]) continue;  // lowered since
    for (const auto& [j, l] : next[i])
      if (h + g * l < sizes[j]) {
        sizes[j] = h + g * l;
        queue.emplace(sizes[j], j);
      }
  }
  return sizes;
}

double measured_gradation(const TriangleMesh& mesh, const std::vector<double>& sizes) {
  double worst = 0.0;
  for (const auto& [a, b] : edges_of(mesh)) {
    const double l = distance(mesh.vertices[a], mesh.vertices[b]);
    if (l > 0.0) worst = std::max(worst, std::abs(sizes[a] - sizes[b]) / l);
  }
  return worst;
}

SizeField::SizeField(TriangleMesh mesh, std::vector<double> sizes,
                     std::shared_ptr<const SurfaceOracle> nearest)
    : mesh_(std::move(mesh)), sizes_(std::move(sizes)), nearest_(std::move(nearest)) {
  if (sizes_.size() != mesh_.vertices.size())
    throw CriteriaError("a size field needs one size per vertex: " +
                        std::to_string(sizes_.size()) + " sizes for " +
                        std::to_string(mesh_.vertices.size()) + " vertices");
  if (sizes_.empty() || mesh_.triangles.empty())
    throw CriteriaError("a size field needs a mesh with triangles");
  if (!nearest_) throw CriteriaError("a size field needs an oracle for its nearest points");
  for (std::size_t i = 0; i < sizes_.size(); ++i)
    if (!(sizes_[i] > 0.0 && std::isfinite(sizes_[i])))
      throw CriteriaError("the size at vertex " + std::to_string(i) +
                          " is not positive and finite");
  // Over the vertices that triangles use: those are what the field interpolates.
  min_ = std::numeric_limits<double>::infinity();
  max_ = 0.0;
  for (const auto& t : mesh_.triangles)
    for (const std::uint32_t v : t) min_ = std::min(min_, sizes_[v]), max_ = std::max(max_, sizes_[v]);
}

double SizeField::on_triangle(std::size_t t, const Vec3& q) const {
  const auto& tri = mesh_.triangles[t];
  const double h0 = sizes_[tri[0]], h1 = sizes_[tri[1]], h2 = sizes_[tri[2]];
  if (h0 == h1 && h1 == h2) return h0;
  /* Barycentrics of q's projection onto the plane of (a, b, c):
       q − a = v·(b − a) + w·(c − a), solved in the least-squares sense (Ericson, Real-Time
     Collision Detection, 3.4), then clamped to the triangle. */
  const Vec3 &a = mesh_.vertices[tri[0]], &b = mesh_.vertices[tri[1]], &c = mesh_.vertices[tri[2]];
  const Vec3 e0 = b - a, e1 = c - a, e2 = q - a;
  const double d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1);
  const double d20 = dot(e2, e0), d21 = dot(e2, e1);
  const double den = d00 * d11 - d01 * d01;
  double v = 0.0, w = 0.0;
  if (den > 0.0 && std::isfinite(den)) {
    v = (d11 * d20 - d01 * d21) / den;
    w = (d00 * d21 - d01 * d20) / den;
  }
  v = std::clamp(v, 0.0, 1.0);
  w = std::clamp(w, 0.0, 1.0);
  if (v + w > 1.0) {
    const double s = v + w;
    v /= s;
    w /= s;
  }
  const double h = h0 + v * (h1 - h0) + w * (h2 - h0);
  // Within the corners' range whatever the rounding.
  return std::clamp(h, std::min({h0, h1, h2}), std::max({h0, h1, h2}));
}

double SizeField::at(const Vec3& p) const {
  if (min_ == max_) return min_;
  const ClosestPoint cp = nearest_->closest_point(p);
  if (cp.primitive < 0 || static_cast<std::size_t>(cp.primitive) >= mesh_.triangles.size())
    return min_;  // no answer: the smallest size, which is never too large
  return on_triangle(static_cast<std::size_t>(cp.primitive), cp.point);
}

std::size_t SizeField::estimate_vertex_count() const {
  const double ideal = 1.5 * std::sqrt(3.0);  // (3√3/2): area per vertex over ε²
  double n = 0.0;
  for (const auto& t : mesh_.triangles) {
    const Vec3 &a = mesh_.vertices[t[0]], &b = mesh_.vertices[t[1]], &c = mesh_.vertices[t[2]];
    const double h = std::min({sizes_[t[0]], sizes_[t[1]], sizes_[t[2]]});
    n += 0.5 * norm(cross(b - a, c - a)) / (ideal * h * h);
  }
  return static_cast<std::size_t>(std::ceil(n));
}

}  // namespace rdmesh
