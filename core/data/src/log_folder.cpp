#include "flowcalib/data/log_folder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "flowcalib/data/pose_files.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/config/scalars.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

// The point format a file name says, or "" for a file that is not a point file.
std::string point_format(const fs::path& p) {
  const auto name = p.filename().string();
  if (name.ends_with(".pcd.bin")) return ".pcd.bin";
  if (name.ends_with(".bin")) return ".bin";
  if (name.ends_with(".pcd")) return ".pcd";
  return "";
}

// Seconds for a message, to the millisecond: "0.5", "1.625", "1533151603.5".
std::string seconds_text(double t) {
  char text[64];
  std::snprintf(text, sizeof text, "%.3f", t);
  std::string out = text;
  out.erase(out.find_last_not_of('0') + 1);
  if (out.back() == '.') out.pop_back();
  return out;
}

std::vector<fs::path> point_files(const fs::path& folder) {
  if (!fs::is_directory(folder)) throw Error(folder.string() + ": no such folder of point files");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file() && !point_format(entry.path()).empty()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error(folder.string() + ": no point files (.bin, .pcd.bin, .pcd)");
  for (const auto& f : files)
    if (point_format(f) != point_format(files.front()))
      throw Error(folder.string() + ": point files of mixed formats (" + files.front().filename().string() + " and " +
                  f.filename().string() + "): one format a log");
  return files;
}

// The lines of `file` that are neither empty nor '#' comments, with their numbers.
std::vector<std::pair<int, std::string>> data_lines(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot open");
  std::vector<std::pair<int, std::string>> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find_first_not_of(" \t\r") != std::string::npos && line[line.find_first_not_of(" \t\r")] != '#') out.emplace_back(n, line);
  return out;
}

void check_count(const fs::path& file, std::size_t count, const char* what, std::size_t sweeps, const fs::path& points) {
  if (count != sweeps)
    throw Error(file.string() + ": " + std::to_string(count) + " " + what + " for the " + std::to_string(sweeps) + " point files of " +
                points.string() + " (one a sweep, in name order)");
}

void check_gaps(const std::vector<SweepInfo>& sweeps, const std::string& source, double max_gap) {
  for (std::size_t i = 1; i < sweeps.size(); ++i) {
    const double gap = sweeps[i].timestamp - sweeps[i - 1].timestamp;
    if (gap > max_gap)
      throw Error(source + ": a gap of " + seconds_text(gap) + " s after sweep " + std::to_string(i - 1) + " (at " +
                  seconds_text(sweeps[i - 1].timestamp - sweeps[0].timestamp) + " s), more than " + seconds_text(max_gap) +
                  " s: a log is one stretch of driving, cut it there");
  }
}

}  // namespace

std::vector<double> read_times(const fs::path& file) {
  std::vector<double> times;
  for (const auto& [n, line] : data_lines(file)) {
    std::istringstream s(line);
    double t = 0;
    std::string rest;
    if (!(s >> t) || !std::isfinite(t) || (s >> rest)) throw Error(file.string() + ":" + std::to_string(n) + ": expected one time in seconds");
    if (!times.empty() && t <= times.back())
      throw Error(file.string() + ":" + std::to_string(n) + ": time " + seconds_text(t) + " does not increase on " + seconds_text(times.back()));
    times.push_back(t);
  }
  return times;
}

bool is_log_folder(const fs::path& dir) { return fs::is_directory(dir / "points"); }

std::string log_name_of_points(const fs::path& points) {
  const auto folder = points.filename().empty() ? points.parent_path() : points;
  return (folder.filename() == "points" ? folder.parent_path() : folder).filename().string();
}

LogSources log_folder_sources(const fs::path& dir) {
  LogSources s;
  const auto folder = dir.filename().empty() ? dir.parent_path() : dir;
  s.name = folder.filename().string();
  s.points = folder / "points";
  if (!fs::is_directory(s.points)) throw Error(folder.string() + ": not a log folder (no points/ in it)");
  for (auto [part, name] : {std::pair{&s.poses, "poses.tum"}, {&s.times, "times.txt"}, {&s.extrinsic_file, "extrinsic.txt"}})
    if (fs::exists(folder / name)) *part = folder / name;
  return s;
}

std::vector<double> read_extrinsic_file(const fs::path& file) {
  std::vector<double> values;
  for (auto [n, line] : data_lines(file)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    for (std::string word; s >> word;) {
      double v = 0;
      if (!scalar_double(word, v)) throw Error(file.string() + ":" + std::to_string(n) + ": a value that is not a finite number");
      values.push_back(v);
    }
  }
  return values;
}

std::string extrinsic_file_text(const Eigen::Isometry3d& e, const std::string& comment) {
  const Eigen::Vector3d t = e.translation(), rpy = rpy_from_rotation(e.linear()) * (180.0 / M_PI);
  std::string text;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) text += "# " + line + "\n";
  char values[256];
  std::snprintf(values, sizeof values, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z());
  return text + values;
}

Eigen::Isometry3d extrinsic_from_values(const std::vector<double>& v, const std::string& what) {
  if (v.size() != 6 || !std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }))
    throw Error(what + ": expected 6 finite numbers x,y,z (m), roll,pitch,yaw (deg), got " + std::to_string(v.size()));
  constexpr double kMaxMetres = 100, kMaxDegrees = 360;  // a LiDAR on the vehicle; one turn
  constexpr std::array<const char*, 6> kNames = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (std::size_t i = 0; i < 6; ++i)
    if (std::abs(v[i]) > (i < 3 ? kMaxMetres : kMaxDegrees))
      throw Error(what + ": " + kNames[i] + " is past " + (i < 3 ? "100 m from the vehicle's origin" : "a turn (360 degrees)"));
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.linear() = rotation_from_rpy(Eigen::Vector3d(v[3], v[4], v[5]) * kDegToRad);
  E.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return E;
}

Log read_log(const LogSources& s, double max_gap_s) {
  Log log;
  log.name = s.name;
  log.files = point_files(s.points);
  const auto n = log.files.size();
  if (s.extrinsic) log.extrinsic = extrinsic_from_values(*s.extrinsic, "extrinsic");
  else if (!s.extrinsic_file.empty()) log.extrinsic = extrinsic_from_values(read_extrinsic_file(s.extrinsic_file), s.extrinsic_file.string());
  else throw Error(s.name + ": no extrinsic (an extrinsic.txt beside points/, or give it: x,y,z,roll,pitch,yaw; 'identity' on purpose)");
  log.sweeps.resize(n);
  std::string times_from;
  if (!s.poses.empty()) {
    const auto poses = read_poses(s.poses, s.poses_format, s.assumed_rate_hz);
    check_count(s.poses, poses.size(), "poses", n, s.points);
    for (std::size_t i = 0; i < n; ++i) log.sweeps[i] = {poses[i].time, poses[i].pose, false};
    if (s.poses_format == PoseFormat::Tum) times_from = s.poses.string();
    log.index_files.push_back(s.poses);
  }
  if (!s.times.empty()) {
    const auto times = read_times(s.times);
    check_count(s.times, times.size(), "times", n, s.points);
    for (std::size_t i = 0; i < n; ++i) {
      const double from_poses = log.sweeps[i].timestamp - log.sweeps[0].timestamp;
      if (s.poses_format == PoseFormat::Tum && !s.poses.empty() && std::abs((times[i] - times[0]) - from_poses) > 0.01)
        throw Error(s.poses.string() + ": pose " + std::to_string(i) + " is " + seconds_text(from_poses) + " s after the first, " +
                    s.times.string() + " says " + seconds_text(times[i] - times[0]) + " s");
      log.sweeps[i].timestamp = times[i];
    }
    times_from = s.times.string(), log.index_files.push_back(s.times);
  }
  if (times_from.empty()) {
    for (std::size_t i = 0; i < n; ++i) log.sweeps[i].timestamp = static_cast<double>(i) / s.assumed_rate_hz;
    log.notes.push_back(s.name + ": no times.txt and no TUM poses: sweeps taken " + seconds_text(1.0 / s.assumed_rate_hz) + " s apart (" +
                        seconds_text(s.assumed_rate_hz) + " Hz assumed)");
    times_from = s.name;
  }
  if (s.poses.empty())
    log.notes.push_back(s.name + ": no poses: the vehicle's motion comes from the scans alone (the flow between them), as it does with poses");
  check_gaps(log.sweeps, times_from, max_gap_s);
  if (!s.extrinsic && !s.extrinsic_file.empty()) log.index_files.push_back(s.extrinsic_file);
  return log;
}

void mark_keyframes(std::vector<SweepInfo>& sweeps, double interval) {
  if (sweeps.empty()) return;
  const double t0 = sweeps.front().timestamp;
  const double end = sweeps.back().timestamp - t0;
  std::size_t i = 0;
  for (int k = 0; k * interval <= end + 0.25 * interval; ++k) {
    const double target = k * interval;
    while (i + 1 < sweeps.size() && std::abs(sweeps[i + 1].timestamp - t0 - target) <= std::abs(sweeps[i].timestamp - t0 - target)) ++i;
    if (std::abs(sweeps[i].timestamp - t0 - target) <= 0.25 * interval) sweeps[i].keyframe = true;
  }
}

}  // namespace flowcalib
