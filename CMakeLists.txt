cmake_minimum_required(VERSION 3.20)
project(rdmesh VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RDMESH_BUILD_TESTS "Build the test suite" ON)
option(RDMESH_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(RDMESH_EXPENSIVE_CHECKS "Turn on expensive internal checks" OFF)
option(RDMESH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RDMESH_UNITY_REFINE "Compile the refinement's files as one translation unit" ON)
option(RDMESH_BUILD_PYTHON "Build the Python module (python/, pybind11; setup.py turns it on)" OFF)
if(RDMESH_BUILD_PYTHON)
  # The module is a shared object, so the static libraries it links are position
  # independent. Only in the module's own build (setup.py's build-python/): the tool's and
  # the tests' code stays as it was.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

option(RDMESH_FUZZ "Build the libFuzzer targets (clang only; implies the sanitizers)" OFF)
if(RDMESH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RDMESH_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ ...")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(RDMESH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# CGAL would otherwise force CMAKE_BUILD_TYPE and print warnings about it.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
set(RDMESH_CGAL_MIN_VERSION 5.5)
find_package(CGAL ${RDMESH_CGAL_MIN_VERSION} REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# fast_float (header-only; Debian's libfast-float-dev): the mesh readers' numbers.
find_package(FastFloat REQUIRED)

# Embree 3 from Debian exports a plain `embree` target. Installed with the package (the
# static oracle_embree links it), where rdmeshConfig.cmake finds embree again.
add_library(rdmesh_embree_dep INTERFACE)
target_link_libraries(rdmesh_embree_dep INTERFACE embree)
add_library(rdmesh::embree ALIAS rdmesh_embree_dep)
set_target_properties(rdmesh_embree_dep PROPERTIES EXPORT_NAME embree)

set(RDMESH_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# ---------------------------------------------------------------------------------------
# The refinement (src/refine/, see refiner.h for its layers): the only code that sees CGAL's
# triangulation. Its files are compiled as one unity translation unit: CGAL's headers are
# parsed once, and the hot paths of the layers inline into each other as they did when the
# refiner was one file.
set(RDMESH_REFINE_SOURCES
  src/refine/refiner.cpp
  src/refine/facet_batch.cpp
  src/refine/protection.cpp
  src/refine/split.cpp
  src/refine/manifold_repair.cpp
  src/refine/coverage_repair.cpp
  src/refine/follow.cpp
  src/refine/feature_distance.cpp
  src/refine/topology_repair.cpp
  src/refine/lone_points.cpp
  src/refine/extraction.cpp
  src/refine/probes.cpp
  src/refine/mesh_surface.cpp
  src/refine/piecewise.cpp
  src/refine/patch.cpp
  src/refine/hausdorff_repair.cpp
)
add_library(rdmesh_refine OBJECT ${RDMESH_REFINE_SOURCES})
target_include_directories(rdmesh_refine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rdmesh_refine PRIVATE CGAL::CGAL TBB::tbb)
# CGAL compiles its Parallel_tag code only when told that TBB is linked: the refiner's
# triangulation data structure (per-thread free lists, for the split's two halves; their
# blocks come from src/page_arena.cpp).
target_compile_definitions(rdmesh_refine PRIVATE CGAL_LINKED_WITH_TBB)
target_compile_options(rdmesh_refine PRIVATE ${RDMESH_WARNINGS})
set_target_properties(rdmesh_refine PROPERTIES UNITY_BUILD ${RDMESH_UNITY_REFINE}
                                               UNITY_BUILD_BATCH_SIZE 0)
if(RDMESH_EXPENSIVE_CHECKS)
  target_compile_definitions(rdmesh_refine PRIVATE RDMESH_EXPENSIVE_CHECKS=1)
endif()

# rdmesh::core — the engine. CGAL-heavy code is kept to the refinement and io.cpp.
add_library(rdmesh_core STATIC
  $<TARGET_OBJECTS:rdmesh_refine>
  src/circumcenter.cpp
  src/page_arena.cpp
  src/surface_grid.cpp
  src/geometry.cpp
  src/topology.cpp
  src/local_topology.cpp
  src/prepare_input.cpp
  src/oracle.cpp
  src/certify.cpp
  src/mesh_distance.cpp
  src/feature_measures.cpp
  src/criteria.cpp
  src/feature_curves.cpp
  src/crease_protection.cpp
  src/features.cpp
  src/feature_polylines.cpp
  src/io.cpp
  src/size_field.cpp
  src/lfs.cpp
  src/exact_checks.cpp
  src/export.cpp
  src/tetgen_ready.cpp
  src/solid.cpp
)
add_library(rdmesh::core ALIAS rdmesh_core)
target_include_directories(rdmesh_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The public headers are C++20 (designated initializers): so must a consumer be.
target_compile_features(rdmesh_core PUBLIC cxx_std_20)
# fast_float is header-only and used inside the readers alone: not a dependency of the package.
target_link_libraries(rdmesh_core PRIVATE CGAL::CGAL TBB::tbb TBB::tbbmalloc
                      $<BUILD_INTERFACE:FastFloat::fast_float>)
# CGAL compiles its Parallel_tag code only when told that TBB is linked: the
# self-intersection check's box intersection.
set_source_files_properties(src/exact_checks.cpp PROPERTIES COMPILE_DEFINITIONS CGAL_LINKED_WITH_TBB)
target_compile_options(rdmesh_core PRIVATE ${RDMESH_WARNINGS})
if(RDMESH_EXPENSIVE_CHECKS)
  target_compile_definitions(rdmesh_core PRIVATE RDMESH_EXPENSIVE_CHECKS=1)
endif()

# ---------------------------------------------------------------------------------------
# Oracles: one target each, behind the SurfaceOracle interface.
add_library(rdmesh_oracle_common STATIC oracles/common/mesh_queries.cpp)
# Its header is the oracles' own: not installed (the static library is, for their links).
target_include_directories(rdmesh_oracle_common PUBLIC
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/oracles/common>)
target_link_libraries(rdmesh_oracle_common PUBLIC rdmesh::core PRIVATE CGAL::CGAL)
target_compile_options(rdmesh_oracle_common PRIVATE ${RDMESH_WARNINGS})

add_library(rdmesh_oracle_embree STATIC oracles/embree/embree_oracle.cpp)
add_library(rdmesh::oracle_embree ALIAS rdmesh_oracle_embree)
target_link_libraries(rdmesh_oracle_embree PUBLIC rdmesh::core
                      PRIVATE rdmesh_oracle_common rdmesh::embree CGAL::CGAL TBB::tbb)
target_compile_options(rdmesh_oracle_embree PRIVATE ${RDMESH_WARNINGS})

add_library(rdmesh_oracle_aabb STATIC oracles/aabb/aabb_oracle.cpp)
add_library(rdmesh::oracle_aabb ALIAS rdmesh_oracle_aabb)
target_link_libraries(rdmesh_oracle_aabb PUBLIC rdmesh::core
                      PRIVATE rdmesh_oracle_common CGAL::CGAL)
target_compile_options(rdmesh_oracle_aabb PRIVATE ${RDMESH_WARNINGS})

add_library(rdmesh_oracle_solid STATIC oracles/solid/solid_oracle.cpp)
add_library(rdmesh::oracle_solid ALIAS rdmesh_oracle_solid)
target_link_libraries(rdmesh_oracle_solid PUBLIC rdmesh::core
                      PRIVATE rdmesh::oracle_embree rdmesh_oracle_common TBB::tbb)
target_compile_options(rdmesh_oracle_solid PRIVATE ${RDMESH_WARNINGS})

add_library(rdmesh_oracle_implicit STATIC oracles/implicit/implicit_oracle.cpp
                                          oracles/implicit/random_surface.cpp)
add_library(rdmesh::oracle_implicit ALIAS rdmesh_oracle_implicit)
target_link_libraries(rdmesh_oracle_implicit PUBLIC rdmesh::core)
target_compile_options(rdmesh_oracle_implicit PRIVATE ${RDMESH_WARNINGS})

# ---------------------------------------------------------------------------------------
# rdmesh::verify — the independent certificate (its own Delaunay triangulation, the exact
# AABB oracle).
add_library(rdmesh_verify STATIC src/verify.cpp src/verify_features.cpp src/solid_reference.cpp)
add_library(rdmesh::verify ALIAS rdmesh_verify)
target_link_libraries(rdmesh_verify PUBLIC rdmesh::core PRIVATE rdmesh::oracle_aabb CGAL::CGAL TBB::tbb)
target_compile_options(rdmesh_verify PRIVATE ${RDMESH_WARNINGS})
# rdmesh::tetgen — TetGen 1.5 in-process (rdmesh::libtet: see cmake/rdmesh_find_tetgen.cmake).
include(cmake/rdmesh_find_tetgen.cmake)
if(NOT RDMESH_TETGEN_FOUND)
  message(FATAL_ERROR "TetGen 1.5 not found (tetgen.h and libtet; Debian: libtet1.5-dev)")
endif()
add_library(rdmesh_tetgen STATIC src/tetgen_bridge.cpp)
add_library(rdmesh::tetgen ALIAS rdmesh_tetgen)
target_link_libraries(rdmesh_tetgen PUBLIC rdmesh::core PRIVATE rdmesh::libtet)
target_compile_options(rdmesh_tetgen PRIVATE ${RDMESH_WARNINGS})

# ---------------------------------------------------------------------------------------
# rdmesh::pipeline — one whole run from an input to a measured mesh (pipeline.h): what the
# tool's `mesh` and `tet` do between their arguments and their outputs, for C++ callers and
# the Python module. Public headers only, so no CGAL or Embree include here.
add_library(rdmesh_pipeline STATIC src/pipeline.cpp)
add_library(rdmesh::pipeline ALIAS rdmesh_pipeline)
target_link_libraries(rdmesh_pipeline PUBLIC rdmesh::core
                      PRIVATE rdmesh::verify rdmesh::oracle_embree rdmesh::oracle_aabb
                              rdmesh::oracle_implicit rdmesh::oracle_solid)
target_compile_options(rdmesh_pipeline PRIVATE ${RDMESH_WARNINGS})

# rdmesh::rdmesh — everything a user links: the pipeline, the oracles, verify, TetGen.
add_library(rdmesh_all INTERFACE)
add_library(rdmesh::rdmesh ALIAS rdmesh_all)
target_link_libraries(rdmesh_all INTERFACE rdmesh::pipeline rdmesh::core rdmesh::verify
                      rdmesh::oracle_embree rdmesh::oracle_aabb rdmesh::oracle_solid
                      rdmesh::oracle_implicit rdmesh::tetgen)
set_target_properties(rdmesh_all PROPERTIES EXPORT_NAME rdmesh)

# ---------------------------------------------------------------------------------------
# The JSON report and what `mesh --verify` and `tet` do after a run (src/cli/report_json.h,
# run_checks.h): shared by the tool and the Python module. Not installed (nlohmann types).
add_library(rdmesh_report STATIC src/cli/report_json.cpp src/cli/run_checks.cpp)
target_include_directories(rdmesh_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rdmesh_report PUBLIC rdmesh::pipeline rdmesh::core rdmesh::verify
                      rdmesh::tetgen nlohmann_json::nlohmann_json)
target_compile_options(rdmesh_report PRIVATE ${RDMESH_WARNINGS})
target_compile_definitions(rdmesh_report PRIVATE RDMESH_VERSION="${PROJECT_VERSION}")

# The command-line tool.
add_executable(rdmesh src/cli/main.cpp)
target_include_directories(rdmesh PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rdmesh PRIVATE rdmesh_report rdmesh::pipeline rdmesh::core rdmesh::verify
                      rdmesh::oracle_implicit rdmesh::tetgen
                      CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(rdmesh PRIVATE ${RDMESH_WARNINGS})
target_compile_definitions(rdmesh PRIVATE RDMESH_VERSION="${PROJECT_VERSION}")

# The tool's code without its main(), for the argument-handling fuzz target and its
# regression test.
add_library(rdmesh_cli_lib STATIC src/cli/main.cpp)
target_compile_definitions(rdmesh_cli_lib PRIVATE RDMESH_CLI_NO_MAIN=1 RDMESH_VERSION="${PROJECT_VERSION}")
target_include_directories(rdmesh_cli_lib PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rdmesh_cli_lib PUBLIC rdmesh_report rdmesh::pipeline rdmesh::core rdmesh::verify
                      rdmesh::oracle_implicit rdmesh::tetgen
                      CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(rdmesh_cli_lib PRIVATE ${RDMESH_WARNINGS})
set_target_properties(rdmesh_cli_lib PROPERTIES EXCLUDE_FROM_ALL TRUE)

# ---------------------------------------------------------------------------------------
# `cmake --install build --prefix P`: the headers, the static libraries, the tool, and the
# package find_package(rdmesh CONFIG) reads (cmake/rdmeshConfig.cmake.in). The refinement's
# objects are inside librdmesh_core.a; rdmesh_oracle_common and the embree shim are
# installed because the static oracles link them.
set(RDMESH_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/rdmesh)
foreach(lib core oracle_embree oracle_aabb oracle_solid oracle_implicit verify tetgen pipeline)
  set_target_properties(rdmesh_${lib} PROPERTIES EXPORT_NAME ${lib})
endforeach()
set_target_properties(rdmesh_oracle_common PROPERTIES EXPORT_NAME oracle_common)
install(TARGETS rdmesh_core rdmesh_oracle_common rdmesh_oracle_embree rdmesh_oracle_aabb
                rdmesh_oracle_solid rdmesh_oracle_implicit rdmesh_verify rdmesh_tetgen
                rdmesh_pipeline rdmesh_embree_dep rdmesh_all
        EXPORT rdmeshTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS rdmesh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/rdmesh DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT rdmeshTargets NAMESPACE rdmesh:: DESTINATION ${RDMESH_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/rdmeshConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/rdmeshConfig.cmake
                              INSTALL_DESTINATION ${RDMESH_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rdmeshConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rdmeshConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/rdmeshConfigVersion.cmake
              cmake/rdmesh_find_tetgen.cmake
        DESTINATION ${RDMESH_INSTALL_CMAKEDIR})

if(RDMESH_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(RDMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RDMESH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
