#include "rdmesh/oracle.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace rdmesh {

int SurfaceTopology::orientation_of(const ComponentTopology& c) {
  if (std::abs(c.signed_volume) < kFlatVolume * std::pow(c.area, 1.5)) return 0;
  return c.signed_volume > 0.0 ? 1 : -1;
}

SurfaceTopology SurfaceTopology::of(const MeshTopology& mesh) {
  SurfaceTopology t;
  bool open = false;
  for (const ComponentTopology& c : mesh.components) {
    t.component_genus.push_back(c.genus());
    t.component_orientation.push_back(c.border_loops > 0 ? 0 : orientation_of(c));
    t.component_border_loops.push_back(static_cast<int>(c.border_loops));
    open |= c.border_loops > 0;
  }
  if (!open) t.component_border_loops.clear();  // every component closed
  return t;
}

bool SurfaceTopology::matched_by(const MeshTopology& mesh) const {
  if (mesh.components.size() != component_genus.size()) return false;
  const bool oriented = component_orientation.size() == component_genus.size();
  // Per genus: components in all, S's facing out and in; the mesh's facing out and in.
  struct Count {
    std::size_t all = 0, out = 0, in = 0;
  };
  const bool loops = component_border_loops.size() == component_genus.size();
  std::map<std::pair<int, int>, std::array<Count, 2>> counts;  // by (genus, border loops)
  for (std::size_t k = 0; k < component_genus.size(); ++k) {
    Count& c = counts[{component_genus[k], loops ? component_border_loops[k] : 0}][0];
    ++c.all;
    if (oriented && component_orientation[k] > 0) ++c.out;
    if (oriented && component_orientation[k] < 0) ++c.in;
  }
  for (const ComponentTopology& m : mesh.components) {
    Count& c = counts[{m.genus(), static_cast<int>(m.border_loops)}][1];
    ++c.all;
    if (m.signed_volume > 0.0) ++c.out;
    if (m.signed_volume < 0.0) ++c.in;
  }
  return std::all_of(counts.begin(), counts.end(), [&](const auto& entry) {
    const auto& [s, m] = entry.second;
    return s.all == m.all && (!oriented || (m.out >= s.out && m.in >= s.in));
  });
}

std::optional<SurfaceHit> SurfaceOracle::first_hit(const Segment3& segment) const {
  std::vector<SurfaceHit> hits;
  all_hits(segment, hits);
  if (hits.empty()) return std::nullopt;
  return hits.front();
}

void SurfaceOracle::all_crossings(const Segment3& segment, std::vector<SurfaceHit>& hits,
                                  std::vector<char>& on_edge) const {
  all_hits(segment, hits);
  on_edge.assign(hits.size(), 0);
}

std::optional<SurfaceHit> SurfaceOracle::first_hit(const Ray3& ray) const {
  // Any point of S lies in the bounding box, so the ray matters only up to the far side of
  // the box; a margin of 1% of the diagonal keeps hits on the box faces inside the clip.
  const Box3 box = bounding_box();
  const double margin = 0.01 * box.diagonal() + 1e-300;
  const Box3 clip = box.inflated(margin);
  const double len = norm(ray.direction);
  if (!(len > 0.0)) return std::nullopt;
  // Far enough to leave the box from anywhere inside it or before it.
  const double reach = (distance(ray.source, clip.center()) + clip.diagonal()) / len;
  const Segment3 seg{ray.source, ray.point(reach)};
  double t0 = 0.0;
  double t1 = 1.0;
  if (!clip_segment(seg, clip, t0, t1)) return std::nullopt;
  const Segment3 inside{seg.point(t0), seg.point(t1)};
  std::optional<SurfaceHit> hit = first_hit(inside);
  if (hit) hit->t = (t0 + hit->t * (t1 - t0)) * reach;
  return hit;
}

namespace {

class KnownTopologyOracle final : public ForwardingOracle {
 public:
  KnownTopologyOracle(std::unique_ptr<SurfaceOracle> inner, SurfaceTopology topology)
      : ForwardingOracle(*inner), inner_(std::move(inner)), topology_(std::move(topology)) {}
  std::optional<SurfaceTopology> topology() const override { return topology_; }

 private:
  std::unique_ptr<SurfaceOracle> inner_;
  SurfaceTopology topology_;
};

}  // namespace

std::unique_ptr<SurfaceOracle> with_topology(std::unique_ptr<SurfaceOracle> inner,
                                             SurfaceTopology topology) {
  return std::make_unique<KnownTopologyOracle>(std::move(inner), std::move(topology));
}

}  // namespace rdmesh
