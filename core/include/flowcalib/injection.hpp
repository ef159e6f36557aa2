#pragma once
// Fault injection (paper III-A, Eq. 1; DESIGN.md section 6): one rotation per sample about
// the vehicle axes, R_e = Rz(yaw) Ry(pitch) Rx(roll), applied to every sweep of the sample.
#include <array>
#include <string>
#include <vector>

#include "flowcalib/params.hpp"
#include "flowcalib/rng.hpp"
#include "flowcalib/types.hpp"

namespace flowcalib {

// The axis combinations in the order of `InjectionOptions::mix`.
inline constexpr std::array<const char*, 8> kCombinations = {
    "aligned", "roll", "pitch", "yaw", "roll+pitch", "roll+yaw", "pitch+yaw", "roll+pitch+yaw"};

struct InjectionOptions {
  // Relative weights of the combinations: the paper's evaluation set by default.
  std::vector<double> mix = {714, 112, 93, 117, 100, 109, 101, 321};
  double min_deg = 0.5;          // a perturbed axis: |angle| ~ U[min, max], random sign
  double max_deg = 5.0;
  double aligned_max_deg = 0.4;  // an unperturbed axis: angle ~ U[-a, a]
  // false: each sample draws its combination from the weights; true: each split holds the
  // combinations in the weights' proportions exactly (exact_combinations).
  bool exact_mix = false;
};

InjectionOptions injection_options(const Params& params);
std::vector<ParamSpec> injection_param_specs();

// A combination drawn from the mix's weights, then its angles.
SampleTruth draw_injection(const InjectionOptions& options, Rng& rng);
// The angles of a given combination (an index into kCombinations).
SampleTruth draw_injection(const InjectionOptions& options, std::size_t combination, Rng& rng);
// n combinations in the mix's proportions (largest remainder: the weights themselves when
// they sum to n), in an order shuffled by rng.
std::vector<std::size_t> exact_combinations(const InjectionOptions& options, std::size_t n, Rng& rng);
Eigen::Matrix3d injection_rotation(const SampleTruth& truth);
std::string combination_name(const SampleTruth& truth);  // one of kCombinations
// aligned, or by the largest |angle|: hard (0.5, 1], medium (1, 2], easy (2, 5] degrees.
std::string severity_name(const SampleTruth& truth);

}  // namespace flowcalib
