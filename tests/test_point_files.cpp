#include <catch2/catch.hpp>

#include "flowcalib/config/config.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/util/error.hpp"
#include "keyframe.hpp"
#include "point_folder_dataset.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;

using test::numbers;

TEST_CASE("the real nuScenes keyframe parses to 34,688 points with intensity and ring") {
  const auto c = test::keyframe_cloud();
  CHECK(c.size() == 34688);
  CHECK(c.points.allFinite());
  CHECK(*std::max_element(c.ring.begin(), c.ring.end()) == 31);
  CHECK(*std::max_element(c.intensity.begin(), c.intensity.end()) <= 255.0F);
}

TEST_CASE("the keyframe's LiDAR extrinsic is nuScenes' mounting: 1.84 m up, turned -90 degrees") {
  const auto f = test::keyframe_json();
  const auto q = quaternion_from_wxyz(numbers(*f.find_path("calibrated_sensor_LIDAR_TOP.rotation_wxyz")));
  const Eigen::Vector3d rpy = rpy_from_rotation(q.toRotationMatrix()) * kRadToDeg;
  CHECK(rpy.z() == Approx(-89.88).margin(0.05));
  CHECK(std::abs(rpy.x()) < 1.5);
  CHECK(std::abs(rpy.y()) < 1.5);
  CHECK(numbers(*f.find_path("calibrated_sensor_LIDAR_TOP.translation"))[2] == Approx(1.84023));
  const auto ego = quaternion_from_wxyz(numbers(*f.find_path("ego_pose.rotation_wxyz")));
  CHECK(ego.norm() == Approx(1.0));
}

TEST_CASE("box removal on the real keyframe removes exactly the points inside its 69 boxes") {
  const auto c = test::keyframe_cloud();
  const auto raw = test::keyframe_raw_boxes();
  REQUIRE(raw.size() == 69);
  const auto boxes = test::keyframe_boxes();
  // Independent count: each point rotated into each box's frame in 2-D; `swap` reads the
  // sizes the other way round (w along the heading).
  const auto count_inside = [&](bool swap) {
    long inside = 0;
    for (Eigen::Index i = 0; i < c.size(); ++i) {
      const double px = c.points(0, i), py = c.points(1, i), pz = c.points(2, i);
      for (const auto& [x, y, z, l, w, h, yaw] : raw) {
        const double lx = std::cos(yaw) * (px - x) + std::sin(yaw) * (py - y);
        const double ly = -std::sin(yaw) * (px - x) + std::cos(yaw) * (py - y);
        if (std::abs(lx) <= (swap ? w : l) / 2 && std::abs(ly) <= (swap ? l : w) / 2 && pz >= z && pz <= z + h) {
          ++inside;
          break;
        }
      }
    }
    return inside;
  };
  const long inside = count_inside(false);
  CHECK(inside == 477);
  CHECK(inside > 3 * count_inside(true));  // the length lies along the heading
  PreprocessOptions o;
  o.min_range = 0, o.max_range = 1e4, o.box_margin = 0, o.voxel = 0;
  o.ego_box = {1e3, 1e3, 1e3, 1e3, 1e3, 1e3};  // crop nothing but the boxes
  PreprocessStats stats;
  (void)preprocess_sweep(c, Eigen::Isometry3d::Identity(), boxes, Eigen::Isometry3d::Identity(), o, stats);
  CHECK(stats.boxes == inside);
  CHECK(stats.ego == 0);
  CHECK(stats.range == 0);
}

TEST_CASE("point files round-trip, and a truncated one is an error naming it") {
  const auto dir = test::temp_dir("points");
  PointCloud c;
  c.points = Matrix3X::Random(3, 7);
  c.intensity.assign(7, 3.0F);
  c.ring.assign(7, 5);
  write_point_file(dir / "a.pcd.bin", c);
  write_point_file(dir / "a.bin", c);
  const auto nu = read_point_file(dir / "a.pcd.bin");
  CHECK((nu.points - c.points).norm() < 1e-6);
  CHECK(nu.ring == c.ring);
  CHECK(read_point_file(dir / "a.bin").size() == 7);
  CHECK(fs::file_size(dir / "a.pcd.bin") == 7 * 20);
  fs::resize_file(dir / "a.pcd.bin", 7 * 20 - 3);
  CHECK_THROWS_WITH(read_point_file(dir / "a.pcd.bin"),
                    Catch::Contains("a.pcd.bin: size 137 bytes is not a multiple of 20"));
  CHECK_THROWS_WITH(read_point_file(dir / "missing.pcd.bin"), Catch::Contains("missing.pcd.bin: no such point file"));
  CHECK_THROWS_WITH(read_point_file(dir / "a.txt"), Catch::Contains("unknown point file type"));
}

TEST_CASE("PCD files: binary and ascii read, binary written, bad headers and truncation named") {
  const auto dir = test::temp_dir("pcd");
  PointCloud c;
  c.points = Matrix3X::Random(3, 50);
  c.intensity.assign(50, 7.0F);
  write_point_file(dir / "a.pcd", c);
  const auto back = read_point_file(dir / "a.pcd");
  REQUIRE(back.size() == 50);
  CHECK((back.points - c.points).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(back.intensity[3] == 7.0F);
  test::write(dir / "b.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS rgb x y z\nSIZE 4 4 4 8\nTYPE U F F F\nCOUNT 1 1 1 1\n"
                             "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 1 2 3\n0 4 5 nan\n");
  const auto ascii = read_point_file(dir / "b.pcd");
  REQUIRE(ascii.size() == 2);
  CHECK(ascii.points.col(0) == Eigen::Vector3d(1, 2, 3));
  CHECK(std::isnan(ascii.points(2, 1)));  // organised clouds mark missing returns with NaN
  test::write(dir / "c.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nPOINTS 3\nDATA binary\n" + std::string(20, '\0'));
  CHECK_THROWS_WITH(read_point_file(dir / "c.pcd"), Catch::Contains("c.pcd: truncated: POINTS 3 need at least 36 bytes, the file has 20"));
  test::write(dir / "d.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nPOINTS 3\nDATA binary_compressed\n");
  CHECK_THROWS_WITH(read_point_file(dir / "d.pcd"), Catch::Contains("d.pcd: DATA binary_compressed is not supported"));
  test::write(dir / "e.pcd", "FIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nPOINTS 0\nDATA ascii\n");
  CHECK_THROWS_WITH(read_point_file(dir / "e.pcd"), Catch::Contains("e.pcd: FIELDS lack x, y or z"));
  CHECK_THROWS_WITH(read_point_file(dir / "f.xyz"), Catch::Contains("unknown point file type"));
}

TEST_CASE("a PCD header is checked before anything is allocated, and ascii rows must be numbers") {
  const auto dir = test::temp_dir("pcdbad");
  const std::string head = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + "POINTS 4000000000\nDATA binary\n", "POINTS 4000000000 is outside 0..16777216"},
      {head + "POINTS 2000000\nDATA binary\n" + std::string(24, '\0'), "need at least 24000000 bytes, the file has 24"},
      {head + "POINTS -5\nDATA ascii\n", "POINTS -5 is outside 0.."},
      {head + "POINTS many\nDATA ascii\n", "POINTS 'many' is not an integer"},
      {"FIELDS x y z\nSIZE 4 4 x\nTYPE F F F\nCOUNT 1 1 1\nPOINTS 1\nDATA ascii\n1 2 3\n", "SIZE 'x' is not an integer"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 2000000000\nPOINTS 1\nDATA ascii\n1 2 3\n", "COUNT 2000000000 is outside"},
      {"FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nCOUNT 1 1 1\nPOINTS 1\nDATA ascii\n1 2 3\n", "field z: SIZE 3 for TYPE F"},
      {head + "POINTS 1\nDATA ascii\nfoo bar baz\n", "point 0: 'foo' is not a number"},
      {head + "POINTS 2\nDATA ascii\n1 2 3\n1 2\n", "point 1 has 2 values, the fields 3"},
      {head + "POINTS 1\nDATA ascii\n1 2 3 4\n", "point 0 has 4 values, the fields 3"}};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const auto file = dir / (std::to_string(k) + ".pcd");
    test::write(file, cases[k].first);
    INFO(cases[k].first);
    CHECK_THROWS_WITH(read_point_file(file), Catch::Contains(cases[k].second) && Catch::Contains(file.string()));
  }
}

TEST_CASE("a point folder with KITTI-format poses: one pose a file, sweeps rate_hz apart, and a pose that is no rotation named") {
  const auto dir = test::temp_dir("point_folder_kitti");
  fs::create_directories(dir / "scans");
  PointCloud cloud;
  cloud.points = Matrix3X::Random(3, 50) * 10.0;
  cloud.intensity.assign(50, 1.0F);
  std::string poses;
  for (int i = 0; i < 3; ++i) {
    write_point_file(dir / "scans" / ("00000" + std::to_string(i) + ".bin"), cloud);
    poses += "1 0 0 " + std::to_string(2 * i) + " 0 1 0 0.5 0 0 1 0\n";
  }
  test::write(dir / "poses.txt", poses);
  PointFolderOptions o;
  o.folder = (dir / "scans").string(), o.poses = (dir / "poses.txt").string();
  o.poses_format = PoseFormat::Kitti, o.rate_hz = 20, o.keyframe_every = 2;
  const PointFolderDataset data(o);
  const auto& sweeps = data.scenes().at(0).sweeps;
  REQUIRE(sweeps.size() == 3);
  CHECK(sweeps[2].timestamp == Approx(0.1));
  CHECK(sweeps[2].ego_pose.translation().isApprox(Eigen::Vector3d(4, 0.5, 0)));
  CHECK((sweeps[0].keyframe && !sweeps[1].keyframe && sweeps[2].keyframe));
  CHECK_THAT(data.assumptions().at(0), Catch::Contains("KITTI poses carry no times; sweeps taken 0.05 s apart"));
  test::write(dir / "poses.txt", poses + "2 0 0 0 0 1 0 0 0 0 1 0\n");
  CHECK_THROWS_WITH(PointFolderDataset(o), Catch::Contains("poses.txt:4: the 3x3 part is not a rotation"));
  test::write(dir / "poses.txt", poses.substr(0, poses.size() - 3) + "\n");
  CHECK_THROWS_WITH(PointFolderDataset(o), Catch::Contains("poses.txt:3: expected 12 finite numbers"));
}
