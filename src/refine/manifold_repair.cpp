// The manifold repair (see manifold_repair.h).

#include "refine/manifold_repair.h"

#include <algorithm>
#include <numeric>
#include <optional>

#include "refine/refiner.h"

namespace rdmesh::refine {

ManifoldRepair::ManifoldRepair(Refiner& host, const Triangulation& tri, std::size_t estimate)
    : host_(host), tri_(tri), deep_repair_allowance_(std::max<std::size_t>(1000, estimate / 2)) {}

void ManifoldRepair::take_dirty(ManifoldRepair& part,
                                const std::function<std::uint32_t(std::uint32_t)>& renamed) {
  for (; !part.dirty_.empty(); part.dirty_.pop()) dirty_.push(renamed(part.dirty_.top()));
}

// Manifold repair, in CGAL Mesh_3's order: first edges in three or more restricted facets,
// then edges in only one, then vertices whose restricted facets form several fans. Dirty
// vertices are classified first (in id order); the most urgent violation is then repaired
// by inserting the centre of the largest ball among the facets concerned.
bool ManifoldRepair::step() {
  const std::vector<Vertex_handle>& by_id = tri_.by_id();
  // The dirty vertices are classified in parallel (each thread with its own scratch).
  dirty_ids_.clear();
  while (!dirty_.empty()) {
    dirty_ids_.push_back(dirty_.top());
    dirty_.pop();
    by_id[dirty_ids_.back()]->info().dirty = false;
  }
  dirty_kinds_.resize(dirty_ids_.size());
  if (dirty_ids_.size() >= by_id.size() / kBulkLinks) {
    std::vector<std::uint32_t> start;
    HugeVector<LinkPair> edges;
    collect_links(start, edges);
    host_.in_parallel(dirty_ids_.size(), 64, [&](std::size_t k) {
      thread_local std::vector<std::uint32_t> ends;
      thread_local Expected expected;
      const std::uint32_t id = dirty_ids_[k];
      const std::span<const LinkPair> link(edges.data() + start[id], start[id + 1] - start[id]);
      expected_at(id, expected);
      dirty_kinds_[k] = link_defect(link, ends, expected).first;
    });
  } else {
    const bool concurrent = host_.concurrent();
    host_.in_parallel(dirty_ids_.size(), 64, [&](std::size_t k) {
      thread_local LinkScratch scratch;
      dirty_kinds_[k] = violation(by_id[dirty_ids_[k]], scratch, concurrent).kind;
    });
  }
  for (std::size_t k = 0; k < dirty_ids_.size(); ++k)
    if (dirty_kinds_[k] != ViolationKind::None) violations_.push({dirty_kinds_[k], dirty_ids_[k]});
  const double sq_size = host_.rules().size().sq_size();
  while (!violations_.empty()) {
    const auto [kind, id] = violations_.top();
    violations_.pop();
    const Vertex_handle v = by_id[id];
    const Violation now = violation(v);  // may have changed since it was queued
    if (now.kind == ViolationKind::None) continue;
    if (now.kind != kind) {
      violations_.push({now.kind, id});
      continue;
    }
    if (now.kind == ViolationKind::MissingCurveEdge) {
      // A curve edge the patch's facets do not reach: it is split (its balls shrink, and a
      // shorter edge is Delaunay sooner); at the floor it is left, and the output measured.
      if (!host_.budget_left()) return true;
      mark_dirty(v);
      if (split_curve_edge(id, now.facet.a)) return true;
      ++host_.stats().manifold_repairs_abandoned;
      continue;
    }
    const LinkEdge& worst = now.facet;
    const bool deep = worst.sq_radius < kDeepRepair * kDeepRepair * sq_size;
    if (worst.sq_radius < kManifoldFloor * kManifoldFloor * sq_size ||
        (deep && deep_repairs_ >= deep_repair_allowance_)) {
      // Below the floor the repair is not resolving a feature of S but chasing one that
      // has none at any scale (a sharp blade): leave the vertex; the output is measured.
      ++host_.stats().manifold_repairs_abandoned;
      continue;
    }
    const FacetFrame f = host_.facets().frame(worst.cell, worst.index);
    const DualResult d = host_.examine(worst.cell, worst.index, f);
    if (!d.restricted) continue;  // cannot happen: the stored state says restricted
    if (!host_.budget_left()) return true;
    mark_dirty(v);  // re-check after the repair
    const Vec3 point = repair_point(v, worst, d);
    if (deep) ++deep_repairs_;
    if (host_.insert(point, worst.cell, Reason::Manifold))
      host_.protection().insert_mirror(point, worst.sq_radius);
    return true;
  }
  return false;
}

// Reads the triangulation only; concurrent: several threads may classify vertices at
// once, each with its own scratch. The result does not depend on the order in which the
// cells around v are found (the link is sorted, ties are broken by ids).
ManifoldRepair::Violation ManifoldRepair::violation(Vertex_handle v, LinkScratch& scratch,
                                                    bool concurrent) const {
  std::vector<LinkEdge>& link = scratch.link;
  std::vector<std::uint32_t>& ends = scratch.ends;
  link.clear();
  host_.facets().for_each_around(v, scratch.cells, concurrent, [&](Cell_handle c, int i, int iv) {
    std::array<std::uint32_t, 2> other{};
    int k = 0;
    for (int j = 0; j < 4; ++j)
      if (j != i && j != iv) other[k++] = c->vertex(j)->info().id;
    link.push_back({std::min(other[0], other[1]), std::max(other[0], other[1]), c, i,
                    c->ball_sq_radius[i]});
  });
  expected_at(v->info().id, scratch.expected);
  if (link.empty() && scratch.expected.curve.empty()) return {};
  // A canonical order, so that sums over the link do not depend on the cells' layout.
  std::sort(link.begin(), link.end(), [](const LinkEdge& x, const LinkEdge& y) {
    return std::tie(x.a, x.b) < std::tie(y.a, y.b);
  });
  // Largest ball first, ties by ids: the choice never depends on memory layout.
  auto larger = [](const LinkEdge& x, const LinkEdge& y) {
    if (x.sq_radius != y.sq_radius) return x.sq_radius > y.sq_radius;
    return std::tie(x.a, x.b) < std::tie(y.a, y.b);
  };
  const auto [kind, w] = link_defect(link, ends, scratch.expected);
  if (kind == ViolationKind::None) return {};
  if (kind == ViolationKind::MissingCurveEdge) return {kind, {w, w, Cell_handle(), 0, 0.0}};
  if (kind == ViolationKind::SeveralFans)
    return {kind, *std::min_element(link.begin(), link.end(), larger)};
  std::optional<LinkEdge> best;
  for (const LinkEdge& e : link)
    if ((e.a == w || e.b == w) && (!best || larger(e, *best))) best = e;
  return {kind, *best};
}

void ManifoldRepair::expected_at(std::uint32_t v, Expected& expected) const {
  expected.curve.clear();
  const PatchState* patch = host_.patch();
  if (!patch || !patch->is_sample(v)) return;
  thread_local std::vector<std::pair<std::uint32_t, int>> next;
  patch->curves->neighbours(patch->patch, patch->sample_of[v], next);
  for (const auto& [s, sides] : next)
    if (patch->has_sample(s)) expected.curve.emplace_back(patch->vertex_of[s]->info().id, sides);
  std::sort(expected.curve.begin(), expected.curve.end());
}

bool ManifoldRepair::split_curve_edge(std::uint32_t v, std::uint32_t w) {
  PatchState& patch = *host_.patch();
  const std::vector<FeatureCurves::Edge> edges =
      patch.curves->edges_between(patch.patch, patch.sample(v), patch.sample(w));
  bool split = false;
  for (const FeatureCurves::Edge& e : edges) split |= patch.split(e);
  return split;
}

// What is wrong with a vertex's link, given as its edges (a, b) (the two other vertices of
// each restricted facet through it), in any order: an edge of the link's vertex w in more
// facets than `expected` says (two, or a curve edge's sides) or in fewer (the first such w
// by id), a curve edge in none (its other end w), several fans, or nothing.
template <class Edges>
std::pair<ManifoldRepair::ViolationKind, std::uint32_t> ManifoldRepair::link_defect(
    const Edges& link, std::vector<std::uint32_t>& ends, const Expected& expected) {
  if (link.empty()) {
    if (!expected.curve.empty()) return {ViolationKind::MissingCurveEdge, expected.curve.front().first};
    return {ViolationKind::None, 0};
  }
  // Fans: connected components of the link (facets sharing an edge through v).
  ends.clear();
  for (const auto& e : link) {
    ends.push_back(e.a);
    ends.push_back(e.b);
  }
  std::sort(ends.begin(), ends.end());
  // Degrees of the link vertices: each must be 2 (an edge in exactly two facets), or for a
  // curve edge the patch's sides along it.
  std::size_t names = 0;
  for (std::size_t i = 0; i < ends.size();) {
    std::size_t j = i;
    while (j < ends.size() && ends[j] == ends[i]) ++j;
    const std::size_t want = expected.curve.empty() ? 2 : static_cast<std::size_t>(expected.of(ends[i]));
    if (j - i != want)
      return {j - i > want ? ViolationKind::SingularEdge : ViolationKind::BorderEdge, ends[i]};
    ++names;
    i = j;
  }
  for (const auto& [w, n] : expected.curve)
    if (!std::binary_search(ends.begin(), ends.end(), w)) return {ViolationKind::MissingCurveEdge, w};
  // Every link vertex has degree 2: the link is a union of cycles; it must be one. Each
  // name appears twice in `ends`: its slot is its rank among the distinct names.
  std::vector<std::size_t> parent(names);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  // (With curve edges, whose ends appear once or twice, the rank among the distinct names.)
  thread_local std::vector<std::uint32_t> distinct;
  if (!expected.curve.empty()) {
    distinct.assign(ends.begin(), ends.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  }
  auto slot = [&](std::uint32_t id) {
    if (!expected.curve.empty())
      return static_cast<std::size_t>(std::lower_bound(distinct.begin(), distinct.end(), id) -
                                      distinct.begin());
    return static_cast<std::size_t>(std::lower_bound(ends.begin(), ends.end(), id) -
                                    ends.begin()) / 2;
  };
  std::size_t fans = names;
  for (const auto& e : link) {
    const std::size_t a = find(slot(e.a)), b = find(slot(e.b));
    if (a != b) {
      parent[std::max(a, b)] = std::min(a, b);
      --fans;
    }
  }
  return {fans == 1 ? ViolationKind::None : ViolationKind::SeveralFans, 0};
}

// The links of every vertex from one pass over the cells in memory order, for a check
// that classifies most vertices (the one after refinement classifies them all: a walk
// around each vertex reaches its cells out of order). The same facets as
// RestrictedFacets::for_each_around: each restricted facet once, through its owner, in the
// link of each of its finite vertices. Vertex id k's edges: edges[start[k]..start[k+1]).
void ManifoldRepair::collect_links(std::vector<std::uint32_t>& start, HugeVector<LinkPair>& edges) {
  static constexpr std::uint32_t kNoId = std::numeric_limits<std::uint32_t>::max();
  const RestrictedFacets& facets = host_.facets();
  const std::size_t vertices = tri_.named();
  // The facets' vertex ids (kNoId for the infinite vertex), read on the refiner's threads.
  HugeVector<std::pair<Cell_handle, int>> listed;
  listed.reserve(facets.estimate(vertices));
  facets.for_each([&](Cell_handle c, int i) { listed.emplace_back(c, i); });
  HugeVector<std::array<std::uint32_t, 3>> triangles(listed.size());
  host_.in_parallel(listed.size(), 1024, [&](std::size_t f) {
    const auto [c, i] = listed[f];
    for (int j = 0, k = 0; j < 4; ++j)
      if (j != i) triangles[f][k++] = tri_.is_infinite(c->vertex(j)) ? kNoId : c->vertex(j)->info().id;
  });
  start.assign(vertices + 1, 0);
  for (const auto& f : triangles)
    for (const std::uint32_t u : f)
      if (u != kNoId) ++start[u + 1];
  for (std::size_t k = 0; k < vertices; ++k) start[k + 1] += start[k];
  edges.resize(start.back());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (const auto& f : triangles)
    for (int j = 0; j < 3; ++j) {
      if (f[j] == kNoId) continue;
      // The infinite vertex by its info().id, as the walk names it: both paths give the
      // same links.
      const std::uint32_t x = f[(j + 1) % 3] == kNoId ? tri_.infinite_id() : f[(j + 1) % 3];
      const std::uint32_t y = f[(j + 2) % 3] == kNoId ? tri_.infinite_id() : f[(j + 2) % 3];
      edges[fill[f[j]]++] = {std::min(x, y), std::max(x, y)};
    }
}

// Where to insert to repair a violation at v (link_ describes v's facets).
//
// Near a sharp blade (two sheets of S meeting at a dihedral angle below 90 degrees), a
// sample v on one sheet is nearer to part of the other sheet than any sample there: v's
// restricted Voronoi region has a second piece, the "shadow", and v gets a second fan of
// facets whose ball centres lie on the other sheet. Inserting a corner of the shadow (a
// ball centre) shrinks it but leaves a smaller shadow, at every scale; inserting the
// point of the other sheet nearest to the shadow's middle gives v a mirror partner that
// takes the whole shadow, and whose own shadow v covers. So: when v has several fans and
// one of them faces away from v's own normal, insert the surface point nearest to the
// centroid of that fan's ball centres; otherwise the centre of the largest ball.
Vec3 ManifoldRepair::repair_point(Vertex_handle v, const LinkEdge& largest,
                                  const DualResult& largest_dual) {
  const SurfaceOracle& oracle = host_.oracle();
  const Vec3 pv = to_vec(v->point());
  // Only near a sharp crease: elsewhere (two sheets close together across a thin gap)
  // the other sheet needs samples at the gap's scale, which the largest ball gives.
  if (!oracle.nearest_sharp_crease_point(pv, 4.0 * std::sqrt(largest.sq_radius)))
    return largest_dual.center;
  const Vec3 nv = oracle.closest_point(pv).normal;
  Vec3 sum;
  std::size_t count = 0;
  double min_sq_radius = kInfinity;
  for (const LinkEdge& e : link_.link) {
    const FacetFrame f = host_.facets().frame(e.cell, e.index);
    const DualResult d = host_.examine(e.cell, e.index, f);
    if (!d.restricted) continue;
    min_sq_radius = std::min(min_sq_radius, d.sq_radius);
    // cos 60°: a ball centre whose normal deviates more is on another sheet.
    if (dot(d.normal, nv) < 0.5) {
      sum = sum + d.center;
      ++count;
    }
  }
  if (count == 0 || count == link_.link.size()) return largest_dual.center;
  const Vec3 target = oracle.closest_point(sum / static_cast<double>(count)).point;
  const Vertex_handle near = tri_.dt().nearest_vertex(to_point(target), largest.cell);
  // A point on top of an existing vertex repairs nothing: fall back on the largest ball.
  if (squared_distance(to_vec(near->point()), target) < 1e-6 * min_sq_radius)
    return largest_dual.center;
  ++host_.stats().shadow_repairs;
  return target;
}

}  // namespace rdmesh::refine
