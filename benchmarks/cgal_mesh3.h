#pragma once
// CGAL 5.5 Mesh_3 used as a surface mesher, the reference the side-by-side benchmark
// compares rdmesh against, without features and with them. Only this header's two .cpp
// files include Mesh_3 (heavy to compile: one without features, one with).

#include <cstddef>
#include <string>
#include <vector>

#include "rdmesh/geometry.h"
#include "rdmesh/mesh.h"

namespace rdmesh::bench {

/// Facet criteria only; no cell criteria (cell size and radius–edge ratio off).
struct Mesh3Criteria {
  double facet_angle_deg = 30.0;
  double facet_size = 0.0;
  double facet_distance = 0.0;
};

struct Mesh3Output {
  /// The facets in the complex as an indexed mesh, each oriented with its normal pointing
  /// from the cell inside the domain to the cell outside. Vertices are those used by a
  /// facet, in triangulation order.
  TriangleMesh surface;
  std::size_t triangulation_vertices = 0;  ///< all vertices of CGAL's triangulation
  /// For each triangle of `surface`, its dual in CGAL's final triangulation (a Voronoi edge,
  /// or a Voronoi ray clipped to `clip`), for an independent measurement of its surface
  /// Delaunay ball; `has_dual[i]` false when the dual misses the box.
  std::vector<Segment3> duals;
  std::vector<char> has_dual;
  double domain_s = 0.0;   ///< Surface_mesh + Polyhedral_mesh_domain_3 construction
  double mesh_s = 0.0;     ///< make_mesh_3
  double extract_s = 0.0;  ///< facets in complex → indexed mesh
  double total_s() const { return domain_s + mesh_s + extract_s; }
};

/// Meshes the closed surface `input` with CGAL Mesh_3: Polyhedral_mesh_domain_3 over a
/// Surface_mesh, Mesh_criteria_3 with the facet criteria above and no cell criteria,
/// make_mesh_3 with manifold(), no_perturb(), no_exude(), no_lloyd(), no_odt().
/// `parallel`: Parallel_tag (TBB; the caller limits the threads with tbb::global_control),
/// else Sequential_tag. CGAL's default random generator is reseeded to 0 before each run
/// (the domain's initial points are random), so sequential runs are repeatable.
/// The duals are computed after the timed part.
Mesh3Output run_cgal_mesh3(const TriangleMesh& input, const Mesh3Criteria& criteria,
                           bool parallel, const Box3& clip);

/// A whole CGAL run as its user writes it: file in, file out.
struct Mesh3FileRun {
  double read_s = 0.0;    ///< CGAL::IO::read_polygon_mesh into a Surface_mesh
  double domain_s = 0.0;  ///< Polyhedral_mesh_domain_3 (its AABB tree)
  double mesh_s = 0.0;    ///< make_mesh_3
  double write_s = 0.0;   ///< facets_in_complex_3_to_triangle_mesh + CGAL::IO::write_OFF
  std::size_t input_triangles = 0;
  std::size_t vertices = 0;  ///< of the written surface
  std::size_t facets = 0;
};

/// Reads `input_path` with CGAL's reader, meshes it as run_cgal_mesh3 does, with the size and
/// the distance given as fractions of the input's bounding-box diagonal, and writes the
/// surface of the complex to `output_path` (OFF). \throws std::runtime_error when the file
/// cannot be read as a closed mesh or the output cannot be written.
Mesh3FileRun run_cgal_mesh3_file(const std::string& input_path, const std::string& output_path,
                                 double relative_size, double relative_distance, bool parallel);

/// The criteria of a run with features: the facet criteria plus the size of the edges
/// along the feature curves, and the angle at which detect_features calls an edge sharp.
struct Mesh3FeaturesCriteria {
  Mesh3Criteria facets;
  double edge_size = 0.0;
  double features_angle_deg = 60.0;
};

struct Mesh3FeaturesOutput {
  /// As Mesh3Output::surface.
  TriangleMesh surface;
  std::size_t triangulation_vertices = 0;
  /// What detect_features found in the input: polylines (curves, each between corners or
  /// closed) and corners.
  std::size_t input_curves = 0;
  std::size_t input_corners = 0;
  /// Of the complex: the edges on the curves, and the corners.
  std::size_t edges_in_complex = 0;
  std::size_t corners_in_complex = 0;
  double domain_s = 0.0;    ///< Surface_mesh + Polyhedral_mesh_domain_with_features_3
  double features_s = 0.0;  ///< detect_features
  double mesh_s = 0.0;      ///< make_mesh_3 (the protecting balls of the curves included)
  double extract_s = 0.0;   ///< facets in complex → indexed mesh
  double total_s() const { return domain_s + features_s + mesh_s + extract_s; }
};

/// Meshes the closed surface `input` with CGAL Mesh_3 keeping its sharp features:
/// Polyhedral_mesh_domain_with_features_3 over a Surface_mesh, detect_features(angle),
/// Mesh_criteria_3 with edge_size, the facet criteria above and no cell criteria,
/// make_mesh_3 with manifold(), no_perturb(), no_exude(), no_lloyd(), no_odt();
/// Sequential_tag, CGAL's default random generator reseeded to 0 first. The polyhedral
/// domain needs a closed input (it tells inside from outside by ray parity).
Mesh3FeaturesOutput run_cgal_mesh3_features(const TriangleMesh& input,
                                            const Mesh3FeaturesCriteria& criteria);

}  // namespace rdmesh::bench
