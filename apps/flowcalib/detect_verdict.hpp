#pragma once
// What `flowcalib detect` concludes of one drive: the drive stage's last state per axis, its
// change points, why an axis stayed unobservable, and the corrected sensor -> vehicle
// calibration; as the text it prints and as the drive's entry of verdict.json (README,
// "Reading a verdict").
#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "flowcalib/geometry/axis_frame.hpp"
#include "flowcalib/runner/drive_eval.hpp"

namespace flowcalib::cli {

// Of one drive's keyframes, how many each cue had evidence in (motion_cues.hpp: translation,
// rotation axis, ground), or none known (`known` false: a detector without the cue block).
struct CueCounts {
  bool known = false;
  int keyframes = 0;
  std::array<int, 3> with_evidence = {0, 0, 0};
};

struct DriveVerdict {
  const DriveOutcome* outcome = nullptr;
  AxisFrame frame = AxisFrame::Vehicle;
  Eigen::Isometry3d published = Eigen::Isometry3d::Identity(), corrected = Eigen::Isometry3d::Identity();
  std::array<double, 3> correction_deg = {0, 0, 0};  // undone about `frame`'s axes: the axes decided misaligned
  std::vector<std::string> misaligned_axes;
  std::array<std::string, 3> unobservable_because;  // for the axes the stage left unobservable
};

DriveVerdict judge_drive(const DriveOutcome& outcome, const Eigen::Isometry3d& extrinsic, AxisFrame frame, const CueCounts& cues);

std::string verdict_text(const DriveVerdict& v, double threshold);
nlohmann::ordered_json verdict_json(const DriveVerdict& v, double threshold);

// A calibration as x,y,z (m), roll,pitch,yaw (deg) with R = Rz(yaw) Ry(pitch) Rx(roll), as
// extrinsic.txt has it (log_folder.hpp), and its quaternion w, x, y, z.
nlohmann::ordered_json calibration_json(const Eigen::Isometry3d& extrinsic);

}  // namespace flowcalib::cli
