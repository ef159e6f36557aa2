// A feature plugin that returns NaN for about a third of the samples (by a hash of the
// sample's id), as a broken extractor would: the run must skip and count those.
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/rng.hpp"

namespace {
class NanFeatures final : public flowcalib::FeatureExtractor {
 public:
  [[nodiscard]] Eigen::MatrixXf extract(const flowcalib::DetectorSample& sample) const override {
    const bool broken = flowcalib::hash_string(sample.id) % 3 == 0;
    return Eigen::MatrixXf::Constant(1, 2, broken ? std::nanf("") : 1.0F);
  }
};

flowcalib::PluginDescriptor describe() {
  flowcalib::PluginDescriptor d;
  d.kind = flowcalib::PluginKind::Features;
  d.name = "test_nan_features";
  d.description = "NaN features for a third of the samples (test plugin)";
  d.make_features = [](const flowcalib::Params&) -> std::unique_ptr<flowcalib::FeatureExtractor> {
    return std::make_unique<NanFeatures>();
  };
  return d;
}
}  // namespace

FLOWCALIB_PLUGIN(describe)
