#pragma once
// Making motion_geometry's sigmas and probabilities mean what they say (ours, beyond the
// paper): a scale per axis so that error / sigma has a standard deviation of 1, then Platt
// scaling of each probability, both fit on a held-out split.
#include <vector>

namespace flowcalib::motion_geometry {

// P' = sigmoid(a logit(P) + b); the identity by default.
struct Platt {
  double a = 1, b = 0;
  [[nodiscard]] double apply(double p) const;
};

// Maximum likelihood of the labels given a logit(P) + b (Newton's method, a light ridge so
// that separable labels give finite weights). The identity with fewer than 10 samples or
// one class.
Platt fit_platt(const std::vector<double>& probabilities, const std::vector<bool>& labels);

// The standard deviation of `normalised_errors` (error / sigma): what multiplies sigma so
// that they have a standard deviation of 1. 1 with fewer than 10 errors.
double fit_sigma_scale(const std::vector<double>& normalised_errors);

}  // namespace flowcalib::motion_geometry
