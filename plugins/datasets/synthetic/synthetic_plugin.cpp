// The synthetic dataset plugin (dataset.source: synthetic): core's procedural world
// (flowcalib/data/synthetic_world.hpp, also what the tests, `synth` and the benchmarks build on).
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/data/synthetic_world.hpp"

namespace flowcalib {
namespace {

PluginDescriptor describe() {
  return dataset_descriptor("synthetic",
                            "a procedural street seen by a ray-cast HDL-32E:"
                            " known poses, extrinsic, boxes and flow",
                            synthetic_param_specs(), make_synthetic_dataset);
}

}  // namespace
}  // namespace flowcalib

FLOWCALIB_PLUGIN(flowcalib::describe)
