// Feature plugin `mean_flow`: the mean flow vector of each step of a sample, flattened
// (3 values a step). A template for a third party's plugin: one descriptor, one factory.
#include <flowcalib/util/error.hpp>
#include <flowcalib/plugin/plugin.hpp>

namespace {

struct Options {
  bool per_second = false;  // divide by the step's duration
};

class MeanFlow final : public flowcalib::FeatureExtractor {
 public:
  explicit MeanFlow(const Options& o) : o_(o) {}
  [[nodiscard]] Eigen::MatrixXf extract(const flowcalib::DetectorSample& sample) const override {
    const flowcalib::FlowField& flow = sample.flow;
    Eigen::MatrixXf out(1, 3 * static_cast<Eigen::Index>(flow.steps.size()));
    for (std::size_t k = 0; k < flow.steps.size(); ++k) {
      if (flow.steps[k].cols() == 0) throw flowcalib::Error("mean_flow: a step without points");
      Eigen::Vector3d mean = flow.steps[k].rowwise().mean();
      if (o_.per_second) mean /= flow.dt.at(k);
      out.block<1, 3>(0, 3 * static_cast<Eigen::Index>(k)) = mean.transpose().cast<float>();
    }
    return out;
  }

 private:
  Options o_;
};

const flowcalib::ParamTable<Options>& table() {
  static const auto instance = [] {
    flowcalib::ParamTable<Options> t;
    t.add("per_second", [](auto& o) -> auto& { return o.per_second; }, "velocity (m/s) instead of displacement (m)");
    return t;
  }();
  return instance;
}

flowcalib::PluginDescriptor describe() {
  flowcalib::PluginDescriptor d;
  d.kind = flowcalib::PluginKind::Features;
  d.name = "mean_flow";
  d.description = "mean flow vector per step (example out-of-tree plugin)";
  d.params = table().specs();
  d.make_features = [](const flowcalib::Params& p) -> std::unique_ptr<flowcalib::FeatureExtractor> {
    return std::make_unique<MeanFlow>(table().read(p));
  };
  return d;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
