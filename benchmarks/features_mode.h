#pragma once
// rdmesh_side_by_side --features: sharp features kept, or not, on CAD parts and open
// surfaces. For each input and ε, three runs, each in its own forked child (measured_child.h),
// in this order:
//   rdmesh without features (MeshJob::features_angle_deg unset: `--no-features`),
//   rdmesh with features (features_angle_deg = 60, the default),
//   CGAL Mesh_3 with features (Polyhedral_mesh_domain_with_features_3, detect_features(60),
//   edge_size = ε; closed inputs only: the polyhedral domain tells inside from outside by
//   ray parity, so an open input is not run);
// all with facet angle 30°, facet size ε, facet distance 0.1% of the diagonal, manifold, one
// thread, no optimiser. Each output is measured the same way, after the timed part: the
// distance from the input's creases (crease_distance at 60°, samples every ε/50) and, on an
// open input, from its border (curve_distance over its border edges) to the output's edges,
// in units of ε; the facets below 30°; closed and manifold.

#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "measured_child.h"

namespace rdmesh::bench {

struct FeaturesModeSettings {
  std::string meshes_dir;
  std::vector<double> sizes = {0.01, 0.005};  ///< ε as fractions of the diagonal
  std::vector<std::string> only, skip;        ///< input names (without .off)
  unsigned repeat = 1;  ///< runs of each configuration, interleaved; the median is kept
  std::string json_path;  ///< the report so far is written there after every case
};

/// Runs the mode (see the file comment), prints its table on `out` and, when given, on
/// `markdown` as Markdown; returns the JSON report (also written to settings.json_path).
nlohmann::json run_features_mode(const FeaturesModeSettings& settings, const ChildLimits& limits,
                                 std::ostream& out, std::ostream* markdown);

}  // namespace rdmesh::bench
