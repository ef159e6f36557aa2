#pragma once
#include <catch2/catch.hpp>

#include "flowcalib/nn/nn.hpp"

namespace flowcalib::test {

using nn::Sequential;
using nn::Tensor;

inline Tensor random_tensor(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  Tensor t(rows, cols);
  for (Eigen::Index i = 0; i < t.size(); ++i) t.data()[i] = static_cast<float>(rng.uniform(-1, 1));
  return t;
}

// loss = sum(weights .* net(x)): its gradient with respect to the output is `weights`.
inline double weighted_loss(Sequential& net, const Tensor& x, const Tensor& weights, ThreadPool& pool) {
  return static_cast<double>((net.forward(x, pool).array() * weights.array()).sum());
}

// Compares backward's gradients of every parameter and of the input with central
// differences, at every `stride`-th entry.
inline void check_gradients(Sequential& net, Tensor x, ThreadPool& pool, Eigen::Index stride = 1) {
  Rng rng(7);
  const Tensor& out = net.forward(x, pool);
  const Tensor weights = random_tensor(out.rows(), out.cols(), rng);
  net.zero_grad();
  net.forward(x, pool);
  const Tensor dx = net.backward(weights, pool, true);
  const double eps = 1e-3;
  const auto compare = [&](float& value, double analytic) {
    const float saved = value;
    value = static_cast<float>(saved + eps);
    const double up = weighted_loss(net, x, weights, pool);
    value = static_cast<float>(saved - eps);
    const double down = weighted_loss(net, x, weights, pool);
    value = saved;
    const double numeric = (up - down) / (2 * eps);
    CHECK(analytic == Approx(numeric).margin(2e-3).epsilon(1e-2));
  };
  for (auto* p : net.parameters())
    for (Eigen::Index i = 0; i < p->value.size(); i += 3 * stride) compare(p->value.data()[i], p->grad.data()[i]);
  for (Eigen::Index i = 0; i < x.size(); i += stride) compare(x.data()[i], dx.data()[i]);
}

}  // namespace flowcalib::test
