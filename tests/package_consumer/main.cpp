// The installed package as a user sees it: public headers, rdmesh::rdmesh, nothing else.
// Meshes the analytic sphere and a box given in memory with run_mesh_job, checks each
// result (converged, closed manifold, genus 0, vertices) and verifies the sphere's mesh
// against a fresh reference. Exits 1 with a line per failure, 0 when all hold.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "rdmesh/mesh.h"
#include "rdmesh/pipeline.h"
#include "rdmesh/verify.h"

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "FAILED: %s\n", what.c_str());
    ++failures;
  }
}

// The run's mesh is a converged closed manifold sphere (genus 0, one component).
void check_run(const std::string& name, const rdmesh::MeshJobResult& run) {
  const rdmesh::TriangleMesh& mesh = run.result.mesh;
  check(run.result.status == rdmesh::Status::Converged,
        name + " converged (" + run.result.reason + ")");
  check(!mesh.vertices.empty() && !mesh.triangles.empty(), name + " has vertices and facets");
  const rdmesh::MeshTopology topo = rdmesh::analyze_topology(mesh);
  check(topo.closed() && topo.manifold() && topo.oriented(), name + " is a closed oriented manifold");
  check(topo.sorted_genera() == std::vector<int>{0}, name + " is one sphere (genus 0)");
  std::printf("%s: %zu vertices, %zu facets, %.2f s\n", name.c_str(), mesh.vertices.size(),
              mesh.triangles.size(), run.timings.mesh_s);
}

// The box [0, 1]³ as 12 outward triangles: sharp edges and corners, so the run keeps
// features (the Embree oracle per patch).
rdmesh::TriangleMesh unit_box() {
  rdmesh::TriangleMesh box;
  for (int i = 0; i < 8; ++i) box.vertices.push_back({double(i & 1), double(i >> 1 & 1), double(i >> 2)});
  box.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return box;
}

}  // namespace

int main() {
  try {
    rdmesh::MeshJob sphere;
    sphere.implicit = "sphere";
    sphere.size = 0.05;
    sphere.relative = true;
    const rdmesh::MeshJobResult sphere_run = rdmesh::run_mesh_job(sphere);
    check_run("sphere", sphere_run);

    const auto reference = rdmesh::make_reference_oracle(sphere, sphere_run);
    rdmesh::VerifyOptions verify;
    verify.size = sphere_run.result.criteria.facet_size;
    verify.hausdorff = false;
    const rdmesh::VerifyReport verdict =
        rdmesh::verify_mesh(sphere_run.result.mesh, *reference, verify);
    check(verdict.passed(), "the sphere's mesh passes verify (failed: " + verdict.failed_names() + ")");

    rdmesh::MeshJob box;
    box.input_mesh = unit_box();
    box.size = 0.05;
    box.relative = true;
    const rdmesh::MeshJobResult box_run = rdmesh::run_mesh_job(box);
    check_run("box", box_run);
    check(box_run.result.features && box_run.result.features->kept, "the box keeps its features");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAILED: exception: %s\n", e.what());
    return 1;
  }
  if (failures > 0) return 1;
  std::printf("package consumer: all checks passed\n");
  return 0;
}
