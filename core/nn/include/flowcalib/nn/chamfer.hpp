#pragma once
// Fit losses of a moving cloud x against a fixed cloud y, for scene-flow priors.
//  ChamferTarget: the truncated two-sided Chamfer loss of Neural Scene Flow Prior (Li et al.
//    2021, the reference code's my_chamfer_fn): the mean over x of min_y |x - y|^2 plus the
//    mean over y of min_x |x - y|^2, each squared distance at or beyond `truncate` counted as
//    0. The tree on y is built once; the one on x at every call. Each call's neighbours bound
//    the next call's searches (a fit moves x a little per call), which changes no answer.
//  DistanceTransformTarget: Fast Neural Scene Flow's loss (Li et al. 2023): the squared
//    distance to y precomputed on a voxel grid (exact Euclidean transform of the occupied
//    cells, Felzenszwalb and Huttenlocher), read by trilinear interpolation; one-sided, the
//    same truncation, no search per call.
#include <memory>

#include "flowcalib/geometry/types.hpp"
#include "flowcalib/nn/nn.hpp"

namespace flowcalib::nn {

class FitLoss {
 public:
  virtual ~FitLoss() = default;
  // The loss at x (3 x n) and its gradient, written to dx.
  virtual double loss(const Tensor& x, Tensor& dx, ThreadPool& pool) const = 0;
};

class ChamferTarget final : public FitLoss {
 public:
  ChamferTarget(const Matrix3X& y, double truncate);
  ~ChamferTarget() override;
  double loss(const Tensor& x, Tensor& dx, ThreadPool& pool) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class DistanceTransformTarget final : public FitLoss {
 public:
  // The grid spans y's bounds plus sqrt(truncate) on every side; more than `max_cells`
  // cells is an Error naming the cell size.
  DistanceTransformTarget(const Matrix3X& y, double truncate, double cell, long max_cells = 80'000'000);
  double loss(const Tensor& x, Tensor& dx, ThreadPool& pool) const override;

 private:
  [[nodiscard]] float at(long i, long j, long k) const { return d2_[static_cast<std::size_t>((k * ny_ + j) * nx_ + i)]; }
  Eigen::Vector3d origin_;
  double cell_, truncate_;
  long nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<float> d2_;  // squared distance at each cell centre, x fastest
};

}  // namespace flowcalib::nn
