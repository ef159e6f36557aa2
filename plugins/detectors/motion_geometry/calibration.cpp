#include "calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace flowcalib::motion_geometry {
namespace {

constexpr double kClip = 1e-9;
double logit(double p) {
  p = std::clamp(p, kClip, 1 - kClip);
  return std::log(p / (1 - p));
}
double sigmoid(double x) { return 1 / (1 + std::exp(-x)); }

}  // namespace

double Platt::apply(double p) const { return a == 1 && b == 0 ? p : sigmoid(a * logit(p) + b); }  // the identity exactly

Platt fit_platt(const std::vector<double>& probabilities, const std::vector<bool>& labels) {
  const auto positives = std::count(labels.begin(), labels.end(), true);
  if (probabilities.size() < 10 || positives == 0 || positives == static_cast<long>(labels.size())) return {};
  std::vector<double> x(probabilities.size());
  std::transform(probabilities.begin(), probabilities.end(), x.begin(), logit);
  constexpr double kRidge = 1e-2;  // on (a - 1) and b: toward the identity
  const auto loss = [&](const Platt& m) {  // negative log likelihood, stable in the tails
    double sum = 0.5 * kRidge * ((m.a - 1) * (m.a - 1) + m.b * m.b);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double z = m.a * x[i] + m.b;
      sum += (z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z))) - (labels[i] ? z : 0.0);
    }
    return sum;
  };
  Platt m;
  double current = loss(m);
  for (int iteration = 0; iteration < 100; ++iteration) {
    double ga = kRidge * (m.a - 1), gb = kRidge * m.b, haa = kRidge, hab = 0, hbb = kRidge;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double q = sigmoid(m.a * x[i] + m.b), r = q - (labels[i] ? 1.0 : 0.0), w = q * (1 - q);
      ga += r * x[i], gb += r;
      haa += w * x[i] * x[i], hab += w * x[i], hbb += w;
    }
    const double det = haa * hbb - hab * hab;
    if (!(det > 0)) break;
    const double da = (hbb * ga - hab * gb) / det, db = (haa * gb - hab * ga) / det;
    double step = 1;  // Newton's step, halved until the loss falls
    Platt next{m.a - da, m.b - db};
    while (loss(next) > current && step > 1e-6) step /= 2, next = {m.a - step * da, m.b - step * db};
    const double improved = loss(next);
    if (!(improved <= current)) break;
    const bool converged = current - improved < 1e-10 * (1 + current);
    m = next, current = improved;
    if (converged) break;
  }
  return m;
}

double fit_sigma_scale(const std::vector<double>& z) {
  if (z.size() < 10) return 1;
  const double mean = std::accumulate(z.begin(), z.end(), 0.0) / static_cast<double>(z.size());
  double sum = 0;
  for (const double v : z) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / static_cast<double>(z.size() - 1));
}

}  // namespace flowcalib::motion_geometry
