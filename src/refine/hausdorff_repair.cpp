// The Hausdorff target's certification (see hausdorff_repair.h).

#include "refine/hausdorff_repair.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "mesh_distance.h"
#include "threads.h"

namespace rdmesh::refine {

namespace {

// Half the circumradius of output facet f: two points of one round closer than this (the
// facet's star shrinks around the first) are one repair, and the second waits for the next
// measurement.
double spacing_at(const TriangleMesh& m, std::uint32_t f) {
  const auto& t = m.triangles[f];
  const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
  const double ab = distance(a, b), bc = distance(b, c), ca = distance(c, a);
  const double twice_area = norm(cross(b - a, c - a));
  if (!(twice_area > 0.0)) return 0.25 * std::max({ab, bc, ca});
  return 0.5 * ab * bc * ca / (2.0 * twice_area);
}

}  // namespace

HausdorffMeasure measure_hausdorff(const TriangleMesh& output, const SurfaceOracle& surface,
                                   double target, int threads) {
  HausdorffMeasure m;
  HausdorffCertificate& c = m.certificate;
  c.target = target;
  const double threshold = (1.0 - kHausdorffMargin) * target;
  const double tolerance = kHausdorffTolerance * target;
  const FarTriangles forward = far_triangles(output, surface, threshold, tolerance, threads);
  m.forward = forward.far;
  c.forward_upper = forward.upper;
  c.lower = forward.lower;
  const std::unique_ptr<SurfaceOracle> to_output = make_mesh_distance(output);
  if (const TriangleMesh* triangles = surface.triangle_mesh()) {
    const FarTriangles backward = far_triangles(*triangles, *to_output, threshold, tolerance, threads);
    c.backward_upper = backward.upper;
    c.lower = std::max(c.lower, backward.lower);
    for (const FarTriangle& f : backward.far) {
      const ClosestPoint near = to_output->closest_point(f.point);
      m.backward.push_back({f.point, f.distance, static_cast<std::int64_t>(f.triangle),
                            static_cast<std::uint32_t>(near.primitive)});
    }
  } else {
    // Every point of S within the spacing of a sample: the distance is 1-Lipschitz.
    const double spacing = kHausdorffSampleSpacing * target;
    const std::vector<Vec3> samples = surface.surface_samples(spacing);
    std::vector<ClosestPoint> near(samples.size());
    in_arena(threads, [&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples.size(), 256),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t k = r.begin(); k != r.end(); ++k)
                            near[k] = to_output->closest_point(samples[k]);
                        });
      return 0;
    });
    double largest = 0.0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      largest = std::max(largest, near[k].distance);
      if (near[k].distance + spacing > threshold)
        m.backward.push_back({samples[k], near[k].distance, -1,
                              static_cast<std::uint32_t>(near[k].primitive)});
    }
    c.backward_sampled = true;
    c.backward_upper = largest + spacing;
    c.lower = std::max(c.lower, largest);
  }
  c.upper = std::max(c.forward_upper, c.backward_upper);
  c.met = c.upper <= target;
  return m;
}

HausdorffLoop certify_hausdorff(HausdorffHost& host, const SurfaceOracle& surface,
                                double target, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  HausdorffCertificate cert;
  std::size_t insertions = 0;
  for (std::size_t round = 1;; ++round) {
    const TriangleMesh& output = host.output();
    HausdorffMeasure m;
    if (!output.triangles.empty()) {
      m = measure_hausdorff(output, surface, target, threads);
    } else {
      m.certificate.target = target;  // nothing to measure: not met
      m.certificate.upper = m.certificate.lower = std::numeric_limits<double>::infinity();
    }
    cert = m.certificate;
    cert.rounds = round;
    if ((m.forward.empty() && m.backward.empty()) || output.triangles.empty() ||
        round >= kMaxHausdorffRounds)
      break;
    // The points, worst first, ties by where they come from (forward, then backward, each
    // in its list's order), spread apart.
    struct Candidate {
      Vec3 point;
      double distance;
      double spacing;
      std::uint32_t facet;
      std::int64_t surface_triangle;
      bool forward;
    };
    std::vector<Candidate> candidates;
    for (const FarTriangle& f : m.forward)
      if (const std::optional<Vec3> c = host.ball_center(f.triangle))
        candidates.push_back({*c, f.distance, spacing_at(output, f.triangle), f.triangle, -1, true});
    for (const HausdorffMeasure::Gap& g : m.backward)
      candidates.push_back({g.point, g.distance, spacing_at(output, g.near_facet), g.near_facet,
                            g.surface_triangle, false});
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.distance > b.distance; });
    std::vector<const Candidate*> chosen;
    for (const Candidate& c : candidates) {
      const bool near = std::any_of(chosen.begin(), chosen.end(), [&](const Candidate* o) {
        return squared_distance(o->point, c.point) < c.spacing * c.spacing;
      });
      if (!near) chosen.push_back(&c);
    }
    bool stopped = false;
    for (const Candidate* c : chosen) {
      if (!host.insert(c->point, c->facet, c->surface_triangle)) {
        stopped = true;
        break;
      }
      ++insertions;
    }
    // The output changed: measured again at the next round; when the host stopped (the
    // budget, a cancel), by finish_hausdorff on the result, unless cancelled.
    if (!host.refine() || stopped) {
      cert.rounds = round;
      cert.insertions = insertions;
      cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return {cert, true};
    }
  }
  cert.insertions = insertions;
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {cert, false};
}

void finish_hausdorff(Result& result, const std::optional<HausdorffLoop>& loop,
                      const SurfaceOracle& surface, int threads) {
  if (!result.criteria.facet_hausdorff) return;
  const double target = *result.criteria.facet_hausdorff;
  if (loop && !loop->stale) result.hausdorff = loop->certificate;
  if (!result.hausdorff && result.status != Status::Cancelled && !result.mesh.triangles.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    result.hausdorff = measure_hausdorff(result.mesh, surface, target, threads).certificate;
    result.hausdorff->rounds = 1 + (loop ? loop->certificate.rounds : 0);
    result.hausdorff->insertions = loop ? loop->certificate.insertions : 0;
    result.hausdorff->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() +
        (loop ? loop->certificate.seconds : 0.0);
  }
  if (!result.hausdorff || result.hausdorff->met) return;
  std::ostringstream msg;
  msg.precision(4);
  msg << "; the Hausdorff target " << target << " is not met: the distance measured lies in ["
      << result.hausdorff->lower << ", " << result.hausdorff->upper << "] after "
      << result.hausdorff->rounds << " measurements";
  if (result.status == Status::Converged) {
    msg << " (the loop's limit)";
    result.status = Status::HausdorffNotMet;
  }
  result.reason += msg.str();
}

}  // namespace rdmesh::refine
