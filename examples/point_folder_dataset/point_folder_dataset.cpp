#include "point_folder_dataset.hpp"

#include <algorithm>

#include "flowcalib/data/point_files.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

bool is_point_file(const fs::path& p) {
  const auto name = p.filename().string();
  return name.ends_with(".bin") || name.ends_with(".pcd");
}

}  // namespace

void PointFolderOptions::validate() const {
  if (folder.empty()) throw Error("folder: required for source point_folder");
  if (poses.empty()) throw Error("poses: required for source point_folder");
  if (extrinsic.size() != 6) throw Error("extrinsic: expected 6 numbers (x, y, z, roll, pitch, yaw)");
  if (keyframe_every < 1) throw Error("keyframe_every: " + std::to_string(keyframe_every) + " is below 1");
  if (!(rate_hz > 0)) throw Error("rate_hz: " + param_text(rate_hz) + " is not above 0");
}

PointFolderDataset::PointFolderDataset(const PointFolderOptions& o) {
  const fs::path folder = o.folder;
  if (!fs::is_directory(folder)) throw Error("dataset.folder: '" + o.folder + "' is not a folder");
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file() && is_point_file(entry.path())) files_.push_back(entry.path());
  std::sort(files_.begin(), files_.end());
  if (files_.empty()) throw Error(o.folder + ": no point files (.bin, .pcd.bin, .pcd)");
  poses_ = o.poses;
  const auto poses = read_poses(o.poses, o.poses_format, o.rate_hz);
  if (poses.size() != files_.size())
    throw Error(o.poses + ": " + std::to_string(poses.size()) + " poses for the " + std::to_string(files_.size()) +
                " point files of " + o.folder + " (one pose a file, in name order)");
  if (o.poses_format == PoseFormat::Kitti)
    assumptions_.push_back(o.poses + ": KITTI poses carry no times; sweeps taken " + param_text(1.0 / o.rate_hz) + " s apart (rate_hz)");
  SceneInfo scene;
  scene.name = folder.filename().empty() ? folder.parent_path().filename().string() : folder.filename().string();
  scene.split = "test";
  const auto& e = o.extrinsic;
  scene.extrinsic.linear() = rotation_from_rpy(Eigen::Vector3d(e[3], e[4], e[5]) * kDegToRad);
  scene.extrinsic.translation() = Eigen::Vector3d(e[0], e[1], e[2]);
  for (std::size_t i = 0; i < poses.size(); ++i)
    scene.sweeps.push_back({poses[i].time, poses[i].pose, i % static_cast<std::size_t>(o.keyframe_every) == 0});
  scenes_.push_back(std::move(scene));
}

PointCloud PointFolderDataset::load_sweep(std::size_t, std::size_t sweep) const { return read_point_file(files_.at(sweep)); }

namespace {

const ParamTable<PointFolderOptions>& table() {
  static const auto instance = [] {
    ParamTable<PointFolderOptions> t;
    t.add("folder", [](auto& o) -> auto& { return o.folder; }, "the point files (.bin, .pcd.bin, .pcd), one sweep each in name order")
        .add("poses", [](auto& o) -> auto& { return o.poses; }, "the poses file: the vehicle in the world, one pose a point file")
        .add_enum("poses_format", [](auto& o) -> auto& { return o.poses_format; }, {{PoseFormat::Tum, "tum"}, {PoseFormat::Kitti, "kitti"}},
                  "tum: `time x y z qx qy qz qw` a line; kitti: 12 numbers, the 3x4 row-major [R|t], no times")
        .add("rate_hz", [](auto& o) -> auto& { return o.rate_hz; }, "sweeps per second, for kitti poses (they carry no times)")
        .add("extrinsic", [](auto& o) -> auto& { return o.extrinsic; },
             "sensor -> vehicle: x, y, z metres, roll, pitch, yaw degrees (R = Rz Ry Rx)")
        .add("keyframe_every", [](auto& o) -> auto& { return o.keyframe_every; }, "every k-th file is a keyframe");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> point_folder_param_specs() { return table().specs(); }

std::unique_ptr<Dataset> make_point_folder_dataset(const Params& p) { return std::make_unique<PointFolderDataset>(table().read(p)); }

}  // namespace flowcalib
