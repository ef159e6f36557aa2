// Detector plugin `python`: a detector written in Python (docs/PYTHON.md). As the `python`
// flow plugin, the experiment names a module and a class, the other keys of `params` going
// to the class as a dict:
//   detector: {plugin: python, params: {module: cue_logistic, class: CueLogistic, steps: 300}}
// CueLogistic(params) may say which feature blocks it reads (`features`, a list of names),
// whether it reads the flow (`reads_flow`, default False) and whether it estimates angles
// (`estimates_angles`, default False). fit(train, validation, context) is optional; predict(sample)
// returns a dict: p_global and p_axis, and optionally misaligned, axis_misaligned, angle_deg,
// sigma_deg, observable. A sample is a dict of numpy arrays (sample_of); in fit each also
// holds its truth. Every call holds the GIL.
#include <pybind11/stl.h>

#include <limits>
#include <set>

#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/error.hpp"
#include "python_embed.hpp"

namespace {

using namespace flowcalib;
using namespace flowcalib::python;

// {id, features: {block: (rows, cols) float32}, ground: (frames, 4) [nx, ny, nz, d], axes:
// 3x3 (column a: the axis of angle a, vehicle frame), flow: {anchor (N, 3), steps [(N, 3)],
// dt [s]} when the detector reads it}.
py::dict sample_of(const DetectorSample& s, bool with_flow) {
  py::dict d;
  d["id"] = s.id;
  py::dict features;
  for (const auto& [name, block] : s.features) features[py::str(name)] = array_of(block);
  d["features"] = features;
  py::array_t<double> ground({static_cast<py::ssize_t>(s.ground.size()), py::ssize_t{4}});
  for (std::size_t f = 0; f < s.ground.size(); ++f) {
    for (int c = 0; c < 3; ++c) ground.mutable_at(f, c) = s.ground[f].normal[c];
    ground.mutable_at(f, 3) = s.ground[f].offset;
  }
  d["ground"] = ground;
  d["axes"] = array_of(s.axes);
  if (with_flow) {
    py::dict flow;
    flow["anchor"] = rows_of(s.flow.anchor);
    py::list steps;
    for (const auto& step : s.flow.steps) steps.append(rows_of(step));
    flow["steps"] = steps, flow["dt"] = py::cast(s.flow.dt);
    d["flow"] = flow;
  }
  return d;
}

py::dict truth_of(const SampleTruth& t) {
  py::dict d;
  d["angles_deg"] = py::array_t<double>(3, t.angles_deg.data());
  d["perturbed"] = py::cast(std::vector<bool>(t.perturbed.begin(), t.perturbed.end()));
  d["misaligned"] = t.misaligned();
  d["frame"] = to_string(t.frame);
  return d;
}

class PythonDetector final : public Detector {
 public:
  explicit PythonDetector(const Params& params) : user_(params) {
    py::gil_scoped_acquire gil;
    const auto& self = user_.get();
    try {
      if (py::hasattr(self, "features")) features_ = self.attr("features").cast<std::vector<std::string>>();
      if (py::hasattr(self, "reads_flow")) reads_flow_ = self.attr("reads_flow").cast<bool>();
      if (py::hasattr(self, "estimates_angles")) estimates_angles_ = self.attr("estimates_angles").cast<bool>();
    } catch (const py::cast_error&) {
      throw Error(user_.name() + ": features is a list of feature block names, reads_flow and estimates_angles booleans");
    }
    if (!py::hasattr(self, "predict")) throw Error(user_.name() + ": the class has no predict(sample)");
  }

  [[nodiscard]] std::vector<std::string> required_features() const override { return features_; }
  [[nodiscard]] bool reads_flow() const override { return reads_flow_; }
  [[nodiscard]] bool estimates_angles() const override { return estimates_angles_; }

  void fit(const FitContext& context) override {
    py::gil_scoped_acquire gil;
    if (!py::hasattr(user_.get(), "fit")) return;
    py::dict c;
    c["output_dir"] = context.output_dir.string(), c["threads"] = context.threads;
    c["log"] = py::cpp_function([log = context.log](const std::string& line) { log(line); });
    try {
      user_.get().attr("fit")(labelled(context.train), labelled(context.validation), c);
    } catch (py::error_already_set& e) {
      throw_python_error(e, user_.name() + ": fit");
    }
  }

  [[nodiscard]] Prediction predict(const DetectorSample& sample) const override {
    py::gil_scoped_acquire gil;
    try {
      return prediction_of(user_.get().attr("predict")(sample_of(sample, reads_flow_)), sample.id);
    } catch (py::error_already_set& e) {
      throw_python_error(e, user_.name() + ": predict(" + sample.id + ")");
    }
  }

 private:
  [[nodiscard]] py::list labelled(const LabelledSamples& set) const {
    py::list out;
    for (std::size_t i = 0; i < set.samples.size(); ++i) {
      py::dict d = sample_of(*set.samples[i], reads_flow_);
      d["truth"] = truth_of(set.truths[i]);
      out.append(d);
    }
    return out;
  }

  // The dict predict returned as a Prediction; an Error naming the sample and the key.
  [[nodiscard]] Prediction prediction_of(const py::object& result, const std::string& id) const {
    const std::string where = user_.name() + ": predict(" + id + ")";
    if (!py::isinstance<py::dict>(result)) throw Error(where + " returned " + shape_of(result) + ", expected a dict");
    const auto d = result.cast<py::dict>();
    static const std::set<std::string> known = {"p_global", "p_axis", "misaligned", "axis_misaligned", "angle_deg", "sigma_deg", "observable"};
    for (const auto& [key, value] : d)
      if (!known.contains(py::str(key).cast<std::string>()))
        throw Error(where + " returned the unknown key '" + py::str(key).cast<std::string>() + "'; known: p_global, p_axis, misaligned, "
                    "axis_misaligned, angle_deg, sigma_deg, observable");
    const auto values = [&](const char* key, Eigen::Index n, bool required) -> std::optional<Eigen::VectorXd> {
      if (!d.contains(key)) {
        if (required) throw Error(where + " returned no '" + key + "'");
        return std::nullopt;
      }
      const auto a = Doubles::ensure(d[key]);
      if (!a || a.size() != n || (n > 1 && a.ndim() != 1)) throw Error(where + ": '" + key + "' is not " + (n > 1 ? "3 numbers" : "a number"));
      Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data(), n);
      if (!v.allFinite()) throw Error(where + ": '" + key + "' is not finite");
      return v;
    };
    const auto probability = [&](const char* key, Eigen::Index n) {
      auto v = *values(key, n, true);
      if ((v.array() < 0).any() || (v.array() > 1).any()) throw Error(where + ": '" + key + "' is not a probability in [0, 1]");
      return v;
    };
    const auto flags = [&](const char* key, const Eigen::VectorXd& fallback) {
      const auto v = values(key, fallback.size(), false).value_or(fallback);
      if (((v.array() != 0) && (v.array() != 1)).any()) throw Error(where + ": '" + key + "' is not true or false");
      return v;
    };
    Prediction p;
    p.p_global = probability("p_global", 1)[0];
    const Eigen::VectorXd p_axis = probability("p_axis", 3);
    p.misaligned = flags("misaligned", Eigen::VectorXd::Constant(1, p.p_global >= 0.5))[0] != 0;
    const Eigen::VectorXd axis_misaligned = flags("axis_misaligned", (p_axis.array() >= 0.5).cast<double>());
    const Eigen::Vector3d none = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  // as flowcalib_net's
    const Eigen::VectorXd angle = values("angle_deg", 3, estimates_angles_).value_or(none);
    const Eigen::VectorXd sigma = values("sigma_deg", 3, estimates_angles_).value_or(none);
    const Eigen::VectorXd observable = flags("observable", Eigen::Vector3d::Constant(estimates_angles_ ? 1.0 : 0.0));
    for (int a = 0; a < 3; ++a) {
      p.p_axis[a] = p_axis[a], p.axis_misaligned[a] = axis_misaligned[a] != 0;
      p.angle_deg[a] = angle[a], p.sigma_deg[a] = sigma[a], p.observable[a] = observable[a] != 0;
    }
    return p;
  }

  UserObject user_;
  std::vector<std::string> features_;
  bool reads_flow_ = false, estimates_angles_ = false;
};

PluginDescriptor describe() {
  auto p = python_descriptor(PluginKind::Detector,
                             "a detector written in Python: module.class(params), its fit(train, validation, context) and predict(sample)",
                             "fit() once, predict() per sample");
  p.make_detector = [](const Params& params) -> std::unique_ptr<Detector> { return std::make_unique<PythonDetector>(params); };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
