// The nuscenes dataset plugin: dataset.source: nuscenes (nuscenes_dataset.hpp).
#include "flowcalib/plugin/plugin.hpp"
#include "nuscenes_dataset.hpp"

namespace flowcalib {
namespace {

PluginDescriptor describe() {
  return dataset_descriptor("nuscenes",
                            "nuScenes (or any log in its layout):"
                            " the tables' scenes, keyframes and sweeps, ego poses, the LiDAR extrinsic, boxes",
                            nuscenes_param_specs(), make_nuscenes_dataset);
}

}  // namespace
}  // namespace flowcalib

FLOWCALIB_PLUGIN(flowcalib::describe)
