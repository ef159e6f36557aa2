// flowcalib._flowcalib, the native part of the Python module (docs/PYTHON.md): point files
// and flow plugins on numpy arrays, experiment runs, the plugins and their parameters. FlowCalib's errors come
// out as flowcalib.Error with the CLI's one-line messages; C++ works with the GIL released,
// on a thread of its own, so that Ctrl-C interrupts it (KeyboardInterrupt), Python plugins
// in it included.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "flowcalib/config/config.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "flowcalib/runner/build_info.hpp"
#include "flowcalib/runner/runner.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/interrupt.hpp"

namespace py = pybind11;

namespace flowcalib {
namespace {

const PluginRegistry& registry() {
  static const PluginRegistry instance(PluginRegistry::default_search_path());
  return instance;
}

// Ctrl-C into the Python code the work's threads are running (a `python` plugin busy in a
// loop), as Python raises it in its main thread: each call raises KeyboardInterrupt at its
// next bytecode, which the plugin turns into Interrupted. The threads the user's program
// started itself are left alone. A plugin blocked inside one C call (a long sleep) stops
// when that call returns. Call with the GIL held.
void interrupt_plugin_threads() {
  const auto threading = py::module_::import("threading");
  py::set theirs;
  for (const auto& [ident, thread] : py::dict(threading.attr("_active")))
    if (!py::isinstance(thread, threading.attr("_DummyThread"))) theirs.add(ident);
  for (const auto& [ident, frame] : py::dict(py::module_::import("sys").attr("_current_frames")()))
    if (!theirs.contains(ident)) PyThreadState_SetAsyncExc(ident.cast<unsigned long>(), PyExc_KeyboardInterrupt);
}

// `work()` on a thread of its own, the GIL released, while this one looks for Python's
// signals every 50 ms: on Ctrl-C the work is asked to stop (interrupt.hpp) and, once it
// has, KeyboardInterrupt is raised; otherwise its result or exception comes back here.
template <class Work>
auto interruptible(Work work) -> decltype(work()) {
  using Result = decltype(work());
  std::optional<Result> result;
  std::exception_ptr error;
  bool done = false, interrupted = false;
  std::mutex mutex;
  std::condition_variable finished;
  clear_interrupt();
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        result.emplace(work());
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard lock(mutex);
      done = true;
      finished.notify_one();
    });
    for (std::unique_lock lock(mutex); !finished.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; });) {
      if (interrupted) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {  // the exception stays set until we raise it
          interrupted = true;
          const py::error_scope pending;  // kept aside while the plugins' threads are told
          interrupt_plugin_threads();
        }
      }
      if (interrupted) request_interrupt();
      lock.lock();
    }
    worker.join();
  }
  clear_interrupt();
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return std::move(*result);
}

std::string shape_text(const py::array& a) {
  std::string out = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) out += (d ? ", " : "") + std::to_string(a.shape(d));
  return out + (a.ndim() == 1 ? ",)" : ")");
}

// The first three columns of an (N, 3+) float32 or float64 C-contiguous array as points; an
// Error naming `what` otherwise, or for an empty array or non-finite coordinates.
template <class T>
Matrix3X copy_points(const py::array_t<T>& a) {
  Matrix3X out(3, a.shape(0));
  const auto view = a.template unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t c = 0; c < 3; ++c) out(c, i) = static_cast<double>(view(i, c));
  return out;
}

// Points as rows: x, y, z and at most this many columns in all (per-point channels after them).
constexpr py::ssize_t kMaxColumns = 8;

Matrix3X points_of(const py::object& given, const std::string& what) {
  const bool array_like = py::isinstance<py::array>(given) || py::isinstance<py::list>(given) || py::isinstance<py::tuple>(given);
  const auto a = array_like ? py::array::ensure(given) : py::array();
  if (!array_like || !a)
    throw Error(what + ": expected a numpy array of shape (N, 3), got a " + py::str(py::type::of(given).attr("__name__")).cast<std::string>());
  if (a.ndim() != 2 || a.shape(1) < 3) throw Error(what + ": expected an array of shape (N, 3) or (N, 3+), got " + shape_text(a));
  if (a.shape(1) > kMaxColumns)
    throw Error(what + ": " + shape_text(a) + " has more columns than a point (x, y, z and at most " + std::to_string(kMaxColumns - 3) +
                " channels): points are rows; for an array of points as columns, pass its transpose");
  if (a.shape(0) == 0) throw Error(what + ": no points");
  if (!(a.flags() & py::array::c_style)) throw Error(what + ": not C-contiguous; pass numpy.ascontiguousarray(" + what + ")");
  Matrix3X points;
  if (py::isinstance<py::array_t<double>>(a)) points = copy_points(py::array_t<double>::ensure(a));
  else if (py::isinstance<py::array_t<float>>(a)) points = copy_points(py::array_t<float>::ensure(a));
  else throw Error(what + ": dtype " + py::str(a.dtype()).cast<std::string>() + "; give float32 or float64");
  long bad = 0;
  for (Eigen::Index i = 0; i < points.cols(); ++i) bad += !is_valid_point(points.col(i));
  if (bad > 0) throw Error(what + ": " + std::to_string(bad) + " points with non-finite coordinates or beyond 100 km");
  return points;
}

// A 3 x N matrix as an (N, 3) float64 array over the same memory, which the array keeps.
py::array_t<double> rows_of(Matrix3X m) {
  auto* owned = new Matrix3X(std::move(m));
  py::capsule free(owned, [](void* p) { delete static_cast<Matrix3X*>(p); });
  return py::array_t<double>({owned->cols(), Eigen::Index{3}}, owned->data(), free);
}

py::array_t<double> read_points(const std::string& path) {
  return rows_of(interruptible([&] { return read_point_file(path).points; }));
}

// Keyword arguments as the plugin's parameters, each value as JSON (which YAML reads).
ConfigNode params_of(const py::kwargs& kwargs) {
  ConfigNode node = ConfigNode::map({"flowcalib.flow", 0});
  const auto dumps = py::module_::import("json").attr("dumps");
  for (const auto& [key, value] : kwargs) apply_override(node, py::str(key).cast<std::string>() + "=" + dumps(value).cast<std::string>());
  return node;
}

py::tuple flow(const py::object& source, const py::object& target, const std::string& plugin, const py::kwargs& kwargs) {
  const auto& d = registry().find(PluginKind::Flow, plugin);
  auto estimator = make_flow(d, Params(d.params, params_of(kwargs), "flow.params"));
  const Matrix3X from = points_of(source, "source"), to = points_of(target, "target");
  const auto t0 = std::chrono::steady_clock::now();
  PairFlow result = interruptible([&] { return estimator->estimate(from, to, {}); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (result.flow.cols() != from.cols() || !result.flow.allFinite())
    throw Error(plugin + ": returned a flow of the wrong size or with non-finite values");
  py::dict info;
  info["iterations"] = result.iterations;
  info["seconds"] = seconds;
  info["transform"] = py::none();
  if (result.transform) {
    py::array_t<double> T({4, 4});
    auto t = T.mutable_unchecked<2>();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) t(r, c) = result.transform->matrix()(r, c);
    info["transform"] = T;
  }
  return py::make_tuple(rows_of(std::move(result.flow)), info);
}

// The run folder `flowcalib run` picks without --out: runs/NAME of the file's (overridden) name.
std::filesystem::path default_out(const std::string& path, const std::vector<std::string>& overrides) {
  ConfigNode config = load_config_file(path);
  for (const auto& o : overrides) apply_override(config, o);
  const auto* name = config.find("name");
  return name != nullptr && name->kind == ConfigNode::Kind::Scalar ? std::filesystem::path("runs") / name->value : std::filesystem::path();
}

// An experiment file run as `flowcalib -q run` runs it, tables unprinted; its run folder.
std::string run(const std::string& path, const std::vector<std::string>& overrides, const std::optional<std::string>& out,
                const std::optional<std::string>& variant) {
  RunRequest r;
  r.file = path, r.overrides = overrides, r.variant = variant;
  r.out_dir = out ? std::filesystem::path(*out) : default_out(path, overrides);
  r.print_tables = false, r.verbosity = Verbosity::Quiet;
  r.command_line = "flowcalib.run(" + path + ")";
  return interruptible([&] {
    run_experiment(r);
    return r.out_dir.string();
  });
}

py::dict described(const PluginDescriptor& p) {
  py::dict d;
  d["name"] = p.name;
  d["kind"] = to_string(p.kind);
  d["description"] = p.description;
  d["library"] = registry().library_of(p).string();
  py::list params;
  for (const auto& s : p.params) {
    py::dict q;
    q["name"] = s.name, q["type"] = to_string(s.type), q["default"] = s.default_value, q["doc"] = s.doc, q["choices"] = s.choices;
    params.append(q);
  }
  d["params"] = params;
  return d;
}

}  // namespace
}  // namespace flowcalib

PYBIND11_MODULE(_flowcalib, m) {
  using namespace flowcalib;
  m.doc() = "FlowCalib's native part: point files, flow plugins on numpy arrays, the plugins";
  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  m.attr("__version__") = build_info().version;
  m.def("read_points", &read_points, py::arg("path"),
        "The points of a .bin (KITTI), .pcd.bin (nuScenes) or .pcd file as an (N, 3) float64 array");
  m.def("flow", &flow, py::arg("source"), py::arg("target"), py::kw_only(), py::arg("plugin") = "icp",
        "The scene flow source -> target by a flow plugin, its keyword arguments the plugin's parameters: "
        "(flow (N, 3) float64, info dict: iterations, seconds, transform 4x4 or None)");
  m.def("run", &run, py::arg("path"), py::arg("overrides"), py::arg("out"), py::arg("variant"),
        "Runs an experiment file (flowcalib.run wraps it); returns the run folder");
  m.def("plugins", [] {
    py::list out;
    for (const auto* p : registry().plugins()) out.append(described(*p));
    return out;
  }, "Every plugin found: name, kind, description, library, params");
  m.def("describe", [](const std::string& name, const std::optional<std::string>& kind) {
    std::vector<const PluginDescriptor*> found;
    for (const auto* p : registry().plugins())
      if (p->name == name && (!kind || *kind == to_string(p->kind))) found.push_back(p);
    if (found.empty()) throw Error("no " + (kind ? *kind + " " : std::string()) + "plugin '" + name + "'; flowcalib.plugins() lists them");
    if (found.size() > 1) {
      std::string kinds;
      for (const auto* p : found) kinds += std::string(kinds.empty() ? "" : ", ") + to_string(p->kind);
      throw Error("plugins of several kinds are named '" + name + "' (" + kinds + "): say which, kind=");
    }
    return described(*found.front());
  }, py::arg("name"), py::arg("kind") = py::none(), "One plugin's name, kind, description, library and parameters");
}
