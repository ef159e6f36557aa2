#pragma once
// How far one cue's reading of one axis strays from the truth: a bias and a variance
// s^2 / W + f^2 that falls with the weight W of the evidence down to a floor f (turning
// slip, body roll and pitch, ground camber). Fit on the training split by maximum
// likelihood.
#include <cstddef>
#include <vector>

namespace flowcalib::motion_geometry {

struct NoiseModel {
  double bias = 0;  // degrees
  double s = 1;     // degrees * sqrt(unit of W)
  double floor = 0.1;
  bool fitted = false;
  [[nodiscard]] double variance(double weight) const { return s * s / weight + floor * floor; }
};

// How a residual counts in the fit. capped: each at most 25 variances (one bad sample does
// not set the scale; but the many large residuals of weak evidence are then nearly free,
// and the variance ends up too small for them). gaussian: the plain likelihood, so weak
// evidence is given the variance its residuals have.
enum class NoiseFit { Capped, Gaussian };

// The fewest readings a noise model is fitted from; with fewer it stays unfitted and the
// cue is not used on that axis.
constexpr std::size_t kMinNoiseSamples = 5;

// The fewest readings a reference is refitted from (refit_references): a median of three
// outvotes one bad keyframe.
constexpr std::size_t kMinReferenceSamples = 3;

// The median of `values` (not empty); the middle one above it for an even count.
double median(std::vector<double> values);

// `residuals` are reading - truth (degrees), `weights` their evidence weights (> 0).
NoiseModel fit_noise_model(const std::vector<double>& residuals, const std::vector<double>& weights, NoiseFit fit);

}  // namespace flowcalib::motion_geometry
