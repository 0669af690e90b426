#pragma once
/// \file features.h
/// Piecewise-smooth surfaces: the feature curves of an input triangle mesh (its sharp
/// edges, its border, its non-manifold edges and the polylines a user gives), the corners
/// where they end, branch or turn sharply, and the smooth patches between them; and the
/// labels an output mesh carries (the patch of each facet, the curves as chains of output
/// vertices) into the writers.
/// \cite Cheng, Dey, Ramos. Delaunay refinement for piecewise smooth complexes. SODA 2007.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"

namespace rdmesh {

/// A polyline: its points in order (a closed one repeats its first point at the end).
using Polyline = std::vector<Vec3>;

/// What counts as a feature.
struct FeatureOptions {
  /// An edge of two triangles is sharp when their normals are more than this many degrees
  /// apart (a dihedral angle below 180° − angle_deg). In (0, 180).
  double angle_deg = 60.0;
  /// Whether sharp edges are features (false: only borders, non-manifold edges and the
  /// user's polylines are).
  bool sharp_edges = true;
  /// Islands thinner than this (a patch bounded only by sharp edges, all to one other patch,
  /// whose 2 × area / perimeter is below it) are no patches of their own: their sharp
  /// edges are no features, and they join the patch around them. A scan's folds (hand:
  /// slivers folded back at 2°, their two sides one patch a hair apart) are such islands;
  /// the mesher sets it to half the size (detail below the size is not kept). 0: off.
  double min_island_width = 0.0;
  /// Patches thinner than this (2 × area / perimeter), wherever they lie, join the patch they
  /// share the longest sharp edges with: a seam's sliver a hair wide between two faces of an
  /// export, which no sample could resolve. The mesher sets it to its curves' floor. 0: off.
  double min_patch_width = 0.0;
  /// Whether a sharp edge with one patch on both sides (a crease that fades out, or ends,
  /// inside a smooth patch) is a feature. The mesher keeps them (a CAD part's fillet that
  /// ends in a face: fandisk, anchor); a scan's crumpled ones make its run fall back to the
  /// smooth mesh.
  bool inner_creases = true;
  /// The user's feature polylines (read_polylines), each point on the input within rounding
  /// (1e-9 of the bounding-box diagonal). Each becomes a chain of edges of FeatureSet::mesh:
  /// its points are inserted as vertices, and between consecutive points the surface is cut
  /// along its section by the plane through the two points that holds the surface's mean
  /// normal at them (on a flat part, the segment itself), inserting a vertex wherever it
  /// crosses an edge, another polyline's included.
  std::vector<Polyline> polylines;
  /// For messages only: the file the polylines came from and the 1-based line of each
  /// (read_polylines' `lines`); ignored when empty or not one per polyline.
  std::string polylines_path;
  std::vector<std::size_t> polyline_lines;
  /// A curve vertex where the curve turns by more than this many degrees (the angle between
  /// its two edges' directions) is a corner. In [0, 180].
  double corner_turn_deg = 60.0;
  /// A sharp crease that ends, or turns sharply, where the surface goes on folding (two
  /// faces meeting at a gentler angle, as where a cylinder leaves a box it pokes through)
  /// is continued along that fold: from the crease's end, the sharpest edge whose normals
  /// are more than this many degrees apart and that turns by at most corner_turn_deg, and
  /// so on, until the path reaches another feature curve (then its edges are sharp edges
  /// too) or runs out of folds, or on for more than 1024 edges (then it is left). 0: off.
  /// The mesher sets a quarter of angle_deg: a fold that ends at a crease's corner would
  /// otherwise leave the two faces beside it in one patch, whose sample then reaches
  /// across the crease's thin side. At a hairpin (two creases meeting at less than 60°)
  /// any fold above 0.5° is followed, turning by up to 90° (src/features.cpp says why).
  double continuation_deg = 0.0;
};

/// One feature curve: a chain of edges of FeatureSet::mesh between two corners, or a closed
/// loop of them without a corner.
struct FeatureCurve {
  /// The kind of an edge that is more than one: Border and NonManifold (the number of
  /// triangles decides) before User, User before Sharp (a polyline laid along a crease
  /// makes it a user curve, so that the polyline's ends are corners).
  enum class Kind : std::uint8_t { Sharp, Border, NonManifold, User };
  /// Vertex ids of FeatureSet::mesh along the curve, in order; a closed curve repeats its
  /// first at the end.
  std::vector<std::uint32_t> vertices;
  /// First vertex == last: a loop without a corner, or one through a single corner (its
  /// first vertex, where it turns sharply or meets a curve of another kind).
  bool closed = false;
  Kind kind = Kind::Sharp;  ///< of its edges (a curve is made of edges of one kind)
  /// The patches the curve bounds, ascending: one for a border, two for a sharp or user
  /// curve between two patches (one when both sides are the same patch), three or more at a
  /// non-manifold edge.
  std::vector<std::uint32_t> patches;
};

/// The topology of one patch: a connected set of triangles joined across non-feature edges.
struct PatchTopology {
  std::size_t triangles = 0;
  /// V − E + F of the patch's triangles alone (a feature edge with the patch on both sides,
  /// a curve ending inside the patch, counts once).
  int euler_characteristic = 0;
  /// Closed chains of the patch's border edges (edges of one of its triangles only): the
  /// components of those edges, joined at a vertex only through the patch's triangles
  /// around it (two loops touching at a vertex count two).
  std::size_t border_loops = 0;
  /// (2 − χ − border_loops) / 2, for an orientable patch.
  int genus = 0;
  double area = 0.0;
};

/// The features of a triangle mesh and the patches between them.
struct FeatureSet {
  /// The input, with vertices added where the user's polylines cross its edges (and its
  /// triangles split there), so that every feature curve runs along edges of this mesh;
  /// the input itself when there are no polylines. The input's vertices keep their ids (the
  /// inserted ones follow), and its triangles too: a split triangle keeps one piece in its
  /// place, the others follow.
  TriangleMesh mesh;
  std::vector<std::uint32_t> triangle_origin;  ///< #F of `mesh`: the input triangle of each
  std::vector<std::uint32_t> triangle_patch;  ///< #F of `mesh`: the patch of each triangle
  std::vector<FeatureCurve> curves;
  std::vector<std::uint32_t> corners;  ///< vertex ids of `mesh`, ascending
  std::vector<PatchTopology> patches;
  std::size_t sharp_edges = 0;         ///< edges of each kind (an edge counts once)
  std::size_t border_edges = 0;
  std::size_t non_manifold_edges = 0;
  std::size_t user_edges = 0;
  /// Islands joined to the patch around them (FeatureOptions::min_island_width), and their
  /// sharp edges that are no features for it.
  std::size_t islands_joined = 0;
  std::size_t island_edges = 0;
  /// Sharp edges inside a patch left out (FeatureOptions::inner_creases false).
  std::size_t inner_crease_edges = 0;
  /// Edges made sharp by continuing a crease (FeatureOptions::continuation_deg).
  std::size_t continued_edges = 0;
  /// True when the input has no feature at all: no curve, and one patch per component.
  bool empty() const { return curves.empty(); }
};

/// Finds the feature curves, corners and patches of `mesh` (indexed, oriented consistently
/// per component as far as the mesh allows; the sharpness of an edge is measured with its
/// two triangles' normals made consistent first, so a triangle turned against its
/// neighbours makes no crease). A zero-area triangle (height below 1e-12 of its longest
/// edge) takes the normal of a neighbour, across its longest edge when it can (it lies
/// along that edge): it makes no crease of its own and joins that neighbour's patch; one
/// with no neighbour to take a normal from makes no sharp edge. Linear time but for sorts
/// of the polylines' few edits; the result depends on the input only.
/// \pre `mesh` has no triangle with two equal vertex ids (prepare_input removes them).
/// \throws InvalidInputError when `options.angle_deg` is outside (0, 180) or
///         `options.corner_turn_deg` outside [0, 180]; when a triangle uses a vertex out of
///         range or twice, or a coordinate is not finite (naming it); when a polyline point
///         lies off the input (naming the polyline, its line, the point and its distance);
///         when the trace of a polyline segment does not reach its other end (naming the
///         polyline, the segment and why: a border, the surface's normals at its ends along
///         it or cancelling, or the trace coming back on itself or running longer than 4
///         times the segment even after halving it 4 times at the surface's point nearest
///         its midpoint).
FeatureSet detect_features(const TriangleMesh& mesh, const FeatureOptions& options);

/// The triangles of `mesh` by `label` (one per triangle): mesh k holds those labelled k, in
/// their order, on the vertices they use, numbered as first used (a vertex used by several
/// labels gets a copy in each). Triangles labelled `count` or more are left out. How a patch
/// becomes a surface of its own: its oracle (FeatureSet::triangle_patch), the topology of the
/// output's facets on it (SurfaceLabels::facet_patch).
/// \pre `label` has one entry per triangle; the indices of `mesh` are in range.
std::vector<TriangleMesh> split_by_label(const TriangleMesh& mesh,
                                         const std::vector<std::uint32_t>& label, std::size_t count);

/// The topology of some facets taken as one patch (PatchTopology): their Euler characteristic,
/// border loops and area as analyze_topology counts them over their components, and the genus
/// from those. What an output patch is compared with its input patch by.
PatchTopology facets_topology(const TriangleMesh& facets);

/// Whether an output patch's facets have the topology of the input patch: the same Euler
/// characteristic and border loops (FeatureQuality::Patch::matches, verify's patch_topology).
inline bool same_patch_topology(const PatchTopology& output, const PatchTopology& input) {
  return output.euler_characteristic == input.euler_characteristic &&
         output.border_loops == input.border_loops;
}

/// Reads CGAL's polylines format: one polyline a line, `n x1 y1 z1 … xn yn zn`, blank
/// lines and lines starting with `#` ignored. `lines`, when given, receives the 1-based
/// line of each polyline (for FeatureOptions::polyline_lines).
/// \throws IoError when the file cannot be read; InvalidInputError naming the file and the
///         line when a line cannot be parsed (a count that is not a positive integer, fewer
///         coordinates than it says, more, a word that is not a number, a non-finite number).
std::vector<Polyline> read_polylines(const std::string& path,
                                     std::vector<std::size_t>* lines = nullptr);

/// What an output surface carries besides its triangles, for the writers: the patch of
/// each facet and the feature curves as chains of output vertices. Simulation users apply
/// boundary conditions by these ids.
struct SurfaceLabels {
  std::vector<std::uint32_t> facet_patch;  ///< #F: the patch of each output triangle, 0-based
  /// Each feature curve as output vertex ids in order (closed: first repeated at the end).
  std::vector<std::vector<std::uint32_t>> curves;
  /// The number of patches (ids run 0..patches-1; a patch may have no facet).
  std::size_t patches = 0;
};

/// What the features of a run were, and what was measured of them on the output (the
/// report's "features" section).
struct FeatureQuality {
  /// Whether the output keeps the features. A closed input whose piecewise run could not
  /// end in a closed manifold (or ran out of budget) is meshed again without features (as
  /// one smooth surface), with a warning: then false, and `not_kept` says why.
  bool kept = true;
  std::string not_kept;
  double angle_deg = 60.0;   ///< the sharp-edge threshold used
  std::string feature_file;  ///< the user's polylines, if any
  /// Of the input (after the polylines are laid into it).
  std::size_t corners = 0;
  std::size_t curves = 0;
  std::size_t patches = 0;
  std::size_t sharp_edges = 0;
  std::size_t border_edges = 0;
  std::size_t non_manifold_edges = 0;
  std::size_t user_edges = 0;
  /// Of the sharp edges, those that continue a crease along a gentler fold
  /// (FeatureOptions::continuation_deg).
  std::size_t continued_edges = 0;
  /// Of the output: vertices on the curves (corners included), and the curve splits the
  /// refinement made (where a point it meant to insert fell in a curve's protecting ball, a
  /// curve edge was missing from its patches' facets, or a curve strayed from its chord).
  std::size_t curve_vertices = 0;
  std::size_t curve_splits = 0;
  /// Distance from the input's curves (sampled every ε/50) to the nearest output edge:
  /// mean and largest, absolute.
  double curve_distance_mean = 0.0;
  double curve_distance_max = 0.0;
  /// Facets below the angle bound, each at a corner where the input itself makes an angle
  /// below it (the angle bound holds elsewhere).
  std::size_t facets_below_angle_at_features = 0;
  /// The smallest facet angle over the facets not at such a corner (what the angle bound is
  /// measured on), degrees.
  double min_angle_deg_elsewhere = 180.0;
  /// Corners where two curves along a common patch meet at less than the angle bound.
  std::size_t small_corners = 0;
  /// Per patch: the input's topology and the output's, and whether they match.
  struct Patch {
    PatchTopology input;
    PatchTopology output;
    bool matches = false;
  };
  std::vector<Patch> per_patch;
  bool patches_match = false;  ///< every patch's output topology equals the input's
};

}  // namespace rdmesh
