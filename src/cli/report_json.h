#pragma once
// The JSON report of `rdmesh mesh` and its one-line summary.

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "rdmesh/export.h"
#include "rdmesh/io.h"
#include "rdmesh/mesh.h"
#include "rdmesh/mesh_surface.h"
#include "rdmesh/pipeline.h"
#include "rdmesh/verify.h"
#include "rdmesh/tetgen_bridge.h"
#include "rdmesh/tetgen_ready.h"

namespace rdmesh {

/// What the CLI did after the run: where it wrote the mesh, and how long its own stages
/// took, seconds.
struct ReportOutput {
  std::string path;  ///< empty if none was written
  double write_s = 0.0;
  double checks_s = 0.0;  ///< the TetGen-ready checklist
  double tetgen_s = 0.0;
};

/// What `rdmesh tet` did with TetGen.
struct TetgenRun {
  std::string switches;  ///< as passed to TetGen
  std::optional<TetMesh> mesh;
  std::optional<TetQuality> quality;
  std::optional<BoundaryComparison> boundary;
  std::string error;   ///< empty on success
  int error_code = 0;  ///< TetGen's code, 0 when TetGen did not fail (or was not run)
  double seconds = 0.0;  ///< TetGen's call (0 when it was not run)
};

/// The report of a run of `job`: input, criteria, options, output, quality, guarantees,
/// refinement, timings, and with `solid` the "solid" section (what the input's triangles
/// enclose, next to the input's own components). Warnings and the sections of `verify` and
/// TetGen are the caller's to add.
nlohmann::json make_report(const MeshJob& job, const MeshJobResult& run,
                           const ReportOutput& output);

/// The `lfs` part of the report's criteria.size_field (and of `verify --lfs`'s report): F,
/// the estimator and its crease angle, the estimate's range and what bounded it, the bounds
/// applied to F × lfs, the time taken.
nlohmann::json lfs_json(const LfsFieldSummary& lfs);

/// The verdicts of `verify_mesh`: {"passed", "failed": [names], "checks": {name: {...}},
/// measurements}.
nlohmann::json verify_json(const VerifyReport& report);
/// The `tetgen_ready` section: each checklist item as {"holds", counts…}, and "all".
nlohmann::json readiness_report(const TetgenReadiness& ready);

/// The names of the checklist items that fail, comma-separated.
std::string failed_readiness_items(const TetgenReadiness& ready);

/// The `tetgen` section of `rdmesh tet`'s report.
nlohmann::json tetgen_report(const TetgenRun& run);

/// "rdmesh: converged: 18234 vertices, ..." from a report made by make_report.
std::string summary_line(const nlohmann::json& report);

/// "rdmesh: <reason>" when the run did not converge (what stopped it and what to change),
/// else empty.
std::string why_not_converged(const nlohmann::json& report);

}  // namespace rdmesh
