#pragma once
/// \file size_field.h
/// A sizing field ε(x) given at the vertices of a triangle mesh (the input) and interpolated
/// linearly on its triangles: the size bound of a graded mesh (Criteria::facet_size_field).

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"
#include "rdmesh/oracle.h"

namespace rdmesh {

/// How the sizes given at the vertices are bounded before they are interpolated.
struct SizeFieldLimits {
  /// Upper bound (`--size`); unset: none.
  std::optional<double> max_size;
  /// Lower bound (`--min-size`); unset: none.
  std::optional<double> min_size;
  /// G ≥ 0: sizes change by at most G per unit length along every input edge,
  /// h_j ≤ h_i + G·|x_i − x_j| (MMG's -hgrad 1+G); unset: the sizes as given.
  std::optional<double> gradation;
};

/// ε(x): sizes at the vertices of `mesh()`, interpolated linearly (barycentric) on its
/// triangles; at a point x, the value at the point of the mesh nearest to x.
/// Immutable and safe to evaluate from several threads at once.
class SizeField {
 public:
  /// \param mesh the triangles the sizes live on (#V vertices).
  /// \param sizes #V sizes, each positive and finite, already limited.
  /// \param nearest an oracle over exactly `mesh` (its primitive ids are `mesh`'s triangle
  ///        ids), for the nearest-point queries.
  /// \throws CriteriaError when the counts differ or a size is not positive and finite.
  SizeField(TriangleMesh mesh, std::vector<double> sizes,
            std::shared_ptr<const SurfaceOracle> nearest);

  /// ε at the point of the mesh nearest to `p`. A triangle whose three sizes are equal gives
  /// that size exactly (so a constant field is the constant, to the bit).
  double at(const Vec3& p) const;
  /// ε at the point `q` of triangle `t` (q on it or near it: its barycentrics are clamped).
  double on_triangle(std::size_t t, const Vec3& q) const;

  double min() const { return min_; }
  double max() const { return max_; }
  const std::vector<double>& vertex_sizes() const { return sizes_; }
  const TriangleMesh& mesh() const { return mesh_; }
  /// Σ over triangles of area / ((3√3/2)·h²), h the smallest size at its corners: the
  /// vertices of an ideal mesh (as estimate_vertex_count, with the field).
  std::size_t estimate_vertex_count() const;

 private:
  TriangleMesh mesh_;
  std::vector<double> sizes_;
  std::shared_ptr<const SurfaceOracle> nearest_;
  double min_ = 0.0;
  double max_ = 0.0;
};

/// The sizes of a size-field file: Medit `.sol` (MeshVersionFormatted, Dimension 3,
/// SolAtVertices with one scalar solution per vertex) when the name ends in `.sol`, else
/// plain text, one number a line (blank lines and lines starting with `#` skipped).
/// \param expected_count the input's vertex count.
/// \throws IoError when the file cannot be opened.
/// \throws CriteriaError naming the file and line when a line cannot be parsed, a size is
///         not positive and finite, or the count differs from `expected_count`.
std::vector<double> read_size_field(const std::string& path, std::size_t expected_count);

/// `sizes` clamped to [min_size, max_size], then graded: each h_j lowered to
/// min_i (h_i + G·d(i, j)), d the shortest path along `mesh`'s edges (Dijkstra).
/// \cite Borouchaki, Hecht, Frey. Mesh gradation control. IJNME 43 (1998) 1143–1165.
/// \throws CriteriaError when min_size > max_size, a bound is not positive and finite, or
///         G is negative or not finite.
std::vector<double> limit_sizes(const TriangleMesh& mesh, std::vector<double> sizes,
                                const SizeFieldLimits& limits);

/// The largest ratio (h_j − h_i) / |x_i − x_j| over the edges of `mesh` (0 without edges):
/// the gradation the sizes have.
double measured_gradation(const TriangleMesh& mesh, const std::vector<double>& sizes);

}  // namespace rdmesh
