#pragma once
// The drive protocol's evaluation (evaluation.mode: drive | knock; docs/PROTOCOL.md
// section 7): each test scene is a drive, its keyframes' predictions go through the drive
// stage (drive_monitor.hpp), and what it decided when is scored: Table 4 (detection by 5,
// 10, 20 and 60 s driven), false alarms, time to detect, the angle at the end, knocks.
#include <string>
#include <vector>

#include "flowcalib/eval/metrics.hpp"
#include "flowcalib/runner/drive_monitor.hpp"

namespace flowcalib {

struct DriveKeyframe {
  double time = 0;  // seconds from the drive's start
  SampleTruth truth;
  Prediction prediction;
};

// One drive's keyframes in time order, and its knock (infinite: none).
struct DriveRecord {
  std::string name;
  double knock_time = std::numeric_limits<double>::infinity();
  double duration = 0;  // the last keyframe's time
  std::vector<DriveKeyframe> keyframes;
  [[nodiscard]] const SampleTruth& final_truth() const { return keyframes.back().truth; }
};

// The drive records of samples given as (drive name, time, knock time, truth, prediction)
// in any order: grouped by name in order of first appearance, sorted by time.
struct DriveSample {
  std::string drive;
  double time = 0, knock_time = std::numeric_limits<double>::infinity();
  SampleTruth truth;
  Prediction prediction;
};
std::vector<DriveRecord> group_drives(const std::vector<DriveSample>& samples);

// The drive stage's calibration from labelled drives (the fitting split's scenes, each
// sample with its own error): per axis, the floor is the spread of the drives' mean
// estimation errors beyond what their keyframe count explains (docs/DRIVE.md section 5);
// the prior, the share of misaligned axes.
DriveCalibration fit_drive_calibration(const std::vector<DriveRecord>& drives, double tail_dof);
std::string drive_calibration_yaml(const DriveCalibration& c, const std::string& fitted_on);
DriveCalibration load_drive_calibration(const std::string& file);  // an Error naming the file and key

struct DriveOutcome {
  const DriveRecord* drive = nullptr;
  std::vector<DriveState> timeline;  // after each keyframe
  std::vector<ChangePoint> changes;
  double detected_at = AxisState::kNone;  // first misaligned decision (after the knock in knock mode)
};
DriveOutcome monitor_drive(const DriveRecord& drive, const DriveOptions& options, const DriveCalibration& calibration,
                           bool estimates);

struct DriveMetrics {
  std::string mode;
  long drives = 0, misaligned = 0, aligned = 0, knocks = 0;
  double aligned_hours = 0, driven_hours = 0;  // aligned driving; all driving
  std::vector<double> horizons = {5, 10, 20, 60};
  // Table 4: per severity and per combination, detected by each horizon (drives that long).
  struct Row {
    std::string category;
    std::vector<long> detected, trials;
  };
  std::vector<Row> severity, combination;
  long false_alarm_drives = 0;        // aligned drives with any axis decided misaligned at any time
  long wrong_axis_drives = 0;         // misaligned drives ending with an unperturbed axis decided misaligned
  long right_axes_drives = 0;         // misaligned drives ending with exactly their perturbed axes misaligned
  double median_detect_s = AxisState::kNone, p90_detect_s = AxisState::kNone;
  std::array<double, 3> end_angle_mae = {0, 0, 0};  // |estimate - truth| at the end, where observable
  std::array<long, 3> end_observed = {0, 0, 0};
  std::array<long, 3> end_covered = {0, 0, 0};      // truth inside the 95 % interval
  long knocks_found = 0;   // knocks with a change point on a knocked axis at or after the knock
  long false_changes = 0;  // every other change point
  long early_alarm_drives = 0;  // knocked drives called misaligned before their knock
  double median_knock_delay_s = AxisState::kNone, median_decision_delay_s = AxisState::kNone;
};
DriveMetrics evaluate_drives(const std::vector<DriveOutcome>& outcomes, const std::string& mode);
std::vector<Table> drive_tables(const DriveMetrics& m);
nlohmann::ordered_json drive_metrics_json(const DriveMetrics& m);  // NaN figures are null
std::vector<LongRow> drive_long_rows(const DriveMetrics& m);  // Table 4 and the summary, long form
// One row per keyframe of each drive: time, per axis estimate, interval, P and decision.
std::string timeline_csv(const std::vector<DriveOutcome>& outcomes);
// One row per drive: its truth, when it was detected, its final estimates and decisions.
std::string drives_csv(const std::vector<DriveOutcome>& outcomes);

}  // namespace flowcalib
