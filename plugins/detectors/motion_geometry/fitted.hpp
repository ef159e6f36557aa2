#pragma once
// What motion_geometry fits (the noise of each cue on each axis and the four decision
// thresholds), kept as the variant's model.fcm so a later run or `model: PATH` reuses it: a
// detector fitted on one dataset can be tested on another.
#include <array>
#include <filesystem>

#include "calibration.hpp"
#include "noise_model.hpp"

namespace flowcalib::motion_geometry {

constexpr const char* kCueNames[3] = {"translation", "rotation_axis", "ground"};

struct Fitted {
  NoiseModel noise[3][3];                                    // [cue][axis]
  std::array<double, 4> thresholds = {0.5, 0.5, 0.5, 0.5};  // roll, pitch, yaw, global
  std::array<bool, 3> use_cue = {true, true, true};          // the cues it was fitted with
  std::array<double, 3> sigma_scale = {1, 1, 1};             // per axis (calibrate; else 1)
  std::array<Platt, 4> platt;                                // roll, pitch, yaw, global (calibrate; else identity)
};

void save_fitted(const std::filesystem::path& file, const Fitted& fitted);
// An Error naming the file when it is not a motion_geometry model of this version.
Fitted load_fitted(const std::filesystem::path& file);

}  // namespace flowcalib::motion_geometry
