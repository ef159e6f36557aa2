#pragma once
// The analytic cues of a miscalibrated sensor R_e in a sample's flow (docs/PROTOCOL.md section 1).
// A static point's motion (R, t) is seen as R' = R_e R R_e^T, t' = R_e t. For a car on a
// circular arc, t = -|t| R^(1/2) e_x, hence R_e e_x = -R'^(-1/2) t' / |t'|:
//   translation cue -> yaw, pitch   (any motion; weight |t'|^2)
//   rotation axis   -> roll, pitch  (only while turning: R_e e_z is the perceived yaw axis;
//                                    weight theta^2)
//   ground normal   -> roll, pitch  (R_e n_ground, a relative cue: compared with a learned
//                                    reference, never with "level")
// A straight drive cannot observe roll from motion: roll leaves e_x in place.
#include <array>
#include <string>
#include <vector>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

enum Cue : int { kTranslation = 0, kRotationAxis = 1, kGround = 2 };
// Which axes (roll, pitch, yaw) each cue reads, as above.
inline constexpr bool kCueReadsAxis[3][3] = {{false, true, true}, {true, true, false}, {true, true, false}};

// One cue's reading of the angles (degrees) and the weight of its evidence; axes a cue does
// not see have weight 0.
struct CueReading {
  std::array<double, 3> angle_deg = {0, 0, 0};
  double weight = 0;  // translation: sum |t'|^2 (m^2); rotation axis: sum theta^2 (rad^2); ground: frames
};

struct CueOptions {
  double min_translation = 0.2;    // m per step, for the translation cue
  double min_rotation_deg = 0.5;   // per step, for the rotation-axis cue
  int fit_iterations = 4;          // robust re-weighting rounds of the rigid fit
  void validate() const;           // an Error "KEY: what is wrong" for an option out of range
};

std::array<CueReading, 3> read_cues(const DetectorSample& sample, const CueOptions& options);

// The cues as the `motion_cues` feature block (1 x 9) and back: per cue its two angles
// (translation: pitch, yaw; rotation axis and ground: roll, pitch) and its weight. A
// detector that reads the block needs no flow in memory.
inline constexpr int kCueBlockSize = 9;
Eigen::RowVectorXf cue_block(const std::array<CueReading, 3>& cues);
// An Error naming the block's shape unless it is 1 x 9.
std::array<CueReading, 3> cues_from_block(const Eigen::MatrixXf& block);

}  // namespace flowcalib
