#pragma once
// What `rdmesh mesh --verify` and `rdmesh tet` do with a finished run, for the tool and the
// Python module (target rdmesh_report, with the JSON report).

#include <functional>
#include <optional>
#include <string>

#include "cli/report_json.h"
#include "rdmesh/pipeline.h"
#include "rdmesh/tetgen_bridge.h"
#include "rdmesh/verify.h"

namespace rdmesh {

/// The piecewise certificate of a mesh of `job`'s input: the input's features found afresh
/// from the reference's triangles (the prepared input) with the options the mesher uses.
VerifyReport verify_features(const MeshJob& job, const SurfaceOracle& reference,
                             const TriangleMesh& mesh, const VerifyOptions& vo);

/// `mesh --verify`: the run's mesh checked against make_reference_oracle(job, run) with the
/// run's size and angle; the piecewise certificate when the run kept its input's features,
/// else the smooth one.
/// \throws InvalidInputError when there is no reference (a solid whose boundary could not
///         be computed).
VerifyReport verify_run(const MeshJob& job, const MeshJobResult& run);

/// `rdmesh verify`: `mesh` checked against `reference` (make_reference_oracle(job)) at the
/// job's size (of the reference's diagonal with `relative`, 0.01 of it unset) and angle, with
/// the piecewise certificate (verify_features) when `piecewise`; `max_hausdorff` is relative
/// like the size. `options`, when given, receives the options the checks ran with; `lfs`,
/// with MeshJob::lfs, how the field checked against was estimated (afresh from the input).
VerifyReport verify_job_mesh(const MeshJob& job, const SurfaceOracle& reference,
                             const TriangleMesh& mesh, bool piecewise, bool hausdorff,
                             const std::optional<double>& max_hausdorff,
                             VerifyOptions* options = nullptr, LfsFieldSummary* lfs = nullptr);

/// `mesh -o path`: `mesh` in the format of `path`'s extension (.off .obj .ply .stl through
/// write_mesh, the other tools' formats through write_surface), with `labels`' patches and
/// curves where the format holds them and there are any.
/// \throws IoError as the writers do.
void write_surface_mesh(const std::string& path, const TriangleMesh& mesh,
                        const SurfaceLabels& labels);

/// `rdmesh tet` after the surface: TetGen on `mesh` (with `labels`' patches as markers when
/// there are any), its quality and whether it kept the boundary. TetGen is not run on an
/// open surface or one that is not TetGen-ready (`ready`); then, on a TetGen failure or a
/// changed boundary, `error` says why (the mesh is then not to be written). `around_tetgen`,
/// when given, is called with the TetGen call to run (the tool redirects its printing).
TetgenRun tetrahedralize_run(
    const TriangleMesh& mesh, const SurfaceLabels& labels, const TetgenReadiness& ready,
    const TetgenOptions& options,
    const std::function<void(const std::function<void()>&)>& around_tetgen = nullptr);

}  // namespace rdmesh
