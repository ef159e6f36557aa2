#pragma once
// A dataset is a list of scenes, each a chain of LiDAR sweeps with ego poses, the sensor
// extrinsic and boxes (docs/ARCHITECTURE.md). Dataset plugins make them (plugin.hpp,
// plugins/datasets/); `dataset.source` names the plugin.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "flowcalib/config/params.hpp"
#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

struct SweepInfo {
  double timestamp = 0.0;                                   // seconds
  Eigen::Isometry3d ego_pose = Eigen::Isometry3d::Identity();  // vehicle -> world
  bool keyframe = false;
};

struct SceneInfo {
  std::string name;
  std::string split;                                          // train, val or test
  Eigen::Isometry3d extrinsic = Eigen::Isometry3d::Identity();  // sensor -> vehicle
  std::vector<SweepInfo> sweeps;                              // in time order
};

class Dataset {
 public:
  virtual ~Dataset() = default;
  [[nodiscard]] virtual const std::vector<SceneInfo>& scenes() const = 0;
  // The sweep's points in the sensor frame. Thread-safe.
  [[nodiscard]] virtual PointCloud load_sweep(std::size_t scene, std::size_t sweep) const = 0;
  // Boxes of the objects at the sweep's time, in the world frame. Thread-safe.
  [[nodiscard]] virtual std::vector<Box> boxes(std::size_t scene, std::size_t sweep) const = 0;
  // What the reader assumed where the data was silent, one line each, for the run's log.
  [[nodiscard]] virtual std::vector<std::string> assumptions() const { return {}; }
  // The files a sweep's points are read from, and the files that describe every scene
  // (tables, poses, calibration): a cached sample is used again only while their sizes and
  // times are those it was computed from (data_fingerprint). None for generated data.
  [[nodiscard]] virtual std::vector<std::filesystem::path> sweep_files(std::size_t /*scene*/, std::size_t /*sweep*/) const { return {}; }
  [[nodiscard]] virtual std::vector<std::filesystem::path> index_files() const { return {}; }
  // The scene's calibration with `extrinsic` (sensor -> vehicle) in place of its own, as a
  // file in the dataset's own convention for a user to put back (flowcalib detect's corrected
  // calibration); none where the dataset keeps no calibration of its own.
  struct CalibrationFile {
    std::string name, text;
  };
  [[nodiscard]] virtual std::optional<CalibrationFile> calibration_file(std::size_t /*scene*/, const Eigen::Isometry3d& /*extrinsic*/) const {
    return std::nullopt;
  }
};

// A hash of the size and modification time of every file in `files` (a missing one counts
// as such), so that data rewritten in place does not pass for what a cache was computed from.
std::uint64_t files_fingerprint(const std::vector<std::filesystem::path>& files);

// The median number of sweeps from one keyframe to the next, both counted (2 for a log of
// keyframes only); 0 when there are fewer than two keyframes.
int sweeps_per_keyframe_interval(const std::vector<SweepInfo>& sweeps);
// The median sweep rate of a scene, Hz (0 for fewer than two sweeps), and of a dataset's
// scenes (the median of theirs).
double sweep_rate_hz(const std::vector<SweepInfo>& sweeps);
double sweep_rate_hz(const Dataset& data);

using SplitScenes = std::map<std::string, std::vector<std::string>>;
// The scene names of each split (train, val, test: always all three), in scene order.
SplitScenes scenes_by_split(const Dataset& data);
// "train 8 (synthetic-0, synthetic-1, ...), val 0, test 16 (...)": each split's scene count
// and its first names, for the log and `validate`.
std::string split_summary(const SplitScenes& splits);

}  // namespace flowcalib
