#pragma once
// The nuScenes reader (dataset.source: nuscenes): the tables a LiDAR loader needs, indexed
// with simdjson; keyframes and the sweep chain between them; ego poses; the LiDAR extrinsic;
// boxes in the global frame, interpolated for sweeps (centre linear, rotation slerp, as the
// devkit does); splits by scene.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flowcalib/data/dataset.hpp"

namespace flowcalib {

struct NuScenesOptions {
  std::string dataroot;
  std::string version = "v1.0-mini";
  std::string channel = "LIDAR_TOP";
  std::vector<std::string> scenes;  // names; empty: every scene with data of `channel`
  // Scenes named here go to that split, the rest to train. With both lists empty and
  // official_splits on, versions the devkit splits (v1.0-trainval, v1.0-mini, v1.0-test) use
  // its lists: official val scenes are our test split (nuScenes test has no boxes) and our
  // validation is drawn among the official train scenes. Otherwise each scene draws its
  // split from (seed, name).
  std::vector<std::string> val_scene_names, test_scene_names;
  bool official_splits = true;
  double val_fraction = 0.1, test_fraction = 0.2;
  int seed = 1;
  void validate() const;  // an Error naming the first broken constraint
};

class NuScenesDataset final : public Dataset {
 public:
  explicit NuScenesDataset(const NuScenesOptions& options);
  ~NuScenesDataset() override;
  [[nodiscard]] const std::vector<SceneInfo>& scenes() const override;
  [[nodiscard]] PointCloud load_sweep(std::size_t scene, std::size_t sweep) const override;
  [[nodiscard]] std::vector<Box> boxes(std::size_t scene, std::size_t sweep) const override;
  // The point file of a sweep, relative paths resolved against dataroot.
  [[nodiscard]] std::filesystem::path sweep_file(std::size_t scene, std::size_t sweep) const;
  [[nodiscard]] std::vector<std::filesystem::path> sweep_files(std::size_t scene, std::size_t sweep) const override {
    return {sweep_file(scene, sweep)};
  }
  [[nodiscard]] std::vector<std::filesystem::path> index_files() const override;  // the version folder's tables
  // The scene's LIDAR row of calibrated_sensor.json (its tokens kept) with `extrinsic`.
  [[nodiscard]] std::optional<CalibrationFile> calibration_file(std::size_t scene, const Eigen::Isometry3d& extrinsic) const override;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

// The devkit's split ("train", "val" or "test") of a scene of a version it splits.
std::optional<std::string> nuscenes_official_split(std::string_view version, std::string_view scene_name);

std::vector<ParamSpec> nuscenes_param_specs();
std::unique_ptr<Dataset> make_nuscenes_dataset(const Params& params);

}  // namespace flowcalib
