#pragma once
/// \file io.h
/// Reading, validating and writing triangle meshes: OFF and OBJ (ASCII), PLY and STL (ASCII
/// or binary).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rdmesh/mesh.h"

namespace rdmesh {

/// A polygon soup as read from a file: faces may have any number of corners.
struct PolygonSoup {
  std::vector<Vec3> points;
  std::vector<std::vector<std::size_t>> faces;
};

/// True for the extensions rdmesh reads and writes: .off .obj .ply .stl (any case).
bool is_supported_mesh_extension(const std::string& path);

/// The extension of `path` in lower case, with its dot ("" when there is none).
std::string lowercase_extension(const std::string& path);

/// Reads a polygon soup; the format follows the extension (any case).
/// \throws IoError when the file is missing or unreadable, the extension is not supported,
///         the content cannot be parsed, or counts in it cannot fit in the file (corrupt or
///         truncated); the message names the file and the problem. Binary OFF is refused.
PolygonSoup read_polygon_soup(const std::string& path);

/// What `prepare_input` did to the soup on its way to a mesh.
struct InputRepairs {
  std::size_t polygons_triangulated = 0;      ///< faces with more than three corners
  std::size_t duplicate_points_merged = 0;    ///< points equal to an earlier point
  std::size_t collapsed_triangles_removed = 0;  ///< two corners the same after merging
  std::size_t duplicate_triangles_removed = 0;  ///< same three vertices as an earlier one
  /// With PrepareOptions::solid: pairs of triangles on the same three vertices facing
  /// opposite ways, removed both (a wall between two parts, inside the solid on both sides).
  std::size_t opposite_triangle_pairs_removed = 0;
  /// Points on border edges moved onto another border point within 1e-6 × the diagonal (a
  /// crack between patches whose copies of the shared points differ by rounding), in both
  /// modes.
  std::size_t border_points_welded = 0;
  /// With PrepareOptions::solid: copies made of pinched vertices (where fans of triangles
  /// share only a point, each fan after the first gets its own copy).
  std::size_t pinched_vertices_split = 0;
  std::size_t zero_area_triangles = 0;        ///< kept (they carry connectivity), counted
  std::size_t unused_points_removed = 0;
};

struct PreparedInput {
  TriangleMesh mesh;
  InputRepairs repairs;
};

/// Turns a soup into the closed manifold triangle mesh the mesher requires:
/// triangulates polygons (ear clipping in their best-fit plane), merges exactly coincident
/// points, drops collapsed and duplicate triangles and unused points, then validates.
/// The result depends on the soup only; the mesh keeps the input order of the vertices and
/// triangles it keeps. Messages and the error's face/vertex ids are 0-based positions in `soup`.
/// \throws InvalidInputError naming the problem and the offending face or vertex: no faces;
///         a face with fewer than 3 corners or an index out of range; a NaN or infinite
///         coordinate; a polygon that cannot be triangulated; border edges (open surface,
///         with their count); edges shared by three or more triangles (non-manifold);
///         a pinched vertex (its triangles form two or more fans), outside solid mode.
/// With `solid` (for `mesh --solid`): triangles on the same three vertices are taken as
/// oriented copies whose winding numbers add up: copies facing opposite ways cancel in pairs
/// and are removed, and one copy is kept of those left over (all facing one way). Border
/// edges are allowed (`orient_for_solid` closes the holes); before that, points on border
/// edges within 1e-6 × the diagonal of each other are welded into one.
/// With `features` (a piecewise-smooth input, features.h): border edges and edges shared by
/// three or more triangles are allowed (they are feature curves); pinched vertices are still
/// refused where every edge has at most two triangles.
struct PrepareOptions {
  bool solid = false;
  bool features = false;
};
PreparedInput prepare_input(PolygonSoup soup, const PrepareOptions& options = {});

/// Writes `mesh` in the format given by the extension (17 significant digits in text
/// formats, double-precision properties in binary PLY, ASCII STL) to a temporary file next to
/// `path`, then renames it over `path`: a failure never leaves a partial file and leaves an
/// existing `path` untouched.
/// \throws IoError on an unsupported extension, a missing directory, a write failure, or a
///         mesh that cannot be written faithfully (an index out of range, a non-finite
///         coordinate).
void write_mesh(const std::string& path, const TriangleMesh& mesh);

/// Checks that `mesh` can be written faithfully to `path` (`path` only names it in messages).
/// \throws IoError on an index out of range or a non-finite coordinate.
void check_mesh_writable(const std::string& path, const TriangleMesh& mesh);

/// Writes `text` to `path` through a temporary file and a rename.
/// \throws IoError on failure.
void write_text_file_atomically(const std::string& path, const std::string& text);

}  // namespace rdmesh
