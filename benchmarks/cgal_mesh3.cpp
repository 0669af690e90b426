// CGAL Mesh_3 without features (Polyhedral_mesh_domain_3), sequential and parallel: one of
// the two translation units that include Mesh_3 (cgal_mesh3_features.cpp is the other).
#include "cgal_mesh3.h"

#include "cgal_mesh3_surface.h"
#include "dual_like_segments.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polyhedral_mesh_domain_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/IO/polygon_mesh_io.h>
#include <CGAL/facets_in_complex_3_to_triangle_mesh.h>
#include <CGAL/make_mesh_3.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace rdmesh::bench {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
using Domain = CGAL::Polyhedral_mesh_domain_3<SurfaceMesh, K>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class Concurrency>
using Triangulation = typename CGAL::Mesh_triangulation_3<Domain, CGAL::Default, Concurrency>::type;
template <class Concurrency>
using Complex = CGAL::Mesh_complex_3_in_triangulation_3<Triangulation<Concurrency>>;

// make_mesh_3 with the facet criteria and no cell criteria (radius–edge bound 0, size 0 are
// both "off" in CGAL's convention), manifold, no optimisers; its time in `seconds`.
template <class Concurrency>
Complex<Concurrency> make_complex(const Domain& domain, const Mesh3Criteria& criteria,
                                  double& seconds) {
  using Criteria = CGAL::Mesh_criteria_3<Triangulation<Concurrency>>;
  const Criteria mesh_criteria(
      typename Criteria::Facet_criteria(criteria.facet_angle_deg, criteria.facet_size,
                                        criteria.facet_distance),
      typename Criteria::Cell_criteria(0.0, 0.0));
  const auto t0 = std::chrono::steady_clock::now();
  Complex<Concurrency> c3t3 = CGAL::make_mesh_3<Complex<Concurrency>>(
      domain, mesh_criteria, CGAL::parameters::manifold(), CGAL::parameters::no_perturb(),
      CGAL::parameters::no_exude(), CGAL::parameters::no_lloyd(), CGAL::parameters::no_odt());
  seconds = seconds_since(t0);
  return c3t3;
}

template <class Concurrency>
void mesh_with(const Domain& domain, const Mesh3Criteria& criteria, const Box3& clip,
               Mesh3Output& out) {
  using Tr = Triangulation<Concurrency>;
  const Complex<Concurrency> c3t3 = make_complex<Concurrency>(domain, criteria, out.mesh_s);

  auto t0 = std::chrono::steady_clock::now();
  const Tr& tr = c3t3.triangulation();
  const std::vector<typename Tr::Facet> facets = extract_complex_surface(c3t3, out.surface);
  out.extract_s = seconds_since(t0);
  out.triangulation_vertices = tr.number_of_vertices();

  // Untimed: each facet's dual (Voronoi edge; the weights are all 0 without features).
  for (const auto& f : facets) {
    const CGAL::Object dual = tr.dual(f);
    Segment3 s;
    bool ok = false;
    if (const auto* seg = CGAL::object_cast<K::Segment_3>(&dual)) {
      s = {to_vec(seg->source()), to_vec(seg->target())};
      ok = true;
    } else if (const auto* ray = CGAL::object_cast<K::Ray_3>(&dual)) {
      const K::Vector_3 d = ray->to_vector();
      ok = clip_ray(to_vec(ray->source()), {d.x(), d.y(), d.z()}, clip, s);
    }
    out.duals.push_back(s);
    out.has_dual.push_back(ok ? 1 : 0);
  }
}

template <class Concurrency>
void mesh_and_write(const Domain& domain, const Mesh3Criteria& criteria,
                    const std::string& output_path, Mesh3FileRun& out) {
  const Complex<Concurrency> c3t3 = make_complex<Concurrency>(domain, criteria, out.mesh_s);
  const auto t0 = std::chrono::steady_clock::now();
  SurfaceMesh surface;
  CGAL::facets_in_complex_3_to_triangle_mesh(c3t3, surface);
  if (!CGAL::IO::write_OFF(output_path, surface, CGAL::parameters::stream_precision(17)))
    throw std::runtime_error("CGAL could not write " + output_path);
  out.write_s = seconds_since(t0);
  out.vertices = surface.number_of_vertices();
  out.facets = surface.number_of_faces();
}

// Calls run(CGAL::Parallel_tag{}) when `parallel`, else run(CGAL::Sequential_tag{}).
template <class Run>
void with_concurrency(bool parallel, Run&& run) {
  if (!parallel) return run(CGAL::Sequential_tag{});
#ifdef CGAL_LINKED_WITH_TBB
  run(CGAL::Parallel_tag{});
#else
  throw std::runtime_error("CGAL was not linked with TBB: no Parallel_tag run");
#endif
}

}  // namespace

Mesh3FileRun run_cgal_mesh3_file(const std::string& input_path, const std::string& output_path,
                                 double relative_size, double relative_distance, bool parallel) {
  Mesh3FileRun out;
  CGAL::get_default_random() = CGAL::Random(0);
  auto t0 = std::chrono::steady_clock::now();
  SurfaceMesh sm;
  if (!CGAL::IO::read_polygon_mesh(input_path, sm) || !CGAL::is_closed(sm))
    throw std::runtime_error("CGAL could not read " + input_path + " as a closed mesh");
  out.read_s = seconds_since(t0);
  out.input_triangles = sm.number_of_faces();
  const CGAL::Bbox_3 b = CGAL::Polygon_mesh_processing::bbox(sm);
  const double diagonal = std::sqrt((b.xmax() - b.xmin()) * (b.xmax() - b.xmin()) +
                                    (b.ymax() - b.ymin()) * (b.ymax() - b.ymin()) +
                                    (b.zmax() - b.zmin()) * (b.zmax() - b.zmin()));
  t0 = std::chrono::steady_clock::now();
  const Domain domain(sm);
  out.domain_s = seconds_since(t0);
  const Mesh3Criteria criteria{30.0, relative_size * diagonal, relative_distance * diagonal};
  with_concurrency(parallel, [&](auto tag) {
    mesh_and_write<decltype(tag)>(domain, criteria, output_path, out);
  });
  return out;
}

Mesh3Output run_cgal_mesh3(const TriangleMesh& input, const Mesh3Criteria& criteria,
                           bool parallel, const Box3& clip) {
  Mesh3Output out;
  CGAL::get_default_random() = CGAL::Random(0);
  auto t0 = std::chrono::steady_clock::now();
  // The domain's AABB tree refers to the mesh's faces: the mesh outlives it.
  const SurfaceMesh sm = to_surface_mesh<SurfaceMesh>(input);
  const Domain domain(sm);
  out.domain_s = seconds_since(t0);
  with_concurrency(parallel, [&](auto tag) { mesh_with<decltype(tag)>(domain, criteria, clip, out); });
  return out;
}

}  // namespace rdmesh::bench
