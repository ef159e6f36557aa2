#pragma once
// The options of the drive stage (runner/include/flowcalib/drive_monitor.hpp, docs/DRIVE.md),
// in core so that experiment files are checked without the runner.
#include <string>
#include <vector>

#include "flowcalib/config/params.hpp"

namespace flowcalib {

// How the drive stage finds a knock in an axis's estimates (docs/DRIVE.md section 4): a
// generalised likelihood ratio over the shift's start and size, or Page's CUSUM of a shift
// of change_deg. Probabilities always take the CUSUM.
enum class ChangeDetector { Glr, Cusum };

// The `drive` section of an experiment (README: experiment files).
struct DriveOptions {
  double aligned_max_deg = 0.4;     // H0 of an axis: |angle| <= this (the protocol's aligned)
  double misaligned_min_deg = 0.5;  // H1: |angle| >= this (the protocol's smallest error)
  double false_alarm = 0.01;        // alpha: the test's chance of calling an aligned axis misaligned
  double miss = 0.01;               // beta: its chance of calling a misaligned axis aligned
  double tail_dof = 4;              // Student-t degrees of freedom of the fusion's weights
  double evidence_weight = 1.0;     // probabilities: the share of a keyframe's log-odds counted
  ChangeDetector change_detector = ChangeDetector::Glr;
  double change_deg = 0.5;          // the smallest knock the change detector looks for
  double change_threshold = 20;     // CUSUM alarm level (log-likelihood ratio): 7 clipped keyframes
  double change_clip = 3;           // one keyframe adds at most this to the CUSUM
  int change_min_keyframes = 4;     // evidence in a segment before it decides or watches for a change
  std::string calibration;          // a drive_model.yaml to take instead of fitting one ("" none)
  void validate() const;            // an Error "KEY: what is wrong" for the first broken constraint
};
DriveOptions drive_options(const Params& params);
std::vector<ParamSpec> drive_param_specs();

}  // namespace flowcalib
