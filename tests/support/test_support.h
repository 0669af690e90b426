#pragma once
// Helpers shared by the test executables: where the shared meshes are, loading them, and
// running the rdmesh CLI.

#include <string>

#include "rdmesh/io.h"
#include "rdmesh/mesh.h"

namespace rdmesh::test {

/// Folder of the shared meshes: $RDMESH_MESHES_DIR, else the one configured at build time,
/// else /work/shared/meshes. Fails the calling test (ADD_FAILURE) when none exists.
std::string meshes_dir();

/// Path of a shared mesh by file name ("elephant.off").
std::string mesh_path(const std::string& name);

/// Reads and prepares a shared mesh (throws on failure).
TriangleMesh load_shared_mesh(const std::string& name);

/// A fresh empty directory under the system temp dir, removed at process exit.
std::string temp_dir();

/// Result of running a command.
struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr, interleaved
};

/// Runs the rdmesh CLI with `args` (a shell-quoted string) and returns its exit code and
/// output.
CommandResult run_cli(const std::string& args);

/// Shell-quotes a single argument.
std::string quote(const std::string& arg);

}  // namespace rdmesh::test
