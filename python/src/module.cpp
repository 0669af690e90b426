// rdmesh._rdmesh: the library behind the Python package (python/rdmesh/__init__.py holds the
// public API). Every run goes through run_mesh_job, as the tool's do; the report is the
// tool's (make_report), and so are `mesh --verify` and `tet` (run_checks.h).
//
// Threads: a run is made on a worker thread with the GIL released, while the calling thread
// waits on it, polls PyErr_CheckSignals (Ctrl-C) and calls the progress callback, so both
// happen in the caller's thread; an exception there raises the run's cancel flag, and the
// worker is joined before it propagates.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>

#include "cli/report_json.h"
#include "cli/run_checks.h"
#include "rdmesh/errors.h"
#include "rdmesh/export.h"
#include "rdmesh/io.h"
#include "rdmesh/pipeline.h"
#include "rdmesh/testing.h"
#include "rdmesh/tetgen_bridge.h"
#include "rdmesh/tetgen_ready.h"
#include "rdmesh/verify.h"
#include "threads.h"

namespace py = pybind11;

namespace rdmesh {
namespace {

// --- arrays in --------------------------------------------------------------------------

// Reads a #rows × `cols` array of any strides (C or Fortran order, views) element by element,
// handing each to `put(row, column, value)`: no intermediate copy.
template <class T, class Put>
void read_strided(const py::array& a, std::size_t cols, Put put) {
  const auto* base = static_cast<const char*>(a.data());
  const py::ssize_t rows = a.shape(0);
  const py::ssize_t s0 = a.strides(0), s1 = a.strides(1);
  for (py::ssize_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < cols; ++j)
      put(static_cast<std::size_t>(i), j,
          *reinterpret_cast<const T*>(base + i * s0 + static_cast<py::ssize_t>(j) * s1));
}

// Reads `a` as the first integer type of `Ts` of its kind (signed or not) and width; false
// when there is none.
template <class... Ts, class Put>
bool read_as_one_of(const py::array& a, std::size_t cols, Put put) {
  const char kind = a.dtype().kind();
  return ((kind == (std::is_signed_v<Ts> ? 'i' : 'u') &&
           a.itemsize() == static_cast<py::ssize_t>(sizeof(Ts)) &&
           (read_strided<Ts>(a, cols, put), true)) ||
          ...);
}

void check_shape(const py::array& a, py::ssize_t cols, const char* what) {
  if (a.ndim() != 2 || a.shape(1) != cols)
    throw py::value_error(
        std::string(what) + " must be an array of shape (n, " + std::to_string(cols) +
        "), not of " + std::to_string(a.ndim()) + " dimension(s)" +
        (a.ndim() == 2 ? " with " + std::to_string(a.shape(1)) + " columns" : ""));
}

std::vector<Vec3> to_points(const py::array& a) {
  check_shape(a, 3, "vertices");
  std::vector<Vec3> points(static_cast<std::size_t>(a.shape(0)));
  auto put = [&](std::size_t i, std::size_t j, double v) { (&points[i].x)[j] = v; };
  const char kind = a.dtype().kind();
  const bool native = a.dtype().attr("isnative").cast<bool>();
  if (kind == 'f' && a.itemsize() == 8 && native)
    read_strided<double>(a, 3, put);
  else if (kind == 'f' && a.itemsize() == 4 && native)
    read_strided<float>(a, 3, put);
  else if (kind == 'f' || kind == 'i' || kind == 'u')
    read_strided<double>(py::array_t<double, py::array::forcecast>::ensure(a), 3, put);
  else
    throw py::type_error("vertices must hold real numbers, not dtype " +
                         py::str(a.dtype()).cast<std::string>());
  return points;
}

// Triangles of any integer dtype; an index that does not fit the 32-bit ids (negative, or
// beyond the vertices) gets prepare_input's message.
std::vector<std::array<std::uint32_t, 3>> to_triangles(const py::array& a, std::size_t vertices) {
  check_shape(a, 3, "faces");
  std::vector<std::array<std::uint32_t, 3>> triangles(static_cast<std::size_t>(a.shape(0)));
  auto put = [&](std::size_t f, std::size_t j, auto index) {
    using I = decltype(index);
    bool bad = false;
    if constexpr (std::is_signed_v<I>) bad = index < 0;
    if (bad || static_cast<std::uint64_t>(index) >= vertices ||
        static_cast<std::uint64_t>(index) > std::numeric_limits<std::uint32_t>::max())
      throw InvalidInputError("face " + std::to_string(f) + " uses vertex " +
                                  std::to_string(index) + ", but the mesh has only " +
                                  std::to_string(vertices) +
                                  " vertices (index out of range; indices are 0-based)",
                              static_cast<std::int64_t>(f));
    triangles[f][j] = static_cast<std::uint32_t>(index);
  };
  const char kind = a.dtype().kind();
  if ((kind == 'i' || kind == 'u') && !a.dtype().attr("isnative").cast<bool>())
    return to_triangles(py::array_t<std::int64_t, py::array::forcecast>::ensure(a), vertices);
  if (!read_as_one_of<std::int64_t, std::int32_t, std::int16_t, std::int8_t, std::uint64_t,
                      std::uint32_t, std::uint16_t, std::uint8_t>(a, 3, put))
    throw py::type_error("faces must hold integers, not dtype " +
                         py::str(a.dtype()).cast<std::string>());
  return triangles;
}

TriangleMesh to_mesh(const py::array& vertices, const py::array& faces) {
  TriangleMesh mesh;
  mesh.vertices = to_points(vertices);
  mesh.triangles = to_triangles(faces, mesh.vertices.size());
  return mesh;
}

// --- arrays out -------------------------------------------------------------------------

// A read-only n × cols view of `data`, kept alive by `owner`.
template <class T, class Stored>
py::array view(const std::vector<Stored>& data, std::size_t cols, py::handle owner) {
  py::array a(py::dtype::of<T>(),
              {static_cast<py::ssize_t>(data.size()), static_cast<py::ssize_t>(cols)},
              {static_cast<py::ssize_t>(sizeof(Stored)), static_cast<py::ssize_t>(sizeof(T))},
              reinterpret_cast<const T*>(data.data()), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// --- running on a worker thread ---------------------------------------------------------

struct ProgressInfo {
  std::size_t vertices = 0;
  std::size_t bad_facets = 0;
  double elapsed_s = 0.0;
};

// Runs `work` (which must not touch Python) on a worker thread with the GIL released;
// delivers progress to `progress` and polls the signals from the calling thread. `options`
// gets the cancel and progress hooks.
template <class Work>
auto run_in_worker(Options& options, const py::object& progress, Work work) {
  struct Shared {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::optional<Progress> latest;
    std::atomic<bool> cancel{false};
  };
  auto shared = std::make_shared<Shared>();
  options.cancel = [shared] { return shared->cancel.load(); };
  if (!progress.is_none())
    options.progress = [shared](const Progress& p) {
      std::lock_guard lock(shared->m);
      shared->latest = p;
      shared->cv.notify_all();
    };
  using R = decltype(work());
  std::optional<R> result;
  std::exception_ptr failure;
  std::thread worker([&] {
    try {
      result.emplace(work());
    } catch (...) {
      failure = std::current_exception();
    }
    std::lock_guard lock(shared->m);
    shared->done = true;
    shared->cv.notify_all();
  });
  // Ctrl-C is seen within this interval (the refinement polls cancel every few insertions).
  constexpr auto kPoll = std::chrono::milliseconds(20);
  std::optional<py::error_already_set> raised;
  for (;;) {
    bool finished = false;
    std::optional<Progress> p;
    {
      py::gil_scoped_release nogil;
      std::unique_lock lock(shared->m);
      shared->cv.wait_for(lock, kPoll, [&] { return shared->done || shared->latest; });
      finished = shared->done;
      p = std::exchange(shared->latest, std::nullopt);
    }
    if (!raised) {
      try {
        if (p && !progress.is_none())
          progress(ProgressInfo{p->vertices, p->bad_facets, p->elapsed_s});
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      } catch (py::error_already_set& e) {
        raised.emplace(std::move(e));
        shared->cancel = true;
      }
    }
    if (finished) break;
  }
  {
    py::gil_scoped_release nogil;
    worker.join();
  }
  if (raised) throw std::move(*raised);
  if (failure) std::rethrow_exception(failure);
  return std::move(*result);
}

// Limits TBB to `threads` (0: all) for a run, as the tool does.
std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               static_cast<std::size_t>(capped_threads(threads)));
}

// --- runs -------------------------------------------------------------------------------

// One `mesh` (or `tet`) run as the module returns it.
struct Run {
  MeshJob job;
  MeshJobResult meshed;
  std::string report;  // JSON text
  std::optional<TetgenRun> tetgen;
  double library_s = 0.0;  // wall time of run_mesh_job alone (benchmarks/python_overhead.py)
};

// Meshes (and with `tetgen_switches` fills with tetrahedra) the job's input, as `rdmesh mesh`
// and `rdmesh tet` do, report included.
std::shared_ptr<Run> run_job(MeshJob job, bool verify,
                             const std::optional<std::string>& tetgen_switches,
                             const py::object& progress) {
  if (tetgen_switches)
    if (const auto problem = check_tetgen_switches(*tetgen_switches))
      throw py::value_error("switches: " + *problem);
  job.keep_reference = verify;
  auto run = std::make_shared<Run>();
  run->job = std::move(job);
  run_in_worker(run->job.options, progress, [&] {
    const auto limit = limit_threads(run->job.options.threads);
    const auto start = std::chrono::steady_clock::now();
    run->meshed = run_mesh_job(run->job);
    run->library_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (run->meshed.result.status == Status::Cancelled) return 0;  // the caller raises
    ReportOutput output;
    std::optional<TetgenReadiness> ready;
    if (tetgen_switches) {
      const auto t = std::chrono::steady_clock::now();
      // As the tool: only facets of different triangulations (patches) can cross.
      ready = check_tetgen_ready(run->meshed.result.mesh, run->meshed.result.labels.facet_patch);
      output.checks_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
      TetgenOptions options;
      options.switches = *tetgen_switches;
      run->tetgen =
          tetrahedralize_run(run->meshed.result.mesh, run->meshed.result.labels, *ready, options);
      output.tetgen_s = run->tetgen->seconds;
    }
    nlohmann::json report = make_report(run->job, run->meshed, output);
    report["warnings"] = run->meshed.warnings;
    if (ready) {
      report["tetgen_ready"] = readiness_report(*ready);
      report["tetgen"] = tetgen_report(*run->tetgen);
    }
    if (verify) {
      const auto t = std::chrono::steady_clock::now();
      report["verify"] = verify_json(verify_run(run->job, run->meshed));
      report["timings_s"]["verify"] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    }
    run->report = report.dump();
    // The result needs neither the input nor the reference any more (the writers use the
    // output alone).
    run->job.input_mesh.reset();
    run->meshed.reference.reset();
    return 0;
  });
  // The hooks refer to this call's shared state.
  run->job.options.cancel = nullptr;
  run->job.options.progress = nullptr;
  return run;
}

// `rdmesh verify`: the verdicts on `mesh` as JSON text, with the job's size and angle (the
// piecewise certificate when `piecewise`).
std::string verify_against(MeshJob job, const TriangleMesh& mesh, bool piecewise, bool hausdorff,
                           const std::optional<double>& max_hausdorff) {
  py::object none = py::none();
  return run_in_worker(job.options, none, [&] {
    const auto limit = limit_threads(job.options.threads);
    const auto reference = make_reference_oracle(job);
    VerifyOptions vo;
    const VerifyReport verdict =
        verify_job_mesh(job, *reference, mesh, piecewise, hausdorff, max_hausdorff, &vo);
    nlohmann::json report = verify_json(verdict);
    report["size"] = vo.size;
    report["angle_deg"] = vo.angle_deg;
    return report.dump();
  });
}

py::dict certified_mesh(int components, int genus, double size,
                        const std::vector<std::uint32_t>& draws) {
  SurfaceRequest request;
  request.components = components;
  request.genus = genus;
  request.size_over_lfs = size;
  testing::CertifiedMesh m;
  {
    py::gil_scoped_release nogil;
    m = testing::mesh_random_surface(build_random_surface(request, draws));
  }
  py::array_t<double> v({static_cast<py::ssize_t>(m.mesh.vertices.size()), py::ssize_t{3}});
  std::memcpy(v.mutable_data(), m.mesh.vertices.data(), m.mesh.vertices.size() * sizeof(Vec3));
  py::array_t<std::int32_t> f({static_cast<py::ssize_t>(m.mesh.triangles.size()), py::ssize_t{3}});
  std::memcpy(f.mutable_data(), m.mesh.triangles.data(),
              m.mesh.triangles.size() * sizeof(m.mesh.triangles[0]));
  py::dict d;
  d["vertices"] = v;
  d["faces"] = f;
  d["components"] = m.genera.size();
  d["genus"] = m.genera;
  d["volume"] = m.volume;
  d["volume_tolerance"] = m.volume_tolerance;
  d["min_angle"] = m.min_angle_deg;
  d["ball_bound"] = m.size;
  d["local_feature_size"] = m.surface.local_feature_size;
  return d;
}

}  // namespace
}  // namespace rdmesh

PYBIND11_MODULE(_rdmesh, m) {
  using namespace rdmesh;
  m.doc() = "rdmesh's C++ library; use the rdmesh package.";

  // The library's exceptions, under the standard ones a Python caller expects.
  py::register_exception<InvalidInputError>(m, "InvalidInputError", PyExc_ValueError);
  py::register_exception<CriteriaError>(m, "CriteriaError", PyExc_ValueError);
  py::register_exception<IoError>(m, "IoError", PyExc_OSError);
  py::register_exception<OracleError>(m, "OracleError", PyExc_RuntimeError);
  py::register_exception<InternalError>(m, "InternalError", PyExc_RuntimeError);

  py::class_<ProgressInfo>(m, "Progress", "A run's progress, as the callback sees it.")
      .def_readonly("vertices", &ProgressInfo::vertices, "sample points inserted so far")
      .def_readonly("bad_facets", &ProgressInfo::bad_facets, "refinement queue (upper bound)")
      .def_readonly("elapsed_s", &ProgressInfo::elapsed_s, "seconds since the run began")
      .def("__repr__", [](const ProgressInfo& p) {
        return "Progress(vertices=" + std::to_string(p.vertices) +
               ", bad_facets=" + std::to_string(p.bad_facets) +
               ", elapsed_s=" + std::to_string(p.elapsed_s) + ")";
      });

  // The job's input is set by the calls below; the criteria and options from Python.
  py::class_<MeshJob>(m, "Job")
      .def(py::init<>())
      .def_readwrite("size", &MeshJob::size)
      .def_readwrite("relative", &MeshJob::relative)
      .def_readwrite("angle_deg", &MeshJob::angle_deg)
      .def_readwrite("distance", &MeshJob::distance)
      .def_readwrite("lfs", &MeshJob::lfs)
      .def_readwrite("hausdorff", &MeshJob::hausdorff)
      .def_readwrite("size_field", &MeshJob::size_field)
      .def_readwrite("min_size", &MeshJob::min_size)
      .def_readwrite("gradation", &MeshJob::gradation)
      .def_readwrite("features_angle_deg", &MeshJob::features_angle_deg)
      .def_readwrite("feature_file", &MeshJob::feature_file)
      .def_readwrite("solid", &MeshJob::solid)
      .def_property(
          "threads", [](const MeshJob& j) { return j.options.threads; },
          [](MeshJob& j, int v) { j.options.threads = v; })
      .def_property(
          "seed", [](const MeshJob& j) { return j.options.seed; },
          [](MeshJob& j, std::uint64_t v) { j.options.seed = v; })
      .def_property(
          "max_vertices", [](const MeshJob& j) { return j.options.max_vertices; },
          [](MeshJob& j, std::optional<std::size_t> v) { j.options.max_vertices = v; })
      .def_property(
          "force", [](const MeshJob& j) { return j.options.force; },
          [](MeshJob& j, bool v) { j.options.force = v; });

  py::class_<Run, std::shared_ptr<Run>>(m, "Run")
      .def_property_readonly("vertices",
                             [](py::object self) {
                               return view<double>(self.cast<Run&>().meshed.result.mesh.vertices, 3,
                                                   self);
                             })
      .def_property_readonly("faces",
                             [](py::object self) {
                               // 32-bit ids below 2^31 (the budget is 15 M vertices): the same bits
                               // as int32.
                               return view<std::int32_t>(
                                   self.cast<Run&>().meshed.result.mesh.triangles, 3, self);
                             })
      .def_property_readonly("patches",
                             [](py::object self) -> py::object {
                               const auto& p = self.cast<Run&>().meshed.result.labels.facet_patch;
                               if (p.empty()) return py::none();
                               py::array a = view<std::int32_t>(p, 1, self);
                               return a.attr("reshape")(-1);
                             })
      .def_property_readonly("curves", [](const Run& r) { return r.meshed.result.labels.curves; })
      .def_property_readonly("status",
                             [](const Run& r) { return to_string(r.meshed.result.status); })
      .def_property_readonly(
          "cancelled", [](const Run& r) { return r.meshed.result.status == Status::Cancelled; })
      .def_property_readonly("report_json", [](const Run& r) { return r.report; })
      .def_property_readonly("library_s", [](const Run& r) { return r.library_s; })
      .def_property_readonly("warnings", [](const Run& r) { return r.meshed.warnings; })
      .def_property_readonly("has_tets", [](const Run& r) { return r.tetgen && r.tetgen->mesh; })
      .def_property_readonly(
          "tet_error", [](const Run& r) { return r.tetgen ? r.tetgen->error : std::string(); })
      .def_property_readonly("tet_vertices",
                             [](py::object self) {
                               return view<double>(self.cast<Run&>().tetgen->mesh->vertices, 3,
                                                   self);
                             })
      .def_property_readonly("tetrahedra",
                             [](py::object self) {
                               return view<std::int32_t>(self.cast<Run&>().tetgen->mesh->tetrahedra,
                                                         4, self);
                             })
      .def_property_readonly("tet_regions",
                             [](py::object self) {
                               py::array a = view<int>(
                                   self.cast<Run&>().tetgen->mesh->tetrahedron_region, 1, self);
                               return a.attr("reshape")(-1);
                             })
      .def_property_readonly("boundary_faces",
                             [](py::object self) {
                               return view<std::int32_t>(
                                   self.cast<Run&>().tetgen->mesh->boundary_faces, 3, self);
                             })
      .def_property_readonly("boundary_markers", [](py::object self) {
        py::array a = view<int>(self.cast<Run&>().tetgen->mesh->boundary_face_marker, 1, self);
        return a.attr("reshape")(-1);
      });

  m.def(
      "mesh_arrays",
      [](const py::array& vertices, const py::array& faces, MeshJob job, bool verify,
         std::optional<std::string> tetgen, py::object progress) {
        job.input_mesh = to_mesh(vertices, faces);
        return run_job(std::move(job), verify, tetgen, progress);
      },
      py::arg("vertices"), py::arg("faces"), py::arg("job"), py::arg("verify"), py::arg("tetgen"),
      py::arg("progress"));
  m.def(
      "mesh_source",
      [](const std::string& path, const std::string& implicit, MeshJob job, bool verify,
         std::optional<std::string> tetgen, py::object progress) {
        job.input_path = path;
        job.implicit = implicit;
        if (!implicit.empty() && std::ranges::count(implicit_surface_names(), implicit) == 0)
          throw InvalidInputError("unknown analytic surface '" + implicit +
                                  "' (choose torus, sphere, ellipsoid or two-spheres)");
        return run_job(std::move(job), verify, tetgen, progress);
      },
      py::arg("path"), py::arg("implicit"), py::arg("job"), py::arg("verify"), py::arg("tetgen"),
      py::arg("progress"));
  m.def("verify", [](py::object surface_vertices, py::object surface_faces, const std::string& path,
                     const std::string& implicit, const py::array& vertices, const py::array& faces,
                     MeshJob job, bool piecewise, bool hausdorff,
                     std::optional<double> max_hausdorff) {
    job.input_path = path;
    job.implicit = implicit;
    if (!surface_vertices.is_none())
      job.input_mesh = to_mesh(surface_vertices.cast<py::array>(), surface_faces.cast<py::array>());
    const TriangleMesh mesh = to_mesh(vertices, faces);
    return verify_against(std::move(job), mesh, piecewise, hausdorff, max_hausdorff);
  });
  m.def("write_run", [](const std::string& path, const Run& run) {
    write_surface_mesh(path, run.meshed.result.mesh, run.meshed.result.labels);
  });
  m.def("write_tets", [](const std::string& path, const Run& run) {
    if (!run.tetgen || !run.tetgen->mesh) throw py::value_error("the run has no tetrahedra");
    write_tet_mesh(path, *run.tetgen->mesh);
  });
  m.def("write_arrays", [](const std::string& path, const py::array& vertices,
                           const py::array& faces, py::object patches) {
    const TriangleMesh mesh = to_mesh(vertices, faces);
    SurfaceLabels labels;
    if (!patches.is_none()) {
      const auto p = py::array_t<std::int64_t, py::array::forcecast>::ensure(patches);
      if (!p || p.ndim() != 1 || static_cast<std::size_t>(p.shape(0)) != mesh.triangles.size())
        throw py::value_error("patches must hold one integer per face");
      std::int64_t top = -1;
      for (py::ssize_t i = 0; i < p.shape(0); ++i) {
        if (p.at(i) < 0) throw py::value_error("patch ids must be >= 0");
        labels.facet_patch.push_back(static_cast<std::uint32_t>(p.at(i)));
        top = std::max(top, p.at(i));
      }
      labels.patches = static_cast<std::size_t>(top + 1);
    }
    write_surface_mesh(path, mesh, labels);
  });
  m.def("implicit_names", [] { return implicit_surface_names(); });
  m.def("surface_draws", [](int components, int genus, double size) {
    SurfaceRequest request;
    request.components = components;
    request.genus = genus;
    request.size_over_lfs = size;
    return random_surface_draws(request);
  });
  m.def("certified_mesh", &certified_mesh);
}
