#include <cmath>

#include "flowcalib/nn.hpp"
#include "simd.hpp"

namespace flowcalib::nn {
namespace {

FLOWCALIB_SIMD_CLONES void relu(const float* __restrict x, float* __restrict y, long n) {
  for (long i = 0; i < n; ++i) y[i] = x[i] > 0.0F ? x[i] : 0.0F;
}

FLOWCALIB_SIMD_CLONES void relu_in_place(float* __restrict y, long n) {
  for (long i = 0; i < n; ++i) y[i] = y[i] > 0.0F ? y[i] : 0.0F;
}

FLOWCALIB_SIMD_CLONES void relu_gradient(const float* __restrict y, const float* __restrict dy, float* __restrict dx,
                                         long n) {
  for (long i = 0; i < n; ++i) dx[i] = y[i] > 0.0F ? dy[i] : 0.0F;
}

FLOWCALIB_SIMD_CLONES void fill_columns(const float* __restrict b, float* __restrict y, long rows, long cols) {
  for (long j = 0; j < cols; ++j)
    for (long i = 0; i < rows; ++i) y[j * rows + i] = b[i];
}

FLOWCALIB_SIMD_CLONES void add_row_sums(const float* __restrict dy, float* __restrict db, long rows, long cols) {
  for (long j = 0; j < cols; ++j)
    for (long i = 0; i < rows; ++i) db[i] += dy[j * rows + i];
}

}  // namespace

Linear::Linear(int in, int out, Rng& rng, bool relu) : relu_(relu) {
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

void Linear::set_blocks(int blocks, int workers) {
  blocks_.resize(static_cast<std::size_t>(blocks));
  workers_.resize(static_cast<std::size_t>(workers));
  for (auto& w : workers_) {
    w.dw = Tensor::Zero(weight_.value.rows(), weight_.value.cols());
    w.db = Tensor::Zero(bias_.value.rows(), 1);
  }
}

const Tensor& Linear::forward(ConstView x, int block) {
  auto& b = blocks_[static_cast<std::size_t>(block)];
  b.x = x.data();
  b.cols = x.cols();
  b.y.resize(weight_.value.rows(), x.cols());
  fill_columns(bias_.value.data(), b.y.data(), b.y.rows(), b.y.cols());  // then y += W x: a pass fewer than adding b after
  gemm(false, false, 1.0F, ConstView(weight_.value.data(), weight_.value.rows(), weight_.value.cols()), x, 1.0F, b.y);
  if (relu_) relu_in_place(b.y.data(), b.y.size());
  return b.y;
}

const Tensor& Linear::backward(ConstView dy, int block, int worker, bool need_dx) {
  const auto& b = blocks_[static_cast<std::size_t>(block)];
  auto& w = workers_[static_cast<std::size_t>(worker)];
  const ConstView x(b.x, weight_.value.cols(), b.cols);
  if (relu_) {
    w.dz.resize(dy.rows(), dy.cols());
    relu_gradient(b.y.data(), dy.data(), w.dz.data(), dy.size());
  }
  const ConstView dz = relu_ ? ConstView(w.dz.data(), w.dz.rows(), w.dz.cols()) : dy;  // before the ReLU
  gemm(false, true, 1.0F, dz, x, 1.0F, w.dw);  // dW += dz x^T
  add_row_sums(dz.data(), w.db.data(), dz.rows(), dz.cols());
  if (need_dx) {
    w.dx.resize(x.rows(), x.cols());
    gemm(true, false, 1.0F, ConstView(weight_.value.data(), weight_.value.rows(), weight_.value.cols()), dz, 0.0F,
         w.dx);
  }
  return w.dx;
}

void Linear::reduce_gradients() {
  for (auto& w : workers_) {
    weight_.grad += w.dw;
    bias_.grad += w.db;
    w.dw.setZero();
    w.db.setZero();
  }
}

void ReLU::set_blocks(int blocks, int workers) {
  y_.resize(static_cast<std::size_t>(blocks));
  dx_.resize(static_cast<std::size_t>(workers));
}

const Tensor& ReLU::forward(ConstView x, int block) {
  auto& y = y_[static_cast<std::size_t>(block)];
  y.resize(x.rows(), x.cols());
  relu(x.data(), y.data(), x.size());
  return y;
}

const Tensor& ReLU::backward(ConstView dy, int block, int worker, bool /*need_dx*/) {
  const auto& y = y_[static_cast<std::size_t>(block)];
  auto& dx = dx_[static_cast<std::size_t>(worker)];
  dx.resize(dy.rows(), dy.cols());
  relu_gradient(y.data(), dy.data(), dx.data(), dy.size());
  return dx;
}

}  // namespace flowcalib::nn
