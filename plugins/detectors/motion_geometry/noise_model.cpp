#include "noise_model.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace flowcalib::motion_geometry {

double median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

NoiseModel fit_noise_model(const std::vector<double>& residuals, const std::vector<double>& weights, NoiseFit fit) {
  const double cap = fit == NoiseFit::Capped ? 25.0 : INFINITY;
  NoiseModel m;
  if (residuals.size() < kMinNoiseSamples) return m;
  m.bias = median(residuals);
  double best = INFINITY;
  for (int i = 0; i <= 40; ++i) {
    const double s = std::pow(10.0, -3.0 + 0.1 * i);
    for (int j = -1; j <= 35; ++j) {
      const double f = j < 0 ? 0.0 : std::pow(10.0, -3.0 + 0.1 * j);
      double nll = 0;
      for (std::size_t k = 0; k < residuals.size(); ++k) {
        const double var = s * s / weights[k] + f * f;
        const double r = residuals[k] - m.bias;
        nll += std::log(var) + std::min(r * r / var, cap);
      }
      if (nll < best) best = nll, m.s = s, m.floor = f;
    }
  }
  m.fitted = true;
  return m;
}

}  // namespace flowcalib::motion_geometry
