#include <cmath>

#include "dense.hpp"
#include "flowcalib/nn/nn.hpp"
#include "simd.hpp"

namespace flowcalib::nn {
namespace {

FLOWCALIB_SIMD_CLONES void relu(const float* __restrict x, float* __restrict y, long n) {
  for (long i = 0; i < n; ++i) y[i] = x[i] > 0.0F ? x[i] : 0.0F;
}

// g = d(loss)/dy becomes d(loss)/dz, zero where the ReLU cut, in place.
FLOWCALIB_SIMD_CLONES void relu_gradient(const float* __restrict y, float* __restrict g, long n) {
  for (long i = 0; i < n; ++i) g[i] = y[i] > 0.0F ? g[i] : 0.0F;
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
  const ConstView w(weight_.value.data(), weight_.value.rows(), weight_.value.cols());
  affine(w, bias_.value.data(), x, relu_, View(b.y.data(), b.y.rows(), b.y.cols()));
  // Every block's forward ends before any backward begins, and the weights stay as they are
  // until then: block 0 packs W^T once for all of them.
  if (block == 0) dense::pack_transposed(w, transposed_);
  return b.y;
}

void Linear::backward(Gradient& grad, int block, int worker, bool need_dx) {
  const auto& b = blocks_[static_cast<std::size_t>(block)];
  auto& w = workers_[static_cast<std::size_t>(worker)];
  const ConstView x(b.x, weight_.value.cols(), b.cols);
  View dz = grad.current();  // d(loss)/dy, and after the ReLU's mask the gradient before it
  const ConstView weight(weight_.value.data(), weight_.value.rows(), weight_.value.cols());
  dense::gradients(weight, transposed_, dz, relu_ ? b.y.data() : nullptr, x, View(w.dw.data(), w.dw.rows(), w.dw.cols()),
                   w.db.data(), need_dx ? grad.spare(x.rows(), x.cols()) : View(nullptr, 0, 0));
  if (need_dx) grad.flip();
}

void Linear::reduce_gradients(int task, int tasks) {
  const auto reduce = [&](Tensor& sum, Tensor Worker::*partial) {
    const auto [begin, end] = block_range(sum.size(), tasks, task);
    auto total = sum.reshaped().segment(begin, end - begin);
    for (auto& w : workers_) {
      auto part = (w.*partial).reshaped().segment(begin, end - begin);
      total += part;
      part.setZero();
    }
  };
  reduce(weight_.grad, &Worker::dw);
  reduce(bias_.grad, &Worker::db);
}

void ReLU::set_blocks(int blocks, int /*workers*/) { y_.resize(static_cast<std::size_t>(blocks)); }

const Tensor& ReLU::forward(ConstView x, int block) {
  auto& y = y_[static_cast<std::size_t>(block)];
  y.resize(x.rows(), x.cols());
  relu(x.data(), y.data(), x.size());
  return y;
}

void ReLU::backward(Gradient& grad, int block, int /*worker*/, bool /*need_dx*/) {
  View g = grad.current();
  relu_gradient(y_[static_cast<std::size_t>(block)].data(), g.data(), g.size());
}

View Gradient::spare(Eigen::Index rows, Eigen::Index cols) {
  auto& b = buffers_[1 - side_];
  if (b.size() < rows * cols) b.resize(rows * cols);
  spare_rows_ = rows, spare_cols_ = cols;
  return {b.data(), rows, cols};
}

void Gradient::flip() {
  side_ = 1 - side_;
  rows_ = spare_rows_, cols_ = spare_cols_;
}

void Gradient::assign(const ConstView& g) {
  spare(g.rows(), g.cols()) = g;
  flip();
}

}  // namespace flowcalib::nn
