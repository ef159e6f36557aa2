#pragma once
// Writes any Dataset in the nuScenes layout: samples/ and sweeps/ point files, the 13 tables
// of VERSION/, and ground_truth/ with the true poses, the extrinsic and the flow of static
// points between consecutive sweeps. Sweeps after a scene's last keyframe are left out:
// in nuScenes a sweep belongs to the keyframe that follows it.
#include <filesystem>
#include <string>

#include "flowcalib/data/dataset.hpp"

namespace flowcalib {

struct NuScenesWriteStats {
  long scenes = 0, keyframes = 0, sweeps = 0, annotations = 0, points = 0;
};

// `extrinsic_error` (vehicle frame) goes into calibrated_sensor only, as error * extrinsic:
// the log of a LiDAR knocked out of its calibration, perceived points rotated as an injected
// error rotates them (injection.hpp); ground_truth/extrinsic.json keeps the true extrinsic.
NuScenesWriteStats write_nuscenes(const Dataset& data, const std::filesystem::path& out,
                                  const std::string& version = "v1.0-synthetic", const std::string& channel = "LIDAR_TOP",
                                  const Eigen::Isometry3d& extrinsic_error = Eigen::Isometry3d::Identity());

}  // namespace flowcalib
