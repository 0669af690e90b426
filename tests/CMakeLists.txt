find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)

# Real meshes shared by the team (CI has them too). Overridable at run time with the
# environment variable RDMESH_MESHES_DIR.
set(RDMESH_MESHES_DIR "${CMAKE_SOURCE_DIR}/../shared/meshes" CACHE PATH "Folder of the shared test meshes")
get_filename_component(RDMESH_MESHES_DIR "${RDMESH_MESHES_DIR}" ABSOLUTE)

add_library(rdmesh_test_support STATIC support/test_support.cpp)
target_include_directories(rdmesh_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(rdmesh_test_support PUBLIC rdmesh::core rdmesh::verify rdmesh::oracle_embree
                      rdmesh::oracle_aabb rdmesh::oracle_implicit rdmesh::oracle_solid rdmesh::tetgen GTest::gtest)
target_compile_definitions(rdmesh_test_support PUBLIC
  RDMESH_MESHES_DIR="${RDMESH_MESHES_DIR}"
  RDMESH_CLI_PATH="$<TARGET_FILE:rdmesh>")

# Fast tests: one executable, label `unit`.
add_executable(rdmesh_unit_tests
  unit/test_geometry_topology.cpp
  unit/test_circumcenter.cpp
  unit/test_pass_helper.cpp
  unit/test_io.cpp
  unit/test_oracles.cpp
  unit/test_criteria.cpp
  unit/test_fuzz_regression.cpp
  fuzz/fuzz_targets.cpp
  unit/test_export.cpp
  unit/test_page_arena.cpp
  unit/test_surface_grid.cpp
  unit/test_crease_protection.cpp
  unit/test_features.cpp
  unit/test_feature_measures.cpp
  unit/test_size_field.cpp
  unit/test_lfs.cpp
)
target_link_libraries(rdmesh_unit_tests PRIVATE rdmesh_test_support rdmesh_cli_lib rdmesh_oracle_common
                      GTest::gtest_main TBB::tbb)
target_compile_definitions(rdmesh_unit_tests PRIVATE
  RDMESH_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus"
  RDMESH_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/unit/golden")
# The dual-edge unit tests look at the refiner through an internal header.
target_include_directories(rdmesh_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/oracles/common)
gtest_discover_tests(rdmesh_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# End-to-end runs of the mesher (library and CLI), label `e2e`.
add_executable(rdmesh_e2e_tests
  e2e/test_mesh_implicit.cpp
  e2e/test_mesh_real.cpp
  e2e/test_cli.cpp
  e2e/test_verify.cpp
  e2e/test_tetgen.cpp
  e2e/test_solid.cpp
  e2e/test_pipeline.cpp
  e2e/test_mesh_features.cpp
  e2e/test_size_field.cpp
  e2e/test_lfs.cpp
  e2e/test_hausdorff.cpp
)
target_link_libraries(rdmesh_e2e_tests PRIVATE rdmesh_test_support rdmesh::pipeline GTest::gtest_main
                      nlohmann_json::nlohmann_json)
add_dependencies(rdmesh_e2e_tests rdmesh)
gtest_discover_tests(rdmesh_e2e_tests PROPERTIES LABELS e2e TIMEOUT 900 DISCOVERY_TIMEOUT 60)

# Property-based tests (RapidCheck), label `property`. The seed is fixed so that CI is
# reproducible; hunt with others: RC_PARAMS="max_success=200" ./rdmesh_property_tests
set(RDMESH_RC_PARAMS "max_success=12 seed=20261214" CACHE STRING "RC_PARAMS for ctest's property tests")
add_executable(rdmesh_property_tests property/test_properties.cpp)
target_link_libraries(rdmesh_property_tests PRIVATE rdmesh_test_support rdmesh::pipeline rapidcheck
                      rapidcheck_gtest GTest::gtest_main)
gtest_discover_tests(rdmesh_property_tests PROPERTIES LABELS property TIMEOUT 900
                     ENVIRONMENT "RC_PARAMS=${RDMESH_RC_PARAMS}" DISCOVERY_TIMEOUT 60)

# libFuzzer targets (clang, -DRDMESH_FUZZ=ON): rdmesh_fuzz_load, rdmesh_fuzz_cli.
if(RDMESH_FUZZ)
  foreach(target load cli)
    add_executable(rdmesh_fuzz_${target} fuzz/fuzz_main.cpp fuzz/fuzz_targets.cpp)
    target_link_libraries(rdmesh_fuzz_${target} PRIVATE rdmesh_cli_lib rdmesh::core)
    target_link_options(rdmesh_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  target_compile_definitions(rdmesh_fuzz_cli PRIVATE RDMESH_FUZZ_TARGET_CLI=1)
endif()
