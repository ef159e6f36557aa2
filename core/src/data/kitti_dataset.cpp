#include "flowcalib/kitti.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "flowcalib/error.hpp"
#include "flowcalib/point_files.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

// 12 numbers of a 3x4 row-major matrix as an isometry; `what` names the file and line.
Eigen::Isometry3d read_3x4(std::istringstream& in, const std::string& what) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      if (!(in >> m(r, c)) || !std::isfinite(m(r, c))) throw Error(what + ": expected 12 finite numbers");
  Eigen::Isometry3d T;
  T.matrix() = m;
  return T;
}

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
    std::ifstream poses(poses_file);
    if (!poses) throw Error(poses_file.string() + ": cannot open the poses");
    const fs::path times_file = dir / "times.txt";
    std::ifstream times_in(times_file);
    index_files_.insert(index_files_.end(), {poses_file, dir / "calib.txt", times_file});
    if (!times_in) assumptions_.push_back(times_file.string() + " is missing: sweeps assumed 0.1 s apart (10 Hz)");
    SceneInfo scene;
    scene.name = "kitti-" + seq;
    const auto in = [&](const std::vector<std::string>& list) { return std::find(list.begin(), list.end(), seq) != list.end(); };
    scene.split = in(o.test_sequences) ? "test" : in(o.val_sequences) ? "val" : "train";
    std::string line;
    for (std::size_t i = 0; i < scans.size(); ++i) {
      if (!std::getline(poses, line))
        throw Error(poses_file.string() + ": " + std::to_string(i) + " poses for " + std::to_string(scans.size()) + " scans");
      std::istringstream s(line);
      const Eigen::Isometry3d P = read_3x4(s, poses_file.string() + ":" + std::to_string(i + 1));
      SweepInfo sweep;
      sweep.ego_pose = Tr.inverse() * P * Tr;  // velodyne (= vehicle) -> world of the first camera
      double t = 0.1 * static_cast<double>(i);
      if (times_in && !(times_in >> t))
        throw Error(times_file.string() + ": " + std::to_string(i) + " times for " + std::to_string(scans.size()) + " scans");
      sweep.timestamp = t;
      sweep.keyframe = i % static_cast<std::size_t>(o.keyframe_every) == 0;
      scene.sweeps.push_back(sweep);
    }
    scenes_.push_back(std::move(scene));
    files_.push_back(std::move(scans));
  }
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

std::unique_ptr<Dataset> make_kitti_dataset(const Params& p) {
  const auto o = kitti_table().read(p);
  if (o.root.empty()) throw Error("dataset.root: required for source kitti_odometry");
  if (o.keyframe_every < 1) throw Error("dataset.keyframe_every must be >= 1");
  if (o.sequences.empty()) throw Error("dataset.sequences: name at least one sequence");
  for (const auto& [key, list] : {std::pair{"val_sequences", &o.val_sequences}, {"test_sequences", &o.test_sequences}})
    for (const auto& seq : *list)
      if (std::find(o.sequences.begin(), o.sequences.end(), seq) == o.sequences.end())
        throw Error(std::string("dataset.") + key + ": '" + seq + "' is not one of dataset.sequences (" + join(o.sequences) + ")");
  return std::make_unique<KittiOdometryDataset>(o);
}

}  // namespace flowcalib
