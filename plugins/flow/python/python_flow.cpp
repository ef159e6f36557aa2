// Flow plugin `python`: a flow estimator written in Python (docs/PYTHON.md). The experiment
// names a module and a class; every other key of `params` goes to the class as a dict:
//   flow: {plugin: python, params: {module: nn_flow, class: NearestNeighbourFlow, radius: 1.0}}
// NearestNeighbourFlow(params).estimate(source, target, hint) gets (N, 3) and (M, 3) float64
// arrays and the hint (the expected 4x4 motion, or None) and returns the flow (N, 3), or a
// tuple (flow, transform 4x4). The module is looked for first in the folder of the file that
// names it. Every call holds the GIL.
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/error.hpp"
#include "python_embed.hpp"

namespace {

using namespace flowcalib;
using namespace flowcalib::python;

class PythonFlow final : public FlowEstimator {
 public:
  explicit PythonFlow(const Params& params) : user_(params) {}

  PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) override {
    check_pair(user_.name(), source, target, 1);
    py::gil_scoped_acquire gil;
    try {
      const py::object motion = hint.initial_motion ? py::object(array_of(hint.initial_motion->matrix())) : py::none();
      return pair_of(user_.get().attr("estimate")(rows_of(source), rows_of(target), motion), source.cols());
    } catch (py::error_already_set& e) {
      throw_python_error(e, user_.name());
    }
  }

 private:
  // The flow (N, 3), or (flow, transform 4x4), checked and as the pipeline's types.
  PairFlow pair_of(const py::object& result, Eigen::Index n) const {
    py::object flow = result, transform = py::none();
    if (py::isinstance<py::tuple>(result) && py::len(result) == 2) flow = result[py::int_(0)], transform = result[py::int_(1)];
    const auto f = Doubles::ensure(flow);
    if (!f || f.ndim() != 2 || f.shape(0) != n || f.shape(1) != 3)
      throw Error(user_.name() + ": estimate returned " + shape_of(flow) + ", expected a flow of shape (" + std::to_string(n) + ", 3)");
    PairFlow out;
    out.flow.resize(3, n);
    std::copy(f.data(), f.data() + 3 * n, out.flow.data());
    if (!transform.is_none()) {
      const auto T = Doubles::ensure(transform);
      if (!T || T.ndim() != 2 || T.shape(0) != 4 || T.shape(1) != 4)
        throw Error(user_.name() + ": estimate returned a transform of " + shape_of(transform) + ", expected (4, 4)");
      Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) motion.matrix()(r, c) = T.at(r, c);
      out.transform = motion;
    }
    return out;
  }

  UserObject user_;
};

PluginDescriptor describe() {
  auto p = python_descriptor(PluginKind::Flow, "a flow estimator written in Python: module.class(params).estimate(source, target, hint)",
                             "estimate() called per pair");
  p.make_flow = [](const Params& params) -> std::unique_ptr<FlowEstimator> { return std::make_unique<PythonFlow>(params); };
  p.identity = source_identity;  // an edited estimator does not reuse the flows of the one before
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
