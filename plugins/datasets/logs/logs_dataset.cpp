#include "logs_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "flowcalib/data/point_files.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

// The log folders an entry of `logs` names: itself, or the log folders in it.
std::vector<fs::path> log_folders(const std::string& entry) {
  const fs::path dir = entry;
  if (is_log_folder(dir)) return {dir};
  if (!fs::is_directory(dir)) throw Error("dataset.logs: " + entry + " is not a folder");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && is_log_folder(e.path())) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  if (out.empty()) throw Error("dataset.logs: " + entry + " is neither a log folder (points/ in it) nor a folder of log folders");
  return out;
}

std::vector<LogSources> sources_of(const LogsOptions& o) {
  std::vector<LogSources> out;
  if (!o.points.empty()) {
    LogSources s;
    s.name = log_name_of_points(o.points);
    s.points = o.points, s.poses = o.poses, s.times = o.times, s.extrinsic_file = o.extrinsic_file;
    out.push_back(s);
  }
  for (const auto& entry : o.logs)
    for (const auto& dir : log_folders(entry)) out.push_back(log_folder_sources(dir));
  for (auto& s : out) {
    if (!o.extrinsic.empty()) s.extrinsic = o.extrinsic;
    s.assumed_rate_hz = o.rate_hz, s.poses_format = o.poses_format;
  }
  return out;
}

// The split of each log: the list that names it, else train while train_logs is empty.
std::map<std::string, std::string> splits_of(const LogsOptions& o, const std::vector<Log>& logs) {
  std::map<std::string, std::string> split;
  std::vector<std::string> names;
  for (const auto& l : logs) names.push_back(l.name);
  for (const auto& [key, list, name] : {std::tuple{"train_logs", &o.train_logs, "train"}, {"val_logs", &o.val_logs, "val"},
                                        {"test_logs", &o.test_logs, "test"}})
    for (const auto& log : *list) {
      if (std::find(names.begin(), names.end(), log) == names.end())
        throw Error(std::string("dataset.") + key + ": no log named '" + log + "' (the logs: " + join(names) + ")");
      if (split.count(log)) throw Error(std::string("dataset.") + key + ": log '" + log + "' is in " + split[log] + " already");
      split[log] = name;
    }
  for (const auto& log : names)
    if (!split.count(log)) {
      if (!o.train_logs.empty())
        throw Error("dataset: log '" + log + "' is in none of train_logs, val_logs, test_logs (with train_logs given, every log is named)");
      split[log] = "train";
    }
  return split;
}

}  // namespace

void LogsOptions::validate() const {
  if (logs.empty() == points.empty()) throw Error("logs: give the log folders (logs: [DIR, ...]) or one log's points folder (points), not both");
  if (points.empty() && !(poses.empty() && times.empty() && extrinsic_file.empty()))
    throw Error("poses, times and extrinsic_file come with points (a log given part by part)");
  if (!extrinsic.empty() && extrinsic.size() != 6) throw Error("extrinsic: expected 6 numbers x,y,z,roll,pitch,yaw, got " + std::to_string(extrinsic.size()));
  if (!(keyframe_interval > 0)) throw Error("keyframe_interval: must be above 0 s");
  if (seconds < 0 || (seconds > 0 && seconds < keyframe_interval))
    throw Error("seconds: 0 (a log is one scene) or at least one keyframe interval (" + param_text(keyframe_interval) + " s)");
  if (!(rate_hz > 0)) throw Error("rate_hz: must be above 0");
  if (!(max_gap > 0)) throw Error("max_gap: must be above 0 s");
  if (copies < 1 || copies > 1000) throw Error("copies: " + std::to_string(copies) + " is not within 1 and 1000");
}

LogsDataset::LogsDataset(const LogsOptions& o) {
  std::map<std::string, fs::path> folder_of;
  for (const auto& s : sources_of(o)) {
    if (folder_of.count(s.name))
      throw Error("dataset.logs: two logs named '" + s.name + "' (" + folder_of[s.name].string() + " and " + s.points.string() + ")");
    folder_of[s.name] = s.points;
    logs_.push_back(read_log(s, o.max_gap));
    notes_.insert(notes_.end(), logs_.back().notes.begin(), logs_.back().notes.end());
    index_files_.insert(index_files_.end(), logs_.back().index_files.begin(), logs_.back().index_files.end());
  }
  const auto split = splits_of(o, logs_);
  const auto per_scene = static_cast<std::size_t>(std::lround(o.seconds / o.keyframe_interval));  // keyframe intervals
  for (std::size_t l = 0; l < logs_.size(); ++l) {
    auto& log = logs_[l];
    mark_keyframes(log.sweeps, o.keyframe_interval);
    const auto add_scene = [&](std::size_t first, std::size_t last, const std::string& name) {
      for (int copy = 0; copy < o.copies; ++copy) {  // each copy a drive of its own, with its own injected error
        SceneInfo scene;
        scene.name = copy == 0 ? name : name + "~" + std::to_string(copy);
        scene.split = split.at(log.name), scene.extrinsic = log.extrinsic;
        scene.sweeps.assign(log.sweeps.begin() + static_cast<std::ptrdiff_t>(first), log.sweeps.begin() + static_cast<std::ptrdiff_t>(last) + 1);
        scenes_.push_back(std::move(scene));
        parts_.push_back({l, first});
      }
    };
    if (per_scene == 0) {
      add_scene(0, log.sweeps.size() - 1, log.name);
      continue;
    }
    std::vector<std::size_t> keyframes;
    for (std::size_t i = 0; i < log.sweeps.size(); ++i)
      if (log.sweeps[i].keyframe) keyframes.push_back(i);
    for (std::size_t k = 0, part = 0; k + 1 < keyframes.size(); k += per_scene, ++part)
      add_scene(keyframes[k], keyframes[std::min(k + per_scene, keyframes.size() - 1)], log.name + "-" + std::to_string(part));
  }
}

PointCloud LogsDataset::load_sweep(std::size_t scene, std::size_t sweep) const { return read_point_file(sweep_files(scene, sweep).front()); }

std::vector<fs::path> LogsDataset::sweep_files(std::size_t scene, std::size_t sweep) const {
  const auto& part = parts_.at(scene);
  return {logs_[part.log].files.at(part.first_sweep + sweep)};
}

std::optional<Dataset::CalibrationFile> LogsDataset::calibration_file(std::size_t scene, const Eigen::Isometry3d& extrinsic) const {
  return CalibrationFile{"extrinsic.corrected.txt",
                         extrinsic_file_text(extrinsic, "sensor -> vehicle of " + logs_[parts_.at(scene).log].name +
                                                            ": x,y,z (m), roll,pitch,yaw (deg), R = Rz(yaw) Ry(pitch) Rx(roll)")};
}

namespace {

const ParamTable<LogsOptions>& table() {
  static const auto instance = [] {
    ParamTable<LogsOptions> t;
    t.add("logs", [](auto& o) -> auto& { return o.logs; }, "log folders (points/, poses.tum, times.txt, extrinsic.txt), or folders of them")
        .add("copies", [](auto& o) -> auto& { return o.copies; },
             "scenes made of each stretch of a log (NAME, NAME~1, ...): in drive mode each a drive with an error of its own")
        .add("points", [](auto& o) -> auto& { return o.points; }, "or one log part by part: its folder of point files")
        .add("poses", [](auto& o) -> auto& { return o.poses; }, "with points: its TUM poses, the vehicle in the world (optional)")
        .add("times", [](auto& o) -> auto& { return o.times; }, "with points: its times, one a sweep (optional)")
        .add_enum("poses_format", [](auto& o) -> auto& { return o.poses_format; }, {{PoseFormat::Tum, "tum"}, {PoseFormat::Kitti, "kitti"}},
                  "tum: `time x y z qx qy qz qw` a line; kitti: 12 numbers, the 3x4 row-major [R|t], no times (rate_hz)")
        .add("extrinsic_file", [](auto& o) -> auto& { return o.extrinsic_file; }, "with points: its extrinsic.txt")
        .add("extrinsic", [](auto& o) -> auto& { return o.extrinsic; },
             "sensor -> vehicle for every log, over its extrinsic.txt: x, y, z metres, roll, pitch, yaw degrees (R = Rz Ry Rx)")
        .add("train_logs", [](auto& o) -> auto& { return o.train_logs; }, "logs to fit on (empty: every log not named below)")
        .add("val_logs", [](auto& o) -> auto& { return o.val_logs; }, "logs for validation")
        .add("test_logs", [](auto& o) -> auto& { return o.test_logs; }, "logs the tables report")
        .add("seconds", [](auto& o) -> auto& { return o.seconds; }, "scene length, seconds (0: each log one scene)")
        .add("keyframe_interval", [](auto& o) -> auto& { return o.keyframe_interval; }, "seconds between keyframes, whatever the sweep rate")
        .add("rate_hz", [](auto& o) -> auto& { return o.rate_hz; }, "sweeps a second where a log has neither times.txt nor TUM poses")
        .add("max_gap", [](auto& o) -> auto& { return o.max_gap; }, "the longest gap between two sweeps of a log, seconds");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> logs_param_specs() { return table().specs(); }

std::unique_ptr<Dataset> make_logs_dataset(const Params& p) { return std::make_unique<LogsDataset>(table().read(p)); }

}  // namespace flowcalib
