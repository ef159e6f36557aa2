// The kitti_odometry dataset plugin: dataset.source: kitti_odometry (kitti_dataset.hpp).
#include "flowcalib/plugin/plugin.hpp"
#include "kitti_dataset.hpp"

namespace flowcalib {
namespace {

PluginDescriptor describe() {
  return dataset_descriptor("kitti_odometry",
                            "KITTI odometry sequences:"
                            " velodyne scans, camera-0 poses through calib.txt's Tr, times.txt; no boxes",
                            kitti_param_specs(), make_kitti_dataset);
}

}  // namespace
}  // namespace flowcalib

FLOWCALIB_PLUGIN(flowcalib::describe)
