// Protected creases and mirrors (see protection.h).

#include "refine/protection.h"

#include <cmath>

#include "refine/refiner.h"

namespace rdmesh::refine {

void Protection::protect(std::vector<std::vector<Vec3>> creases) {
  own_.emplace(std::move(creases), kCreaseSpacing * size_, kProtectionRatio);
  creases_ = &*own_;
}

std::vector<Vec3> Protection::initial_points() {
  return own_ ? own_->initial_points() : std::vector<Vec3>();
}

void Protection::insert_samples(const std::vector<Vec3>& points) {
  if (points.empty()) return;
  Triangulation& tri = host_.tri();
  Cell_handle hint = tri.by_id().back()->cell();
  for (const Vec3& p : points) {
    host_.insert_crease_point(p, hint);
    hint = tri.by_id().back()->cell();
  }
}

bool Protection::split_near(const Vec3& p, std::int64_t k, Cell_handle hint) {
  const std::vector<Vec3> points = own_->split_around(p, k, kCreaseFloor * size_);
  Triangulation& tri = host_.tri();
  for (const Vec3& q : points) {
    if (!host_.budget_left()) return true;
    host_.insert_crease_point(q, hint);
    hint = tri.by_id().back()->cell();
    ++host_.stats().crease_splits;
  }
  return !points.empty();
}

void Protection::insert_mirror(const Vec3& p, double sq_radius) {
  const std::optional<Vec3> m = host_.oracle().mirror_across_sharp_crease(p, std::sqrt(sq_radius));
  if (!m || !is_finite(*m)) return;
  PartState& part = host_.part();
  if (part.active()) {  // left to the parent, after the split
    deferred_.push_back({*m, sq_radius, part.new_vertices.back()});
    return;
  }
  insert_mirror_point(*m, sq_radius, host_.tri().by_id().back()->cell());  // p's vertex, just inserted
}

void Protection::insert_deferred_mirrors(const Protection& part) {
  for (const DeferredMirror& m : part.deferred_) insert_mirror_point(m.point, m.sq_radius, m.next_to->cell());
}

void Protection::insert_mirror_point(const Vec3& m, double sq_radius, Cell_handle hint) {
  const Vertex_handle near = host_.tri().dt().nearest_vertex(to_point(m), hint);
  if (squared_distance(to_vec(near->point()), m) < kMirrorGap * kMirrorGap * sq_radius) return;
  if (!host_.budget_left()) return;
  host_.insert(m, near->cell(), Reason::Mirror);
}

}  // namespace rdmesh::refine
