#include <cmath>
#include <limits>

#include "flowcalib/nn/chamfer.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::nn {
namespace {

// The 1-D squared-distance transform of f along a line of n samples with `stride`
// (Felzenszwalb & Huttenlocher 2012, lower envelope of parabolas), in units of cells.
void transform_line(float* f, long n, long stride, std::vector<float>& d, std::vector<long>& v, std::vector<float>& z) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  d.resize(static_cast<std::size_t>(n));
  v.resize(static_cast<std::size_t>(n));
  z.resize(static_cast<std::size_t>(n + 1));
  const auto F = [&](long q) { return f[q * stride]; };
  long k = -1;
  for (long q = 0; q < n; ++q) {
    if (F(q) == inf) continue;
    float s = -inf;
    while (k >= 0) {
      const long p = v[static_cast<std::size_t>(k)];
      s = ((F(q) + static_cast<float>(q * q)) - (F(p) + static_cast<float>(p * p))) / static_cast<float>(2 * (q - p));
      if (s > z[static_cast<std::size_t>(k)]) break;
      --k;
    }
    ++k;
    v[static_cast<std::size_t>(k)] = q;
    z[static_cast<std::size_t>(k)] = k == 0 ? -inf : s;
    z[static_cast<std::size_t>(k + 1)] = inf;
  }
  if (k < 0) return;  // nothing on this line
  long j = 0;
  for (long q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(j + 1)] < static_cast<float>(q)) ++j;
    const long p = v[static_cast<std::size_t>(j)];
    d[static_cast<std::size_t>(q)] = static_cast<float>((q - p) * (q - p)) + F(p);
  }
  for (long q = 0; q < n; ++q) f[q * stride] = d[static_cast<std::size_t>(q)];
}

}  // namespace

DistanceTransformTarget::DistanceTransformTarget(const Matrix3X& y, double truncate, double cell, long max_cells)
    : cell_(cell), truncate_(truncate) {
  if (y.cols() == 0) throw Error("distance transform: empty target cloud");
  if (!(cell > 0)) throw Error("distance transform: cell must be > 0");
  const double pad = std::sqrt(truncate) + cell;
  origin_ = y.rowwise().minCoeff().array() - pad;
  const Eigen::Vector3d extent = (y.rowwise().maxCoeff().array() + pad) - origin_.array();
  // Counted in doubles first: coordinates of 1e30 would overflow an integer count.
  const Eigen::Array3d cells = (extent.array() / cell).ceil() + 1;
  if (!cells.allFinite() || cells.prod() > static_cast<double>(max_cells))
    throw Error("distance transform: a " + std::to_string(cell) + " m grid over the cloud's extent needs " +
                std::to_string(cells.prod()) + " cells (limit " + std::to_string(max_cells) + "); use a larger cell");
  nx_ = static_cast<long>(cells.x()), ny_ = static_cast<long>(cells.y()), nz_ = static_cast<long>(cells.z());
  d2_.assign(static_cast<std::size_t>(nx_ * ny_ * nz_), std::numeric_limits<float>::infinity());
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    const Eigen::Vector3d g = (y.col(c) - origin_) / cell;
    const long i = std::lround(g.x()), j = std::lround(g.y()), k = std::lround(g.z());
    d2_[static_cast<std::size_t>((k * ny_ + j) * nx_ + i)] = 0.0F;
  }
  std::vector<float> d, z;
  std::vector<long> v;
  for (long k = 0; k < nz_; ++k)
    for (long j = 0; j < ny_; ++j) transform_line(&d2_[static_cast<std::size_t>((k * ny_ + j) * nx_)], nx_, 1, d, v, z);
  for (long k = 0; k < nz_; ++k)
    for (long i = 0; i < nx_; ++i) transform_line(&d2_[static_cast<std::size_t>(k * ny_ * nx_ + i)], ny_, nx_, d, v, z);
  for (long j = 0; j < ny_; ++j)
    for (long i = 0; i < nx_; ++i) transform_line(&d2_[static_cast<std::size_t>(j * nx_ + i)], nz_, nx_ * ny_, d, v, z);
  const auto scale = static_cast<float>(cell * cell);
  for (auto& value : d2_) value *= scale;  // cells^2 -> m^2
}

double DistanceTransformTarget::loss(const Tensor& x, Tensor& dx, ThreadPool& pool) const {
  const int blocks = pool.threads();
  std::vector<double> sums(static_cast<std::size_t>(blocks), 0.0);
  dx.resize(3, x.cols());
  const auto n = static_cast<double>(x.cols());
  pool.run(blocks, [&](int block) {
    const auto [begin, end] = block_range(x.cols(), blocks, block);
    for (long c = begin; c < end; ++c) {
      dx.col(c).setZero();
      const Eigen::Vector3d g = (x.col(c).cast<double>() - origin_) / cell_;
      const long i = static_cast<long>(std::floor(g.x())), j = static_cast<long>(std::floor(g.y())),
                 k = static_cast<long>(std::floor(g.z()));
      if (i < 0 || j < 0 || k < 0 || i + 1 >= nx_ || j + 1 >= ny_ || k + 1 >= nz_) continue;  // beyond reach: 0
      const double u = g.x() - static_cast<double>(i), v = g.y() - static_cast<double>(j), w = g.z() - static_cast<double>(k);
      double value = 0;
      Eigen::Vector3d grad = Eigen::Vector3d::Zero();
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          for (int e = 0; e < 2; ++e) {
            const double f = at(i + a, j + b, k + e);
            const double wu = a ? u : 1 - u, wv = b ? v : 1 - v, ww = e ? w : 1 - w;
            value += wu * wv * ww * f;
            grad += f * Eigen::Vector3d((a ? 1 : -1) * wv * ww, wu * (b ? 1 : -1) * ww, wu * wv * (e ? 1 : -1));
          }
      if (value >= truncate_) continue;
      sums[static_cast<std::size_t>(block)] += value;
      dx.col(c) = (grad / (cell_ * n)).cast<float>();
    }
  });
  double total = 0;
  for (const double s : sums) total += s;
  return total / n;
}

}  // namespace flowcalib::nn
