// A plugin whose factory throws: the error must name the plugin.
#include <stdexcept>

#include "flowcalib/plugin/plugin.hpp"

namespace {
flowcalib::PluginDescriptor describe() {
  flowcalib::PluginDescriptor d;
  d.kind = flowcalib::PluginKind::Detector;
  d.name = "test_throwing";
  d.description = "a detector whose factory throws (test plugin)";
  d.make_detector = [](const flowcalib::Params&) -> std::unique_ptr<flowcalib::Detector> {
    throw std::runtime_error("out of coffee");
  };
  return d;
}
}  // namespace

FLOWCALIB_PLUGIN(describe)
