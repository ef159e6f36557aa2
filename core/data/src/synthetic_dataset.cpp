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

const ParamTable<SyntheticOptions>& synthetic_table() {
  static const auto instance = [] {
    ParamTable<SyntheticOptions> t;
    t.add("seed", [](auto& o) -> auto& { return o.seed; }, "seed of the world: layouts, trajectories, sensor noise")
        .add("train_scenes", [](auto& o) -> auto& { return o.train_scenes; }, "scenes for fitting the detector")
        .add("val_scenes", [](auto& o) -> auto& { return o.val_scenes; }, "scenes for validation (learned detectors)")
        .add("test_scenes", [](auto& o) -> auto& { return o.test_scenes; }, "held-out scenes the tables report")
        .add("seconds", [](auto& o) -> auto& { return o.seconds; }, "length of each scene")
        .add("max_speed", [](auto& o) -> auto& { return o.max_speed; }, "top speed of the ego car, m/s")
        .add("moving_objects", [](auto& o) -> auto& { return o.moving_objects; }, "moving cars per scene")
        .add("pedestrians", [](auto& o) -> auto& { return o.pedestrians; }, "walking pedestrians per scene")
        .add("cyclists", [](auto& o) -> auto& { return o.cyclists; }, "cyclists per scene")
        .add("max_grade", [](auto& o) -> auto& { return o.max_grade; }, "steepest road slope (rise over run)")
        .add("camber", [](auto& o) -> auto& { return o.camber; }, "road slope from the crown to the kerb (rise over run)")
        .add("body_tilt_deg_per_mps2", [](auto& o) -> auto& { return o.body_tilt_deg_per_mps2; },
             "body pitch and roll per m/s^2 of acceleration (capped at 0.5 deg)")
        .add("azimuth_steps", [](auto& o) -> auto& { return o.lidar.azimuth_steps; }, "LiDAR columns per turn")
        .add("range_noise", [](auto& o) -> auto& { return o.lidar.range_noise; }, "range noise, metres (1 sigma)")
        .add("dropout", [](auto& o) -> auto& { return o.lidar.dropout; }, "share of returns lost")
        .add("max_range", [](auto& o) -> auto& { return o.lidar.max_range; }, "LiDAR range, metres")
        .add("motion_distortion", [](auto& o) -> auto& { return o.lidar.motion_distortion; },
             "cast each column from the pose at its own time (not de-skewed)");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> synthetic_param_specs() { return synthetic_table().specs(); }

std::unique_ptr<Dataset> make_synthetic_dataset(const Params& p) { return std::make_unique<SyntheticDataset>(synthetic_table().read(p)); }

}  // namespace flowcalib
