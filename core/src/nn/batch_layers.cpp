// The layers that see a whole batch at once: BatchNorm1d and PointNet's pooling.
#include "flowcalib/error.hpp"
#include "flowcalib/nn.hpp"

namespace flowcalib::nn {

BatchNorm::BatchNorm(int features, float momentum, float eps) : momentum_(momentum), eps_(eps) {
  gamma_.value = Tensor::Ones(features, 1);
  beta_.value = Tensor::Zero(features, 1);
  gamma_.grad = Tensor::Zero(features, 1);
  beta_.grad = Tensor::Zero(features, 1);
  running_mean_ = Tensor::Zero(features, 1);
  running_var_ = Tensor::Ones(features, 1);
}

const Tensor& BatchNorm::forward(ConstView x, int /*block*/) {
  if (x.rows() != gamma_.value.rows())
    throw Error("nn::BatchNorm: " + std::to_string(x.rows()) + " rows for " + std::to_string(gamma_.value.rows()) + " features");
  const auto n = static_cast<float>(x.cols());
  Eigen::VectorXf mean, var;
  if (training_) {
    if (x.cols() < 2) throw Error("nn::BatchNorm: training needs more than one value per feature");
    mean = x.rowwise().mean();
    var = (x.colwise() - mean).array().square().rowwise().sum() / n;
    running_mean_ = (1 - momentum_) * running_mean_ + momentum_ * mean;
    running_var_ = (1 - momentum_) * running_var_ + momentum_ * var * (n / (n - 1));
  } else {
    mean = running_mean_;
    var = running_var_;
  }
  inv_std_ = (var.array() + eps_).rsqrt();
  x_hat_ = inv_std_.asDiagonal() * (x.colwise() - mean);
  y_ = gamma_.value.col(0).asDiagonal() * x_hat_;
  y_.colwise() += beta_.value.col(0);
  return y_;
}

const Tensor& BatchNorm::backward(ConstView dy, int /*block*/, int /*worker*/, bool need_dx) {
  const Eigen::VectorXf sum_dy = dy.rowwise().sum();
  const Eigen::VectorXf sum_dy_xhat = (dy.array() * x_hat_.array()).rowwise().sum();
  gamma_.grad += sum_dy_xhat;
  beta_.grad += sum_dy;
  if (!need_dx) return dx_;
  const Eigen::VectorXf scale = gamma_.value.col(0).cwiseProduct(inv_std_);
  if (!training_) {
    dx_ = scale.asDiagonal() * dy;
    return dx_;
  }
  // d/dx of gamma (x - mean) / std with the batch's mean and std (Ioffe & Szegedy 2015).
  const auto n = static_cast<float>(dy.cols());
  dx_ = dy;
  dx_.colwise() -= sum_dy / n;
  dx_ -= (sum_dy_xhat / n).asDiagonal() * x_hat_;
  dx_ = scale.asDiagonal() * dx_;
  return dx_;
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
  for (Eigen::Index s = 0; s < samples; ++s) {
    const auto cols = x.middleCols(s * points_, points_);
    for (Eigen::Index c = 0; c < channels; ++c) {
      Eigen::Index at = 0;
      y_(c, s) = cols.row(c).maxCoeff(&at);
      argmax_(c, s) = s * points_ + at;
    }
    y_.col(s).tail(channels) = cols.rowwise().mean();
  }
  return y_;
}

const Tensor& MaxMeanPool::backward(ConstView dy, int /*block*/, int /*worker*/, bool need_dx) {
  if (!need_dx) return dx_;
  const Eigen::Index channels = argmax_.rows();
  dx_.resize(channels, in_cols_);
  for (Eigen::Index s = 0; s < argmax_.cols(); ++s) {
    dx_.middleCols(s * points_, points_).colwise() = dy.col(s).tail(channels) / static_cast<float>(points_);
    for (Eigen::Index c = 0; c < channels; ++c) dx_(c, argmax_(c, s)) += dy(c, s);
  }
  return dx_;
}

}  // namespace flowcalib::nn
