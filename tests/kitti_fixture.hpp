#pragma once
// A KITTI odometry folder written from the synthetic world (tests of the reader and of
// flowcalib detect on KITTI).
#include <cstdio>

#include "flowcalib/data/point_files.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "kitti_dataset.hpp"
#include "test_helpers.hpp"

namespace flowcalib::test {
namespace fs = std::filesystem;
inline std::string row_3x4(const Eigen::Isometry3d& T) {
  std::string s;
  char buf[40];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof buf, "%s%.17g", s.empty() ? "" : " ", T.matrix()(r, c));
      s += buf;
    }
  return s;
}

// Eleven scans of the synthetic world in the KITTI odometry layout, with a camera that is
// not the velodyne: P_i = Tr V_i Tr^-1 for vehicle poses V_i relative to the first.
struct KittiFixture {
  fs::path root = test::temp_dir("kitti");
  Eigen::Isometry3d Tr = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> vehicle;

  // `error` (vehicle frame) turns the scans as a LiDAR knocked off its calibration sees them.
  explicit KittiFixture(int scans = 11, int pose_lines = 11, double seconds = 1.5,
                        const Eigen::Isometry3d& error = Eigen::Isometry3d::Identity()) {
    SyntheticOptions o;
    o.train_scenes = 1, o.test_scenes = 0, o.seconds = seconds;
    const SyntheticDataset data(o);
    const auto& scene = data.scenes()[0];
    Tr.linear() = rotation_from_rpy(-M_PI / 2, 0, -M_PI / 2);  // x right, y down, z forward
    Tr.translation() << 0.0, -0.08, -0.27;
    fs::create_directories(root / "sequences/07/velodyne");
    fs::create_directories(root / "poses");
    std::string poses;
    for (int i = 0; i < scans; ++i) {
      PointCloud c = data.load_sweep(0, static_cast<std::size_t>(2 * i));  // 10 Hz
      c.transform(error * scene.extrinsic);                                // velodyne = vehicle frame
      char name[32];
      std::snprintf(name, sizeof name, "%06d.bin", i);
      write_point_file(root / "sequences/07/velodyne" / name, c, PointFormat::Kitti);
      vehicle.push_back(scene.sweeps[0].ego_pose.inverse() * scene.sweeps[static_cast<std::size_t>(2 * i)].ego_pose);
      if (i < pose_lines) poses += row_3x4(Tr * vehicle.back() * Tr.inverse()) + "\n";
    }
    test::write(root / "poses/07.txt", poses);
    test::write(root / "sequences/07/calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: " + row_3x4(Tr) + "\n");
  }
  KittiOptions options() const {
    KittiOptions o;
    o.root = root.string();
    o.sequences = {"07"};
    o.test_sequences = {"07"};
    return o;
  }
};


}  // namespace flowcalib::test
