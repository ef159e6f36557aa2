// The layers that see a whole batch at once: BatchNorm1d and PointNet's pooling. Both cut
// the columns into one range per thread; sums are kept per range and added in range
// order, so a thread count gives the same numbers on every run.
#include <utility>

#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"
#include "simd.hpp"

namespace flowcalib::nn {
namespace {

// Runs fn(begin, end, task) over `cols` columns cut into one range per thread.
template <class F>
void over_columns(ThreadPool* pool, Eigen::Index cols, const F& fn) {
  const int tasks = pool ? static_cast<int>(std::min<Eigen::Index>(pool->threads(), std::max<Eigen::Index>(cols, 1))) : 1;
  const auto run = [&](int t) {
    const auto [begin, end] = block_range(cols, tasks, t);
    fn(begin, end, t);
  };
  if (pool && tasks > 1) pool->run(tasks, run);
  else run(0);
}

// Columns [0, cols) of the backward pass: dz = dy where the output was kept (all of it
// without the ReLU), with the row sums of dz and dz x^ added to s_dz and s_dzx.
FLOWCALIB_SIMD_CLONES void bn_backward_sums(const float* __restrict x, const float* __restrict y, const float* __restrict dy,
                                            float* __restrict dz, const float* __restrict mean, const float* __restrict inv,
                                            float* __restrict s_dz, float* __restrict s_dzx, long rows, long cols, bool relu) {
  for (long j = 0; j < cols; ++j)
    for (long r = 0; r < rows; ++r) {
      const long k = j * rows + r;
      const float d = relu && y[k] <= 0.0F ? 0.0F : dy[k];
      dz[k] = d;
      s_dz[r] += d;
      s_dzx[r] += d * (x[k] - mean[r]) * inv[r];
    }
}

FLOWCALIB_SIMD_CLONES void bn_backward_dx(const float* __restrict x, const float* __restrict dz, float* __restrict dx,
                                          const float* __restrict mean, const float* __restrict inv, const float* __restrict scale,
                                          const float* __restrict mean_dz, const float* __restrict mean_dzx, long rows, long cols) {
  for (long j = 0; j < cols; ++j)
    for (long r = 0; r < rows; ++r) {
      const long k = j * rows + r;
      dx[k] = scale[r] * (dz[k] - mean_dz[r] - (x[k] - mean[r]) * inv[r] * mean_dzx[r]);
    }
}

}  // namespace

BatchNorm::BatchNorm(int features, bool relu, float momentum, float eps) : relu_(relu), momentum_(momentum), eps_(eps) {
  gamma_.value = Tensor::Ones(features, 1);
  beta_.value = Tensor::Zero(features, 1);
  gamma_.grad = Tensor::Zero(features, 1);
  beta_.grad = Tensor::Zero(features, 1);
  running_mean_ = Tensor::Zero(features, 1);
  running_var_ = Tensor::Ones(features, 1);
}

// f(j, acc) adds column j's terms to acc (float, at most 256 columns before they go into
// the double partial).
template <class F>
Eigen::VectorXd BatchNorm::row_sums(Eigen::Index cols, const F& f) {
  const Eigen::Index rows = gamma_.value.rows();
  std::vector<Eigen::VectorXd> partial(static_cast<std::size_t>(pool_ ? pool_->threads() : 1), Eigen::VectorXd::Zero(rows));
  over_columns(pool_, cols, [&](Eigen::Index begin, Eigen::Index end, int t) {
    Eigen::VectorXf acc = Eigen::VectorXf::Zero(rows);
    auto& out = partial[static_cast<std::size_t>(t)];
    for (Eigen::Index j = begin; j < end; ++j) {
      f(j, acc.data());
      if ((j - begin) % 256 == 255) out += acc.cast<double>(), acc.setZero();
    }
    out += acc.cast<double>();
  });
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(rows);
  for (const auto& p : partial) sum += p;
  return sum;
}

const Tensor& BatchNorm::forward(ConstView x, int /*block*/) {
  const Eigen::Index rows = gamma_.value.rows();
  if (x.rows() != rows) throw Error("nn::BatchNorm: " + std::to_string(x.rows()) + " rows for " + std::to_string(rows) + " features");
  x_ = x.data();
  const float* X = x.data();
  const auto n = static_cast<double>(x.cols());
  if (training_) {
    if (x.cols() < 2) throw Error("nn::BatchNorm: training needs more than one value per feature");
    mean_ = (row_sums(x.cols(), [&](Eigen::Index j, float* acc) {
               for (Eigen::Index r = 0; r < rows; ++r) acc[r] += X[j * rows + r];
             }) / n).cast<float>();
    const float* m = mean_.data();
    const Eigen::VectorXd var = row_sums(x.cols(), [&](Eigen::Index j, float* acc) {
                                  for (Eigen::Index r = 0; r < rows; ++r) {
                                    const float d = X[j * rows + r] - m[r];
                                    acc[r] += d * d;
                                  }
                                }) / n;
    inv_std_ = (var.array() + eps_).rsqrt().cast<float>();
    running_mean_ = (1 - momentum_) * running_mean_ + momentum_ * mean_;
    running_var_ = (1 - momentum_) * running_var_ + momentum_ * (var * (n / (n - 1))).cast<float>();
  } else {
    mean_ = running_mean_;
    inv_std_ = (running_var_.array() + eps_).rsqrt();
  }
  const Eigen::VectorXf scale = gamma_.value.col(0).cwiseProduct(inv_std_);
  const Eigen::VectorXf shift = beta_.value.col(0) - mean_.cwiseProduct(scale);
  y_.resize(rows, x.cols());
  float* Y = y_.data();
  const float *a = scale.data(), *b = shift.data();
  over_columns(pool_, x.cols(), [&](Eigen::Index begin, Eigen::Index end, int) {
    for (Eigen::Index j = begin; j < end; ++j)
      for (Eigen::Index r = 0; r < rows; ++r) {
        const float v = X[j * rows + r] * a[r] + b[r];
        Y[j * rows + r] = relu_ && v < 0.0F ? 0.0F : v;
      }
  });
  return y_;
}

void BatchNorm::backward(Gradient& grad, int /*block*/, int /*worker*/, bool need_dx) {
  const ConstView dy = std::as_const(grad).current();
  const Eigen::Index rows = gamma_.value.rows(), cols = dy.cols();
  dz_.resize(rows, cols);
  const int tasks = pool_ ? pool_->threads() : 1;
  std::vector<Eigen::VectorXd> s_dz(static_cast<std::size_t>(tasks), Eigen::VectorXd::Zero(rows)), s_dzx = s_dz;
  over_columns(pool_, cols, [&](Eigen::Index begin, Eigen::Index end, int t) {
    Eigen::VectorXf a(rows), b(rows);
    for (Eigen::Index j = begin; j < end; j += 256) {  // float sums of 256 columns at most, then double
      const Eigen::Index k = j * rows, n = std::min<Eigen::Index>(256, end - j);
      a.setZero(), b.setZero();
      bn_backward_sums(x_ + k, y_.data() + k, dy.data() + k, dz_.data() + k, mean_.data(), inv_std_.data(), a.data(), b.data(),
                       rows, n, relu_);
      s_dz[static_cast<std::size_t>(t)] += a.cast<double>();
      s_dzx[static_cast<std::size_t>(t)] += b.cast<double>();
    }
  });
  Eigen::VectorXd sum_dz = Eigen::VectorXd::Zero(rows), sum_dzx = sum_dz;
  for (int t = 0; t < tasks; ++t) sum_dz += s_dz[static_cast<std::size_t>(t)], sum_dzx += s_dzx[static_cast<std::size_t>(t)];
  gamma_.grad += sum_dzx.cast<float>();
  beta_.grad += sum_dz.cast<float>();
  if (!need_dx) return;
  // In training the batch's mean and std depend on x too (Ioffe & Szegedy 2015):
  // dx = gamma / std (dz - mean(dz) - x^ mean(dz x^)).
  const Eigen::VectorXf scale = gamma_.value.col(0).cwiseProduct(inv_std_);
  const auto n = static_cast<double>(cols);
  const Eigen::VectorXf mean_dz = training_ ? Eigen::VectorXf((sum_dz / n).cast<float>()) : Eigen::VectorXf::Zero(rows);
  const Eigen::VectorXf mean_dzx = training_ ? Eigen::VectorXf((sum_dzx / n).cast<float>()) : Eigen::VectorXf::Zero(rows);
  float* dx = grad.spare(rows, cols).data();
  over_columns(pool_, cols, [&](Eigen::Index begin, Eigen::Index end, int) {
    const Eigen::Index k = begin * rows;
    bn_backward_dx(x_ + k, dz_.data() + k, dx + k, mean_.data(), inv_std_.data(), scale.data(), mean_dz.data(),
                   mean_dzx.data(), rows, end - begin);
  });
  grad.flip();
}

MaxMeanPool::MaxMeanPool(Eigen::Index points) : points_(points) {
  if (points < 1) throw Error("nn::MaxMeanPool: a sample needs at least one point");
}

const Tensor& MaxMeanPool::forward(ConstView x, int /*block*/) {
  if (x.cols() % points_ != 0)
    throw Error("nn::MaxMeanPool: " + std::to_string(x.cols()) + " columns are not samples of " + std::to_string(points_) + " points");
  const Eigen::Index channels = x.rows(), samples = x.cols() / points_;
  in_cols_ = x.cols();
  y_.resize(2 * channels, samples);
  argmax_.resize(channels, samples);
  over_columns(pool_, samples, [&](Eigen::Index begin, Eigen::Index end, int) {
    for (Eigen::Index s = begin; s < end; ++s) {
      Eigen::VectorXf best = x.col(s * points_), sum = Eigen::VectorXf::Zero(channels);
      argmax_.col(s).setConstant(s * points_);
      for (Eigen::Index j = s * points_; j < (s + 1) * points_; ++j) {  // column by column: contiguous
        const auto col = x.col(j);
        sum += col;
        for (Eigen::Index c = 0; c < channels; ++c)
          if (col[c] > best[c]) best[c] = col[c], argmax_(c, s) = j;
      }
      y_.col(s).head(channels) = best;
      y_.col(s).tail(channels) = sum / static_cast<float>(points_);
    }
  });
  return y_;
}

void MaxMeanPool::backward(Gradient& grad, int /*block*/, int /*worker*/, bool need_dx) {
  if (!need_dx) return;
  const ConstView dy = std::as_const(grad).current();
  const Eigen::Index channels = argmax_.rows();
  View dx = grad.spare(channels, in_cols_);
  over_columns(pool_, argmax_.cols(), [&](Eigen::Index begin, Eigen::Index end, int) {
    for (Eigen::Index s = begin; s < end; ++s) {
      dx.middleCols(s * points_, points_).colwise() = dy.col(s).tail(channels) / static_cast<float>(points_);
      for (Eigen::Index c = 0; c < channels; ++c) dx(c, argmax_(c, s)) += dy(c, s);
    }
  });
  grad.flip();
}

}  // namespace flowcalib::nn
