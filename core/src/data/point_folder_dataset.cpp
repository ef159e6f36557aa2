#include "flowcalib/point_folder.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "flowcalib/error.hpp"
#include "flowcalib/geometry.hpp"
#include "flowcalib/point_files.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

bool is_point_file(const fs::path& p) {
  const auto name = p.filename().string();
  return name.ends_with(".bin") || name.ends_with(".pcd");
}

// The poses of the file, one per non-comment line; `what` lines name file:line.
std::vector<std::pair<double, Eigen::Isometry3d>> read_tum_poses(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot open the poses");
  std::vector<std::pair<double, Eigen::Isometry3d>> poses;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line.front() == '#') continue;
    std::istringstream s(line);
    double v[8];
    for (auto& x : v)
      if (!(s >> x) || !std::isfinite(x))
        throw Error(file.string() + ":" + std::to_string(n) + ": expected 8 finite numbers: time x y z qx qy qz qw");
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1) > 1e-3) throw Error(file.string() + ":" + std::to_string(n) + ": the quaternion is not of unit length");
    if (!poses.empty() && v[0] <= poses.back().first)
      throw Error(file.string() + ":" + std::to_string(n) + ": times must increase");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    poses.emplace_back(v[0], T);
  }
  return poses;
}

}  // namespace

PointFolderDataset::PointFolderDataset(const PointFolderOptions& o) {
  const fs::path folder = o.folder;
  if (!fs::is_directory(folder)) throw Error("dataset.folder: '" + o.folder + "' is not a folder");
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file() && is_point_file(entry.path())) files_.push_back(entry.path());
  std::sort(files_.begin(), files_.end());
  if (files_.empty()) throw Error(o.folder + ": no point files (.bin, .pcd.bin, .pcd)");
  poses_ = o.poses;
  const auto poses = read_tum_poses(o.poses);
  if (poses.size() != files_.size())
    throw Error(o.poses + ": " + std::to_string(poses.size()) + " poses for the " + std::to_string(files_.size()) +
                " point files of " + o.folder + " (one pose a file, in name order)");
  SceneInfo scene;
  scene.name = folder.filename().empty() ? folder.parent_path().filename().string() : folder.filename().string();
  scene.split = "test";
  const auto& e = o.extrinsic;
  scene.extrinsic.linear() = rotation_from_rpy(Eigen::Vector3d(e[3], e[4], e[5]) * kDegToRad);
  scene.extrinsic.translation() = Eigen::Vector3d(e[0], e[1], e[2]);
  for (std::size_t i = 0; i < poses.size(); ++i)
    scene.sweeps.push_back({poses[i].first, poses[i].second, i % static_cast<std::size_t>(o.keyframe_every) == 0});
  scenes_.push_back(std::move(scene));
}

PointCloud PointFolderDataset::load_sweep(std::size_t, std::size_t sweep) const { return read_point_file(files_.at(sweep)); }

namespace {

const ParamTable<PointFolderOptions>& table() {
  static const auto instance = [] {
    ParamTable<PointFolderOptions> t;
    t.add("folder", [](auto& o) -> auto& { return o.folder; }, "the point files (.bin, .pcd.bin, .pcd), one sweep each in name order")
        .add("poses", [](auto& o) -> auto& { return o.poses; },
             "TUM poses file: `time x y z qx qy qz qw` a line, the vehicle in the world, one a point file")
        .add("extrinsic", [](auto& o) -> auto& { return o.extrinsic; },
             "sensor -> vehicle: x, y, z metres, roll, pitch, yaw degrees (R = Rz Ry Rx)")
        .add("keyframe_every", [](auto& o) -> auto& { return o.keyframe_every; }, "every k-th file is a keyframe");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> point_folder_param_specs() { return table().specs(); }

std::unique_ptr<Dataset> make_point_folder_dataset(const Params& p) {
  const auto o = table().read(p);
  if (o.folder.empty()) throw Error("dataset.folder: required for source point_folder");
  if (o.poses.empty()) throw Error("dataset.poses: required for source point_folder");
  if (o.extrinsic.size() != 6) throw Error("dataset.extrinsic: expected 6 numbers (x, y, z, roll, pitch, yaw)");
  if (o.keyframe_every < 1) throw Error("dataset.keyframe_every must be >= 1");
  return std::make_unique<PointFolderDataset>(o);
}

}  // namespace flowcalib
