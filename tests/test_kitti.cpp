#include <catch2/catch.hpp>

#include "kitti_fixture.hpp"

using namespace flowcalib;
using test::KittiFixture;
namespace fs = std::filesystem;

TEST_CASE("KITTI odometry: the ego motion between scans is Tr^-1 P_i^-1 P_j Tr") {
  const KittiFixture f;
  const KittiOdometryDataset data(f.options());
  REQUIRE(data.scenes().size() == 1);
  const auto& s = data.scenes()[0];
  CHECK(s.name == "kitti-07");
  CHECK(s.split == "test");
  REQUIRE(s.sweeps.size() == 11);
  CHECK(s.sweeps[0].keyframe);
  CHECK(s.sweeps[5].keyframe);
  CHECK_FALSE(s.sweeps[3].keyframe);
  CHECK(s.sweeps[4].timestamp == Approx(0.4));
  for (std::size_t i = 0; i < 11; ++i) CHECK((s.sweeps[i].ego_pose.matrix() - f.vehicle[i].matrix()).norm() < 1e-9);
  CHECK(s.extrinsic.matrix().isIdentity());
  CHECK(data.load_sweep(0, 3).size() > 10000);
  CHECK(data.boxes(0, 3).empty());
}

TEST_CASE("KITTI without times.txt says it assumes 10 Hz, a times.txt shorter than the scans is an error") {
  const KittiFixture f(3, 3);
  const KittiOdometryDataset data(f.options());
  REQUIRE(data.assumptions().size() == 1);
  CHECK_THAT(data.assumptions()[0], Catch::Contains("sequences/07/times.txt is missing: sweeps assumed 0.1 s apart (10 Hz)"));
  test::write(f.root / "sequences/07/times.txt", "0.0\n0.1037\n");
  CHECK_THROWS_WITH(KittiOdometryDataset(f.options()), Catch::Contains("times.txt: 2 times for 3 scans"));
  test::write(f.root / "sequences/07/times.txt", "0.0\n0.1037\n0.2\n");
  const KittiOdometryDataset timed(f.options());
  CHECK(timed.assumptions().empty());
  CHECK(timed.scenes()[0].sweeps[1].timestamp == 0.1037);
  // Issue 31: two columns were read token by token, times that did not increase were taken.
  test::write(f.root / "sequences/07/times.txt", "0.0 0\n0.1 1\n0.2 2\n");
  CHECK_THROWS_WITH(KittiOdometryDataset(f.options()), Catch::Contains("times.txt:1: expected one time in seconds"));
  test::write(f.root / "sequences/07/times.txt", "0.0\n0.2\n0.1\n");
  CHECK_THROWS_WITH(KittiOdometryDataset(f.options()), Catch::Contains("times.txt:3: time 0.1 does not increase on 0.2"));
}

TEST_CASE("a KITTI poses file shorter than its scans is an error naming it") {
  const KittiFixture f(11, 9);
  CHECK_THROWS_WITH(KittiOdometryDataset(f.options()), Catch::Contains("poses/07.txt: 9 poses for 11 scans"));
}

TEST_CASE("a KITTI calibration without Tr is an error naming it") {
  const KittiFixture f(3, 3);
  test::write(f.root / "sequences/07/calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  CHECK_THROWS_WITH(KittiOdometryDataset(f.options()), Catch::Contains("calib.txt: no 'Tr:' line"));
  test::write(f.root / "sequences/07/calib.txt", "Tr: 2 0 0 0 0 1 0 0 0 0 1 0\n");  // issue 31: was taken as it stood
  CHECK_THROWS_WITH(KittiOdometryDataset(f.options()), Catch::Contains("calib.txt:1: the 3x3 part is not a rotation"));
  auto every = f.options();
  for (const int k : {0, -1}) {
    every.keyframe_every = k;
    CHECK_THROWS_WITH(every.validate(), Catch::Contains("keyframe_every: " + std::to_string(k) + " is below 1"));
  }
  auto o = f.options();
  o.sequences = {"99"};
  CHECK_THROWS_WITH(KittiOdometryDataset(o), Catch::Contains("sequences/99/velodyne: no such folder"));
}

TEST_CASE("a KITTI split naming a sequence the dataset does not use is an error naming it") {
  ConfigNode node = ConfigNode::map();
  node.child("root") = ConfigNode::scalar("/nowhere");
  node.child("test_sequences") = parse_yaml("[\"08\"]", "test");
  std::vector<ParamSpec> specs = {{"source", ParamType::String, "kitti_odometry", "", {}}};
  for (const auto& p : kitti_param_specs()) specs.push_back(p);
  CHECK_THROWS_WITH(make_kitti_dataset(Params(specs, node, "dataset")),
                    Catch::Contains("dataset.test_sequences: '08' is not one of dataset.sequences (00)"));
}
