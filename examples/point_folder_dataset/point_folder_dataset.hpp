#pragma once
// A log as a folder of point files and a poses file (dataset.source: point_folder): the
// files (.bin KITTI, .pcd.bin nuScenes, .pcd) in name order, one sweep each, and one pose a
// file, the vehicle's pose in the world at the sweep's time, in either format:
//   tum    `time x y z qx qy qz qw` a line ('#' lines are comments)
//   kitti  `r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz` a line (3x4 row-major [R|t], as
//          kiss-icp and the KITTI devkit write them); no times: the sweeps are `rate_hz` apart
// The extrinsic (sensor -> vehicle) is given as x, y, z metres and roll, pitch, yaw degrees
// (R = Rz Ry Rx). No boxes; every `keyframe_every`-th file is a keyframe. The one scene is
// the test split: this is a source to run a fitted detector on (flowcalib detect), not to
// fit one.
#include <string>
#include <vector>

#include "flowcalib/config/params.hpp"
#include "flowcalib/data/dataset.hpp"
#include "flowcalib/data/pose_files.hpp"

namespace flowcalib {

struct PointFolderOptions {
  std::string folder, poses;
  PoseFormat poses_format = PoseFormat::Tum;
  double rate_hz = 10.0;  // kitti poses: the sweep rate
  std::vector<double> extrinsic = {0, 0, 0, 0, 0, 0};
  int keyframe_every = 10;  // 20 Hz sweeps -> 2 Hz keyframes
  void validate() const;    // an Error naming the first broken constraint
};

class PointFolderDataset final : public Dataset {
 public:
  explicit PointFolderDataset(const PointFolderOptions& options);
  [[nodiscard]] const std::vector<SceneInfo>& scenes() const override { return scenes_; }
  [[nodiscard]] PointCloud load_sweep(std::size_t scene, std::size_t sweep) const override;
  [[nodiscard]] std::vector<Box> boxes(std::size_t, std::size_t) const override { return {}; }
  [[nodiscard]] std::vector<std::string> assumptions() const override { return assumptions_; }
  [[nodiscard]] std::vector<std::filesystem::path> sweep_files(std::size_t, std::size_t sweep) const override { return {files_.at(sweep)}; }
  [[nodiscard]] std::vector<std::filesystem::path> index_files() const override { return {poses_}; }

 private:
  std::vector<SceneInfo> scenes_;
  std::vector<std::string> assumptions_;
  std::vector<std::filesystem::path> files_;
  std::filesystem::path poses_;
};

std::vector<ParamSpec> point_folder_param_specs();
std::unique_ptr<Dataset> make_point_folder_dataset(const Params& params);

}  // namespace flowcalib
