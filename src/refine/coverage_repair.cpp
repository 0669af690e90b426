// The coverage repair and the surface samples (see coverage_repair.h).

#include "refine/coverage_repair.h"

#include <algorithm>

#include "grid_key.h"
#include "refine/refiner.h"

namespace rdmesh::refine {

void CoverageRepair::make_samples_ahead() {
  samples_ahead_ = std::async(std::launch::async, [this] {
    return host_.oracle().surface_samples(kSampleSpacing * host_.criteria().facet_size);
  });
}

const std::vector<Vec3>& CoverageRepair::samples() {
  if (!samples_.empty()) return samples_;
  // Samples every ε/2: with every sample within ε of a vertex, every point of S is within
  // ε(1 + 1/(2√3)) ≈ 1.29ε of one (a mesh oracle's grid puts each point of S within
  // spacing/√3 of a sample). A finer grid costs more than the meshing on coarse inputs.
  samples_ = samples_ahead_.valid()
                 ? samples_ahead_.get()
                 : host_.oracle().surface_samples(kSampleSpacing * host_.criteria().facet_size);
  all_uncovered_ = true;  // uncovered_ is every sample, not listed (see step)
  return samples_;
}

bool CoverageRepair::step() {
  samples();
  Triangulation& tri = host_.tri();
  Delaunay& dt = tri.dt();
  const double sq_size = host_.rules().size().sq_size();
  // Inserting points only brings vertices closer: a sample once within ε of a vertex
  // stays so, and only the others are looked at again.
  struct Far {
    double sq_distance;
    std::size_t sample;
    Vertex_handle nearest;
  };
  // The first time, every sample is looked at: when there are more samples than
  // vertices, those within ε of a vertex are found from the vertices' side instead,
  // through a grid of the vertices (the same test, squared distance ≤ ε², as below), and
  // only the others are listed and go on.
  if (all_uncovered_) {
    all_uncovered_ = false;
    std::vector<char> near;
    const bool marked = samples_.size() > tri.named();
    if (marked) mark_samples_near_vertices(near);
    uncovered_.clear();
    for (std::uint32_t k = 0; k < samples_.size(); ++k)
      if (!marked || !near[k]) uncovered_.push_back(k);
  }
  std::vector<Far> far;
  Cell_handle hint;
  for (const std::uint32_t k : uncovered_) {
    const Point p = to_point(samples_[k]);
    // Consecutive samples are close to each other: the last cell is a good start. A vertex
    // of the cell containing p within ε settles it without a nearest-vertex search.
    hint = dt.locate(p, hint);
    bool covered = false;
    for (int j = 0; j < 4 && !covered; ++j)
      covered = !dt.is_infinite(hint->vertex(j)) &&
                CGAL::squared_distance(hint->vertex(j)->point(), p) <= sq_size;
    if (covered) continue;
    const Vertex_handle nearest = dt.nearest_vertex(p, hint);
    const double sq = CGAL::squared_distance(nearest->point(), p);
    if (sq > sq_size) far.push_back({sq, k, nearest});
  }
  uncovered_.clear();
  for (const Far& f : far) uncovered_.push_back(static_cast<std::uint32_t>(f.sample));
  std::sort(far.begin(), far.end(), [](const Far& x, const Far& y) {
    return x.sq_distance != y.sq_distance ? x.sq_distance > y.sq_distance : x.sample < y.sample;
  });
  bool inserted = false;
  for (const Far& candidate : far) {
    const std::size_t k = candidate.sample;
    const Point p = to_point(samples_[k]);
    const Vertex_handle near = dt.nearest_vertex(p, candidate.nearest->cell());
    if (CGAL::squared_distance(near->point(), p) <= sq_size) continue;
    if (!host_.budget_left()) return true;
    inserted |= host_.insert(samples_[k], near->cell(), Reason::Coverage);
  }
  return inserted;
}

// Marks (near[k] = 1) every sample k within ε of a vertex (squared distance ≤ ε²),
// looking from each sample at the vertices in the grid cells around it: cells of side ε,
// or coarser where the box is too large for the keys (grid_key.h), so that the vertices
// within ε of a sample lie in its cell's column and the eight around it, one cell up or
// down. The grid lives only during the call.
void CoverageRepair::mark_samples_near_vertices(std::vector<char>& near) {
  const Triangulation& tri = host_.tri();
  const double sq_size = host_.rules().size().sq_size();
  const GridKey grid(host_.facets().clip_box(), host_.criteria().facet_size);
  // The vertices sorted by cell, and where each cell's run starts in that order (one
  // entry per non-empty cell, searched by bisection). There are several times fewer
  // vertices than samples, so this grid is the small one.
  std::vector<std::pair<std::uint64_t, Vec3>> vertices(tri.named());
  for (std::uint32_t k = 0; k < tri.named(); ++k) {
    const Vec3 p = to_vec(tri.vertex(k)->point());
    vertices[k] = {grid(p), p};
  }
  // (Which of a cell's vertices comes first does not matter: any one within ε will do.)
  std::sort(vertices.begin(), vertices.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::pair<std::uint64_t, std::uint32_t>> runs;  // (cell key, first position)
  for (std::uint32_t j = 0; j < vertices.size(); ++j)
    if (runs.empty() || runs.back().first != vertices[j].first) runs.emplace_back(vertices[j].first, j);
  near.assign(samples_.size(), 0);
  const auto within = [&](const Vec3& s, const Vec3& v) {
    return CGAL::squared_distance(to_point(s), to_point(v)) <= sq_size;
  };
  // The position in `vertices` of a vertex within ε of s, or npos. The three cells of a
  // column (x, y, z-1..z+1) have consecutive keys, so one bisection finds them; the
  // sample's own column first.
  constexpr std::size_t npos = ~std::size_t{0};
  const auto find_near = [&](const Vec3& s) {
    const auto c = grid.at(s);
    for (const auto& [dx, dy] : {std::pair{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1},
                                {-1, 1}, {1, -1}, {1, 1}}) {
      if (c[0] + dx < 0 || c[1] + dy < 0) continue;
      const std::uint64_t first =
          GridKey::pack(c[0] + dx, c[1] + dy, std::max<std::int64_t>(c[2] - 1, 0));
      const std::uint64_t last = GridKey::pack(c[0] + dx, c[1] + dy, c[2] + 1);
      auto it = std::lower_bound(
          runs.begin(), runs.end(), first,
          [](const std::pair<std::uint64_t, std::uint32_t>& r, std::uint64_t x) { return r.first < x; });
      for (; it != runs.end() && it->first <= last; ++it) {
        const std::size_t end = it + 1 == runs.end() ? vertices.size() : (it + 1)->second;
        for (std::size_t j = it->second; j < end; ++j)
          if (within(s, vertices[j].second)) return j;
      }
    }
    return npos;
  };
  // Whether a sample is marked depends on it and the vertices only, so chunks of samples
  // can be done in any order, on any thread. Consecutive samples are close (a mesh
  // oracle lists them triangle by triangle), so the vertex that covered the last one is
  // tried first.
  constexpr std::size_t kChunk = 4096;
  host_.in_parallel((samples_.size() + kChunk - 1) / kChunk, 1, [&](std::size_t chunk) {
    std::size_t last = npos;
    const std::size_t end = std::min(samples_.size(), (chunk + 1) * kChunk);
    for (std::size_t k = chunk * kChunk; k < end; ++k) {
      const Vec3& s = samples_[k];
      if (last != npos && within(s, vertices[last].second)) {
        near[k] = 1;
        continue;
      }
      const std::size_t j = find_near(s);
      if (j == npos) continue;
      near[k] = 1;
      last = j;
    }
  });
}

}  // namespace rdmesh::refine
