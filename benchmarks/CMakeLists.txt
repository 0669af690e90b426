find_package(benchmark REQUIRED)

add_executable(rdmesh_micro_benchmarks micro_oracles.cpp)
target_link_libraries(rdmesh_micro_benchmarks PRIVATE rdmesh::core rdmesh::oracle_embree
                      rdmesh::oracle_aabb rdmesh::oracle_implicit benchmark::benchmark)
target_compile_definitions(rdmesh_micro_benchmarks PRIVATE
  RDMESH_MESHES_DIR="${CMAKE_SOURCE_DIR}/../shared/meshes")
