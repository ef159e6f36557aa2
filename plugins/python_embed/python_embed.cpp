#include "python_embed.hpp"

#include <dlfcn.h>
#include <pybind11/embed.h>

#include <mutex>

#include "flowcalib/config/scalars.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/interrupt.hpp"
#include "flowcalib/util/rng.hpp"

namespace flowcalib::python {
namespace {

// The class, imported with `folder` first on sys.path; an Error naming module and class.
py::object python_class(const Params& params) {
  const auto module = params.get_string("module"), name = params.get_string("class");
  if (module.empty() || name.empty()) throw Error(params.context() + ": name the Python module and class (module:, class:)");
  try {
    const auto folder = params.get_string("folder");
    py::list path = py::module_::import("sys").attr("path");
    if (!folder.empty() && !path.contains(folder)) path.insert(0, folder);
    return py::module_::import(module.c_str()).attr(name.c_str());
  } catch (py::error_already_set& e) {
    throw Error(params.context() + ": python " + module + "." + name + ": " + last_line(e));
  }
}

}  // namespace

// Python's library is made global first, so that C extensions (numpy) find its symbols.
// numpy and pybind11's table of its C API are loaded here, on one thread: loaded first by
// two workers at once, one would hold the GIL waiting on the table's C++ static guard while
// the other, inside the guard, waits for the GIL (a user's `import numpy` inside a call
// started exactly that).
void ensure_interpreter() {
  static std::once_flag once;
  std::call_once(once, [] {
    Dl_info python{};
    if (dladdr(reinterpret_cast<void*>(&Py_IsInitialized), &python) != 0 && python.dli_fname != nullptr)
      dlopen(python.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
    const bool ours = !Py_IsInitialized();  // else flowcalib runs inside the user's Python
    if (ours) {
      // No signal handlers: Ctrl-C stays the program's. No program folder on sys.path: it
      // would be the working folder, whose files would stand in for the user's modules.
      py::initialize_interpreter(false, 0, nullptr, false);
      PyEval_SaveThread();
    }
    py::gil_scoped_acquire gil;
    if (ours)  // a plugin's os._exit would end the run with nothing said: it raises instead
      py::exec(R"(
import os
def _exit(status):
    raise RuntimeError(f"os._exit({status}) called: a plugin may not end flowcalib's process")
os._exit = _exit
del _exit
)");
    try {
      (void)py::module_::import("numpy");
      (void)py::array_t<double>(0);
    } catch (py::error_already_set& e) {
      throw Error("python plugins: numpy, through which they get and give arrays, does not import: " + last_line(e));
    }
  });
}

std::string last_line(const py::error_already_set& e) {
  return py::str(e.type().attr("__name__")).cast<std::string>() + ": " + py::str(e.value()).cast<std::string>();
}

void throw_python_error(const py::error_already_set& e, const std::string& who) {
  if (e.matches(PyExc_KeyboardInterrupt)) throw Interrupted();
  throw Error(who + ": " + last_line(e));
}

std::string shape_of(const py::object& o) {
  return py::hasattr(o, "shape") ? "shape " + py::str(o.attr("shape")).cast<std::string>()
                                 : "a " + py::str(py::type::of(o).attr("__name__")).cast<std::string>();
}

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
  bool b = false;
  int i = 0;
  double d = 0;
  if (node.kind == ConfigNode::Kind::Null || s == "null" || s == "~") return py::none();
  if (scalar_bool(s, b)) return py::bool_(b);
  if (scalar_int(s, i)) return py::int_(i);
  if (scalar_double(s, d)) return py::float_(d);
  return py::str(s);
}

py::array_t<double> rows_of(const Matrix3X& points) {
  py::array_t<double> out({points.cols(), Eigen::Index{3}});
  std::copy(points.data(), points.data() + points.size(), out.mutable_data());
  return out;
}

UserObject::UserObject(const Params& params) : name_("python " + params.get_string("module") + "." + params.get_string("class")) {
  ensure_interpreter();
  py::gil_scoped_acquire gil;
  const py::object cls = python_class(params);
  py::dict args;
  for (const auto& [key, value] : params.node().keys)
    if (key != "module" && key != "class" && key != "folder") args[py::str(key)] = python_of(value);
  try {
    instance_ = cls(args);
  } catch (py::error_already_set& e) {
    throw Error(name_ + ": " + last_line(e));
  }
}

UserObject::~UserObject() {
  py::gil_scoped_acquire gil;
  instance_ = py::object();
}

PluginDescriptor python_descriptor(PluginKind kind, std::string description, const std::string& called) {
  PluginDescriptor p;
  p.kind = kind;
  p.name = "python";
  p.description = std::move(description);
  p.params = {{"module", ParamType::String, "\"\"", "the Python module: MODULE.py beside the experiment file, or one on sys.path", {}},
              {"class", ParamType::String, "\"\"", "its class: built with a dict of the other keys, " + called, {}},
              {"folder", ParamType::String, folder_of_key_default("module"),
               "the folder the module is imported from first: by default that of the experiment file, which the resolved "
               "config keeps (so detect imports the module the model was fitted with)", {}},
              {kOtherKeys, ParamType::String, "", "any other key: passed to the class", {}}};
  return p;
}

std::string source_identity(const Params& params) {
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
}

}  // namespace flowcalib::python
