#pragma once
// The manifold repair: every vertex's restricted facets must form one disk, every
// restricted edge lie in exactly two facets. Vertices whose facets changed are marked
// dirty as the refinement goes; once the queue is empty they are classified (in CGAL
// Mesh_3's order of urgency: edges in three or more facets, edges in one, several fans)
// and the most urgent violation is repaired by an insertion.
//
// Owns: the dirty vertices, the queued violations, the link scratch, the count of deep
// repairs. May not touch: the queue of bad facets or the criteria; it inserts through the
// driver (Refiner::insert).

#include <cstdint>
#include <functional>
#include <queue>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

#include "page_arena.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

class Refiner;
struct DualResult;

class ManifoldRepair {
 public:
  // Manifold repairs refine balls down to ε/2^20: thin gaps and short blades need little
  // depth, but a spike or a corner where sharp creases meet can need balls of ε/1000 and
  // less before the link of the vertex there is one disc (femur at 1%: down to about
  // ε/3e5 at a four-faced spike whose creases are 63-72 degrees). A violation that persists
  // below the floor is abandoned, and the result says so. At a long blade the repair refines
  // the whole crease towards the floor, so repairs below ε/64 ("deep") are limited to half
  // the estimated vertex count (at least 1000); beyond, deep violations are abandoned too.
  static constexpr double kManifoldFloor = 1.0 / 1048576.0;
  static constexpr double kDeepRepair = 1.0 / 64.0;
  // A check with at least 1/kBulkLinks of the vertices dirty collects every link in one
  // pass over the cells (collect_links) instead of walking around each dirty vertex.
  static constexpr std::size_t kBulkLinks = 8;

  ManifoldRepair(Refiner& host, const Triangulation& tri, std::size_t estimate);

  // A vertex whose restricted facets changed, to be checked.
  void mark_dirty(Vertex_handle u) {
    if (tri_.is_infinite(u) || u->info().dirty) return;
    u->info().dirty = true;
    dirty_.push(u->info().id);
  }
  // A part of a split's dirty vertices, under their names after the split.
  void take_dirty(ManifoldRepair& part, const std::function<std::uint32_t(std::uint32_t)>& renamed);

  // Classifies the dirty vertices and repairs the most urgent violation by an insertion.
  // True when something was inserted (or the budget stopped the run).
  bool step();

 private:
  // One restricted facet incident to a vertex, as seen in its link.
  struct LinkEdge {
    std::uint32_t a, b;  // ids of the two other vertices
    Cell_handle cell;
    int index;
    double sq_radius;
  };
  // What is wrong at a vertex, most urgent first, and the facet to refine for it.
  // MissingCurveEdge (patch mode): a curve edge along the patch in none of its facets.
  enum class ViolationKind { SingularEdge = 0, BorderEdge = 1, MissingCurveEdge = 2, SeveralFans = 3, None = 4 };
  struct Violation {
    ViolationKind kind = ViolationKind::None;
    LinkEdge facet{};
  };
  struct QueuedViolation {
    ViolationKind kind;
    std::uint32_t vertex;
    bool operator>(const QueuedViolation& o) const {
      return std::tie(kind, vertex) > std::tie(o.kind, o.vertex);
    }
  };
  // The facets each edge (v, w) must have: 2, or in patch mode the patch's sides along a
  // curve edge; and the curve edges at v that must be there. A vertex's own scratch.
  struct Expected {
    std::vector<std::pair<std::uint32_t, int>> curve;  // (vertex id, facets), ascending
    int of(std::uint32_t w) const {
      for (const auto& [id, n] : curve)
        if (id == w) return n;
      return 2;
    }
  };
  // The scratch of violation(): the link of the vertex and its ends.
  struct LinkScratch {
    std::vector<Cell_handle> cells;
    std::vector<LinkEdge> link;  // sorted by (a, b)
    std::vector<std::uint32_t> ends;
    Expected expected;
  };
  struct LinkPair {
    std::uint32_t a, b;
  };

  Violation violation(Vertex_handle v) { return violation(v, link_, false); }
  Violation violation(Vertex_handle v, LinkScratch& scratch, bool concurrent) const;
  // Fills `expected` for vertex id v (empty outside patch mode, or off the curves).
  void expected_at(std::uint32_t v, Expected& expected) const;
  template <class Edges>
  static std::pair<ViolationKind, std::uint32_t> link_defect(const Edges& link,
                                                             std::vector<std::uint32_t>& ends,
                                                             const Expected& expected);
  // Splits the curve edge (v, w) (patch mode); true when it was split.
  bool split_curve_edge(std::uint32_t v, std::uint32_t w);
  void collect_links(std::vector<std::uint32_t>& start, HugeVector<LinkPair>& edges);
  Vec3 repair_point(Vertex_handle v, const LinkEdge& largest, const DualResult& largest_dual);

  Refiner& host_;
  const Triangulation& tri_;
  std::priority_queue<std::uint32_t, std::vector<std::uint32_t>, std::greater<>> dirty_;
  std::priority_queue<QueuedViolation, std::vector<QueuedViolation>, std::greater<>> violations_;
  LinkScratch link_;  // the last vertex violation(v) looked at
  std::vector<std::uint32_t> dirty_ids_;
  std::vector<ViolationKind> dirty_kinds_;
  std::size_t deep_repairs_ = 0;
  std::size_t deep_repair_allowance_ = 0;
};

}  // namespace rdmesh::refine
