#pragma once
// The real nuScenes keyframe of tests/data/nuscenes-keyframe: its cloud, its LiDAR's
// calibration and its boxes, as frame.json gives them.
#include <array>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "flowcalib/config/config.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/geometry/geometry.hpp"

namespace flowcalib::test {

inline const std::filesystem::path kKeyframeDir = std::filesystem::path(FLOWCALIB_SOURCE_DIR) / "tests/data/nuscenes-keyframe";
inline const std::string kKeyframeCloud = "n015-2018-07-24-11-22-45+0800__LIDAR_TOP__1532402927647951.pcd.bin";

inline ConfigNode keyframe_json() {
  std::ifstream in(kKeyframeDir / "frame.json");
  return parse_yaml(std::string((std::istreambuf_iterator<char>(in)), {}), "frame.json");  // JSON is YAML
}

inline std::vector<double> numbers(const ConfigNode& list) {
  std::vector<double> out;
  for (const auto& item : list.items) out.push_back(std::stod(item.value));
  return out;
}

inline PointCloud keyframe_cloud() { return read_point_file(kKeyframeDir / kKeyframeCloud); }

// LIDAR_TOP -> ego, from calibrated_sensor.
inline Eigen::Isometry3d keyframe_extrinsic() {
  const auto f = keyframe_json();
  const auto t = numbers(*f.find_path("calibrated_sensor_LIDAR_TOP.translation"));
  return make_isometry({t[0], t[1], t[2]}, quaternion_from_wxyz(numbers(*f.find_path("calibrated_sensor_LIDAR_TOP.rotation_wxyz"))));
}

// frame.json's boxes: mmdetection3d's LiDAR convention, x, y, z of the bottom face's centre,
// l, w, h, yaw about z.
inline std::vector<std::array<double, 7>> keyframe_raw_boxes() {
  std::vector<std::array<double, 7>> out;
  const auto frame = keyframe_json();
  for (const auto& b : frame.find_path("boxes_lidar_frame.boxes")->items) {
    const auto v = numbers(b);
    out.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6]});
  }
  return out;
}

// The same as Boxes in the LiDAR frame.
inline std::vector<Box> keyframe_boxes() {
  std::vector<Box> boxes;
  for (const auto& [x, y, z, l, w, h, yaw] : keyframe_raw_boxes()) {
    Box b;
    b.center = {x, y, z + h / 2};
    b.size = {l, w, h};
    b.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    boxes.push_back(b);
  }
  return boxes;
}

}  // namespace flowcalib::test
