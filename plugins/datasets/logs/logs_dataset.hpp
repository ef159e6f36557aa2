#pragma once
// Log folders as a dataset (dataset.source: logs): each log (log_folder.hpp's layout) goes
// whole to the split its name is listed in (train_logs, val_logs, test_logs; with no
// train_logs the logs listed nowhere are train), and is cut into scenes of `seconds`, the
// keyframe where two scenes meet shared by both. Keyframes every `keyframe_interval` seconds
// of sweep time, whatever the sweep rate. No boxes. The protocol runs on it as on any
// dataset: errors injected, a detector fitted on known-good drives of one's own car.
#include <string>
#include <vector>

#include "flowcalib/data/dataset.hpp"
#include "flowcalib/data/log_folder.hpp"

namespace flowcalib {

struct LogsOptions {
  std::vector<std::string> logs;              // log folders, or folders of log folders
  std::string points, poses, times;           // or one log given part by part
  PoseFormat poses_format = PoseFormat::Tum;  // of every log's poses
  std::string extrinsic_file;                 // its extrinsic.txt, with `points`
  std::vector<double> extrinsic;              // x,y,z,roll,pitch,yaw for every log, over its file
  std::vector<std::string> train_logs, val_logs, test_logs;
  double seconds = 0;                         // scene length; 0: each log one scene
  double keyframe_interval = 0.5;             // 2 Hz keyframes, as nuScenes' and the paper's
  double rate_hz = 10;                        // assumed where a log has neither times nor poses
  double max_gap = 1;                         // seconds between sweeps past which a log is refused
  int copies = 1;                             // scenes of each stretch: many injected drives of one log
  void validate() const;                      // an Error naming the first broken constraint
};

class LogsDataset final : public Dataset {
 public:
  explicit LogsDataset(const LogsOptions& options);
  [[nodiscard]] const std::vector<SceneInfo>& scenes() const override { return scenes_; }
  [[nodiscard]] PointCloud load_sweep(std::size_t scene, std::size_t sweep) const override;
  [[nodiscard]] std::vector<Box> boxes(std::size_t, std::size_t) const override { return {}; }
  [[nodiscard]] std::vector<std::string> assumptions() const override { return notes_; }
  [[nodiscard]] std::vector<std::filesystem::path> sweep_files(std::size_t scene, std::size_t sweep) const override;
  [[nodiscard]] std::vector<std::filesystem::path> index_files() const override { return index_files_; }
  [[nodiscard]] std::optional<CalibrationFile> calibration_file(std::size_t scene, const Eigen::Isometry3d& extrinsic) const override;

 private:
  struct Part {
    std::size_t log = 0, first_sweep = 0;  // the scene's sweeps in its log
  };
  std::vector<Log> logs_;
  std::vector<SceneInfo> scenes_;
  std::vector<Part> parts_;
  std::vector<std::string> notes_;
  std::vector<std::filesystem::path> index_files_;
};

std::vector<ParamSpec> logs_param_specs();
std::unique_ptr<Dataset> make_logs_dataset(const Params& params);

}  // namespace flowcalib
