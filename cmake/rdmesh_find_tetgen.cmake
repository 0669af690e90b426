# TetGen 1.5 (Debian's libtet1.5-dev has no CMake config): its header and libtet as the
# imported target rdmesh::libtet. Used by the build and, installed, by rdmeshConfig.cmake,
# so that a consumer finds the library the same way; the caller decides what a missing
# TetGen means (RDMESH_TETGEN_FOUND).
if(TARGET rdmesh::libtet)
  set(RDMESH_TETGEN_FOUND TRUE)
  return()
endif()
find_path(TETGEN_INCLUDE_DIR tetgen.h)
find_library(TETGEN_LIBRARY tet)
if(TETGEN_INCLUDE_DIR AND TETGEN_LIBRARY)
  add_library(rdmesh::libtet UNKNOWN IMPORTED)
  set_target_properties(rdmesh::libtet PROPERTIES
    IMPORTED_LOCATION "${TETGEN_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${TETGEN_INCLUDE_DIR}")
  set(RDMESH_TETGEN_FOUND TRUE)
else()
  set(RDMESH_TETGEN_FOUND FALSE)
endif()
