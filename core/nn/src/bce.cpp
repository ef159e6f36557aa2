#include <cmath>

#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::nn {
namespace {

// log(1 + e^z) without overflow.
double softplus(double z) { return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z)); }

}  // namespace

double bce_with_logits(const Tensor& logits, const Tensor& targets, const Eigen::VectorXf& pos_weight, Tensor* grad) {
  if (targets.rows() != logits.rows() || targets.cols() != logits.cols())
    throw Error("nn::bce_with_logits: targets of another shape than the logits");
  if (pos_weight.size() != logits.rows()) throw Error("nn::bce_with_logits: one positive weight per row is needed");
  if (logits.size() == 0) throw Error("nn::bce_with_logits: no logits");
  const double n = static_cast<double>(logits.size());
  if (grad) grad->resize(logits.rows(), logits.cols());
  double loss = 0;
  for (Eigen::Index j = 0; j < logits.cols(); ++j)
    for (Eigen::Index r = 0; r < logits.rows(); ++r) {
      const double z = logits(r, j), y = targets(r, j), w = pos_weight[r];
      // -log s(z) = softplus(-z), -log(1 - s(z)) = softplus(z)
      loss += w * y * softplus(-z) + (1 - y) * softplus(z);
      if (grad) {
        const double s = 1 / (1 + std::exp(-z));
        (*grad)(r, j) = static_cast<float>((w * y * (s - 1) + (1 - y) * s) / n);
      }
    }
  return loss / n;
}

}  // namespace flowcalib::nn
