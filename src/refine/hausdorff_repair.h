#pragma once
// The Hausdorff target's certification (Criteria::facet_hausdorff): once every other
// criterion holds, the two-sided distance between the output and S is measured by branch
// and bound (far_triangles, certify.h), and where it is above the loop's threshold points
// are inserted and the refinement goes on, until nothing is far or the rounds are spent.
//
// The points are refinement points of the restricted Delaunay kind, so the refinement's
// guarantees keep holding and the loop ends: for an output facet that strays, its surface
// Delaunay ball centre (the point Boissonnat–Oudot insert for a bad facet; on S, at the
// ball's radius from every vertex, which is at least the facet's distance from S there); for
// a point of S far from the output, that point itself (on S, and farther than the threshold
// from every vertex). Each is at least the threshold from the sample, so the loop inserts
// finitely many. After them the refinement restores the size, angle and topology criteria.
//
// Owns: the measurement and the choice of points. May not touch: the triangulations; the
// host (the smooth driver, or the piecewise one's patches) inserts and refines.

#include <cstdint>
#include <optional>
#include <vector>

#include "rdmesh/certify.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/oracle.h"

namespace rdmesh::refine {

// The loop measures against (1 − kMargin) H, so that a measurement made to within kMargin H
// (verify's, with --hausdorff H) finds H met; kMeasureTolerance H is how close to its
// threshold a part's bound may get before it is called far rather than split further.
inline constexpr double kHausdorffMargin = 0.05;
inline constexpr double kHausdorffTolerance = 0.02;
// An analytic S has no triangles: the side from S to the output is measured at its samples
// every kSampleSpacing H, and bounded by their largest distance plus that spacing.
inline constexpr double kHausdorffSampleSpacing = 0.25;

// With a Hausdorff target the feature curves' edges are held within kHausdorffChord × H
// of the input curves (when that is looser than their own ε/100, FeatureCurves::kChord):
// a curve edge is an output edge, so its chord error is part of the distance, and ε/100
// at a size of 3% is 0.03% of the diagonal, far below the targets asked (0.1–0.25%); the
// dense curve samples it made were most of a CAD part's vertices (anchor at 0.25%: 964
// curve vertices and 3.5k angle repairs around them, of 4.8k). Half of H leaves the other
// half to the facets beside the curve; the loop measures what they do.
inline constexpr double kHausdorffChord = 0.5;

// One side's far places, and the certificate of a measurement.
struct HausdorffMeasure {
  HausdorffCertificate certificate;  // rounds, insertions, seconds: the loop's to fill
  std::vector<FarTriangle> forward;  // output facets with a point farther than the threshold
  struct Gap {
    Vec3 point;                     // on S
    double distance = 0.0;          // to the output
    std::int64_t surface_triangle;  // of S's triangles (-1 for an analytic S)
    std::uint32_t near_facet;       // the output facet nearest to it
  };
  std::vector<Gap> backward;  // points of S farther than the threshold from the output
};

// Measures `output` against S both ways at the loop's threshold.
HausdorffMeasure measure_hausdorff(const TriangleMesh& output, const SurfaceOracle& surface,
                                   double target, int threads);

// What the loop asks of the driver that owns the triangulations.
class HausdorffHost {
 public:
  virtual ~HausdorffHost() = default;
  // The output as it would be extracted now; valid until the next insertion.
  virtual const TriangleMesh& output() = 0;
  // The surface Delaunay ball centre of output facet `facet` now (before any insertion).
  virtual std::optional<Vec3> ball_center(std::uint32_t facet) = 0;
  // Inserts p (on S): at output facet `facet`'s ball centre, or a point of S's triangle
  // `surface_triangle` (-1: not known) near output facet `facet`. False when the budget
  // stops it (the status says so).
  virtual bool insert(const Vec3& p, std::uint32_t facet, std::int64_t surface_triangle) = 0;
  // The refinement after the insertions; false when it stopped (budget, cancel).
  virtual bool refine() = 0;
};

// The loop: measure, insert, refine, until nothing is far (certified), kMaxHausdorffRounds
// measurements, or the host stops. The certificate is of the host's last output, but
// `stale` when the host stopped after inserting (its output then differs from the last one
// measured; the rounds, insertions and seconds still count).
struct HausdorffLoop {
  HausdorffCertificate certificate;
  bool stale = false;
};
HausdorffLoop certify_hausdorff(HausdorffHost& host, const SurfaceOracle& surface,
                                double target, int threads);

// After the run, with a Hausdorff target: the loop's certificate when it is of the output;
// else (a run that stopped before the loop or in it: budget, manifold) the output measured
// once, so that the certificate is always of the output (not for a cancelled run: its
// caller wants it to stop); a target not met is said in the reason and the status.
void finish_hausdorff(Result& result, const std::optional<HausdorffLoop>& loop,
                      const SurfaceOracle& surface, int threads);

}  // namespace rdmesh::refine
