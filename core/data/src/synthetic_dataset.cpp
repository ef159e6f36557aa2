#include "flowcalib/util/error.hpp"
#include "flowcalib/data/synthetic_world.hpp"

namespace flowcalib {

SyntheticDataset::SyntheticDataset(SyntheticOptions options) : options_(std::move(options)) {
  int index = 0;
  const auto add = [&](int count, const char* split) {
    for (int i = 0; i < count; ++i) scenes_.push_back(make_synthetic_scene(options_, index++, split));
  };
  add(options_.train_scenes, "train");
  add(options_.val_scenes, "val");
  add(options_.test_scenes, "test");
  for (const auto& s : scenes_) infos_.push_back(s.info);
}

PointCloud SyntheticDataset::load_sweep(std::size_t scene, std::size_t sweep) const {
  return cast_sweep(scenes_.at(scene), options_, sweep);
}

std::vector<Box> SyntheticDataset::boxes(std::size_t scene, std::size_t sweep) const {
  const auto& s = scenes_.at(scene);
  auto out = moving_boxes(s, s.info.sweeps.at(sweep).timestamp);
  out.insert(out.end(), s.parked.begin(), s.parked.end());
  return out;
}

void SyntheticOptions::validate() const {
  for (const auto& [key, count] : {std::pair{"train_scenes", train_scenes}, {"val_scenes", val_scenes}, {"test_scenes", test_scenes}})
    if (count < 0) throw Error(std::string(key) + ": " + std::to_string(count) + " is below 0");
  if (seconds < 1.0) throw Error("seconds: " + param_text(seconds) + " is below 1 s, too short for a keyframe interval");
  if (lidar.azimuth_steps < 8) throw Error("azimuth_steps: must be at least 8");
  if (lidar.max_range <= lidar.min_range) throw Error("max_range: must exceed the LiDAR's minimum range");
}

namespace {

// The plugin's parameters: the world's options and the sensor it is seen by.
struct SyntheticParams {
  SyntheticOptions world;
  SensorChoice sensor;
  void validate() const {
    sensor.validate();
    SyntheticOptions resolved = world;
    apply_sensor(sensor, resolved);
    resolved.validate();
  }
};

const ParamTable<SyntheticParams>& synthetic_table() {
  static const auto instance = [] {
    ParamTable<SyntheticParams> t;
    t.add("seed", [](auto& o) -> auto& { return o.world.seed; }, "seed of the world: layouts, trajectories, sensor noise")
        .add("train_scenes", [](auto& o) -> auto& { return o.world.train_scenes; }, "scenes for fitting the detector")
        .add("val_scenes", [](auto& o) -> auto& { return o.world.val_scenes; }, "scenes for validation (learned detectors)")
        .add("test_scenes", [](auto& o) -> auto& { return o.world.test_scenes; }, "held-out scenes the tables report")
        .add("seconds", [](auto& o) -> auto& { return o.world.seconds; }, "length of each scene")
        .add("max_speed", [](auto& o) -> auto& { return o.world.max_speed; }, "top speed of the ego car, m/s")
        .add("moving_objects", [](auto& o) -> auto& { return o.world.moving_objects; }, "moving cars per scene")
        .add("pedestrians", [](auto& o) -> auto& { return o.world.pedestrians; }, "walking pedestrians per scene")
        .add("cyclists", [](auto& o) -> auto& { return o.world.cyclists; }, "cyclists per scene")
        .add("max_grade", [](auto& o) -> auto& { return o.world.max_grade; }, "steepest road slope (rise over run)")
        .add("camber", [](auto& o) -> auto& { return o.world.camber; }, "road slope from the crown to the kerb (rise over run)")
        .add("body_tilt_deg_per_mps2", [](auto& o) -> auto& { return o.world.body_tilt_deg_per_mps2; },
             "body pitch and roll per m/s^2 of acceleration (capped at 0.5 deg)")
        .add_enum("sensor", [](auto& o) -> auto& { return o.sensor.preset; }, sensor_preset_names(),
                  "the LiDAR and its mounting (docs/SYNTHETIC_WORLD.md, Sensors): nuScenes' HDL-32E, KITTI's HDL-64E, an Ouster "
                  "OS1-64 or a VLP-16; the keys below change one thing of it")
        .add("beams", [](auto& o) -> auto& { return o.sensor.beams; }, "beams, spread evenly over elevations_deg (0: the sensor's)")
        .add("elevations_deg", [](auto& o) -> auto& { return o.sensor.elevations_deg; }, "[lowest, highest] beam, degrees ([]: the sensor's)")
        .add("rate_hz", [](auto& o) -> auto& { return o.sensor.rate_hz; }, "sweeps a second; keyframes stay 0.5 s apart (0: the sensor's)")
        .add("azimuth_steps", [](auto& o) -> auto& { return o.sensor.azimuth_steps; }, "LiDAR columns per turn (0: the sensor's)")
        .add("max_range", [](auto& o) -> auto& { return o.sensor.max_range; }, "LiDAR range, metres (0: the sensor's)")
        .add("mount", [](auto& o) -> auto& { return o.sensor.mount; },
             "[x, y, z, yaw]: the sensor in the vehicle frame, metres from the ground below the rear axle, and its yaw, degrees "
             "([]: the sensor's)")
        .add("range_noise", [](auto& o) -> auto& { return o.world.lidar.range_noise; }, "range noise, metres (1 sigma)")
        .add("dropout", [](auto& o) -> auto& { return o.world.lidar.dropout; }, "share of returns lost")
        .add("motion_distortion", [](auto& o) -> auto& { return o.world.lidar.motion_distortion; },
             "cast each column from the pose at its own time (not de-skewed)");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> synthetic_param_specs() { return synthetic_table().specs(); }

std::unique_ptr<Dataset> make_synthetic_dataset(const Params& p) {
  const auto params = synthetic_table().read(p);
  SyntheticOptions world = params.world;
  apply_sensor(params.sensor, world);
  return std::make_unique<SyntheticDataset>(std::move(world));
}

}  // namespace flowcalib
