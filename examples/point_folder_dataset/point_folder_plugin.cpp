// The point_folder dataset plugin (dataset.source: point_folder, point_folder_dataset.hpp):
// the example of a dataset plugin, built in the tree and, against an installed FlowCalib, out
// of it (CMakeLists.txt).
#include "flowcalib/plugin/plugin.hpp"
#include "point_folder_dataset.hpp"

namespace flowcalib {
namespace {

PluginDescriptor describe() {
  return dataset_descriptor("point_folder",
                            "the example of a dataset plugin: a folder of point files and a poses file (TUM or KITTI format)"
                            " as one test scene (logs of your own: the logs dataset)",
                            point_folder_param_specs(), make_point_folder_dataset);
}

}  // namespace
}  // namespace flowcalib

FLOWCALIB_PLUGIN(flowcalib::describe)
