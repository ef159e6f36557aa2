#include "kitti_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "flowcalib/data/log_folder.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/data/pose_files.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

Eigen::Isometry3d read_calibration(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot open the calibration");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.starts_with("Tr:")) {
      std::istringstream s(line.substr(3));
      return read_3x4(s, file.string() + ":" + std::to_string(n));
    }
  throw Error(file.string() + ": no 'Tr:' line (velodyne to camera 0)");
}

}  // namespace

KittiOdometryDataset::KittiOdometryDataset(const KittiOptions& o) {
  const fs::path root = o.root;
  for (const auto& seq : o.sequences) {
    const fs::path dir = root / "sequences" / seq;
    const fs::path velodyne = dir / "velodyne";
    if (!fs::is_directory(velodyne)) throw Error(velodyne.string() + ": no such folder (dataset.sequences: " + seq + ")");
    std::vector<fs::path> scans;
    for (const auto& entry : fs::directory_iterator(velodyne))
      if (entry.path().extension() == ".bin") scans.push_back(entry.path());
    std::sort(scans.begin(), scans.end());
    if (scans.empty()) throw Error(velodyne.string() + ": no scans");
    const Eigen::Isometry3d Tr = read_calibration(dir / "calib.txt");
    const fs::path poses_file = root / "poses" / (seq + ".txt");
    const auto poses = read_kitti_poses(poses_file);
    if (poses.size() < scans.size())
      throw Error(poses_file.string() + ": " + std::to_string(poses.size()) + " poses for " + std::to_string(scans.size()) + " scans");
    const fs::path times_file = dir / "times.txt";
    const bool timed = fs::exists(times_file);
    const auto times = timed ? read_times(times_file) : std::vector<double>{};
    if (timed && times.size() < scans.size())
      throw Error(times_file.string() + ": " + std::to_string(times.size()) + " times for " + std::to_string(scans.size()) + " scans");
    index_files_.insert(index_files_.end(), {poses_file, dir / "calib.txt", times_file});
    if (!timed) assumptions_.push_back(times_file.string() + " is missing: sweeps assumed 0.1 s apart (10 Hz)");
    SceneInfo scene;
    scene.name = "kitti-" + seq;
    const auto in = [&](const std::vector<std::string>& list) { return std::find(list.begin(), list.end(), seq) != list.end(); };
    scene.split = in(o.test_sequences) ? "test" : in(o.val_sequences) ? "val" : "train";
    for (std::size_t i = 0; i < scans.size(); ++i) {
      SweepInfo sweep;
      sweep.ego_pose = Tr.inverse() * poses[i] * Tr;  // velodyne (= vehicle) -> world of the first camera
      sweep.timestamp = timed ? times[i] : 0.1 * static_cast<double>(i);
      sweep.keyframe = i % static_cast<std::size_t>(o.keyframe_every) == 0;
      scene.sweeps.push_back(sweep);
    }
    scenes_.push_back(std::move(scene));
    files_.push_back(std::move(scans));
    calibrations_.push_back(dir / "calib.txt");
  }
}

std::optional<Dataset::CalibrationFile> KittiOdometryDataset::calibration_file(std::size_t scene, const Eigen::Isometry3d& extrinsic) const {
  const auto& file = calibrations_.at(scene);
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot open the calibration");
  std::string text, line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.starts_with("Tr:")) {
      text += line + "\n";
      continue;
    }
    std::istringstream s(line.substr(3));
    const Eigen::Matrix4d Tr = (read_3x4(s, file.string() + ":" + std::to_string(n)) * extrinsic).matrix();
    text += "Tr:";
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        char value[32];
        std::snprintf(value, sizeof value, " %.12e", Tr(r, c));
        text += value;
      }
    text += "\n";
  }
  return CalibrationFile{"calib.corrected.txt", text};
}

PointCloud KittiOdometryDataset::load_sweep(std::size_t scene, std::size_t sweep) const {
  return read_point_file(files_.at(scene).at(sweep), PointFormat::Kitti);
}

namespace {

const ParamTable<KittiOptions>& kitti_table() {
  static const auto instance = [] {
    ParamTable<KittiOptions> t;
    t.add("root", [](auto& o) -> auto& { return o.root; }, "the KITTI odometry folder (holding sequences/ and poses/)")
        .add("sequences", [](auto& o) -> auto& { return o.sequences; }, "sequences to use, e.g. [\"00\", \"05\"]")
        .add("val_sequences", [](auto& o) -> auto& { return o.val_sequences; }, "sequences of the validation split")
        .add("test_sequences", [](auto& o) -> auto& { return o.test_sequences; }, "sequences of the test split")
        .add("keyframe_every", [](auto& o) -> auto& { return o.keyframe_every; }, "every k-th scan is a keyframe");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> kitti_param_specs() { return kitti_table().specs(); }

void KittiOptions::validate() const {
  if (root.empty()) throw Error("root: required for source kitti_odometry");
  if (keyframe_every < 1) throw Error("keyframe_every: " + std::to_string(keyframe_every) + " is below 1");
  if (sequences.empty()) throw Error("sequences: name at least one sequence");
  for (const auto& [key, list] : {std::pair{"val_sequences", &val_sequences}, {"test_sequences", &test_sequences}})
    for (const auto& seq : *list)
      if (std::find(sequences.begin(), sequences.end(), seq) == sequences.end())
        throw Error(std::string(key) + ": '" + seq + "' is not one of dataset.sequences (" + join(sequences) + ")");
}

std::unique_ptr<Dataset> make_kitti_dataset(const Params& p) { return std::make_unique<KittiOdometryDataset>(kitti_table().read(p)); }

}  // namespace flowcalib
