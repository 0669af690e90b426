// read_polygon_soup's throughput, in MB/s and triangles/s, on generated closed meshes (a
// torus grid of about 1M and 10M triangles) written as binary STL, binary PLY (float32
// coordinates, uchar/int faces: the common exporter layout), ASCII OFF and OBJ (9 significant
// digits). The files go to a temporary folder, made on first use and removed at exit; the
// measured reads find them in the page cache (warm), as a mesh read twice does.
//
// Only soup.points and soup.faces.size() are used, so this file also builds against the
// readers before the fast parsers (how benchmarks/README.md's "before" column was measured).

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "rdmesh/io.h"
#include "rdmesh/mesh.h"

namespace {

namespace fs = std::filesystem;

// A torus of n × m quads, two triangles each.
rdmesh::TriangleMesh torus(std::uint32_t n, std::uint32_t m) {
  rdmesh::TriangleMesh t;
  t.vertices.reserve(std::size_t{n} * m);
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = 0; j < m; ++j) {
      const double u = 2 * std::numbers::pi * i / n;
      const double v = 2 * std::numbers::pi * j / m;
      t.vertices.push_back({(1 + 0.4 * std::cos(v)) * std::cos(u),
                            (1 + 0.4 * std::cos(v)) * std::sin(u), 0.4 * std::sin(v)});
    }
  auto id = [&](std::uint32_t i, std::uint32_t j) { return (i % n) * m + (j % m); };
  t.triangles.reserve(2 * std::size_t{n} * m);
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = 0; j < m; ++j) {
      t.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return t;
}

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // little-endian hosts only, like the formats here
  out.append(bytes, sizeof(T));
}

void put_number(std::string& out, double value) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 9);
  out.append(buffer, r.ptr);
}

std::string encode(const rdmesh::TriangleMesh& t, const std::string& format) {
  std::string out;
  if (format == "stl") {
    out.assign(80, ' ');
    put(out, static_cast<std::uint32_t>(t.triangles.size()));
    for (const auto& tri : t.triangles) {
      for (int k = 0; k < 3; ++k) put(out, 0.0f);
      for (std::uint32_t v : tri)
        for (int k = 0; k < 3; ++k) put(out, static_cast<float>(t.vertices[v][k]));
      put(out, std::uint16_t{0});
    }
  } else if (format == "ply") {
    out = "ply\nformat binary_little_endian 1.0\nelement vertex " +
          std::to_string(t.vertices.size()) +
          "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
          std::to_string(t.triangles.size()) +
          "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const rdmesh::Vec3& p : t.vertices)
      for (int k = 0; k < 3; ++k) put(out, static_cast<float>(p[k]));
    for (const auto& tri : t.triangles) {
      put(out, std::uint8_t{3});
      for (std::uint32_t v : tri) put(out, static_cast<std::int32_t>(v));
    }
  } else {
    const bool off = format == "off";
    if (off)
      out = "OFF\n" + std::to_string(t.vertices.size()) + " " +
            std::to_string(t.triangles.size()) + " 0\n";
    for (const rdmesh::Vec3& p : t.vertices) {
      out += off ? "" : "v ";
      for (int k = 0; k < 3; ++k) {
        put_number(out, p[k]);
        out += k < 2 ? ' ' : '\n';
      }
    }
    for (const auto& tri : t.triangles) {
      out += off ? "3" : "f";
      for (std::uint32_t v : tri) {
        out += ' ';
        out += std::to_string(off ? v : v + 1);
      }
      out += '\n';
    }
  }
  return out;
}

struct Input {
  std::string path;
  std::uintmax_t bytes = 0;
};

class Inputs {
 public:
  ~Inputs() {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  // The file of `format` for a torus of `n` × `m` quads, written on first use.
  const Input& get(const std::string& format, std::uint32_t n, std::uint32_t m) {
    const std::string key = format + std::to_string(n) + "x" + std::to_string(m);
    auto it = files_.find(key);
    if (it != files_.end()) return it->second;
    if (dir_.empty()) {
      dir_ = fs::temp_directory_path() / ("rdmesh-io-bench-" + std::to_string(::getpid()));
      fs::create_directories(dir_);
    }
    Input in;
    in.path = (dir_ / (key + "." + format)).string();
    const std::string bytes = encode(torus(n, m), format);
    std::ofstream(in.path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    in.bytes = bytes.size();
    return files_.emplace(key, in).first->second;
  }

 private:
  fs::path dir_;
  std::map<std::string, Input> files_;
};

Inputs& inputs() {
  static Inputs instance;
  return instance;
}

// Arguments: the torus's n and m (2nm triangles).
void read(benchmark::State& state, const std::string& format) {
  const auto n = static_cast<std::uint32_t>(state.range(0));
  const auto m = static_cast<std::uint32_t>(state.range(1));
  const Input& in = inputs().get(format, n, m);
  std::size_t faces = 0;
  for (auto _ : state) {
    const rdmesh::PolygonSoup soup = rdmesh::read_polygon_soup(in.path);
    faces = soup.faces.size();
    benchmark::DoNotOptimize(soup.points.data());
  }
  state.counters["MB/s"] = benchmark::Counter(static_cast<double>(in.bytes) / 1e6,
                                              benchmark::Counter::kIsIterationInvariantRate);
  state.counters["Mtriangles/s"] = benchmark::Counter(static_cast<double>(faces) / 1e6,
                                                      benchmark::Counter::kIsIterationInvariantRate);
  state.counters["file_MB"] = static_cast<double>(in.bytes) / 1e6;
}

// 1000 × 500 × 2 = 1M triangles; 2500 × 2000 × 2 = 10M.
void sizes(benchmark::internal::Benchmark* b) {
  b->Args({1000, 500})->Args({2500, 2000})->Unit(benchmark::kMillisecond)->MinTime(2.0);
}

BENCHMARK_CAPTURE(read, binary_stl, std::string("stl"))->Apply(sizes);
BENCHMARK_CAPTURE(read, binary_ply, std::string("ply"))->Apply(sizes);
BENCHMARK_CAPTURE(read, ascii_off, std::string("off"))->Apply(sizes);
BENCHMARK_CAPTURE(read, obj, std::string("obj"))->Apply(sizes);

}  // namespace

BENCHMARK_MAIN();
