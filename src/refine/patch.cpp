// A patch's samples in its refiner (see patch.h).

#include <sstream>

#include "refine/refiner.h"

namespace rdmesh::refine {

// A patch's first sample: the oracle's initial points outside the curves' protecting balls,
// then the samples of the curves along the patch; a flat patch (its points coplanar) gets
// two vertices far off its plane on either side, so that the triangulation spans a volume.
// Those are never in a restricted facet: every point of the patch is nearer to a sample of
// it (within the patch's diagonal) than to them (ten diagonals off).
void PatchSampling::first_sample(Refiner& r) {
  PatchState* patch_ = r.patch_;
  Triangulation& tri_ = r.tri_;
  const SurfaceOracle& oracle_ = r.oracle_;
  const Options& options_ = r.options_;
  RefinementStats& stats_ = r.stats_;
  const std::vector<Vec3> points =
      oracle_.initial_points(options_.initial_points_per_component, options_.seed);
  Delaunay& dt = tri_.dt();
  Cell_handle hint;
  const auto add = [&](const Vec3& p) -> Vertex_handle {
    const std::size_t before = dt.number_of_vertices();
    const Vertex_handle v = dt.insert(to_point(p), hint);
    if (dt.number_of_vertices() != before) tri_.name_next(v);
    hint = v->cell();
    return v;
  };
  for (const Vec3& p : points)
    if (!patch_->curves->protecting(patch_->patch, p)) add(p);
  for (const std::uint32_t s : patch_->curves->patch_samples(patch_->patch)) {
    const Vertex_handle v = add(patch_->curves->point(s));
    patch_->record(v->info().id, s, v);
    ++stats_.by_curve;
  }
  if (dt.dimension() == 2) {
    std::vector<Vec3> flat;
    flat.reserve(tri_.by_id().size());
    for (const Vertex_handle w : tri_.by_id()) flat.push_back(to_vec(w->point()));
    for (const Vec3& far : far_points_off_plane(flat, oracle_.bounding_box())) {
      const Vertex_handle v = add(far);
      patch_->record(v->info().id, PatchState::kFar, v);
    }
  }
  stats_.initial_points = tri_.named();
  if (dt.dimension() < 3) {
    std::ostringstream msg;
    msg << "the first sample of patch " << patch_->patch << " (" << tri_.named()
        << " points) spans no plane: the patch is degenerate";
    throw InvalidInputError(msg.str());
  }
  for (auto it = dt.finite_facets_begin(); it != dt.finite_facets_end(); ++it)
    r.examine_and_queue(it->first, it->second);
  if (r.criteria_.manifold)
    for (Vertex_handle v : tri_.by_id()) r.manifold_.mark_dirty(v);
}

void PatchSampling::insert_sample(Refiner& r, std::uint32_t s) {
  PatchState* patch_ = r.patch_;
  Triangulation& tri_ = r.tri_;
  if (patch_->has_sample(s)) return;
  const Vec3& p = patch_->curves->point(s);
  // A neighbour along the curve that is here already is the hint.
  Cell_handle hint = tri_.by_id().back()->cell();
  std::vector<std::pair<std::uint32_t, int>> next;
  patch_->curves->neighbours(patch_->patch, s, next);
  for (const auto& [n, sides] : next)
    if (patch_->has_sample(n)) {
      hint = patch_->vertex_of[n]->cell();
      break;
    }
  const Point point = to_point(p);
  Delaunay::Locate_type lt;
  int li, lj;
  const Cell_handle start = tri_.dt().locate(point, lt, li, lj, hint);
  if (lt == Delaunay::VERTEX) {  // a vertex there already: it is the sample
    const Vertex_handle v = start->vertex(li);
    patch_->record(v->info().id, s, v);
    return;
  }
  tri_.find_conflicts<false>(point, start);
  r.fill_hole(point, Reason::Curve);
  const Vertex_handle v = tri_.by_id().back();
  patch_->record(v->info().id, s, v);
}

}  // namespace rdmesh::refine
