#pragma once
// Flow plugins loaded from the build's plugin folder, and preprocessed synthetic frames.
#include "flowcalib/config/config.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/plugin/registry.hpp"

namespace flowcalib::test {

inline std::unique_ptr<FlowEstimator> flow_plugin(const std::string& name, const std::string& yaml = "{}") {
  static const PluginRegistry registry({FLOWCALIB_PLUGIN_DIR});
  const auto& d = registry.find(PluginKind::Flow, name);
  return make_flow(d, Params(d.params, parse_yaml(yaml, "test"), "flow.params"));
}

// A sweep of scene 0 in the vehicle frame, moving objects and ground removed.
inline Matrix3X synthetic_frame(const SyntheticDataset& data, std::size_t sweep) {
  PreprocessStats stats;
  const auto& scene = data.scenes()[0];
  std::vector<Box> boxes;
  for (const auto& b : data.boxes(0, sweep)) boxes.push_back(b.transformed(scene.sweeps[sweep].ego_pose.inverse()));
  return preprocess_sweep(data.load_sweep(0, sweep), scene.extrinsic, boxes, Eigen::Isometry3d::Identity(), {}, stats).points;
}

inline Matrix3X moved(const Eigen::Isometry3d& T, const Matrix3X& points) {
  return (T.linear() * points).colwise() + T.translation();
}

}  // namespace flowcalib::test
