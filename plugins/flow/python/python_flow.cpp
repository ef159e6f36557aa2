// Flow plugin `python`: a flow estimator written in Python (docs/PYTHON.md). The experiment
// names a module and a class; every other key of `params` goes to the class as a dict:
//   flow: {plugin: python, params: {module: nn_flow, class: NearestNeighbourFlow, radius: 1.0}}
// NearestNeighbourFlow(params).estimate(source, target, hint) gets (N, 3) and (M, 3) float64
// arrays and the hint (the expected 4x4 motion, or None) and returns the flow (N, 3), or a
// tuple (flow, transform 4x4). The module is looked for first in the folder of the file that
// names it. Where there is no interpreter (the command line) the plugin starts one; inside
// Python (flowcalib.run) it uses the running one. Every call holds the GIL.
#include <dlfcn.h>
#include <pybind11/embed.h>
#include <pybind11/numpy.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "flowcalib/config/params.hpp"
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/rng.hpp"

namespace py = pybind11;

namespace {

using namespace flowcalib;

// Started once and never finalized (estimators may outlive main), the GIL given back after.
// Python's library is made global first, so that C extensions (numpy) find its symbols.
void ensure_interpreter() {
  static std::once_flag once;
  std::call_once(once, [] {
    Dl_info python{};
    if (dladdr(reinterpret_cast<void*>(&Py_IsInitialized), &python) != 0 && python.dli_fname != nullptr)
      dlopen(python.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
    if (Py_IsInitialized()) return;
    py::initialize_interpreter(false);  // no signal handlers: Ctrl-C stays the program's
    PyEval_SaveThread();
  });
}

// What a Python exception says on its traceback's last line: "ValueError: what".
std::string last_line(const py::error_already_set& e) {
  return py::str(e.type().attr("__name__")).cast<std::string>() + ": " + py::str(e.value()).cast<std::string>();
}

// A parameter as Python: booleans, null, integers and numbers as such, lists and maps
// element by element, any other text as str.
py::object python_of(const ConfigNode& node) {
  if (node.kind == ConfigNode::Kind::List) {
    py::list out;
    for (const auto& item : node.items) out.append(python_of(item));
    return out;
  }
  if (node.kind == ConfigNode::Kind::Map) {
    py::dict out;
    for (const auto& [key, value] : node.keys) out[py::str(key)] = python_of(value);
    return out;
  }
  const std::string& s = node.value;
  if (node.kind == ConfigNode::Kind::Null || s == "null" || s == "~") return py::none();
  if (s == "true" || s == "false") return py::bool_(s == "true");
  char* end = nullptr;
  const long long i = std::strtoll(s.c_str(), &end, 10);
  if (!s.empty() && *end == '\0') return py::int_(i);
  const double d = std::strtod(s.c_str(), &end);
  if (!s.empty() && *end == '\0') return py::float_(d);
  return py::str(s);
}

py::array_t<double> rows_of(const Matrix3X& points) {  // (N, 3), a copy the estimator may keep
  py::array_t<double> out({points.cols(), Eigen::Index{3}});
  std::copy(points.data(), points.data() + points.size(), out.mutable_data());
  return out;
}

py::object hint_of(const FlowHint& hint) {
  if (!hint.initial_motion) return py::none();
  py::array_t<double> T({4, 4});
  const Eigen::Matrix4d m = hint.initial_motion->matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T.mutable_at(r, c) = m(r, c);
  return T;
}

class PythonFlow final : public FlowEstimator {
 public:
  PythonFlow(py::object instance, std::string name) : instance_(std::move(instance)), name_(std::move(name)) {}
  ~PythonFlow() override {
    py::gil_scoped_acquire gil;
    instance_ = py::object();
  }
  PythonFlow(const PythonFlow&) = delete;
  PythonFlow& operator=(const PythonFlow&) = delete;

  PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) override {
    check_pair(name_, source, target, 1);
    py::gil_scoped_acquire gil;
    try {
      return pair_of(instance_.attr("estimate")(rows_of(source), rows_of(target), hint_of(hint)), source.cols());
    } catch (py::error_already_set& e) {
      throw Error(name_ + ": " + last_line(e));
    }
  }

 private:
  // The flow (N, 3), or (flow, transform 4x4), checked and as the pipeline's types.
  PairFlow pair_of(const py::object& result, Eigen::Index n) const {
    py::object flow = result, transform = py::none();
    if (py::isinstance<py::tuple>(result) && py::len(result) == 2) flow = result[py::int_(0)], transform = result[py::int_(1)];
    const auto f = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(flow);
    if (!f || f.ndim() != 2 || f.shape(0) != n || f.shape(1) != 3)
      throw Error(name_ + ": estimate returned " + shape(flow) + ", expected a flow of shape (" + std::to_string(n) + ", 3)");
    PairFlow out;
    out.flow.resize(3, n);
    std::copy(f.data(), f.data() + 3 * n, out.flow.data());
    if (!transform.is_none()) {
      const auto T = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(transform);
      if (!T || T.ndim() != 2 || T.shape(0) != 4 || T.shape(1) != 4)
        throw Error(name_ + ": estimate returned a transform of " + shape(transform) + ", expected (4, 4)");
      Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) motion.matrix()(r, c) = T.at(r, c);
      out.transform = motion;
    }
    return out;
  }
  static std::string shape(const py::object& o) {
    return py::hasattr(o, "shape") ? "shape " + py::str(o.attr("shape")).cast<std::string>() : "a " + py::str(py::type::of(o).attr("__name__")).cast<std::string>();
  }

  py::object instance_;
  std::string name_;
};

// The module's folder for sys.path: that of the file whose `module:` key named it.
std::string folder_of(const Params& params) {
  const auto* node = params.node().find("module");
  const std::filesystem::path file = node != nullptr ? node->origin.file : "";
  return std::filesystem::is_regular_file(file) ? std::filesystem::absolute(file).parent_path().string() : "";
}

// The class, imported with its module's folder first on sys.path; an Error naming them.
py::object python_class(const Params& params) {
  const auto module = params.get_string("module"), name = params.get_string("class");
  if (module.empty() || name.empty()) throw Error(params.context() + ": name the Python module and class (module:, class:)");
  try {
    const auto folder = folder_of(params);
    py::list path = py::module_::import("sys").attr("path");
    if (!folder.empty() && !path.contains(folder)) path.insert(0, folder);
    return py::module_::import(module.c_str()).attr(name.c_str());
  } catch (py::error_already_set& e) {
    throw Error(params.context() + ": python " + module + "." + name + ": " + last_line(e));
  }
}

PluginDescriptor describe() {
  PluginDescriptor p;
  p.kind = PluginKind::Flow;
  p.name = "python";
  p.description = "a flow estimator written in Python: module.class(params).estimate(source, target, hint)";
  p.params = {{"module", ParamType::String, "\"\"", "the Python module: MODULE.py beside the experiment file, or one on sys.path", {}},
              {"class", ParamType::String, "\"\"", "its class: built with a dict of the other keys, estimate() called per pair", {}},
              {kOtherKeys, ParamType::String, "", "any other key: passed to the class", {}}};
  p.make_flow = [](const Params& params) -> std::unique_ptr<FlowEstimator> {
    ensure_interpreter();
    py::gil_scoped_acquire gil;
    const py::object cls = python_class(params);
    py::dict args;
    for (const auto& [key, value] : params.node().keys)
      if (key != "module" && key != "class") args[py::str(key)] = python_of(value);
    const std::string name = "python " + params.get_string("module") + "." + params.get_string("class");
    try {
      return std::make_unique<PythonFlow>(cls(args), name);
    } catch (py::error_already_set& e) {
      throw Error(name + ": " + last_line(e));
    }
  };
  // The module's source: an edited estimator does not reuse the flows of the one before.
  p.identity = [](const Params& params) -> std::string {
    ensure_interpreter();
    py::gil_scoped_acquire gil;
    const py::object cls = python_class(params);
    try {
      const py::object file = py::module_::import("inspect").attr("getsourcefile")(cls);
      const py::object source = py::module_::import("pathlib").attr("Path")(file).attr("read_bytes")();
      return "source " + std::to_string(hash_string(source.cast<std::string>()));
    } catch (py::error_already_set& e) {
      throw Error(params.context() + ": the source of python " + params.get_string("module") + ": " + last_line(e));
    }
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
