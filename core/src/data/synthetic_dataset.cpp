#include "flowcalib/error.hpp"
#include "flowcalib/synthetic_world.hpp"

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

std::vector<ParamSpec> dataset_param_specs(const std::string& source) {
  std::vector<ParamSpec> specs = {
      {"source", ParamType::String, "synthetic", "where the scenes come from", {"synthetic"}},
  };
  if (source == "synthetic") {
    const SyntheticOptions d;
    specs.insert(specs.end(), {
        {"seed", ParamType::Int, "1", "seed of the world: layouts, trajectories, sensor noise", {}},
        {"train_scenes", ParamType::Int, std::to_string(d.train_scenes), "scenes for fitting the detector", {}},
        {"val_scenes", ParamType::Int, std::to_string(d.val_scenes), "scenes for validation (learned detectors)", {}},
        {"test_scenes", ParamType::Int, std::to_string(d.test_scenes), "held-out scenes the tables report", {}},
        {"seconds", ParamType::Double, param_text(d.seconds), "length of each scene", {}},
        {"max_speed", ParamType::Double, param_text(d.max_speed), "top speed of the ego car, m/s", {}},
        {"moving_objects", ParamType::Int, std::to_string(d.moving_objects), "moving cars per scene", {}},
        {"body_tilt_deg_per_mps2", ParamType::Double, param_text(d.body_tilt_deg_per_mps2),
         "body pitch and roll per m/s^2 of acceleration (capped at 0.5 deg)", {}},
        {"azimuth_steps", ParamType::Int, std::to_string(d.lidar.azimuth_steps), "LiDAR columns per turn", {}},
        {"range_noise", ParamType::Double, param_text(d.lidar.range_noise), "range noise, metres (1 sigma)", {}},
        {"dropout", ParamType::Double, param_text(d.lidar.dropout), "share of returns lost", {}},
        {"max_range", ParamType::Double, param_text(d.lidar.max_range), "LiDAR range, metres", {}},
        {"motion_distortion", ParamType::Bool, d.lidar.motion_distortion ? "true" : "false",
         "cast each column from the pose at its own time (not de-skewed)", {}},
    });
  }
  return specs;
}

std::unique_ptr<Dataset> make_dataset(const Params& p) {
  const auto source = p.get_string("source");
  if (source != "synthetic") throw Error("dataset.source: unknown source '" + source + "'");
  SyntheticOptions o;
  o.seed = static_cast<std::uint64_t>(p.get_int("seed"));
  o.train_scenes = p.get_int("train_scenes");
  o.val_scenes = p.get_int("val_scenes");
  o.test_scenes = p.get_int("test_scenes");
  o.seconds = p.get_double("seconds");
  o.max_speed = p.get_double("max_speed");
  o.moving_objects = p.get_int("moving_objects");
  o.body_tilt_deg_per_mps2 = p.get_double("body_tilt_deg_per_mps2");
  o.lidar.azimuth_steps = p.get_int("azimuth_steps");
  o.lidar.range_noise = p.get_double("range_noise");
  o.lidar.dropout = p.get_double("dropout");
  o.lidar.max_range = p.get_double("max_range");
  o.lidar.motion_distortion = p.get_bool("motion_distortion");
  if (o.train_scenes < 0 || o.val_scenes < 0 || o.test_scenes < 0) throw Error("dataset: scene counts must be >= 0");
  if (o.seconds < 1.0) throw Error("dataset.seconds: " + std::to_string(o.seconds) + " is below 1 s, too short for a keyframe interval");
  if (o.lidar.azimuth_steps < 8) throw Error("dataset.azimuth_steps: must be at least 8");
  return std::make_unique<SyntheticDataset>(o);
}

}  // namespace flowcalib
