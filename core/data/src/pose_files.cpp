#include "flowcalib/data/pose_files.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

std::ifstream open_poses(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot open the poses");
  return in;
}

std::string where(const fs::path& file, int line) { return file.string() + ":" + std::to_string(line); }

}  // namespace

Eigen::Isometry3d read_3x4(std::istream& in, const std::string& what) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      if (!(in >> m(r, c)) || !std::isfinite(m(r, c))) throw Error(what + ": expected 12 finite numbers");
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0)
    throw Error(what + ": the 3x3 part is not a rotation");
  Eigen::Isometry3d T;
  T.matrix() = m;
  return T;
}

std::vector<StampedPose> read_tum_poses(const fs::path& file) {
  auto in = open_poses(file);
  std::vector<StampedPose> poses;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line.front() == '#') continue;
    std::istringstream s(line);
    double v[8];
    for (auto& x : v)
      if (!(s >> x) || !std::isfinite(x)) throw Error(where(file, n) + ": expected 8 finite numbers: time x y z qx qy qz qw");
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1) > 1e-3) throw Error(where(file, n) + ": the quaternion is not of unit length");
    if (!poses.empty() && v[0] <= poses.back().time) throw Error(where(file, n) + ": times must increase");
    StampedPose p{v[0], Eigen::Isometry3d::Identity()};
    p.pose.linear() = q.normalized().toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    poses.push_back(p);
  }
  return poses;
}

std::vector<Eigen::Isometry3d> read_kitti_poses(const fs::path& file) {
  auto in = open_poses(file);
  std::vector<Eigen::Isometry3d> poses;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::istringstream s(line);
    poses.push_back(read_3x4(s, where(file, n)));
  }
  return poses;
}

std::vector<StampedPose> read_poses(const fs::path& file, PoseFormat format, double rate_hz) {
  if (format == PoseFormat::Tum) return read_tum_poses(file);
  std::vector<StampedPose> out;
  for (const auto& pose : read_kitti_poses(file)) out.push_back({static_cast<double>(out.size()) / rate_hz, pose});
  return out;
}

}  // namespace flowcalib
