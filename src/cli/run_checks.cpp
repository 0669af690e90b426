#include "cli/run_checks.h"

#include <chrono>

#include "rdmesh/export.h"
#include "rdmesh/features.h"
#include "rdmesh/io.h"

namespace rdmesh {

VerifyReport verify_features(const MeshJob& job, const SurfaceOracle& reference,
                             const TriangleMesh& mesh, const VerifyOptions& vo) {
  const FeatureSet features =
      detect_features(*reference.triangle_mesh(), mesher_feature_options(job, vo.size));
  return verify_piecewise_mesh(mesh, features, vo);
}

VerifyReport verify_run(const MeshJob& job, const MeshJobResult& run) {
  const auto reference = make_reference_oracle(job, run);
  VerifyOptions vo;
  vo.size = run.result.criteria.facet_size;
  vo.size_field = run.result.criteria.facet_size_field;
  vo.angle_deg = run.result.criteria.facet_angle_deg;
  vo.solid = job.solid;
  vo.max_hausdorff = run.result.criteria.facet_hausdorff;
  // A run that kept its input's features gets the piecewise certificate, with the run's
  // angle and feature file; one that fell back to the smooth mode (or had no features), the
  // smooth one.
  const auto& features = run.result.features;
  return features && features->kept && job.features_angle_deg
             ? verify_features(job, *reference, run.result.mesh, vo)
             : verify_mesh(run.result.mesh, *reference, vo);
}

VerifyReport verify_job_mesh(const MeshJob& job, const SurfaceOracle& reference,
                             const TriangleMesh& mesh, bool piecewise, bool hausdorff,
                             const std::optional<double>& max_hausdorff, VerifyOptions* options,
                             LfsFieldSummary* lfs) {
  const double diag = reference.bounding_box().diagonal();
  VerifyOptions vo;
  vo.size = job_facet_size(job, diag);
  // With a size field, the field the mesher was given, built afresh from the files (with
  // --lfs estimated afresh from the input, the same way).
  if ((vo.size_field = job_size_field(job, diag, lfs))) vo.size = vo.size_field->max();
  vo.angle_deg = job.angle_deg;
  vo.hausdorff = hausdorff;
  vo.solid = job.solid;
  if (max_hausdorff) vo.max_hausdorff = *max_hausdorff * (job.relative ? diag : 1.0);
  if (options) *options = vo;
  return piecewise ? verify_features(job, reference, mesh, vo) : verify_mesh(mesh, reference, vo);
}

void write_surface_mesh(const std::string& path, const TriangleMesh& mesh,
                        const SurfaceLabels& labels) {
  // With features, the formats that can hold them carry each facet's patch and the curves.
  if (is_supported_mesh_extension(path))
    write_mesh(path, mesh);
  else if (!labels.facet_patch.empty())
    write_surface(path, mesh, labels);
  else
    write_surface(path, mesh);
}

TetgenRun tetrahedralize_run(
    const TriangleMesh& mesh, const SurfaceLabels& labels, const TetgenReadiness& ready,
    const TetgenOptions& options,
    const std::function<void(const std::function<void()>&)>& around_tetgen) {
  TetgenRun tetgen;
  tetgen.switches = tetgen_switches(options);
  if (!mesh.triangles.empty() && !analyze_topology(mesh).closed()) {
    tetgen.error =
        "the surface is open (its border is the input's): TetGen fills closed surfaces "
        "only; write it with rdmesh mesh (.mesh, .vtp, .msh keep its patches); TetGen "
        "was not run";
    return tetgen;
  }
  if (!ready.ready()) {
    tetgen.error = "the surface is not TetGen-ready (" + failed_readiness_items(ready) +
                   "); TetGen was not run";
    return tetgen;
  }
  const auto t = std::chrono::steady_clock::now();
  try {
    const SolidRegions regions = find_solid_regions(mesh);
    // With features, each boundary face's marker is its patch + 1.
    const auto call = [&] {
      tetgen.mesh = labels.facet_patch.empty() ? tetrahedralize(mesh, regions, options)
                                               : tetrahedralize(mesh, regions, labels, options);
    };
    if (around_tetgen)
      around_tetgen(call);
    else
      call();
  } catch (const TetgenError& e) {
    tetgen.error = e.what();
    tetgen.error_code = e.code();
  }
  tetgen.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  if (tetgen.mesh) {
    tetgen.quality = measure_tet_mesh(*tetgen.mesh);
    tetgen.boundary = compare_boundary(mesh, *tetgen.mesh);
    if (!tetgen.boundary->preserved()) {
      // -Y promises the surface as it is; a mesh with another boundary is not written.
      const BoundaryComparison& b = *tetgen.boundary;
      tetgen.error = "TetGen changed the boundary (" + std::to_string(b.surface_facets_missing) +
                     " surface facets missing, " + std::to_string(b.extra_boundary_faces) +
                     " other boundary faces); the tetrahedral mesh is not written";
    }
  }
  return tetgen;
}

}  // namespace rdmesh
