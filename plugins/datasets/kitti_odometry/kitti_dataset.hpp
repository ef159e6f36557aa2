#pragma once
// The KITTI odometry reader (dataset.source: kitti_odometry): sequences/NN/velodyne/%06d.bin
// scans, poses/NN.txt camera-0 poses (3x4 row-major a line), sequences/NN/calib.txt `Tr`
// (velodyne -> camera 0), sequences/NN/times.txt when present. The velodyne frame is the
// vehicle frame (x forward, y left, z up), so the extrinsic is the identity and the ego
// motion between scans i and j is Tr^-1 P_i^-1 P_j Tr. KITTI has no boxes and no keyframes:
// every `keyframe_every`-th scan is taken as one.
#include <string>
#include <vector>

#include "flowcalib/data/dataset.hpp"

namespace flowcalib {

struct KittiOptions {
  std::string root;
  std::vector<std::string> sequences = {"00"};
  std::vector<std::string> val_sequences, test_sequences;  // the rest are train
  int keyframe_every = 5;                                  // 10 Hz scans -> 2 Hz keyframes
  void validate() const;  // an Error naming the first broken constraint
};

class KittiOdometryDataset final : public Dataset {
 public:
  explicit KittiOdometryDataset(const KittiOptions& options);
  [[nodiscard]] const std::vector<SceneInfo>& scenes() const override { return scenes_; }
  [[nodiscard]] PointCloud load_sweep(std::size_t scene, std::size_t sweep) const override;
  [[nodiscard]] std::vector<Box> boxes(std::size_t, std::size_t) const override { return {}; }
  [[nodiscard]] std::vector<std::string> assumptions() const override { return assumptions_; }
  [[nodiscard]] std::vector<std::filesystem::path> sweep_files(std::size_t scene, std::size_t sweep) const override {
    return {files_.at(scene).at(sweep)};
  }
  [[nodiscard]] std::vector<std::filesystem::path> index_files() const override { return index_files_; }  // poses, calib, times
  // calib.txt with its Tr line (velodyne -> camera 0) for the velodyne at `extrinsic` in the
  // frame of the one Tr was measured for (KITTI's vehicle frame is its velodyne's).
  [[nodiscard]] std::optional<CalibrationFile> calibration_file(std::size_t scene, const Eigen::Isometry3d& extrinsic) const override;

 private:
  std::vector<SceneInfo> scenes_;
  std::vector<std::filesystem::path> calibrations_;
  std::vector<std::string> assumptions_;
  std::vector<std::filesystem::path> index_files_;
  std::vector<std::vector<std::filesystem::path>> files_;
};

std::vector<ParamSpec> kitti_param_specs();
std::unique_ptr<Dataset> make_kitti_dataset(const Params& params);

}  // namespace flowcalib
