#include <catch2/catch.hpp>

#include "flowcalib/config/params.hpp"
#include "flowcalib/data/sensor_identity.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/samples.hpp"

using namespace flowcalib;

namespace {
SyntheticOptions small_world() {
  SyntheticOptions o;
  o.train_scenes = 1;
  o.test_scenes = 1;
  o.seconds = 2.0;
  return o;
}
}  // namespace

TEST_CASE("the synthetic world is deterministic from its seed") {
  const SyntheticDataset a(small_world()), b(small_world());
  const auto ca = a.load_sweep(0, 5), cb = b.load_sweep(0, 5);
  REQUIRE(ca.size() == cb.size());
  CHECK(ca.points == cb.points);
  auto other = small_world();
  other.seed = 2;
  CHECK(SyntheticDataset(other).load_sweep(0, 5).points.cols() != ca.size());
}

TEST_CASE("a synthetic sweep looks like a nuScenes HDL-32E sweep") {
  const SyntheticDataset data(small_world());
  const auto& scene = data.scenes()[0];
  CHECK(scene.sweeps.size() == 40);  // 20 Hz for 2 s
  CHECK(scene.sweeps[0].keyframe);
  CHECK(scene.sweeps[10].keyframe);
  CHECK_FALSE(scene.sweeps[5].keyframe);
  CHECK(scene.extrinsic.translation().z() == Approx(1.84).margin(0.01));
  const auto c = data.load_sweep(0, 3);
  CHECK(c.size() > 25000);  // nuScenes: about 34k a sweep
  CHECK(c.size() < 36000);
  CHECK(*std::max_element(c.ring.begin(), c.ring.end()) == 31);
  // In the vehicle frame the road under the car is at z = 0 (the terrain bends away slowly),
  // and the lowest beams see the car's own roof.
  PointCloud v = c;
  v.transform(scene.extrinsic);
  int near = 0, ground = 0, own = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double r = v.points.col(i).head<2>().norm();
    if (r < 2.5) ++own;
    if (r >= 2.5 && r < 15) ++near, ground += std::abs(v.points(2, i)) < 0.1;
  }
  CHECK(ground > near / 3);
  CHECK(own > 1000);
}

TEST_CASE("the synthetic world's sensors: presets for nuScenes' HDL-32E, KITTI's HDL-64E, an OS1-64 and a VLP-16, and one key changed") {
  const auto dataset_of = [](const std::string& yaml) {
    return make_synthetic_dataset(Params(synthetic_param_specs(), parse_yaml("{train_scenes: 1, test_scenes: 0, seconds: 1, " + yaml + "}", "test"),
                                         "dataset"));
  };
  struct Expected {
    const char* sensor;
    int rings;
    std::size_t sweeps_a_second;
    double height;
  };
  for (const auto& e : {Expected{"hdl32e", 32, 20, 1.84}, Expected{"hdl64e", 64, 10, 1.73}, Expected{"os1_64", 64, 10, 1.9},
                        Expected{"vlp16", 16, 10, 1.8}}) {
    INFO(e.sensor);
    const auto data = dataset_of(std::string("sensor: ") + e.sensor + ", azimuth_steps: 180");
    const auto& scene = data->scenes()[0];
    CHECK(scene.sweeps.size() == e.sweeps_a_second);
    CHECK(sweeps_per_keyframe_interval(scene.sweeps) == static_cast<int>(e.sweeps_a_second / 2 + 1));  // keyframes 0.5 s apart
    CHECK(scene.extrinsic.translation().z() == Approx(e.height).margin(0.01));
    const auto c = data->load_sweep(0, 0);
    CHECK(*std::max_element(c.ring.begin(), c.ring.end()) == e.rings - 1);
    // Its beams tell the preset, with the ring numbers and without (as KITTI's files are).
    auto no_rings = c;
    no_rings.ring.clear();
    const auto preset = std::find_if(sensor_preset_names().begin(), sensor_preset_names().end(), [&](const auto& p) { return p.second == e.sensor; });
    CHECK(matching_preset(beam_pattern({c})) == preset->first);
    CHECK(matching_preset(beam_pattern({no_rings})) == preset->first);
  }
  const auto kitti = dataset_of("sensor: hdl64e, azimuth_steps: 180");
  CHECK(kitti->scenes()[0].extrinsic.linear().isIdentity(1e-12));  // x forward, as KITTI's Velodyne
  const auto changed = dataset_of("sensor: hdl64e, beams: 16, rate_hz: 20, mount: [1, 0, 2.5, 90], azimuth_steps: 180");
  CHECK(changed->scenes()[0].sweeps.size() == 20);
  CHECK(changed->scenes()[0].extrinsic.translation().z() == Approx(2.5));
  CHECK(changed->scenes()[0].extrinsic.linear()(1, 0) == Approx(1.0));  // yawed 90 degrees
  const auto c = changed->load_sweep(0, 0);
  CHECK(*std::max_element(c.ring.begin(), c.ring.end()) == 15);
  CHECK_THROWS_WITH(dataset_of("sensor: hdl64e, elevations_deg: [2, -24]"), Catch::Contains("dataset.elevations_deg: expected [lowest, highest]"));
  CHECK_THROWS_WITH(dataset_of("mount: [1, 0, 1.8]"), Catch::Contains("dataset.mount: expected [x, y, z, yaw]"));
  CHECK_THROWS_WITH(dataset_of("rate_hz: -10"), Catch::Contains("dataset.rate_hz: -10 is not within 0"));
}

TEST_CASE("the ego car drives forward and moving cars have boxes that move") {
  const SyntheticDataset data(small_world());
  const auto& s = data.scenes()[0];
  const Eigen::Isometry3d motion = s.sweeps[0].ego_pose.inverse() * s.sweeps[39].ego_pose;
  CHECK(motion.translation().x() >= 0);
  const auto b0 = data.boxes(0, 0), b1 = data.boxes(0, 39);
  REQUIRE(b0.size() == b1.size());
  int moved = 0;
  for (std::size_t i = 0; i < b0.size(); ++i) moved += (b0[i].center - b1[i].center).norm() > 1.0;
  CHECK(moved == 9);  // 4 cars, 4 pedestrians, a cyclist
  CHECK(std::count_if(b0.begin(), b0.end(), [](const Box& b) { return b.moving; }) == 9);
  CHECK(std::count_if(b0.begin(), b0.end(), [](const Box& b) { return b.category == "human.pedestrian.adult"; }) == 4);
}

TEST_CASE("the sample builder picks n_t farthest-apart frames of each keyframe interval") {
  const SyntheticDataset data(small_world());
  const auto samples = build_samples(data, 5);
  REQUIRE(samples.size() == 6);  // 4 keyframes per scene, 3 with an interval before them
  CHECK(samples[0].frames == std::vector<std::size_t>{0, 3, 5, 8, 10});
  CHECK(samples[0].keyframe == 10);
  CHECK(samples[0].split == "train");
  CHECK(samples.back().split == "test");
  CHECK(build_samples(data, 11).size() == 6);
  CHECK(build_samples(data, 12).empty());
  CHECK_THROWS(build_samples(data, 1));
  const auto fewer = build_samples(data, 12, 1, true);  // sample.short_intervals: fewer_frames
  REQUIRE(fewer.size() == 6);
  CHECK(fewer[0].frames.size() == 11);  // every sweep of the interval
  CHECK(fewer[0].frames.front() == 0);
  CHECK(fewer[0].frames.back() == 10);
  CHECK(build_samples(data, 5, 1, true)[0].frames == samples[0].frames);  // a full interval: the same frames
}
