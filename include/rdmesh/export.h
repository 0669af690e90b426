#pragma once
/// \file export.h
/// Writers for the formats meshing and simulation tools read: TetGen `.poly` and `.smesh`,
/// Medit `.mesh`, VTK XML `.vtp` / `.vtu`, Gmsh `.msh` 4.1 and TetGen `.node/.ele/.face`;
/// the solids a closed surface bounds (regions and holes for TetGen); the tetrahedral mesh
/// type. The surface writers also carry a piecewise-smooth surface's labels (features.h's
/// SurfaceLabels: the patch of each facet, the feature curves). OFF, OBJ, PLY and STL stay
/// in io.h (through CGAL).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rdmesh/features.h"
#include "rdmesh/mesh.h"

namespace rdmesh {

/// The solids bounded by a closed surface made of disjoint closed components.
///
/// A component nested in k others has depth k. The space inside a component of even depth
/// and outside the components directly nested in it is solid (a *region*); inside a
/// component of odd depth it is void (a *hole*), and so on alternately: a sphere of radius
/// 0.5 inside one of radius 1 bounds a shell, the inner sphere's inside being a hole.
struct SolidRegions {
  std::vector<std::uint32_t> component_of_triangle;  ///< #F component ids (component_ids)
  std::vector<int> depth;                            ///< per component
  std::vector<int> parent;  ///< per component: the component it is directly inside, or −1
  /// Per component: a point strictly inside it and outside every other component nested in
  /// it, i.e. inside the solid (even depth) or the hole (odd depth) the component bounds.
  std::vector<Vec3> inner_point;
  /// Components of even depth, each giving one TetGen region (numbered 1, 2, … in order).
  std::vector<std::uint32_t> region_components;
  /// Components of odd depth, each giving one TetGen hole.
  std::vector<std::uint32_t> hole_components;
};

/// Finds the components of `mesh`, how they nest (a vertex of one inside another, by exact
/// ray parity) and a point inside each. The inner point is taken a little inside the
/// component's largest triangle, along its normal (flipped when the component encloses a
/// negative volume), halfway to the nearest other triangle that way.
/// \pre the components are closed, pairwise disjoint and free of self-intersections (the
///      TetGen-ready checklist); otherwise nesting and points are meaningless.
/// \throws InvalidInputError when the mesh has no triangle, an index is out of range or a
///         coordinate is not finite.
SolidRegions find_solid_regions(const TriangleMesh& mesh);

/// A tetrahedral mesh with its boundary faces.
struct TetMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 4>> tetrahedra;  ///< positively oriented
  std::vector<int> tetrahedron_region;                   ///< #T region number (1, 2, …)
  std::vector<std::array<std::uint32_t, 3>> boundary_faces;
  /// #faces: the surface component + 1, or the patch + 1 when tetrahedralized with labels
  std::vector<int> boundary_face_marker;
};

/// True for the surface formats of this header: .poly .smesh .mesh .vtp .msh (any case).
bool is_export_surface_extension(const std::string& path);

/// True for the tetrahedral mesh formats: .mesh .vtu .node .ele (any case).
bool is_tet_mesh_extension(const std::string& path);

/// Writes a closed surface in the format of the extension, 17 significant digits:
/// - `.poly` (TetGen PLC: nodes, one single-triangle facet per triangle with the component
///   + 1 as boundary marker, the holes, one region per solid with its number as attribute),
/// - `.smesh` (the same with TetGen's short facet syntax),
/// - `.mesh` (Medit, MeshVersionFormatted 2: vertices, triangles with the component + 1 as
///   reference),
/// - `.vtp` (VTK XML PolyData, ASCII, with a `component` cell array),
/// - `.msh` (Gmsh 4.1 ASCII: one discrete surface entity per component).
/// Indices are 1-based in every format but `.vtp`. Written to a temporary file and renamed.
/// \throws IoError on an unsupported extension or a write failure, or a mesh that cannot be
///         written faithfully (an index out of range, a non-finite coordinate).
void write_surface(const std::string& path, const TriangleMesh& mesh);

/// Same, with the regions already found (`find_solid_regions(mesh)`).
void write_surface(const std::string& path, const TriangleMesh& mesh, const SolidRegions& regions);

/// The problem with `labels` as the labels of `mesh`, if any: `facet_patch` not of #F
/// entries, a patch id ≥ `patches`, more patches or curves than an `int` id holds, a curve
/// of fewer than two vertices, a curve vertex out of range, two consecutive curve vertices
/// that are not the two ends of an edge of the mesh (a curve is a chain of edges), or
/// curves that meet other than at their ends (a vertex inside a curve that is another
/// curve's end, inside another curve too, or twice inside its own). The message names the
/// triangle or the curve and the vertices.
/// \pre every index in `mesh.triangles` is < `mesh.vertices.size()`.
std::optional<std::string> check_surface_labels(const TriangleMesh& mesh,
                                                const SurfaceLabels& labels);

/// Writes a surface with its patches and feature curves, by extension, 17 significant
/// digits; the surface may be open (have border edges) except for TetGen:
/// - `.poly`, `.smesh`: as above (holes, regions), with the facet markers = patch + 1; the
///   curves are not written (TetGen's PLC keeps every input edge anyway with `-pY`);
/// - `.mesh` (Medit): triangles with the reference patch + 1; `Edges`, each curve edge with
///   the reference curve + 1; `Ridges` listing every curve edge (MMG keeps a ridge's two
///   sides' normals apart); `Corners` listing the ends of the open curves;
/// - `.vtp`: the curves as `Lines` (one polyline cell per curve, in order) before the
///   triangles' `Polys`; cell arrays `patch` (−1 on lines), `curve` (−1 on polys) and
///   `component` (a line's is that of the triangles along it), all 0-based;
/// - `.msh` (Gmsh 4.1): one discrete surface entity per patch (tag patch + 1, patches
///   without a facet included), one curve entity per curve (tag curve + 1, its 2-node line
///   elements in order), one point entity per curve end and per closed curve's first
///   vertex (tags 1, 2, … by ascending vertex id); each curve bounded by its end points
///   (the end negated, Gmsh's convention), each surface by the curves along its triangles
///   (negated when the curve runs against them; a curve with the patch on both sides is
///   inside it and left out); nodes on the lowest-dimensional entity they lie on. Gmsh can
///   rebuild the geometry and remesh it (`CreateGeometry; Mesh 2`) when every edge where
///   two patches meet or the surface ends is on a curve, as with a piecewise-smooth
///   surface's labels; a patch is not required to be so bounded. Physical groups
///   "patch_<patch + 1>" (dimension 2) and "curve_<curve + 1>" (dimension 1), physical tag
///   = entity tag. Triangle element tags are the facet index + 1, the lines follow.
/// Written to a temporary file and renamed.
/// \throws IoError on an unsupported extension, a write failure, an empty mesh, a mesh that
///         cannot be written faithfully (an index out of range, a non-finite coordinate),
///         labels that do not fit the mesh (`check_surface_labels`), or an open surface to
///         `.poly` / `.smesh` (TetGen needs closed components to fill).
void write_surface(const std::string& path, const TriangleMesh& mesh,
                   const SurfaceLabels& labels);

/// The files `write_tet_mesh(path, …)` writes: `path` itself, or for `.node` / `.ele` the
/// three files `<base>.node`, `<base>.ele`, `<base>.face`.
std::vector<std::string> tet_mesh_files(const std::string& path);

/// Writes a tetrahedral mesh by extension: `.mesh` (Medit: vertices, boundary triangles with
/// their marker, tetrahedra with their region), `.vtu` (VTK XML UnstructuredGrid, ASCII, with
/// a `region` cell array) or `.node`/`.ele` (TetGen's `.node`, `.ele` with the region as
/// attribute, `.face` with the marker; 1-based). Each file goes through a temporary file and
/// a rename; when one of the three TetGen files fails, those already written are removed.
/// \throws IoError on an unsupported extension, a write failure or an index out of range.
void write_tet_mesh(const std::string& path, const TetMesh& mesh);

}  // namespace rdmesh
