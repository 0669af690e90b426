find_package(benchmark REQUIRED)
# CGAL's TBB support (CGAL::TBB_support, defines CGAL_LINKED_WITH_TBB) for Mesh_3's
# Parallel_tag in the side-by-side comparison.
include(CGAL_TBB_support)

set(RDMESH_BENCH_MESHES_DIR "${CMAKE_SOURCE_DIR}/../shared/meshes")

# Helpers shared by the benchmarks: forked measured runs, CGAL Delaunay builds, the JSON
# and tables of the side-by-side's modes.
add_library(rdmesh_bench_support STATIC measured_child.cpp delaunay_build.cpp
            dual_like_segments.cpp bench_report.cpp)
target_include_directories(rdmesh_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdmesh_bench_support PUBLIC rdmesh::core nlohmann_json::nlohmann_json
                      PRIVATE CGAL::CGAL)
target_compile_options(rdmesh_bench_support PRIVATE ${RDMESH_WARNINGS})

# The two translation units that include CGAL Mesh_3 (heavy: each alone, without features
# and with them).
add_library(rdmesh_bench_cgal_mesh3 STATIC cgal_mesh3.cpp cgal_mesh3_features.cpp)
target_include_directories(rdmesh_bench_cgal_mesh3 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdmesh_bench_cgal_mesh3 PUBLIC rdmesh::core
                      PRIVATE rdmesh_bench_support CGAL::CGAL)
if(TARGET CGAL::TBB_support)
  target_link_libraries(rdmesh_bench_cgal_mesh3 PRIVATE CGAL::TBB_support)
endif()

add_executable(rdmesh_micro_benchmarks micro_oracles.cpp micro_delaunay_criteria.cpp
               micro_embree_packets.cpp)
target_link_libraries(rdmesh_micro_benchmarks PRIVATE rdmesh::core rdmesh::oracle_embree
                      rdmesh::oracle_aabb rdmesh::oracle_implicit rdmesh_bench_support
                      rdmesh::embree benchmark::benchmark)
target_compile_definitions(rdmesh_micro_benchmarks PRIVATE
  RDMESH_MESHES_DIR="${RDMESH_BENCH_MESHES_DIR}")

# read_polygon_soup's MB/s and triangles/s on generated large inputs (run:
# build/benchmarks/rdmesh_io_benchmarks).
add_executable(rdmesh_io_benchmarks io_readers.cpp)
target_link_libraries(rdmesh_io_benchmarks PRIVATE rdmesh::core benchmark::benchmark)
target_compile_options(rdmesh_io_benchmarks PRIVATE ${RDMESH_WARNINGS})

# rdmesh and CGAL Mesh_3 side by side (run: build/benchmarks/rdmesh_side_by_side).
add_executable(rdmesh_side_by_side side_by_side.cpp features_mode.cpp)
target_link_libraries(rdmesh_side_by_side PRIVATE rdmesh::core rdmesh::oracle_embree
                      rdmesh::oracle_aabb rdmesh::oracle_implicit rdmesh_bench_support
                      rdmesh_bench_cgal_mesh3 rdmesh::pipeline CLI11::CLI11
                      nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(rdmesh_side_by_side PRIVATE ${RDMESH_WARNINGS})
target_compile_definitions(rdmesh_side_by_side PRIVATE
  RDMESH_MESHES_DIR="${RDMESH_BENCH_MESHES_DIR}")

# The whole process, file in and file out, rdmesh's command against CGAL Mesh_3's whole run,
# on the shared meshes and a scale series (run: build/benchmarks/rdmesh_whole_process).
add_executable(rdmesh_whole_process whole_process.cpp)
target_link_libraries(rdmesh_whole_process PRIVATE rdmesh::core rdmesh_bench_support
                      rdmesh_bench_cgal_mesh3 CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(rdmesh_whole_process PRIVATE ${RDMESH_WARNINGS})
target_compile_definitions(rdmesh_whole_process PRIVATE
  RDMESH_MESHES_DIR="${RDMESH_BENCH_MESHES_DIR}")

# What a Hausdorff target costs by four routes (run: build/benchmarks/rdmesh_hausdorff_table
# MESH.off...; see its header).
add_executable(rdmesh_hausdorff_table hausdorff_table.cpp)
target_link_libraries(rdmesh_hausdorff_table PRIVATE rdmesh::core rdmesh::oracle_aabb
                      rdmesh_bench_cgal_mesh3 rdmesh::pipeline CLI11::CLI11
                      nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(rdmesh_hausdorff_table PRIVATE ${RDMESH_WARNINGS})
