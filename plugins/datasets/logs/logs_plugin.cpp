// The logs dataset plugin: dataset.source: logs (logs_dataset.hpp).
#include "flowcalib/plugin/plugin.hpp"
#include "logs_dataset.hpp"

namespace flowcalib {
namespace {

PluginDescriptor describe() {
  return dataset_descriptor("logs",
                            "log folders of your own (points/, poses.tum, times.txt, extrinsic.txt),"
                            " split by log name, cut into scenes; no boxes",
                            logs_param_specs(), make_logs_dataset);
}

}  // namespace
}  // namespace flowcalib

FLOWCALIB_PLUGIN(flowcalib::describe)
