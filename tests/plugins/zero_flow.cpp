// A third party's flow plugin: zero flow. The tests drop it into a folder of their own.
#include "flowcalib/plugin/plugin.hpp"

namespace {
class ZeroFlow final : public flowcalib::FlowEstimator {
 public:
  flowcalib::PairFlow estimate(const flowcalib::Matrix3X& source, const flowcalib::Matrix3X&,
                               const flowcalib::FlowHint&) override {
    flowcalib::PairFlow out;
    out.flow = flowcalib::Matrix3X::Zero(3, source.cols());
    return out;
  }
};

flowcalib::PluginDescriptor describe() {
  flowcalib::PluginDescriptor d;
  d.kind = flowcalib::PluginKind::Flow;
  d.name = "test_zero_flow";
  d.description = "zero flow (test plugin)";
  d.params = {{"scale", flowcalib::ParamType::Double, "1.0", "unused", {}}};
  d.make_flow = [](const flowcalib::Params&) -> std::unique_ptr<flowcalib::FlowEstimator> {
    return std::make_unique<ZeroFlow>();
  };
  return d;
}
}  // namespace

FLOWCALIB_PLUGIN(describe)
