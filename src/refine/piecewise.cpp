// Piecewise-smooth surfaces: one refiner per patch, the feature curves shared (see
// mesh_surface.h's mesh_piecewise_smooth, patch.h and feature_curves.h).
//
// Each patch is meshed as a restricted Delaunay triangulation of its own sample, against an
// oracle of its own triangles: a Voronoi cell of one patch never reaches across a curve to
// another, whatever the angle between them, so no facet joins two patches and no mirror is
// needed at a sharp blade. What the patches share is the curves: their samples are in every
// patch along them, and a split made for one patch is inserted into all of them. The
// patches are refined in turn, then again those that a later patch's splits reached, until
// none changes: the output depends on the patches' order only, never on the threads.

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>

#include "feature_curves.h"
#include "rdmesh/certify.h"
#include "rdmesh/errors.h"
#include "rdmesh/feature_measures.h"
#include "rdmesh/mesh_surface.h"
#include "refine/hausdorff_repair.h"
#include "refine/refiner.h"

namespace rdmesh {

namespace {

using refine::PatchState;
using refine::Refiner;
using refine::Snapshot;

// Passes of the repair of facets two patches both take (see mesh_piecewise_smooth).
constexpr int kDuplicatePasses = 4;

// The patches' meshes joined: each curve sample one vertex, the facets labelled by patch,
// in a canonical order (each triangle from its smallest index, triangles sorted).
struct Joined {
  TriangleMesh mesh;
  std::vector<std::uint32_t> facet_patch;
  std::vector<std::uint32_t> facet_in_patch;  // by facet: its index in its patch's snapshot
  std::vector<std::uint32_t> vertex_of_sample;  // by sample: its output vertex, or kNone
};

Joined join(const std::vector<Snapshot>& snaps, const std::vector<PatchState>& states,
            std::size_t samples) {
  Joined out;
  out.vertex_of_sample.assign(samples, PatchState::kNone);
  // Three vertices, the patch and the facet's index in the patch's snapshot (never needed to
  // order two facets: one patch has no facet twice).
  std::vector<std::array<std::uint32_t, 5>> facets;
  for (std::uint32_t p = 0; p < snaps.size(); ++p) {
    const Snapshot& snap = snaps[p];
    std::vector<std::uint32_t> global(snap.mesh.vertices.size());
    for (std::size_t k = 0; k < snap.mesh.vertices.size(); ++k) {
      const std::uint32_t id = snap.vertex_ids[k];
      if (states[p].is_sample(id)) {
        std::uint32_t& v = out.vertex_of_sample[states[p].sample_of[id]];
        if (v == PatchState::kNone) {
          v = static_cast<std::uint32_t>(out.mesh.vertices.size());
          out.mesh.vertices.push_back(snap.mesh.vertices[k]);
        }
        global[k] = v;
        continue;
      }
      global[k] = static_cast<std::uint32_t>(out.mesh.vertices.size());
      out.mesh.vertices.push_back(snap.mesh.vertices[k]);
    }
    for (std::uint32_t k = 0; k < snap.mesh.triangles.size(); ++k) {
      const auto& t = snap.mesh.triangles[k];
      std::array<std::uint32_t, 3> v{global[t[0]], global[t[1]], global[t[2]]};
      while (v[0] > v[1] || v[0] > v[2]) v = {v[1], v[2], v[0]};
      facets.push_back({v[0], v[1], v[2], p, k});
    }
  }
  std::sort(facets.begin(), facets.end());
  for (const auto& f : facets) {
    out.mesh.triangles.push_back({f[0], f[1], f[2]});
    out.facet_patch.push_back(f[3]);
    out.facet_in_patch.push_back(f[4]);
  }
  return out;
}

// Each curve as output vertices: its samples in order, cut where one is not an output
// vertex or two consecutive ones are not an output edge (a curve edge the refinement had to
// leave, which the measurements report).
std::vector<std::vector<std::uint32_t>> curve_chains(const FeatureCurves& curves, const Joined& j) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const auto& t : j.mesh.triangles)
    for (int k = 0; k < 3; ++k) edges.emplace_back(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  const auto is_edge = [&](std::uint32_t a, std::uint32_t b) {
    return std::binary_search(edges.begin(), edges.end(), std::pair{std::min(a, b), std::max(a, b)});
  };
  std::vector<std::vector<std::uint32_t>> out;
  for (std::uint32_t c = 0; c < curves.curve_count(); ++c) {
    std::vector<std::uint32_t> chain;
    for (const std::uint32_t s : curves.chain(c)) {
      const std::uint32_t v = j.vertex_of_sample[s];
      if (v == PatchState::kNone || (!chain.empty() && !is_edge(chain.back(), v))) {
        if (chain.size() >= 2) out.push_back(chain);
        chain.clear();
        if (v == PatchState::kNone) continue;
      }
      chain.push_back(v);
    }
    if (chain.size() >= 2) out.push_back(chain);
  }
  return out;
}

void add_stats(RefinementStats& to, const RefinementStats& s) {
  to.initial_points += s.initial_points;
  to.insertions += s.insertions;
  to.by_size += s.by_size;
  to.by_angle += s.by_angle;
  to.by_distance += s.by_distance;
  to.by_manifold += s.by_manifold;
  to.by_coverage += s.by_coverage;
  to.by_topology += s.by_topology;
  to.by_lone += s.by_lone;
  to.by_feature += s.by_feature;
  to.manifold_repairs_abandoned += s.manifold_repairs_abandoned;
  to.shadow_repairs += s.shadow_repairs;
  to.by_mirror += s.by_mirror;
  to.split_parts += s.split_parts;
  to.split_insertions += s.split_insertions;
  to.lone_points += s.lone_points;
  to.crease_vertices += s.crease_vertices;
  to.crease_splits += s.crease_splits;
  to.protected_points_inserted += s.protected_points_inserted;
  to.by_curve += s.by_curve;
  to.by_hausdorff += s.by_hausdorff;
  to.oracle_queries += s.oracle_queries;
  to.oracle_queries_skipped += s.oracle_queries_skipped;
  to.oracle_queries_spared += s.oracle_queries_spared;
}

// The output edges along the input's border curves, (lo, hi), sorted.
std::vector<std::pair<std::uint32_t, std::uint32_t>> border_edges(const FeatureSet& features,
                                                                  const FeatureCurves& curves,
                                                                  const std::vector<std::uint32_t>& vertex_of_sample) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::uint32_t c = 0; c < features.curves.size(); ++c) {
    if (features.curves[c].kind != FeatureCurve::Kind::Border) continue;
    const std::vector<std::uint32_t> chain = curves.chain(c);
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      const std::uint32_t a = vertex_of_sample[chain[k]], b = vertex_of_sample[chain[k + 1]];
      if (a != PatchState::kNone && b != PatchState::kNone) out.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The input's triangles turned over onto their neighbours: each of their edges shared with
// one other triangle (two at least) between normals more than kTurnedOver apart, so that the
// surface folds back onto itself there, flatter than any sample can follow. Their ids.
constexpr double kTurnedOverDeg = 150.0;
std::vector<std::uint32_t> turned_over(const TriangleMesh& input) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> uses;
  for (std::uint32_t t = 0; t < input.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = input.triangles[t][k], b = input.triangles[t][(k + 1) % 3];
      uses[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  const auto normal = [&](std::uint32_t t) {
    const auto& v = input.triangles[t];
    return normalized(cross(input.vertices[v[1]] - input.vertices[v[0]], input.vertices[v[2]] - input.vertices[v[0]]));
  };
  const double cos_turned = std::cos(kTurnedOverDeg * 3.14159265358979323846 / 180.0);
  std::vector<std::uint32_t> out;
  for (std::uint32_t t = 0; t < input.triangles.size(); ++t) {
    int shared = 0, folded = 0;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = input.triangles[t][k], b = input.triangles[t][(k + 1) % 3];
      const auto& at = uses[{std::min(a, b), std::max(a, b)}];
      if (at.size() != 2) continue;
      ++shared;
      folded += dot(normal(t), normal(at[0] == t ? at[1] : at[0])) < cos_turned;
    }
    if (shared >= 2 && folded == shared) out.push_back(t);
  }
  return out;
}

// Where an output that is not a manifold with the input's border is worst, for its reason:
// its edges in one facet off the border curves and in three or more, the most of them
// within `size` of one point (their midpoints counted by cells of that size), and the
// patches of their facets, and the input's triangles turned over there. Empty when there is
// none.
std::string where_not_manifold(const TriangleMesh& mesh, const std::vector<std::uint32_t>& facet_patch,
                               const std::vector<std::pair<std::uint32_t, std::uint32_t>>& border,
                               const TriangleMesh& input, double size) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> facets_of;  // edge -> facets
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
      facets_of[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  std::vector<std::pair<Vec3, const std::vector<std::uint32_t>*>> bad;  // midpoint, facets
  for (const auto& [e, facets] : facets_of) {
    const bool on_border = facets.size() == 1 && std::binary_search(border.begin(), border.end(), e);
    if (facets.size() != 2 && !on_border) bad.emplace_back(0.5 * (mesh.vertices[e.first] + mesh.vertices[e.second]), &facets);
  }
  if (bad.empty()) return {};
  std::map<std::array<long long, 3>, std::size_t> per_cell;
  const auto cell = [&](const Vec3& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor(p.x / size)),
                                    static_cast<long long>(std::floor(p.y / size)),
                                    static_cast<long long>(std::floor(p.z / size))};
  };
  for (const auto& [m, facets] : bad) ++per_cell[cell(m)];
  const auto best = std::max_element(per_cell.begin(), per_cell.end(),
                                     [](const auto& x, const auto& y) { return x.second < y.second; });
  Vec3 centre{};
  std::size_t in_cell = 0;
  for (const auto& [m, facets] : bad)
    if (cell(m) == best->first) centre = centre + m, ++in_cell;
  centre = centre / static_cast<double>(in_cell);
  std::size_t near = 0;
  std::vector<std::uint32_t> patches;
  for (const auto& [m, facets] : bad) {
    if (distance(m, centre) > size) continue;
    ++near;
    for (const std::uint32_t t : *facets) patches.push_back(facet_patch[t]);
  }
  std::sort(patches.begin(), patches.end());
  patches.erase(std::unique(patches.begin(), patches.end()), patches.end());
  std::ostringstream msg;
  msg.precision(4);
  msg << "; " << near << " of the " << bad.size() << " edges in one facet off the border or in three or more lie within "
      << size << " of (" << centre.x << ", " << centre.y << ", " << centre.z << "), on patch" << (patches.size() > 1 ? "es" : "");
  for (std::size_t k = 0; k < patches.size() && k < 8; ++k) msg << (k ? ", " : " ") << patches[k];
  if (patches.size() > 8) msg << ", ...";
  std::size_t turned = 0;
  for (const std::uint32_t t : turned_over(input)) {
    const auto& v = input.triangles[t];
    turned += distance(centre, closest_point_on_triangle(centre, input.vertices[v[0]], input.vertices[v[1]],
                                                         input.vertices[v[2]])) <= size;
  }
  if (turned > 0)
    msg << "; there the input folds back onto itself: " << turned << " of its triangles are turned over onto "
        << "their neighbours (normals more than " << kTurnedOverDeg << " degrees from theirs across every edge)";
  return msg.str();
}

// The Hausdorff loop's host on the patches (hausdorff_repair.h): the output is their joined
// mesh; a facet's point goes to its patch, a point of S to the patch of its triangle.
class PiecewiseHausdorffHost final : public refine::HausdorffHost {
 public:
  PiecewiseHausdorffHost(std::vector<std::unique_ptr<Refiner>>& refiners,
                         const std::vector<PatchState>& states,
                         const std::vector<const SurfaceOracle*>& patches,
                         const FeatureCurves& curves, std::function<void(std::uint32_t)> touched,
                         std::function<bool()> settle, std::function<void(std::uint32_t)> stopped)
      : refiners_(refiners), states_(states), patches_(patches), curves_(curves),
        touched_(std::move(touched)), settle_(std::move(settle)), stopped_(std::move(stopped)) {}

  // A patch without insertions since its last snapshot keeps it (its cells are alive).
  const TriangleMesh& output() override {
    snaps_.resize(refiners_.size());
    taken_at_.resize(refiners_.size(), SIZE_MAX);
    for (std::size_t p = 0; p < refiners_.size(); ++p) {
      Refiner& r = *refiners_[p];
      r.examine_pending();
      if (taken_at_[p] == r.stats().insertions) continue;
      snaps_[p] = r.final_snapshot();
      taken_at_[p] = r.stats().insertions;
    }
    joined_ = join(snaps_, states_, curves_.sample_count());
    return joined_.mesh;
  }
  std::optional<Vec3> ball_center(std::uint32_t facet) override {
    Refiner& r = *refiners_[joined_.facet_patch[facet]];
    const refine::ExtractedFacet& f = snaps_[joined_.facet_patch[facet]].facets[joined_.facet_in_patch[facet]];
    const refine::DualResult d = r.examine(f.cell, f.index, r.facets().frame(f.cell, f.index));
    if (!d.restricted) return std::nullopt;
    return d.center;
  }
  bool insert(const Vec3& p, std::uint32_t facet, std::int64_t surface_triangle) override {
    std::uint32_t patch = joined_.facet_patch[facet];
    refine::Cell_handle hint;
    if (surface_triangle >= 0) {
      // The patch nearest to p (on it, unless p lies on a curve between patches; the first
      // of those then): the whole surface's triangles need not be the features' ones (a
      // feature file's polylines are laid into the latter).
      double best = refine::kInfinity;
      for (std::uint32_t q = 0; q < patches_.size(); ++q) {
        const double d = patches_[q]->closest_point(p).distance;
        if (d < best) best = d, patch = q;
      }
    } else {
      // A vertex of the facet: vertices outlive the insertions, cells do not.
      const Snapshot& snap = snaps_[patch];
      const auto& t = snap.mesh.triangles[joined_.facet_in_patch[facet]];
      hint = refiners_[patch]->tri().vertex(snap.vertex_ids[t[0]])->cell();
    }
    Refiner& r = *refiners_[patch];
    if (!r.budget_left()) {
      stopped_(patch);
      return false;
    }
    r.insert(p, hint, refine::Reason::Hausdorff);
    touched_(patch);
    return true;
  }
  bool refine() override { return settle_(); }

 private:
  std::vector<std::unique_ptr<Refiner>>& refiners_;
  const std::vector<PatchState>& states_;
  const std::vector<const SurfaceOracle*>& patches_;
  const FeatureCurves& curves_;
  std::function<void(std::uint32_t)> touched_;
  std::function<bool()> settle_;
  std::function<void(std::uint32_t)> stopped_;
  std::vector<Snapshot> snaps_;
  std::vector<std::size_t> taken_at_;  // each snapshot's RefinementStats::insertions
  Joined joined_;
};

}  // namespace

Result mesh_piecewise_smooth(const PiecewiseSurface& surface, const Criteria& criteria,
                             const Options& options) {
  validate_criteria(criteria, options.force);
  if (!surface.features || !surface.whole || surface.patches.size() != surface.features->patches.size())
    throw InvalidInputError("mesh_piecewise_smooth: one oracle per patch is needed");
  const FeatureSet& features = *surface.features;
  const SurfaceOracle& whole = *surface.whole;
  const Box3 box = whole.bounding_box();
  if (box.empty() || !(box.diagonal() > 0.0))
    throw InvalidInputError("the surface has an empty or degenerate bounding box");
  // With a size field, its own estimate (each input triangle at its corners' smallest size).
  const std::size_t estimate = criteria.facet_size_field
                                   ? criteria.facet_size_field->estimate_vertex_count()
                                   : estimate_vertex_count(whole.area(), criteria.facet_size);
  const std::size_t budget = options.max_vertices.value_or(default_vertex_budget(estimate));
  if (estimate > budget) {
    std::ostringstream msg;
    msg << "a facet size of " << criteria.facet_size << " needs at least about " << estimate
        << " vertices (surface area " << whole.area() << " / (2.6 × size²)), more than the budget of "
        << budget << "; raise the size or --max-vertices";
    throw CriteriaError(msg.str());
  }
  const auto t_start = std::chrono::steady_clock::now();
  const auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };

  FeatureCurves curves(features, criteria.facet_size, criteria.facet_size_field.get(),
                       criteria.facet_hausdorff ? refine::kHausdorffChord * *criteria.facet_hausdorff : 0.0);
  const std::size_t n = features.patches.size();
  std::vector<PatchState> states(n);
  std::vector<std::unique_ptr<Refiner>> refiners(n);
  std::vector<char> needs(n, 1);
  std::size_t running = n;
  // Progress counts every patch's vertices.
  const auto total = [&] {
    std::size_t v = 0;
    for (const auto& r : refiners)
      if (r) v += r->tri().named();
    return v;
  };
  Options patch_options = options;
  if (options.progress)
    patch_options.progress = [&](const Progress& p) {
      options.progress({total(), p.bad_facets, since()});
    };
  for (std::uint32_t p = 0; p < n; ++p) {
    PatchState& s = states[p];
    s.patch = p;
    s.curves = &curves;
    s.angle_deg = criteria.facet_angle_deg;
    s.vertices = total;
    s.split = [&, p](const FeatureCurves::Edge& e) {
      (void)p;
      const std::vector<std::uint32_t> added = curves.split(e);
      for (const std::uint32_t sample : added)
        for (const std::uint32_t q : curves.sample_patches(sample)) {
          refiners[q]->insert_sample(sample);
          if (q != running) needs[q] = 1;
        }
      return !added.empty();
    };
    refiners[p] = std::make_unique<Refiner>(*surface.patches[p], criteria, patch_options, budget, s);
  }
  for (std::uint32_t p = 0; p < n; ++p) refiners[p]->start();
  const double initial_s = since();
  Status status = Status::Converged;
  std::string reason = "every criterion holds";
  // The patches in turn, then again those that a later patch's splits reached, until none
  // changes.
  const auto refine_rounds = [&] {
    for (bool any = true; any && status == Status::Converged;) {
      any = false;
      for (std::uint32_t p = 0; p < n && status == Status::Converged; ++p) {
        if (!needs[p]) continue;
        needs[p] = 0;
        any = true;
        running = p;
        refiners[p]->refine_more();
        running = n;
        if (refiners[p]->status_now() != Status::Converged) {
          status = refiners[p]->status_now();
          reason = "patch " + std::to_string(p) + ": " + refiners[p]->reason();
          if (status == Status::VertexLimitReached)
            reason += "; the input has " + std::to_string(features.curves.size()) + " feature curves and " +
                      std::to_string(features.corners.size()) +
                      " corners, each resolved by the sample (a scan's noise, or creases turning by "
                      "little more than the feature angle, may be better meshed with a larger "
                      "--features angle or --no-features)";
        }
      }
    }
  };
  // Two patches may each take the same facet of three curve samples (along a curved crease
  // between them, or at a corner they share twice): the curve edges of such a facet are
  // split in both, and the patches refined again, until no facet is taken twice (or the
  // curves reach their floor there).
  const auto settle = [&] {
    refine_rounds();
    for (int pass = 0; pass < kDuplicatePasses && status == Status::Converged; ++pass) {
      std::map<std::array<std::uint32_t, 3>, std::vector<std::uint32_t>> taken;  // samples -> patches
      for (std::uint32_t p = 0; p < n; ++p) {
        refiners[p]->examine_pending();
        refiners[p]->facets().for_each([&](refine::Cell_handle c, int i) {
          std::array<std::uint32_t, 3> key;
          for (int j = 0, k = 0; j < 4; ++j) {
            if (j == i) continue;
            const std::uint32_t id = c->vertex(j)->info().id;
            if (!states[p].is_sample(id)) return;
            key[k++] = states[p].sample_of[id];
          }
          std::sort(key.begin(), key.end());
          taken[key].push_back(p);
        });
      }
      bool split = false;
      for (const auto& [key, patches] : taken) {
        if (patches.size() < 2) continue;
        for (int k = 0; k < 3; ++k)
          for (const FeatureCurves::Edge& e : curves.edges_between(patches[0], key[k], key[(k + 1) % 3]))
            split |= states[patches[0]].split(e);
      }
      if (!split) break;
      std::fill(needs.begin(), needs.end(), 1);
      refine_rounds();
    }
  };
  settle();
  // The Hausdorff target's loop (hausdorff_repair.h), on the patches' joined output.
  std::optional<refine::HausdorffLoop> hausdorff;
  if (criteria.facet_hausdorff && status == Status::Converged) {
    PiecewiseHausdorffHost host(
        refiners, states, surface.patches, curves,
        [&](std::uint32_t p) { needs[p] = 1; },
        [&] {
          settle();
          return status == Status::Converged;
        },
        [&](std::uint32_t p) {
          status = refiners[p]->status_now();
          reason = "patch " + std::to_string(p) + ": " + refiners[p]->reason();
        });
    hausdorff = refine::certify_hausdorff(host, whole, *criteria.facet_hausdorff, options.threads);
  }
  const double refined_s = since();

  Result result;
  result.status = status;
  result.reason = reason;
  result.criteria = criteria;
  std::vector<Snapshot> snaps;
  snaps.reserve(n);
  double max_sq_radius = 0.0, max_center_distance = 0.0, max_size_ratio = 0.0;
  std::vector<std::size_t> ratio_histogram(11, 0);
  std::size_t failed = 0;
  for (std::uint32_t p = 0; p < n; ++p) {
    // A run stopped early (the budget, a cancel) may leave samples another patch inserted
    // here unexamined.
    refiners[p]->examine_pending();
    snaps.push_back(refiners[p]->final_snapshot());
    max_sq_radius = std::max(max_sq_radius, snaps.back().max_sq_radius);
    max_center_distance = std::max(max_center_distance, snaps.back().max_center_distance);
    max_size_ratio = std::max(max_size_ratio, snaps.back().max_size_ratio);
    for (std::size_t b = 0; b < ratio_histogram.size(); ++b)
      ratio_histogram[b] += snaps.back().size_ratio_histogram[b];
    RefinementStats s = refiners[p]->stats();
    s.lone_points = snaps.back().lone;
    add_stats(result.stats, s);
    failed += refiners[p]->failed_insertions();
  }
  Joined joined = join(snaps, states, curves.sample_count());
  result.labels.facet_patch = std::move(joined.facet_patch);
  result.labels.patches = n;
  result.labels.curves = curve_chains(curves, joined);
  result.mesh = std::move(joined.mesh);
  result.stats.estimated_vertices = estimate;
  result.stats.vertex_budget = budget;
  result.timings.initial_sample_s = initial_s;
  result.timings.refinement_s = refined_s - initial_s;
  result.timings.extraction_s = since() - refined_s;
  if (result.status == Status::Converged && (failed > 0 || result.stats.lone_points > 0)) {
    std::ostringstream msg;
    msg << "every criterion holds";
    if (failed > 0) msg << "; " << failed << " insertions found their point already in the sample";
    if (result.stats.lone_points > 0)
      msg << "; " << result.stats.lone_points
          << " sample points are in no restricted facet (detail of the surface finer than "
             "the sample) and are not output vertices";
    result.reason = msg.str();
  }

  // --- measurements ---------------------------------------------------------------------
  const auto t0 = std::chrono::steady_clock::now();
  Quality& q = result.quality;
  q.max_ball_radius = std::sqrt(max_sq_radius);
  q.max_center_distance = max_center_distance;
  q.max_ball_radius_over_size = max_size_ratio;
  q.ball_size_ratio_histogram = ratio_histogram;
  const AngleRange angles = angle_range(result.mesh);
  q.min_angle_deg = angles.min_deg;
  q.max_angle_deg = angles.max_deg;
  const MeshTopology topo = analyze_topology(result.mesh);
  q.closed = !result.mesh.triangles.empty() && topo.closed();
  q.manifold = topo.manifold();
  q.oriented = topo.oriented();
  q.components = topo.components.size();
  q.component_genus = topo.sorted_genera();
  q.components_facing_in = static_cast<std::size_t>(
      std::count_if(topo.components.begin(), topo.components.end(),
                    [](const ComponentTopology& c) { return c.border_loops == 0 && c.signed_volume < 0.0; }));
  const MeshTopology input_topo = analyze_topology(features.mesh);
  if (input_topo.manifold()) {
    const SurfaceTopology input = SurfaceTopology::of(input_topo);
    q.input_component_genus = input.component_genus;
    std::sort(q.input_component_genus.begin(), q.input_component_genus.end());
    q.topology_matches_input = q.manifold && (q.closed || !input_topo.closed()) && input.matched_by(topo);
  }
  q.max_vertex_distance = max_vertex_distance(result.mesh, whole, options.threads);

  FeatureQuality fq;
  fq.angle_deg = 0.0;  // the caller's to fill (the threshold is an input property)
  fq.corners = features.corners.size();
  fq.curves = features.curves.size();
  fq.patches = n;
  fq.sharp_edges = features.sharp_edges;
  fq.border_edges = features.border_edges;
  fq.non_manifold_edges = features.non_manifold_edges;
  fq.user_edges = features.user_edges;
  fq.continued_edges = features.continued_edges;
  fq.curve_vertices = static_cast<std::size_t>(std::count_if(
      joined.vertex_of_sample.begin(), joined.vertex_of_sample.end(),
      [](std::uint32_t v) { return v != PatchState::kNone; }));
  fq.curve_splits = curves.splits();
  // Every input curve (sharp, border, non-manifold, the user's), sampled every ε/50, to the
  // nearest output edge.
  const CurveDistance cd = curve_distance(curve_polylines(features), result.mesh,
                                          criteria.facet_size / 50.0, options.threads);
  fq.curve_distance_mean = cd.mean;
  fq.curve_distance_max = cd.max;
  // Facets below the angle bound: each at a small corner (the exemption), counted.
  if (criteria.facet_angle_deg > 0.0) {
    for (std::size_t f = 0; f < result.mesh.triangles.size(); ++f) {
      const auto& t = result.mesh.triangles[f];
      const auto a = triangle_angles_deg(result.mesh.vertices[t[0]], result.mesh.vertices[t[1]],
                                         result.mesh.vertices[t[2]]);
      const double smallest = std::min({a[0], a[1], a[2]});
      bool exempt = false;
      if (smallest < criteria.facet_angle_deg)
        exempt = curves.at_small_corner({result.mesh.vertices[t[0]], result.mesh.vertices[t[1]],
                                         result.mesh.vertices[t[2]]},
                                        criteria.facet_angle_deg, result.labels.facet_patch[f]);
      if (exempt) ++fq.facets_below_angle_at_features;
      else fq.min_angle_deg_elsewhere = std::min(fq.min_angle_deg_elsewhere, smallest);
    }
    fq.small_corners = curves.small_corners(criteria.facet_angle_deg);
  } else {
    fq.min_angle_deg_elsewhere = angles.min_deg;
  }
  // Each patch's topology against the input's (its facets, on the vertices they use).
  const std::vector<TriangleMesh> per_patch = split_by_label(result.mesh, result.labels.facet_patch, n);
  fq.patches_match = true;
  for (std::uint32_t p = 0; p < n; ++p) {
    FeatureQuality::Patch pq;
    pq.input = features.patches[p];
    pq.output = facets_topology(per_patch[p]);
    pq.matches = same_patch_topology(pq.output, pq.input);
    fq.patches_match &= pq.matches;
    fq.per_patch.push_back(pq);
  }
  result.features = std::move(fq);
  const bool closed_as_input = q.closed == (input_topo.border_edges == 0);
  if (result.status == Status::Converged && !(closed_as_input && q.manifold && q.oriented)) {
    result.status = Status::NotManifold;
    std::ostringstream msg;
    msg << "size and angle criteria hold, but the output has " << topo.border_edges << " border and "
        << topo.non_manifold_edges << " non-manifold edges, " << topo.non_manifold_vertices
        << " non-manifold vertices (the input: " << input_topo.border_edges << " border, "
        << input_topo.non_manifold_edges << " non-manifold edges); "
        << result.stats.manifold_repairs_abandoned << " manifold repairs were abandoned";
    msg << where_not_manifold(result.mesh, result.labels.facet_patch,
                              border_edges(features, curves, joined.vertex_of_sample), features.mesh,
                              criteria.facet_size);
    result.reason = msg.str();
  }
  refine::finish_hausdorff(result, hausdorff, whole, options.threads);
  result.timings.measurement_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace rdmesh
