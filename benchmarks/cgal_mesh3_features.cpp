// CGAL Mesh_3 with sharp features (Polyhedral_mesh_domain_with_features_3), sequential only:
// one of the two translation units that include Mesh_3 (cgal_mesh3.cpp is the other), kept
// apart so that each compiles in its own 2 minutes and 4 GB.
#include "cgal_mesh3.h"

#include "cgal_mesh3_surface.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polyhedral_mesh_domain_with_features_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/make_mesh_3.h>

#include <chrono>
#include <iterator>
#include <tuple>
#include <vector>

namespace rdmesh::bench {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
using Domain = CGAL::Polyhedral_mesh_domain_with_features_3<K, SurfaceMesh>;
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr, Domain::Corner_index, Domain::Curve_index>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Mesh3FeaturesOutput run_cgal_mesh3_features(const TriangleMesh& input,
                                            const Mesh3FeaturesCriteria& criteria) {
  Mesh3FeaturesOutput out;
  CGAL::get_default_random() = CGAL::Random(0);
  auto t0 = std::chrono::steady_clock::now();
  // This domain keeps its own copy of the mesh (stored_polyhedra), so a temporary will do.
  Domain domain(to_surface_mesh<SurfaceMesh>(input));
  out.domain_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  domain.detect_features(criteria.features_angle_deg);
  out.features_s = seconds_since(t0);
  {
    std::vector<std::tuple<Domain::Curve_index, std::pair<K::Point_3, Domain::Index>,
                           std::pair<K::Point_3, Domain::Index>>>
        curves;
    domain.get_curves(std::back_inserter(curves));
    out.input_curves = curves.size();
    std::vector<std::pair<Domain::Corner_index, K::Point_3>> corners;
    domain.get_corners(std::back_inserter(corners));
    out.input_corners = corners.size();
  }

  // Cell criteria (radius–edge bound 0, size 0) are both "off" in CGAL's convention.
  const Criteria mesh_criteria(
      Criteria::Edge_criteria(criteria.edge_size),
      Criteria::Facet_criteria(criteria.facets.facet_angle_deg, criteria.facets.facet_size,
                               criteria.facets.facet_distance),
      Criteria::Cell_criteria(0.0, 0.0));
  t0 = std::chrono::steady_clock::now();
  const C3t3 c3t3 = CGAL::make_mesh_3<C3t3>(
      domain, mesh_criteria, CGAL::parameters::features(domain), CGAL::parameters::manifold(),
      CGAL::parameters::no_perturb(), CGAL::parameters::no_exude(), CGAL::parameters::no_lloyd(),
      CGAL::parameters::no_odt());
  out.mesh_s = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  extract_complex_surface(c3t3, out.surface);
  out.extract_s = seconds_since(t0);
  out.triangulation_vertices = c3t3.triangulation().number_of_vertices();
  out.edges_in_complex = c3t3.number_of_edges_in_complex();
  out.corners_in_complex = c3t3.number_of_corners();
  return out;
}

}  // namespace rdmesh::bench
