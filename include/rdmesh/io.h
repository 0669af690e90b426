#pragma once
/// \file io.h
/// Reading, validating and writing triangle meshes: OFF and OBJ (ASCII), PLY and STL (ASCII
/// or binary).

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "rdmesh/mesh.h"

namespace rdmesh {

/// The faces of a polygon soup, stored flat: the corners of all faces one after the other and
/// where each face starts, so that ten million faces are two allocations, not ten million.
/// Face `f` is the span `(*this)[f]` of its corner indices (0-based, into the soup's points).
class FaceList {
 public:
  FaceList() = default;
  /// `{{0, 1, 2}, {0, 2, 3, 1}}`: faces given corner by corner.
  FaceList(std::initializer_list<std::initializer_list<std::size_t>> faces);
  /// Takes `corners` and `starts` as they are: face f is corners[starts[f] .. starts[f+1]).
  /// \pre `starts` is non-decreasing, starts with 0 and ends with corners.size().
  FaceList(std::vector<std::size_t> corners, std::vector<std::size_t> starts);

  std::size_t size() const { return starts_.size() - 1; }
  bool empty() const { return size() == 0; }
  std::span<const std::size_t> operator[](std::size_t f) const {
    return {corners_.data() + starts_[f], starts_[f + 1] - starts_[f]};
  }
  std::span<std::size_t> operator[](std::size_t f) {
    return {corners_.data() + starts_[f], starts_[f + 1] - starts_[f]};
  }
  void push_back(std::initializer_list<std::size_t> face) {
    corners_.insert(corners_.end(), face.begin(), face.end());
    starts_.push_back(corners_.size());
  }
  void push_back(std::span<const std::size_t> face) {
    corners_.insert(corners_.end(), face.begin(), face.end());
    starts_.push_back(corners_.size());
  }
  /// Removes the last face. \pre `!empty()`.
  void pop_back() {
    starts_.pop_back();
    corners_.resize(starts_.back());
  }
  /// Room for `faces` more faces of `corners_each` corners.
  void reserve(std::size_t faces, std::size_t corners_each = 3) {
    starts_.reserve(starts_.size() + faces);
    corners_.reserve(corners_.size() + faces * corners_each);
  }
  /// All corners, face after face, and where each face starts (size() + 1 entries).
  const std::vector<std::size_t>& corners() const { return corners_; }
  const std::vector<std::size_t>& starts() const { return starts_; }

  template <bool kConst>
  class Iterator {
   public:
    using List = std::conditional_t<kConst, const FaceList, FaceList>;
    using value_type = std::span<std::conditional_t<kConst, const std::size_t, std::size_t>>;
    using difference_type = std::ptrdiff_t;
    Iterator() = default;
    Iterator(List* list, std::size_t f) : list_(list), f_(f) {}
    value_type operator*() const { return (*list_)[f_]; }
    Iterator& operator++() {
      ++f_;
      return *this;
    }
    Iterator operator++(int) {
      Iterator old = *this;
      ++f_;
      return old;
    }
    bool operator==(const Iterator& o) const { return f_ == o.f_; }

   private:
    List* list_ = nullptr;
    std::size_t f_ = 0;
  };
  Iterator<true> begin() const { return {this, 0}; }
  Iterator<true> end() const { return {this, size()}; }
  Iterator<false> begin() { return {this, 0}; }
  Iterator<false> end() { return {this, size()}; }

 private:
  std::vector<std::size_t> corners_;
  std::vector<std::size_t> starts_{0};
};

/// A polygon soup as read from a file: faces may have any number of corners.
struct PolygonSoup {
  std::vector<Vec3> points;
  FaceList faces;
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
  /// analyze_topology(mesh), as the checks found it (computed once: it is a sort of every
  /// edge, seconds on millions of triangles).
  MeshTopology topology;
};

/// Turns a soup into the closed manifold triangle mesh the mesher requires:
/// triangulates polygons (ear clipping in their best-fit plane), merges exactly coincident
/// points, drops collapsed and duplicate triangles and unused points, then validates.
/// The result depends on the soup only; the mesh keeps the input order of the vertices and
/// triangles it keeps. Messages and the error's face/vertex ids are 0-based positions in `soup`.
/// \throws InvalidInputError naming the problem and the offending face or vertex: no faces;
///         a face with fewer than 3 corners or an index out of range; a NaN or infinite
///         coordinate; a polygon that cannot be triangulated; border edges (open surface,
///         with their count); edges shared by three or more triangles (non-manifold) and
///         a pinched vertex (its triangles form two or more fans), outside solid mode.
/// With `solid` (for `mesh --solid`): triangles on the same three vertices are taken as
/// oriented copies whose winding numbers add up: copies facing opposite ways cancel in pairs
/// and are removed, and one copy is kept of those left over (all facing one way). Border
/// edges are allowed (`orient_for_solid` closes the holes); before that, points on border
/// edges within 1e-6 × the diagonal of each other are welded into one. Edges shared by three
/// or more triangles are allowed (the winding number is that of the soup); where there are
/// none, each fan of a pinched vertex after the first gets its own copy of the point.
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
