#pragma once
// The feature curves of a piecewise-smooth input as the refinement protects them (internal
// to the engine; no CGAL). Each curve of a FeatureSet (a polyline along the input's edges)
// is sampled; a corner is one sample shared by every curve that meets there; consecutive
// samples of a curve form a curve edge, and each curve edge (a, b) has a protecting ball:
// centred at the curve's point m halfway along it from a to b, radius max(|m − a|, |m − b|).
// While no other sample of a patch lies in the balls of its curve edges, each curve point
// halfway between two samples is nearer to them than to any other sample, so it lies in the
// Voronoi face of (a, b): the edge is Delaunay, and the restricted facets of the patch reach
// it (restricted_facets.h). The refinement keeps the balls empty: a point it would insert in
// one splits the curve edge instead, which shrinks the balls there.
//
// Splits are made so that termination holds for any input angle: the samples around a
// corner lie on concentric shells (the same distances from the corner on every curve that
// meets there; a split next to a corner halves the shell's radius on each of them), so that
// two curves meeting at a small angle see each other's samples in pairs, as an isosceles
// trapezoid's corners, whose four points are cocircular: both curve edges stay Delaunay at
// every scale (Shewchuk's concentric shells in Triangle). Splits stop at kFloor × ε.
//
// Owns: the samples (ids shared by every patch), the curve edges and their balls, the
// corner shells. Knows nothing of the triangulations: the refiners insert the samples.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rdmesh/features.h"
#include "rdmesh/geometry.h"
#include "rdmesh/size_field.h"

namespace rdmesh {

// A corner as the angle rule sees it (FeatureCurves::at_small_corner): the curves that end
// there, how far from it the rule reaches, and the smallest angle its curves make. A function
// of the input's curves alone, so that `verify --features` recomputes the rule from the
// input as the refinement applied it.
struct CornerShape {
  std::vector<std::pair<std::uint32_t, bool>> ends;  // (curve, at its start), by curve
  double reach = 0.0;            // kCornerReach × size, at most a third of its shortest curve
  double min_angle_deg = 180.0;  // between two of its curves along a common patch
  // Per patch along two of its curves: the smallest angle they make (ascending by patch).
  // The angle rule exempts a patch's facets only where that patch's own angle is small.
  std::vector<std::pair<std::uint32_t, double>> patch_angle_deg;
  // The smallest angle two of its curves along `patch` make (180 when none).
  double angle_at(std::uint32_t patch) const;
};

// One per corner of `features` (in the order of features.corners). The reach is at most a
// third of the corner's shortest curve so that the shells of a curve's two corners leave a
// gap; the angle between two curves is that of their directions from the corner to their
// points at a third of the reach (a curved crease turns little over that). Degenerate
// curves (fewer than two points, or of zero length) end at no corner.
std::vector<CornerShape> corner_shapes(const FeatureSet& features, double size);

// Two points far off the plane of `points` (coplanar, three of them not collinear), one on
// either side, ten diagonals of `box` from its centre: the triangulation of a flat patch's
// points spans a volume with them, and every point of the patch (within the box) is nearer
// to the patch's own points than to them, so they are in no restricted facet. The plane is
// taken through three points far apart (the first, the farthest from it, the farthest from
// the line of those two). The refinement of a flat patch and `verify --features` add them.
std::array<Vec3, 2> far_points_off_plane(const std::vector<Vec3>& points, const Box3& box);

class FeatureCurves {
 public:
  // The first samples of a curve are at most kSpacing × ε apart (Mesh_3's benchmark runs
  // use edge_size = ε the same way): a facet on a curve edge of length s has a ball of
  // radius at least s/2, within ε.
  static constexpr double kSpacing = 1.0;
  // Each curve edge stays within kChord × ε of the input curve between its ends (its
  // largest distance to the input polyline's vertices there): a curved crease (a hole's
  // rim, a fillet's edge) is followed to a hundredth of the size. Looser chords save
  // vertices but the mean distance grows with them where the creases are arcs (about 2/3 of
  // the chord): measured at 1%, kChord 0.02 gave 0.98–1.24× Mesh_3's vertices on five CAD
  // parts (1.0–1.9× at 0.01) with the largest distance 0.020 ε, but a capped cylinder's
  // rims a mean of 0.0078 ε, above the 0.005 ε the features are held to.
  static constexpr double kChord = 0.01;
  // Splits stop at edges of kFloor × ε.
  static constexpr double kFloor = 1e-3;

  // A curve edge: samples a, b consecutive on `curve`, a before b.
  struct Edge {
    std::uint32_t curve;
    std::uint32_t a, b;
  };
  // How a patch lies along a curve: on one side (a border of the patch) or on both (a
  // crease ending inside the patch).
  struct Bound {
    std::uint32_t curve;
    int sides;
  };

  // Samples every curve of `features` at most kSpacing × size apart, corners first, each
  // curve edge within kChord × size of the input curve (within `chord` instead, when it
  // is larger: a Hausdorff target's own allowance). With a size field, each curve at most
  // kSpacing × (the field's smallest value at the curve's input vertices) apart.
  FeatureCurves(const FeatureSet& features, double size, const SizeField* field = nullptr,
                double chord = 0.0);

  std::size_t curve_count() const { return curves_.size(); }
  std::size_t sample_count() const { return samples_.size(); }
  std::size_t corner_count() const { return corners_.size(); }
  const Vec3& point(std::uint32_t sample) const { return samples_[sample].p; }
  bool is_corner(std::uint32_t sample) const { return samples_[sample].corner >= 0; }
  std::size_t splits() const { return splits_; }

  // The curves along patch `patch`, ascending.
  const std::vector<Bound>& bounds(std::uint32_t patch) const;
  // The patches along `curve`, ascending.
  const std::vector<std::uint32_t>& patches(std::uint32_t curve) const { return curves_[curve].patches; }
  // A curve's samples in order (a closed curve repeats its first at the end).
  std::vector<std::uint32_t> chain(std::uint32_t curve) const;
  // The samples on the curves along `patch`, each once, ascending.
  std::vector<std::uint32_t> patch_samples(std::uint32_t patch) const;
  // The patches a sample lies on through its curves (a corner: those of all its curves),
  // ascending.
  std::vector<std::uint32_t> sample_patches(std::uint32_t sample) const;
  // The samples next to `sample` along the curves along `patch`, each with the number of
  // facets of `patch` their edge must have (the sides), ascending by sample.
  void neighbours(std::uint32_t patch, std::uint32_t sample,
                  std::vector<std::pair<std::uint32_t, int>>& out) const;
  // The facets of `patch` edge (a, b) of two samples must have: the sides of a curve edge,
  // 2 for any other edge.
  int expected_facets(std::uint32_t patch, std::uint32_t a, std::uint32_t b) const;

  // The curve edge along `patch` whose protecting ball holds p strictly (the one whose
  // centre is nearest), if any.
  std::optional<Edge> protecting(std::uint32_t patch, const Vec3& p) const;
  // Splits curve edge e: at a corner, the corner's shell halves on every curve there; else
  // at the curve's point halfway; then every ball the new samples fall in, or that holds a
  // sample of another curve along a common patch, is split in turn (separate). The new
  // samples, or none when e is at the floor (or no longer an edge).
  std::vector<std::uint32_t> split(const Edge& e);
  // The curve edge (a, b) of `curve` if a and b are consecutive on it.
  std::optional<Edge> edge(std::uint32_t curve, std::uint32_t a, std::uint32_t b) const;
  // The curve edges along `patch` between a and b (usually one).
  std::vector<Edge> edges_between(std::uint32_t patch, std::uint32_t a, std::uint32_t b) const;

  // Whether a facet with these corners lies at a corner where two curves make an angle below
  // `angle_deg`: all three within the corner's reach (the angle bound does not hold there:
  // the input's own angle is smaller, and a point inside the wedge makes a facet thinner
  // still, at every scale).
  // Only a facet of a patch along the two curves that make the small angle is exempt: the
  // other patches at the corner meet it at their own, larger, angles.
  bool at_small_corner(const std::array<Vec3, 3>& points, double angle_deg, std::uint32_t patch) const;
  // The corners where two curves along a common patch meet at less than `angle_deg`.
  std::size_t small_corners(double angle_deg) const;
  // The reach of the angle rule at a corner, in sizes (see corner_shapes).
  static constexpr double kCornerReach = 1.0;

 private:
  struct Sample {
    Vec3 p;
    int corner = -1;  // its corner's index, or -1
    // Per curve it lies on: (curve, arclength). A corner lies on several.
    std::vector<std::pair<std::uint32_t, double>> along;
  };
  struct Curve {
    std::vector<Vec3> points;  // the input polyline
    std::vector<double> s;     // arclength at each point
    bool closed = false;
    int start_corner = -1, end_corner = -1;
    std::map<double, std::uint32_t> samples;  // by arclength; a closed curve's end is its start
    std::vector<std::uint32_t> patches;
    std::vector<Bound> sides;  // per patch along it
  };
  struct Corner {
    std::uint32_t sample;
    // The ends of curves at the corner: (curve, at its start).
    std::vector<std::pair<std::uint32_t, bool>> ends;
    double min_angle_deg = 180.0;  // between two of its curves along a common patch
    std::vector<std::pair<std::uint32_t, double>> patch_angle_deg;  // CornerShape's
    double reach = 0.0;            // kCornerReach × size, at most a third of its shortest curve
  };
  struct Ball {
    Edge e;
    Vec3 centre;
    double radius;
    bool alive;
  };

  double length(const Curve& c) const { return c.s.back(); }
  Vec3 point_at(const Curve& c, double s) const;
  // The arclength in (lo, hi) of curve c where the distance from its point at `from` reaches r
  // first (walking from `from` towards `towards`), or nothing.
  std::optional<double> at_distance(const Curve& c, double from, double towards, double r) const;
  std::uint32_t add_sample(const Vec3& p, std::uint32_t curve, double s);
  void add_ball(std::uint32_t curve, std::uint32_t a, std::uint32_t b);
  void kill_ball(std::uint32_t curve, std::uint32_t a, std::uint32_t b);
  // The arclength of sample k on curve c (a closed curve's start also ends it: `end`).
  double arclength(std::uint32_t k, std::uint32_t c, bool end = false) const;
  std::uint32_t insert_on(std::uint32_t curve, double s);
  void refine_chords(std::uint32_t curve);
  // Keeps the balls empty of other curves' samples: a ball holding a sample of a curve along
  // one of its patches (other than its own ends, and than the samples of another curve at a
  // small corner they share, within its reach, whose shells pair up instead) is split, until
  // none is left or the balls are at the floor. Looks at the balls from `first_ball` on and
  // at those around the samples from `first_sample` on. The samples added.
  std::vector<std::uint32_t> separate(std::size_t first_ball, std::size_t first_sample);
  std::vector<std::uint32_t> split_one(const Edge& e);
  bool shares_patch(std::uint32_t curve, std::uint32_t sample) const;
  bool paired_at_corner(std::uint32_t curve, std::uint32_t sample) const;
  double chord_error(const Curve& c, double s0, double s1) const;
  std::uint64_t cell_key(const Vec3& p, int dx, int dy, int dz) const;

  double size_;
  double chord_;  // the bound on a curve edge's chord error
  std::vector<Sample> samples_;
  std::vector<Curve> curves_;
  std::vector<Corner> corners_;
  std::vector<std::vector<Bound>> patch_bounds_;
  std::vector<Ball> balls_;
  std::unordered_map<std::uint64_t, std::uint32_t> ball_of_edge_;  // (a, b) key -> ball
  double cell_ = 1.0;
  Vec3 origin_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;          // balls by cell
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> sample_grid_;   // samples by cell
  std::size_t splits_ = 0;
};

}  // namespace rdmesh
