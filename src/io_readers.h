#pragma once
// The two paths of read_polygon_soup, for its tests: the fast parsers over the file's bytes,
// and CGAL's readers (with rdmesh's checks before them), which take every file the fast
// parsers leave: a malformed file (so every error message is the one it always was) and the
// rare dialects the fast parsers do not handle (OFF with normals or texture coordinates,
// numbers written in ways istream reads but the strict fast grammar does not, ...).

#include <string>

#include "rdmesh/io.h"

namespace rdmesh::detail {

struct ReadOptions {
  bool memory_map = true;  ///< false: read the file into a buffer, the path taken when mmap fails
  bool fast = true;        ///< false: CGAL's readers only
};

/// read_polygon_soup with the path chosen; same contract.
PolygonSoup read_polygon_soup(const std::string& path, const ReadOptions& options);

}  // namespace rdmesh::detail
