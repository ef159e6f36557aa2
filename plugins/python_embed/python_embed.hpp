#pragma once
// What the `python` flow and detector plugins share (docs/PYTHON.md): the embedded
// interpreter, the user's class named by an experiment file, parameters and matrices as
// Python objects, and a Python exception as one line.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "flowcalib/config/params.hpp"
#include "flowcalib/geometry/types.hpp"
#include "flowcalib/plugin/plugin.hpp"

namespace flowcalib::python {

namespace py = pybind11;

// Starts the interpreter where there is none (the command line), never finalized, the GIL
// released after; inside Python (flowcalib.run) the running one serves.
void ensure_interpreter();

// What a Python exception says on its traceback's last line: "ValueError: what".
std::string last_line(const py::error_already_set& e);
// A Python exception out of the user's code as FlowCalib's: an Error "WHO: ValueError: what",
// or, for a KeyboardInterrupt (Ctrl-C raised into the call: flowcalib.run), Interrupted, which
// no sample records as a failure.
[[noreturn]] void throw_python_error(const py::error_already_set& e, const std::string& who);

// "shape (2, 3)" for an array, "a NoneType" for anything else.
std::string shape_of(const py::object& o);

// A parameter as Python: null as None; booleans, integers and numbers as a parameter of
// that type reads them (scalars.hpp: yes/on are True); lists and maps element by element;
// any other text as str.
py::object python_of(const ConfigNode& node);

// What a Python answer is read through: any array-like as C-ordered float64.
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An (N, 3) float64 copy of a 3 x N matrix.
py::array_t<double> rows_of(const Matrix3X& points);

// A copy of a matrix as a (rows, cols) array of its scalar type.
template <class Derived>
py::array_t<typename Derived::Scalar> array_of(const Eigen::MatrixBase<Derived>& m) {
  py::array_t<typename Derived::Scalar> out({m.rows(), m.cols()});
  auto view = out.template mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) view(r, c) = m(r, c);
  return out;
}

// The object a plugin keeps of the user's class: built from `params` (module:, class:, the
// other keys as a dict) with the GIL held, and dropped with it held, whatever the thread.
class UserObject {
 public:
  explicit UserObject(const Params& params);  // an Error naming the module and class
  ~UserObject();
  UserObject(const UserObject&) = delete;
  UserObject& operator=(const UserObject&) = delete;

  [[nodiscard]] const py::object& get() const { return instance_; }
  [[nodiscard]] const std::string& name() const { return name_; }  // "python MODULE.CLASS"

 private:
  py::object instance_;
  std::string name_;
};

// The descriptor of a `python` plugin of `kind`, its factory left to set: its parameters
// module, class and any other key (passed to the class); `called` says what the plugin
// calls, for the class's doc.
PluginDescriptor python_descriptor(PluginKind kind, std::string description, const std::string& called);

// The source of the class `params` name, as text for the cache key: an edited class does
// not reuse what the one before computed.
std::string source_identity(const Params& params);

}  // namespace flowcalib::python
