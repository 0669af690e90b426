// One whole run (pipeline.h): what `rdmesh mesh` and `rdmesh tet` do between parsing their
// arguments and writing their outputs.

#include "rdmesh/pipeline.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "rdmesh/certify.h"
#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/features.h"
#include "rdmesh/implicit_oracle.h"
#include "rdmesh/mesh_oracles.h"

namespace rdmesh {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

bool has_mesh_input(const MeshJob& job) {
  return !job.input_path.empty() || job.input_mesh.has_value();
}

// Whether the job keeps the features of its input (a mesh input outside solid mode).
bool features_on(const MeshJob& job) {
  return job.features_angle_deg.has_value() && has_mesh_input(job) && !job.solid;
}

// The analytic surface of a job without a mesh input: the torus unless it names another.
std::string implicit_name(const MeshJob& job) {
  return job.implicit.empty() ? "torus" : job.implicit;
}

void check_job(const MeshJob& job) {
  const int inputs = (job.input_path.empty() ? 0 : 1) + (job.input_mesh ? 1 : 0) +
                     (job.implicit.empty() ? 0 : 1);
  if (inputs > 1)
    throw InvalidInputError("a mesh job takes one input: a file, a mesh in memory or an "
                            "analytic surface, not several");
  if (job.solid && !has_mesh_input(job))
    throw InvalidInputError("solid mode needs a mesh input (the analytic surfaces are already "
                            "the boundaries of their solids)");
  if (job.features_angle_deg &&
      !(*job.features_angle_deg > 0.0 && *job.features_angle_deg < 180.0))
    throw CriteriaError("the feature angle must lie strictly between 0 and 180 degrees");
  if (!job.feature_file.empty() && !job.features_angle_deg)
    throw InvalidInputError("a feature file needs features on (it cannot go with no features)");
  if (job.lfs) {
    if (!(*job.lfs > 0.0 && std::isfinite(*job.lfs))) {
      std::ostringstream s;
      s << "the local feature size factor F (--lfs) must be positive and finite, got " << *job.lfs;
      throw CriteriaError(s.str());
    }
    if (!job.size_field.empty())
      throw CriteriaError("give a size field file or --lfs, not both");
  }
  const bool field = !job.size_field.empty() || job.lfs;
  // The field's bounds, in the units they are given in (both relative or both not).
  if (field) limit_sizes({}, {}, {job.size, job.min_size, job.gradation});
  if (job.hausdorff && (!(*job.hausdorff > 0.0) || !std::isfinite(*job.hausdorff)))
    throw CriteriaError("the Hausdorff target must be a positive length (got " +
                        std::to_string(*job.hausdorff) + ")");
  if (job.hausdorff && job.relative && *job.hausdorff >= 1.0)
    throw CriteriaError("a Hausdorff target of " + std::to_string(*job.hausdorff) +
                        " of the diagonal is no target: any mesh inside the bounding box is "
                        "closer (give a fraction below 1)");
  if (job.hausdorff && job.solid)
    throw CriteriaError("a Hausdorff target is not offered in solid mode (the distance would "
                        "be measured to the solid's boundary, which the refiner sees through "
                        "winding numbers only)");
  if ((job.min_size || job.gradation) && !field)
    throw CriteriaError("a minimum size or a gradation needs a size field (--size-field or --lfs)");
  if (field && !has_mesh_input(job))
    throw InvalidInputError("a size field needs a mesh input (its sizes are at the input's "
                            "vertices)");
  if (!job.feature_file.empty() && job.solid)
    throw InvalidInputError("a feature file cannot go with solid mode (features are kept on "
                            "the input's own surface)");
}

// The features of a prepared input and one oracle per patch.
struct FeatureInput {
  FeatureSet features;
  std::vector<std::unique_ptr<SurfaceOracle>> patches;
};

FeatureInput build_feature_input(const TriangleMesh& mesh, const MeshJob& job, double size,
                                 const EmbreeOracleOptions& eo) {
  FeatureInput in;
  in.features = detect_features(mesh, mesher_feature_options(job, size));
  const FeatureSet& fs = in.features;
  // Each patch's triangles on the vertices they use (a vertex gets one copy in each patch).
  std::vector<TriangleMesh> sub = split_by_label(fs.mesh, fs.triangle_patch, fs.patches.size());
  // Each patch's oracle answers with the patch's topology (its components' genera and border
  // loops), which an oracle over an open mesh does not know.
  for (TriangleMesh& m : sub) {
    SurfaceTopology topology = SurfaceTopology::of(analyze_topology(m));
    in.patches.push_back(with_topology(make_embree_oracle(std::move(m), eo), std::move(topology)));
  }
  return in;
}

// The job's mesh input as a soup: a mesh in memory goes through the same preparation as a
// file's faces, so both are merged, cleaned and validated alike.
PreparedInput prepare_job_input(const MeshJob& job, MeshJobTimings* timings = nullptr) {
  const auto t = Clock::now();
  PolygonSoup soup;
  if (job.input_mesh) {
    soup.points = job.input_mesh->vertices;
    soup.faces.reserve(job.input_mesh->triangles.size());
    for (const auto& t : job.input_mesh->triangles) soup.faces.push_back({t[0], t[1], t[2]});
  } else {
    soup = read_polygon_soup(job.input_path);
  }
  const auto t_prepare = Clock::now();
  PrepareOptions po;
  po.solid = job.solid;
  po.features = features_on(job);
  PreparedInput prepared = prepare_input(std::move(soup), po);
  if (timings) {
    timings->read_s = std::chrono::duration<double>(t_prepare - t).count();
    timings->prepare_s = seconds_since(t_prepare);
  }
  return prepared;
}

// Self-crossings of a component shallower than this fraction of the size are meshed through.
constexpr double kShallowCrossing = 1e-3;

// A surface that crosses itself has no manifold to recover where its sheets cross; nor do
// two components that meet (even only along shared edges or faces, as copies shifted along
// an axis do, where no edge passes through another triangle's interior). Touching contacts
// within one component, as zero-area seam triangles leave, are tolerated, and so are
// crossings within a component shallower than a thousandth of the size everywhere (the
// corner of a zero-area seam triangle rounded off its line makes its neighbours cross by
// 1e-17): far below what the mesh resolves, they are meshed as a surface, with a warning
// (returned).
std::optional<std::string> refuse_self_intersection(const TriangleMesh& mesh, double size) {
  const std::vector<std::uint32_t> component = component_ids(mesh);
  const auto any = find_crossing_or_contact_between_groups(mesh, component);
  if (!any) return std::nullopt;
  const double shallow = kShallowCrossing * size;
  const auto pair = component[any->first] != component[any->second]
                        ? any
                        : find_crossing_or_contact_between_groups(mesh, component, shallow);
  const auto near = [&](std::uint32_t t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 at = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
    std::ostringstream s;
    s << "(" << at.x << ", " << at.y << ", " << at.z << ")";
    return s.str();
  };
  if (!pair) {
    std::ostringstream w;
    w << "the input surface crosses itself (triangles " << any->first << " and " << any->second
      << " near " << near(any->first) << ", after merging duplicate points), but nowhere by "
      << "more than " << shallow << " (" << kShallowCrossing
      << " of the size): meshed as a surface; --solid meshes the boundary of the solid it "
         "encloses";
    return w.str();
  }
  const char* how = component[pair->first] == component[pair->second]
                        ? "cross"
                        : "of two different components meet";
  std::ostringstream msg;
  msg << "the input surface intersects itself: triangles " << pair->first << " and "
      << pair->second << " (after merging duplicate points) " << how << " near "
      << near(pair->first);
  // An open input encloses a solid only once its holes are closed, which --solid does for
  // small ones only.
  const std::size_t border = analyze_topology(mesh).border_edges;
  if (border > 0)
    msg << "; the input is also open (" << border << " border edges), so it encloses a solid only "
        << "if --solid can close its holes (by cones adding at most 5% of its area); otherwise "
        << "the crossing must be mended in the input";
  else
    msg << "; to mesh the boundary of the solid it encloses (the union of the overlapping "
           "parts), run again with --solid";
  throw InvalidInputError(msg.str());
}

// The warnings of what orient_for_solid and prepare_input's solid mode repaired.
void warn_solid_repairs(const SolidOrientation& oriented, const InputRepairs& repairs,
                        double input_area, std::vector<std::string>& warnings) {
  if (oriented.reoriented_triangles > 0)
    warnings.push_back(std::to_string(oriented.reoriented_triangles) +
                       " input triangles faced against their neighbours and were turned");
  if (oriented.holes_closed > 0) {
    std::ostringstream w;
    w << oriented.holes_closed << (oriented.holes_closed == 1 ? " hole (" : " holes (")
      << oriented.hole_edges << " border edges) closed by cones from their centroids, area "
      << oriented.hole_area << " (" << 100.0 * oriented.hole_area / input_area
      << "% of the input's): the surface meshed there is the cone, not the input";
    warnings.push_back(w.str());
  }
  if (repairs.pinched_vertices_split > 0)
    warnings.push_back(std::to_string(repairs.pinched_vertices_split) +
                       " copies made of pinched vertices (fans of triangles that share only a "
                       "point)");
  if (repairs.opposite_triangle_pairs_removed > 0)
    warnings.push_back(std::to_string(repairs.opposite_triangle_pairs_removed) +
                       " pairs of input triangles on the same corners faced opposite ways (a "
                       "wall inside the solid) and were removed");
  for (std::size_t c = 0; c < oriented.flipped.size(); ++c)
    if (oriented.flipped[c])
      warnings.push_back("input component " + std::to_string(c) +
                         " was turned the other way out: at nesting depth " +
                         std::to_string(oriented.nesting_depth[c]) + " it bounds " +
                         (oriented.nesting_depth[c] % 2 == 0 ? "material (normals out)"
                                                             : "a cavity (normals in)"));
}

// Where the solid's boundary (the reference) is itself not a manifold: parts that touch
// along an edge (four or more of its triangles there) or at a point. No closed manifold mesh
// has that shape; the run is made all the same (its status says what came of it).
std::optional<std::string> non_manifold_boundary(const TriangleMesh& boundary,
                                                 const MeshTopology& topology) {
  if (topology.non_manifold_edges == 0 && topology.non_manifold_vertices == 0) return std::nullopt;
  std::ostringstream w;
  w << "the solid's boundary is not a manifold: ";
  if (topology.non_manifold_edges > 0) {
    const std::vector<EdgeUse> edges = sorted_edge_uses(boundary.triangles);
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
      if (j - i >= 3) {
        const Vec3 at = 0.5 * (boundary.vertices[edges[i].lo] + boundary.vertices[edges[i].hi]);
        w << topology.non_manifold_edges
          << (topology.non_manifold_edges == 1 ? " edge is" : " edges are") << " shared by "
          << (j - i) << " or more of its triangles (for example near (" << at.x << ", " << at.y
          << ", " << at.z << "): parts of the solid touch along an edge there)";
        break;
      }
      i = j;
    }
  } else {
    w << topology.non_manifold_vertices
      << (topology.non_manifold_vertices == 1 ? " vertex is" : " vertices are")
      << " pinched (parts of the solid touch at a point)";
  }
  w << "; no closed manifold mesh has its shape there";
  return w.str();
}

// Solid mode: orients the prepared input by nesting depth, computes the solid's boundary
// the independent way (its topology is what the refiner's topology repair aims at), and
// builds the winding-number oracle.
std::unique_ptr<SurfaceOracle> build_solid_oracle(PreparedInput prepared,
                                                  const EmbreeOracleOptions& eo,
                                                  MeshJobResult& run) {
  const double input_area = surface_area(prepared.mesh);
  SolidOrientation oriented = orient_for_solid(std::move(prepared.mesh));
  warn_solid_repairs(oriented, prepared.repairs, input_area, run.warnings);
  SolidSummary& summary = run.solid.emplace();
  SolidOracleOptions so;
  so.embree = eo;
  try {
    const auto t_ref = Clock::now();
    run.reference = solid_boundary_reference(oriented.mesh);
    const MeshTopology rt = analyze_topology(*run.reference);
    if (rt.closed() && rt.manifold()) so.topology = SurfaceTopology::of(rt);
    SolidReferenceSummary& ref = summary.reference.emplace();
    ref.triangles = run.reference->triangles.size();
    ref.closed_manifold = rt.closed() && rt.manifold();
    ref.components = rt.components.size();
    ref.component_genus = rt.sorted_genera();
    ref.non_manifold_edges = rt.non_manifold_edges;
    ref.non_manifold_vertices = rt.non_manifold_vertices;
    ref.seconds = seconds_since(t_ref);
    if (const auto why = non_manifold_boundary(*run.reference, rt)) run.warnings.push_back(*why);
  } catch (const InvalidInputError& e) {
    run.reference.reset();
    summary.reference.reset();
    run.warnings.push_back(std::string("the solid's topology is unknown: ") + e.what());
    summary.reference_error = e.what();
  }
  summary.flipped_components = oriented.flipped_components;
  summary.reoriented_triangles = oriented.reoriented_triangles;
  summary.holes_closed = oriented.holes_closed;
  summary.hole_border_edges = oriented.hole_edges;
  summary.hole_cone_area = oriented.hole_area;
  summary.nesting_depth = oriented.nesting_depth;
  summary.intersecting_components = oriented.intersecting_components;
  auto solid_oracle = make_solid_oracle(std::move(oriented.mesh), so);
  summary.oracle = solid_oracle->solid_info();
  return solid_oracle;
}

// The plain mode: the Embree oracle over the prepared input, which must not cross itself.
std::unique_ptr<SurfaceOracle> build_plain_oracle(PreparedInput prepared,
                                                  const EmbreeOracleOptions& eo,
                                                  const MeshJob& job, MeshJobResult& run) {
  const MeshTopology& topology = *run.input.mesh_topology;
  for (std::size_t c = 0; c < topology.components.size(); ++c)
    if (topology.components[c].border_edges == 0 && topology.components[c].signed_volume < 0)
      run.warnings.push_back("input component " + std::to_string(c) +
                             " encloses a negative volume: its normals point inward (or it "
                             "bounds a cavity); the output is oriented as the input there");
  if (job.keep_reference) run.reference = prepared.mesh;
  return make_embree_oracle(std::move(prepared.mesh), eo);
}

// Loads a mesh input, fills what the report says about it and builds its oracle.
std::unique_ptr<SurfaceOracle> load_mesh_input(const MeshJob& job, MeshJobResult& run) {
  PreparedInput prepared = prepare_job_input(job, &run.timings);
  auto t = Clock::now();
  if (!job.solid) {
    // The size, as the criteria will set it, from the input's own box.
    const double size = job_facet_size(job, bounding_box(prepared.mesh).diagonal());
    if (auto warning = refuse_self_intersection(prepared.mesh, size))
      run.warnings.push_back(std::move(*warning));
  }
  run.timings.input_check_s = seconds_since(t);
  run.timings.load_s = run.timings.read_s + run.timings.prepare_s + run.timings.input_check_s;
  InputSummary& info = run.input;
  info.source = job.input_mesh ? "memory" : job.input_path;
  info.mesh_topology = prepared.topology;
  info.repairs = prepared.repairs;
  info.vertices = prepared.mesh.vertices.size();
  info.facets = prepared.mesh.triangles.size();
  t = Clock::now();
  EmbreeOracleOptions eo;
  eo.threads = job.options.threads;
  if (prepared.repairs.border_points_welded > 0)
    run.warnings.push_back(std::to_string(prepared.repairs.border_points_welded) +
                           " points on border edges were welded to a border point within "
                           "1e-6 of the diagonal (a crack closed)");
  std::unique_ptr<SurfaceOracle> oracle =
      job.solid ? build_solid_oracle(std::move(prepared), eo, run)
                : build_plain_oracle(std::move(prepared), eo, job, run);
  run.timings.oracle_build_s = seconds_since(t);
  return oracle;
}

// The input as read, for the size field: the file's vertices in its order (what the field's
// sizes are given at), polygons split into fans.
TriangleMesh size_field_mesh(const MeshJob& job) {
  if (job.input_mesh) return *job.input_mesh;
  const PolygonSoup soup = read_polygon_soup(job.input_path);
  TriangleMesh mesh;
  mesh.vertices = soup.points;
  for (const auto& f : soup.faces)
    for (std::size_t k = 2; k < f.size(); ++k)
      mesh.triangles.push_back({static_cast<std::uint32_t>(f[0]),
                                static_cast<std::uint32_t>(f[k - 1]),
                                static_cast<std::uint32_t>(f[k])});
  return mesh;
}

// A field's sizes as read, checked before any work; limited once the diagonal is known.
// With --lfs the sizes are estimated then, from the input as read.
struct FieldInput {
  TriangleMesh mesh;
  std::vector<double> sizes;
};

std::optional<FieldInput> read_job_field(const MeshJob& job) {
  if (job.size_field.empty() && !job.lfs) return std::nullopt;
  FieldInput in;
  in.mesh = size_field_mesh(job);
  if (!job.lfs) in.sizes = read_size_field(job.size_field, in.mesh.vertices.size());
  return in;
}

std::shared_ptr<const SizeField> limited_field(FieldInput in, const MeshJob& job,
                                               double diagonal, LfsFieldSummary* summary) {
  const double unit = job.relative ? diagonal : 1.0;
  SizeFieldLimits limits;
  if (job.size) limits.max_size = *job.size * unit;
  if (job.min_size) limits.min_size = *job.min_size * unit;
  limits.gradation = job.gradation;
  auto nearest = std::shared_ptr<const SurfaceOracle>(make_aabb_oracle(in.mesh));
  if (job.lfs) {
    /* ε(x) = F × lfs(x), between the size (by default the default size: lfs alone would
       give a ball-shaped part balls of a tenth of its diagonal, of the right topology but a
       poor approximation) and the minimum size (by default kLfsMinSize of it). The
       estimate's rays go through the exact AABB oracle, as `verify` builds it: the same
       field in both. */
    const auto t = Clock::now();
    LfsFieldSummary lfs;
    lfs.factor = *job.lfs;
    lfs.crease_angle_deg = job.features_angle_deg.value_or(60.0);
    lfs.max_size = requested_facet_size(job.size, job.relative, diagonal);
    lfs.min_size = job.min_size ? *job.min_size * unit : kLfsMinSize * lfs.max_size;
    if (lfs.min_size > lfs.max_size) {
      std::ostringstream s;
      s << "the minimum size " << lfs.min_size << " is above the default size " << lfs.max_size
        << " (0.01 of the diagonal), the upper bound of --lfs: give --size too";
      throw CriteriaError(s.str());
    }
    limits.max_size = lfs.max_size;
    limits.min_size = lfs.min_size;
    lfs.estimate = estimate_lfs(in.mesh, *nearest,
                                {.crease_angle_deg = lfs.crease_angle_deg,
                                 .threads = job.options.threads});
    in.sizes = lfs.estimate.lfs;
    for (double& h : in.sizes) h *= lfs.factor;
    lfs.seconds = seconds_since(t);
    if (summary) *summary = std::move(lfs);
  }
  std::vector<double> sizes = limit_sizes(in.mesh, std::move(in.sizes), limits);
  return std::make_shared<const SizeField>(std::move(in.mesh), std::move(sizes),
                                           std::move(nearest));
}

// The criteria the job asks for on a surface of this bounding-box diagonal.
Criteria job_criteria(const MeshJob& job, double diagonal, std::optional<FieldInput> field,
                      std::optional<LfsFieldSummary>& lfs) {
  Criteria criteria;
  const double unit = job.relative ? diagonal : 1.0;
  criteria.facet_size = job_facet_size(job, diagonal);
  if (field) {
    LfsFieldSummary summary;
    criteria.facet_size_field = limited_field(std::move(*field), job, diagonal, &summary);
    criteria.facet_size = criteria.facet_size_field->max();
    if (job.lfs) lfs = std::move(summary);
  }
  criteria.facet_angle_deg = job.angle_deg;
  if (job.distance) criteria.facet_distance = *job.distance * unit;
  if (job.hausdorff) criteria.facet_hausdorff = *job.hausdorff * unit;
  validate_criteria(criteria, job.options.force);
  return criteria;
}

// Islands thinner than this many sizes join the patch around them (FeatureOptions::
// min_island_width): detail below the size is not kept.
constexpr double kMinIslandWidth = 0.5;
// Patches thinner than the curves' floor (FeatureCurves::kFloor, 1e-3 of the size) join a
// neighbour: no sample could resolve them.
constexpr double kMinPatchWidth = 1e-3;
// Creases are continued along folds sharper than this fraction of the feature angle
// (FeatureOptions::continuation_deg): 15° at the default 60°. Measured on the property's
// random unions of boxes and cylinders (48-sided, 7.5° between sides), the share that fell
// back to the smooth mesh: 27% without, 3% at 15°, 5% at 20°, 8% at 30° (60 cases, seed 11);
// 24%, 6%, 8%, 10% (100 cases, seed 29).
constexpr double kContinuation = 0.25;

}  // namespace

FeatureOptions mesher_feature_options(const MeshJob& job, double size) {
  if (!job.features_angle_deg)
    throw InvalidInputError("mesher_feature_options: the job has no features (--no-features)");
  FeatureOptions fo;
  fo.angle_deg = *job.features_angle_deg;
  fo.min_island_width = kMinIslandWidth * size;
  fo.min_patch_width = kMinPatchWidth * size;
  fo.continuation_deg = kContinuation * fo.angle_deg;
  if (!job.feature_file.empty()) {
    fo.polylines = read_polylines(job.feature_file, &fo.polyline_lines);
    fo.polylines_path = job.feature_file;
  }
  return fo;
}

std::shared_ptr<const SizeField> job_size_field(const MeshJob& job, double diagonal,
                                                LfsFieldSummary* lfs) {
  check_job(job);
  std::optional<FieldInput> in = read_job_field(job);
  return in ? limited_field(std::move(*in), job, diagonal, lfs) : nullptr;
}

double requested_facet_size(const std::optional<double>& size, bool relative, double diagonal) {
  return size ? *size * (relative ? diagonal : 1.0) : 0.01 * diagonal;
}

double job_facet_size(const MeshJob& job, double diagonal) {
  if (!job.size && job.hausdorff) return kHausdorffDefaultSize * diagonal;
  return requested_facet_size(job.size, job.relative, diagonal);
}

const std::vector<std::string>& implicit_surface_names() {
  static const std::vector<std::string> names = {"torus", "sphere", "ellipsoid", "two-spheres"};
  return names;
}

std::unique_ptr<SurfaceOracle> make_named_implicit_oracle(const std::string& name) {
  if (name == "torus") return make_implicit_oracle({ImplicitShape::torus(1.0, 0.4)});
  if (name == "sphere") return make_implicit_oracle({ImplicitShape::sphere(1.0)});
  if (name == "ellipsoid") return make_implicit_oracle({ImplicitShape::ellipsoid(1.0, 0.6, 0.4)});
  if (name == "two-spheres")
    return make_implicit_oracle(
        {ImplicitShape::sphere(1.0, {-1.5, 0, 0}), ImplicitShape::sphere(0.7, {1.5, 0, 0})});
  throw InvalidInputError("unknown analytic surface '" + name +
                          "' (choose torus, sphere, ellipsoid or two-spheres)");
}

MeshJobResult run_mesh_job(const MeshJob& job) {
  check_job(job);
  // A size field is read and checked before any work.
  std::optional<FieldInput> field = read_job_field(job);
  MeshJobResult run;
  std::unique_ptr<SurfaceOracle> oracle;
  if (has_mesh_input(job)) {
    oracle = load_mesh_input(job, run);
  } else {
    const auto t = Clock::now();
    const std::string name = implicit_name(job);
    oracle = make_named_implicit_oracle(name);
    run.timings.load_s = seconds_since(t);
    run.input.source = "implicit:" + name;
  }
  InputSummary& info = run.input;
  info.description = oracle->description();
  info.bbox_diagonal = oracle->bounding_box().diagonal();
  info.area = oracle->area();
  if (const auto topo = oracle->topology()) info.component_genus = topo->component_genus;

  const Criteria criteria = job_criteria(job, info.bbox_diagonal, std::move(field), run.lfs);
  // A mesh input with features: its curves, corners and patches; without any (a closed smooth
  // input), meshed as without features.
  std::optional<FeatureInput> features;
  if (features_on(job)) {
    const auto t_features = Clock::now();
    EmbreeOracleOptions eo;
    eo.threads = job.options.threads;
    features = build_feature_input(*oracle->triangle_mesh(), job, criteria.facet_size, eo);
    if (features->features.empty() && job.feature_file.empty()) features.reset();
    run.timings.oracle_build_s += seconds_since(t_features);
  }
  const auto t = Clock::now();
  if (features) {
    PiecewiseSurface surface;
    surface.features = &features->features;
    surface.whole = oracle.get();
    for (const auto& p : features->patches) surface.patches.push_back(p.get());
    run.result = mesh_piecewise_smooth(surface, criteria, job.options);
    run.result.features->angle_deg = *job.features_angle_deg;
    run.result.features->feature_file = job.feature_file;
    // A closed manifold input whose features could not all be kept (a scan's noisy creases,
    // curves meeting where two patches fold onto each other) is meshed as one smooth surface
    // instead, as --no-features would; the features section says why. Not with the user's
    // own polylines, which they asked for by name.
    const Status s = run.result.status;
    const MeshTopology& input_topology = *run.input.mesh_topology;
    if ((s == Status::NotManifold || s == Status::VertexLimitReached) && job.feature_file.empty() &&
        input_topology.closed() && input_topology.manifold()) {
      FeatureQuality kept_not = *run.result.features;
      kept_not.kept = false;
      kept_not.not_kept = run.result.reason;
      run.warnings.push_back("the input's features could not all be kept (" + run.result.reason +
                             "): meshed as one smooth surface instead, as with --no-features");
      run.result = mesh_surface(*oracle, criteria, job.options);
      run.result.features = std::move(kept_not);
    }
  } else {
    run.result = mesh_surface(*oracle, criteria, job.options);
  }
  run.timings.mesh_s = seconds_since(t);
  if (run.result.status == Status::NotManifold && run.solid && run.solid->reference &&
      (run.solid->reference->non_manifold_edges > 0 ||
       run.solid->reference->non_manifold_vertices > 0))
    run.result.reason = "the solid's boundary itself is not a manifold (parts of it touch along "
                        "an edge or at a point; see the warnings), so no closed manifold mesh "
                        "has its shape: " + run.result.reason;
  // In solid mode the vertices' distance to the solid's boundary is measured against the
  // exact reference boundary (as verify's on_surface) when there is one: the solid oracle's
  // closest point judges buried or not with probes 1e-5 of the diagonal long, and took two
  // of bones' vertices, on the boundary, for buried. A cancelled run is not measured: its
  // caller wants it to stop.
  if (job.solid && run.reference && !run.result.mesh.vertices.empty() &&
      run.result.status != Status::Cancelled)
    run.result.quality.max_vertex_distance = max_vertex_distance(
        run.result.mesh, *make_aabb_oracle(*run.reference), job.options.threads);
  return run;
}

std::unique_ptr<SurfaceOracle> make_reference_oracle(const MeshJob& job) {
  check_job(job);
  if (!has_mesh_input(job)) return make_named_implicit_oracle(implicit_name(job));
  TriangleMesh prepared = prepare_job_input(job).mesh;
  if (job.solid) prepared = solid_boundary_reference(orient_for_solid(std::move(prepared)).mesh);
  return make_aabb_oracle(std::move(prepared));
}

std::unique_ptr<SurfaceOracle> make_reference_oracle(const MeshJob& job,
                                                     const MeshJobResult& run) {
  if (run.reference) return make_aabb_oracle(*run.reference);
  if (run.solid)
    throw InvalidInputError("there is no reference surface to check against: the solid's "
                            "boundary could not be computed (" + run.solid->reference_error +
                            ")");
  return make_reference_oracle(job);
}

SampleMesh mesh_random_sample(const SurfaceRequest& request, std::uint64_t seed) {
  SampleMesh sample;
  sample.surface = random_surface_from_seed(request, seed);
  Criteria criteria;
  criteria.facet_size = sample.surface.size;
  sample.result = mesh_surface(*make_implicit_oracle(sample.surface.shapes), criteria);
  if (sample.result.status != Status::Converged) return sample;
  VerifyOptions vo;
  vo.size = sample.surface.size;
  // A fresh oracle: verify trusts nothing of the run's.
  sample.verdict =
      verify_mesh(sample.result.mesh, *make_implicit_oracle(sample.surface.shapes), vo);
  return sample;
}

}  // namespace rdmesh
