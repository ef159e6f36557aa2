// Point-to-plane ICP (Chen & Medioni) with Tukey weights, linearised about the current
// estimate and solved as a 6x6 system per iteration; target normals by local PCA. The
// kernel starts as wide as the correspondence radius and narrows to `robust_kernel`, so a
// far start still converges and the end ignores outliers.
#include <Eigen/Cholesky>

#include <numeric>

#include "flowcalib/geometry/kdtree.hpp"
#include "icp_options.hpp"

namespace flowcalib::icp {

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

}  // namespace

Alignment align_point_to_plane(const Matrix3X& source, const Matrix3X& target, const Eigen::Isometry3d& guess,
                               double radius, const Options& o, ThreadPool& pool) {
  const KdTree tree(target);
  const LazyNormals normals(tree, static_cast<std::size_t>(o.normal_neighbours));
  Alignment a;
  a.transform = guess;
  const double r2 = radius * radius;
  const int blocks = pool.threads();
  std::vector<Matrix6> As(static_cast<std::size_t>(blocks));
  std::vector<Vector6> bs(static_cast<std::size_t>(blocks));
  std::vector<long> matched(static_cast<std::size_t>(blocks)), near(static_cast<std::size_t>(blocks));
  double c = std::max(radius, o.robust_kernel);
  for (a.iterations = 1; a.iterations <= o.max_iterations; ++a.iterations, c = std::max(o.robust_kernel, 0.7 * c)) {
    pool.run(blocks, [&](int block) {
      Matrix6 A = Matrix6::Zero();
      Vector6 b = Vector6::Zero();
      long found = 0, close = 0;
      const auto [begin, end] = block_range(source.cols(), blocks, block);
      for (Eigen::Index i = begin; i < end; ++i) {
        const Eigen::Vector3d p = a.transform * Eigen::Vector3d(source.col(i));
        const auto [j, d2] = tree.nearest(p, r2);
        if (j < 0) continue;
        ++close;
        const Eigen::Vector3d n = normals(j);
        if (n.squaredNorm() < 0.5) continue;
        const double e = n.dot(p - target.col(j));
        if (std::abs(e) >= c) continue;
        ++found;
        const double w = (1 - (e / c) * (e / c)) * (1 - (e / c) * (e / c));
        Vector6 J;
        J << p.cross(n), n;
        A.noalias() += w * J * J.transpose();
        b.noalias() += w * e * J;
      }
      As[static_cast<std::size_t>(block)] = A;
      bs[static_cast<std::size_t>(block)] = b;
      matched[static_cast<std::size_t>(block)] = found, near[static_cast<std::size_t>(block)] = close;
    });
    if (a.iterations == 1)
      require_overlap(std::accumulate(near.begin(), near.end(), 0L), std::accumulate(matched.begin(), matched.end(), 0L), source.cols(), radius, o);
    Matrix6 A = Matrix6::Zero();
    Vector6 b = Vector6::Zero();
    for (int k = 0; k < blocks; ++k) A += As[static_cast<std::size_t>(k)], b += bs[static_cast<std::size_t>(k)];
    A.diagonal().array() += 1e-9 * (A.trace() + 1.0);  // keeps directions no plane constrains at rest
    const Vector6 delta = -A.ldlt().solve(b);
    const Eigen::Vector3d w = delta.head<3>();
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    if (w.norm() > 0) step.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    step.translation() = delta.tail<3>();
    a.transform = step * a.transform;
    if (c <= o.robust_kernel && w.norm() < 1e-5 && delta.tail<3>().norm() < 1e-4) break;  // 6e-4 deg, 0.1 mm
  }
  a.iterations = std::min(a.iterations, o.max_iterations);
  return a;
}

}  // namespace flowcalib::icp
