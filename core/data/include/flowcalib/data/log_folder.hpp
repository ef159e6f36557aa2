#pragma once
// A log folder, the unit a user brings (README "Your own logs"):
//   LOG/points/         one sweep a file in name order, all of one format: .bin (KITTI),
//                       .pcd.bin (nuScenes) or .pcd
//   LOG/poses.tum       optional: the vehicle in the world, one pose a sweep (TUM lines)
//   LOG/times.txt       optional: one time a sweep, seconds, increasing
//   LOG/extrinsic.txt   the LiDAR's calibration, sensor -> vehicle: x,y,z metres and
//                       roll,pitch,yaw degrees, R = Rz(yaw) Ry(pitch) Rx(roll)
// Sweep times come from times.txt, else from the poses, else from an assumed rate (said in
// the notes). Poses only place a dataset's boxes in the vehicle frame, and a log has none:
// without them the sweeps' poses are identities, and the motion every cue reads is the one
// the flow estimates between the scans.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "flowcalib/data/dataset.hpp"
#include "flowcalib/data/pose_files.hpp"

namespace flowcalib {

// Where a log's parts are; the standard layout or one given part by part.
struct LogSources {
  std::string name;                     // the log's name: its folder's, or the points folder's
  std::filesystem::path points;         // the folder of point files
  std::filesystem::path poses, times;   // optional (empty: none)
  PoseFormat poses_format = PoseFormat::Tum;
  std::filesystem::path extrinsic_file; // optional when `extrinsic` is given
  std::optional<std::vector<double>> extrinsic;  // x, y, z, roll, pitch, yaw: wins over the file
  double assumed_rate_hz = 10.0;        // sweeps a second when neither times nor TUM poses say
};

// A log's name from its points folder: the folder's, or its parent's for LOG/points.
std::string log_name_of_points(const std::filesystem::path& points);

// The parts of the standard layout under `dir` (optional ones only where present).
LogSources log_folder_sources(const std::filesystem::path& dir);
// True when `dir` holds a points/ folder: a log folder, not a folder of them.
bool is_log_folder(const std::filesystem::path& dir);

struct Log {
  std::string name;
  std::vector<std::filesystem::path> files;  // one a sweep, in time order
  std::vector<SweepInfo> sweeps;             // times from the first sweep; keyframes unmarked
  Eigen::Isometry3d extrinsic = Eigen::Isometry3d::Identity();
  std::vector<std::string> notes;            // what was assumed, for the run's log
  std::vector<std::filesystem::path> index_files;  // poses, times, extrinsic: the cache's fingerprint
};

// Reads and checks a log: a missing or empty points folder, mixed point formats, a count of
// poses or times other than the sweeps', times that do not increase or leave a gap of more
// than `max_gap_s`, an extrinsic that is not 6 finite numbers: an Error naming the file.
Log read_log(const LogSources& sources, double max_gap_s = 1.0);

// A times file: one time in seconds a line, increasing ('#' lines are comments); an Error
// names file:line.
std::vector<double> read_times(const std::filesystem::path& file);

// The x,y,z,roll,pitch,yaw of an extrinsic file (commas or spaces, '#' comments) as the
// sensor -> vehicle transform; `values` the same six numbers given directly.
std::vector<double> read_extrinsic_file(const std::filesystem::path& file);
Eigen::Isometry3d extrinsic_from_values(const std::vector<double>& values, const std::string& what);
// An extrinsic file's text for `extrinsic`: `comment` as '#' lines, then x,y,z,roll,pitch,yaw.
std::string extrinsic_file_text(const Eigen::Isometry3d& extrinsic, const std::string& comment);

// Marks as keyframes the sweeps nearest to every `interval` seconds from the first (one
// within a quarter interval of its time), so any sweep rate gives 2 Hz keyframes at 0.5 s.
void mark_keyframes(std::vector<SweepInfo>& sweeps, double interval);

}  // namespace flowcalib
