#include "test_support.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

namespace fs = std::filesystem;

namespace rdmesh::test {

std::string meshes_dir() {
  if (const char* env = std::getenv("RDMESH_MESHES_DIR"); env && fs::is_directory(env))
    return env;
  if (fs::is_directory(RDMESH_MESHES_DIR)) return RDMESH_MESHES_DIR;
  if (fs::is_directory("/work/shared/meshes")) return "/work/shared/meshes";
  ADD_FAILURE() << "shared meshes not found: set RDMESH_MESHES_DIR (configured: "
                << RDMESH_MESHES_DIR << ")";
  return RDMESH_MESHES_DIR;
}

std::string mesh_path(const std::string& name) { return (fs::path(meshes_dir()) / name).string(); }

TriangleMesh load_shared_mesh(const std::string& name) {
  return prepare_input(read_polygon_soup(mesh_path(name))).mesh;
}

namespace {
struct TempRoot {
  fs::path path;
  TempRoot() {
    std::string templ = (fs::temp_directory_path() / "rdmesh-test-XXXXXX").string();
    if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
    path = templ;
  }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

std::string temp_dir() {
  static TempRoot root;
  static int counter = 0;
  fs::path p = root.path / ("d" + std::to_string(counter++));
  fs::create_directories(p);
  return p.string();
}

std::string quote(const std::string& arg) {
  std::string q = "'";
  for (char c : arg) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

CommandResult run_cli(const std::string& args) {
  const std::string cmd = quote(RDMESH_CLI_PATH) + " " + args + " 2>&1";
  CommandResult result;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return result;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) result.output.append(buf, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

}  // namespace rdmesh::test
