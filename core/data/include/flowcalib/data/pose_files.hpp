#pragma once
// Trajectory files, one pose a line (the vehicle in the world, or KITTI's camera 0):
//   TUM    `time x y z qx qy qz qw`, '#' lines are comments, times increasing
//   KITTI  12 numbers: the 3x4 row-major [R|t] (the KITTI devkit's and kiss-icp's format)
// Errors name file:line.
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

enum class PoseFormat { Tum, Kitti };  // a poses file's lines: TUM, or KITTI's 3x4 with no times

struct StampedPose {
  double time = 0.0;  // seconds
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// 12 finite numbers of a 3x4 row-major [R|t] from `in`, R within 1e-3 of a rotation;
// `what` names the file and line.
Eigen::Isometry3d read_3x4(std::istream& in, const std::string& what);
std::vector<StampedPose> read_tum_poses(const std::filesystem::path& file);
// Every line's pose (read_3x4).
std::vector<Eigen::Isometry3d> read_kitti_poses(const std::filesystem::path& file);
// Either format's poses; KITTI's are taken 1 / rate_hz apart from 0.
std::vector<StampedPose> read_poses(const std::filesystem::path& file, PoseFormat format, double rate_hz);

}  // namespace flowcalib
