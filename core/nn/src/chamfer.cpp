#include "flowcalib/nn/chamfer.hpp"

#include <atomic>
#include <cmath>
#include <optional>

#include "flowcalib/geometry/kdtree.hpp"

namespace flowcalib::nn {

namespace {

// A search bound from the last call's answer: the distance to that neighbour now, a hair
// wider so that it passes the search's strict test. The true nearest is at most as far, so
// the answer is the same as with the truncation alone; the search just enters fewer cells.
double bound_from(Eigen::Index last, const Eigen::Vector3d& q, const Matrix3X& points, double truncate) {
  if (last < 0) return truncate;
  return std::min(truncate, (q - points.col(last)).squaredNorm() * (1.0 + 1e-9) + 1e-300);
}

// each(i) for i in [0, count) on every thread of `pool`, in chunks taken by whichever thread
// is free (search times vary across a cloud); task 0 calls first() before taking any. No
// answer depends on which thread computed it.
template <class First, class Each>
void in_chunks(ThreadPool& pool, long count, const First& first, const Each& each) {
  std::atomic<long> next{0};
  pool.run(pool.threads(), [&](int task) {
    if (task == 0) first();
    constexpr long chunk = 64;
    for (long c; (c = next.fetch_add(chunk)) < count;)
      for (long i = c; i < std::min(c + chunk, count); ++i) each(i);
  });
}

}  // namespace

struct ChamferTarget::Impl {
  Matrix3X y;
  KdTree tree{y};
  double truncate;
  // The nearest neighbours of the last call, each direction: iterations of a fit move x a
  // little, so they bound the next call's searches (see bound_from).
  std::vector<Eigen::Index> last_x_to_y, last_y_to_x;
  Impl(const Matrix3X& points, double t) : y(points), truncate(t) {}
};

ChamferTarget::ChamferTarget(const Matrix3X& y, double truncate) : impl_(std::make_unique<Impl>(y, truncate)) {}
ChamferTarget::~ChamferTarget() = default;

double ChamferTarget::loss(const Tensor& x, Tensor& dx, ThreadPool& pool) const {
  const auto& y = impl_->y;
  const double truncate = impl_->truncate;
  const Matrix3X xd = x.cast<double>();
  const auto nx = static_cast<double>(xd.cols()), ny = static_cast<double>(y.cols());
  std::vector<double> d2_x(static_cast<std::size_t>(x.cols()));
  auto& nearest_x = impl_->last_y_to_x;
  auto& nearest_y = impl_->last_x_to_y;
  if (nearest_y.size() != static_cast<std::size_t>(x.cols())) {
    nearest_x.assign(static_cast<std::size_t>(y.cols()), -1);
    nearest_y.assign(static_cast<std::size_t>(x.cols()), -1);
  }
  std::vector<double> d2_y(static_cast<std::size_t>(y.cols()));
  std::optional<KdTree> x_tree;
  dx.resize(3, x.cols());
  // x -> y, each point's own gradient and distance (truncated distances prune the search).
  // Task 0 first builds the tree on x.
  in_chunks(pool, xd.cols(), [&] { x_tree.emplace(xd); }, [&](long i) {
    const auto k = static_cast<std::size_t>(i);
    const auto [j, d2] = impl_->tree.nearest(xd.col(i), bound_from(nearest_y[k], xd.col(i), y, truncate));
    nearest_y[k] = j;
    d2_x[k] = j >= 0 ? d2 : 0.0;
    const Eigen::Vector3d grad = j >= 0 ? Eigen::Vector3d(2.0 / nx * (xd.col(i) - y.col(j))) : Eigen::Vector3d::Zero();
    dx.col(i) = grad.cast<float>();
  });
  in_chunks(pool, y.cols(), [] {}, [&](long j) {  // y -> x: gradients gathered below
    const auto k = static_cast<std::size_t>(j);
    const auto [i, d2] = x_tree->nearest(y.col(j), bound_from(nearest_x[k], y.col(j), xd, truncate));
    nearest_x[k] = i;
    d2_y[k] = i >= 0 ? d2 : INFINITY;
  });
  double lx = 0, ly = 0;
  for (Eigen::Index j = 0; j < y.cols(); ++j) {  // in order, so that no sum depends on the threads
    if (d2_y[static_cast<std::size_t>(j)] >= truncate) continue;
    ly += d2_y[static_cast<std::size_t>(j)];
    const auto i = nearest_x[static_cast<std::size_t>(j)];
    dx.col(i) += (2.0 / ny * (xd.col(i) - y.col(j))).cast<float>();
  }
  for (const double v : d2_x) lx += v;
  return lx / nx + ly / ny;
}

}  // namespace flowcalib::nn
