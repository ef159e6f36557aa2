#pragma once
// The drive-level stage (docs/DRIVE.md): one drive's per-keyframe predictions, in time order,
// fused into a running answer per axis. The error of a mounted LiDAR stays the same from
// keyframe to keyframe until something knocks it, so the keyframes' evidence adds up:
//  - a detector that estimates angles (Detector::estimates_angles) gives each axis a robust
//    fusion of its observable keyframes' estimates (Student-t weights: one bad keyframe
//    cannot move it) and a sequential test on the fused estimate (section 2);
//  - one that gives probabilities only gives accumulated log-odds and the same test
//    (section 3);
//  - either way a change detector (CUSUM on the same evidence, section 4) starts a new
//    segment when the sensor is knocked in mid-drive.
// An axis with no evidence in its segment is `unobservable`: the stage never guesses it.
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "flowcalib/config/drive_options.hpp"
#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

// What a run learns for the drive stage from its fitting split (drive_model.yaml, section 5),
// per axis: how strongly one keyframe's estimation error carries over to the next (lag-1
// autocorrelation: ground camber and body roll last seconds, so n keyframes are worth
// fewer), the spread of a drive's systematic error that no number of keyframes averages
// away, and the share of misaligned axes the detector's probabilities assume.
struct DriveCalibration {
  std::array<double, 3> correlation = {0, 0, 0};
  std::array<double, 3> floor_deg = {0, 0, 0};
  std::array<double, 3> prior = {0.5, 0.5, 0.5};
  std::string fitted_on;  // what drive_model.yaml says it was fitted on
};

// What the sequential test can ever decide on one axis whose floor is `floor_deg`, however
// many keyframes come (docs/DRIVE.md section 2: the interval never narrows below the floor):
// misaligned for an estimate above `misaligned_above_deg`, aligned for one below
// `aligned_below_deg` (negative: never).
struct DecidableRange {
  double misaligned_above_deg = 0, aligned_below_deg = 0;
};
DecidableRange decidable_range(const DriveOptions& options, double floor_deg);
// Var(mean of n AR(1) errors with lag-1 correlation phi) / Var(mean of n independent ones).
double correlated_mean_inflation(std::size_t n, double phi);

enum class AxisDecision { Unobservable, Undecided, Aligned, Misaligned };
const char* to_string(AxisDecision decision);

struct AxisState {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  double estimate_deg = kNone;  // fused estimate of the segment (NaN without estimates)
  double low_deg = kNone, high_deg = kNone;  // its 95 % interval
  double p_misaligned = kNone;  // P(|angle| > the midpoint of aligned_max and misaligned_min)
  double log_ratio = 0;         // the test's statistic: log P(evidence | H1) / P(evidence | H0)
  AxisDecision decision = AxisDecision::Unobservable;
  double decided_at = kNone;    // when the segment first reached `decision`
  double segment_start = kNone;  // when the segment began (the drive's start or a change)
  int keyframes = 0;            // keyframes with evidence in the segment
};

struct ChangePoint {
  int axis = 0;
  double detected_at = 0;  // the keyframe that raised the alarm
  double changed_at = 0;   // the change's estimated time: the first keyframe of the new segment
};

struct DriveState {
  double time = 0;
  std::array<AxisState, 3> axes;
  // Misaligned when any axis is; aligned when all are; otherwise undecided.
  [[nodiscard]] AxisDecision overall() const;
};

class DriveMonitor {
 public:
  DriveMonitor(DriveOptions options, DriveCalibration calibration, bool estimates);
  // Adds the next keyframe (times increasing); returns the state after it.
  const DriveState& add(double time, const Prediction& prediction);
  [[nodiscard]] const DriveState& state() const { return state_; }
  [[nodiscard]] const std::vector<ChangePoint>& changes() const { return changes_; }

 private:
  struct Evidence {
    double time, value, sigma;  // an estimate and its sigma, or a log-odds increment (sigma NaN)
  };
  struct Segment {
    std::vector<Evidence> evidence;
    double cusum_up = 0, cusum_down = 0;        // probabilities' change detector
    std::size_t up_start = 0, down_start = 0;  // first evidence after each CUSUM's last zero
    double mean = 0, spread = 0;  // the evidence's fused estimate and its correlated standard error, as update_axis left them
  };
  void update_axis(int axis, double time);
  [[nodiscard]] bool change_detected(int axis, const Evidence& next);
  [[nodiscard]] std::optional<std::size_t> shift_start(int axis, const Evidence& next) const;
  [[nodiscard]] std::optional<std::size_t> cusum_start(int axis, const Evidence& next);
  [[nodiscard]] double change_score(int axis, const Evidence& e, double direction) const;

  DriveOptions o_;
  DriveCalibration c_;
  bool estimates_;
  DriveState state_;
  std::array<Segment, 3> segments_;
  std::vector<ChangePoint> changes_;
  std::size_t added_ = 0;  // keyframes so far
};

// The robust fused mean and its standard error of estimates with sigmas (Student-t with
// `dof` degrees of freedom, iteratively reweighted; docs/DRIVE.md section 2).
struct FusedEstimate {
  double mean = 0, sigma = 0;
};
FusedEstimate robust_fusion(const std::vector<double>& values, const std::vector<double>& sigmas, double dof);

}  // namespace flowcalib
