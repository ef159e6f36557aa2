#include <cmath>

#include "flowcalib/nn.hpp"

namespace flowcalib::nn {

Linear::Linear(int in, int out, Rng& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  const auto draw = [&](Tensor& t, Eigen::Index rows, Eigen::Index cols) {
    t.resize(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j)
      for (Eigen::Index i = 0; i < rows; ++i) t(i, j) = static_cast<float>(rng.uniform(-bound, bound));
  };
  draw(weight_.value, out, in);
  draw(bias_.value, out, 1);
  weight_.grad = Tensor::Zero(out, in);
  bias_.grad = Tensor::Zero(out, 1);
}

void Linear::set_blocks(int blocks) {
  blocks_.resize(static_cast<std::size_t>(blocks));
  for (auto& b : blocks_) {
    b.dw = Tensor::Zero(weight_.value.rows(), weight_.value.cols());
    b.db = Tensor::Zero(bias_.value.rows(), 1);
  }
}

const Tensor& Linear::forward(ConstView x, int block) {
  auto& b = blocks_[static_cast<std::size_t>(block)];
  b.x = x.data();
  b.cols = x.cols();
  b.y.resize(weight_.value.rows(), x.cols());
  b.y.colwise() = bias_.value.col(0);  // then y += W x: one pass fewer than adding b after
  gemm(false, false, 1.0F, ConstView(weight_.value.data(), weight_.value.rows(), weight_.value.cols()), x, 1.0F, b.y);
  return b.y;
}

const Tensor& Linear::backward(ConstView dy, int block, bool need_dx) {
  auto& b = blocks_[static_cast<std::size_t>(block)];
  const ConstView x(b.x, weight_.value.cols(), b.cols);
  gemm(false, true, 1.0F, dy, x, 1.0F, b.dw);  // dW += dy x^T
  b.db.col(0) += dy.rowwise().sum();
  if (need_dx) {
    b.dx.resize(x.rows(), x.cols());
    gemm(true, false, 1.0F, ConstView(weight_.value.data(), weight_.value.rows(), weight_.value.cols()), dy, 0.0F,
         b.dx);
  }
  return b.dx;
}

void Linear::reduce_gradients() {
  for (auto& b : blocks_) {
    weight_.grad += b.dw;
    bias_.grad += b.db;
    b.dw.setZero();
    b.db.setZero();
  }
}

const Tensor& ReLU::forward(ConstView x, int block) {
  auto& b = blocks_[static_cast<std::size_t>(block)];
  b.y = x.cwiseMax(0.0F);
  return b.y;
}

const Tensor& ReLU::backward(ConstView dy, int block, bool /*need_dx*/) {
  auto& b = blocks_[static_cast<std::size_t>(block)];
  b.dx.resize(dy.rows(), dy.cols());
  const float* y = b.y.data();
  const float* g = dy.data();
  float* dx = b.dx.data();
  for (Eigen::Index i = 0; i < dy.size(); ++i) dx[i] = y[i] > 0.0F ? g[i] : 0.0F;
  return b.dx;
}

}  // namespace flowcalib::nn
