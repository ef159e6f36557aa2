#pragma once
// Fault injection (paper III-A, Eq. 1; docs/PROTOCOL.md section 3): one rotation per sample,
// R = Rz(yaw) Ry(pitch) Rx(roll) about the axes of the vehicle or of the LiDAR, applied to
// every sweep of the sample.
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "flowcalib/config/params.hpp"
#include "flowcalib/geometry/types.hpp"
#include "flowcalib/util/rng.hpp"

namespace flowcalib {

// How a sample's perturbed axes draw their |angle| ~ U[min_deg, max_deg]: each its own
// (per_axis), or one shared by all of them (per_sample, Eq. 1's single alpha_err), the
// signs independent either way.
enum class Magnitude { PerAxis, PerSample };

struct InjectionOptions {
  // Relative weights of the combinations: the paper's evaluation set by default.
  std::vector<double> mix = {714, 112, 93, 117, 100, 109, 101, 321};
  double min_deg = 0.5;          // a perturbed axis: |angle| ~ U[min, max], random sign
  double max_deg = 5.0;
  double aligned_max_deg = 0.4;  // an unperturbed axis: angle ~ U[-a, a]
  // false: each sample draws its combination from the weights; true: each split holds the
  // combinations in the weights' proportions exactly (exact_combinations).
  bool exact_mix = false;
  AxisFrame frame = AxisFrame::Vehicle;  // the axes the angles are about
  Magnitude magnitude = Magnitude::PerAxis;
  void validate() const;  // an Error "KEY: what is wrong" for the first broken constraint
};

// Where the injected rotation acts, in vehicle coordinates: about `axes` (column a: the
// axis of angle a) through `pivot`.
struct InjectionFrame {
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
};
// vehicle: the vehicle's axes through its origin. lidar: the sensor's axes (the extrinsic's
// rotation) through the sensor's origin, as Eq. 1 rotates the points in the sensor frame.
InjectionFrame injection_frame(AxisFrame frame, const Eigen::Isometry3d& extrinsic);

InjectionOptions injection_options(const Params& params);
std::vector<ParamSpec> injection_param_specs();

// A combination drawn from the mix's weights, then its angles.
SampleTruth draw_injection(const InjectionOptions& options, Rng& rng);
// The angles of a given combination (an index into kCombinations).
SampleTruth draw_injection(const InjectionOptions& options, std::size_t combination, Rng& rng);
// n combinations in the mix's proportions (largest remainder: the weights themselves when
// they sum to n), in an order shuffled by rng.
std::vector<std::size_t> exact_combinations(const InjectionOptions& options, std::size_t n, Rng& rng);
// R = Rz(yaw) Ry(pitch) Rx(roll) of the truth's angles, about the truth's own axes.
Eigen::Matrix3d injection_rotation(const SampleTruth& truth);
// The vehicle-frame points as the miscalibrated sensor perceives them:
// p' = pivot + A R A^T (p - pivot), with A and pivot from `frame`.
Eigen::Isometry3d injection_transform(const SampleTruth& truth, const InjectionFrame& frame);

// evaluation.mode (docs/PROTOCOL.md section 7): keyframe, each sample its own error (the
// paper's); drive, each test scene one error held for the whole scene; knock, each test
// scene starts aligned and takes its error at a random time in its middle half.
enum class EvaluationMode { Keyframe, Drive, Knock };
inline const std::vector<std::pair<EvaluationMode, std::string>>& evaluation_mode_names() {
  static const std::vector<std::pair<EvaluationMode, std::string>> names = {
      {EvaluationMode::Keyframe, "keyframe"}, {EvaluationMode::Drive, "drive"}, {EvaluationMode::Knock, "knock"}};
  return names;
}
EvaluationMode evaluation_mode(const std::string& name);  // an Error naming the value otherwise

// A scene's error over time: `before` until knock_time (seconds from the scene's first
// sweep), `after` from then on; infinite knock_time: one error throughout.
struct DriveTruth {
  SampleTruth before, after;
  double knock_time = std::numeric_limits<double>::infinity();
  [[nodiscard]] const SampleTruth& at(double t) const { return t < knock_time ? before : after; }
};
// drive: `combination` (or one drawn from the mix) throughout. knock: aligned, then at
// U[duration/4, 3 duration/4] the combination's angles on its perturbed axes (the others
// keep theirs); an aligned draw is a drive with no knock, a control.
DriveTruth draw_drive_truth(const InjectionOptions& options, EvaluationMode mode, std::optional<std::size_t> combination,
                            double duration, Rng& rng);  // one of kCombinations

}  // namespace flowcalib
