#include "flowcalib/geometry/geometry.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "flowcalib/util/error.hpp"

namespace flowcalib {

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) { return rotation_from_rpy(rpy.x(), rpy.y(), rpy.z()); }

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = cos p sin r, R(1,0) = cos p sin y.
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Quaterniond quaternion_from_wxyz(const std::vector<double>& wxyz) {
  if (wxyz.size() != 4) throw Error("a rotation quaternion has 4 values (w, x, y, z), got " + std::to_string(wxyz.size()));
  Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  const double n = q.norm();
  if (!std::isfinite(n) || n < 1e-9) throw Error("rotation quaternion is zero or not finite");
  return q.normalized();
}

std::vector<double> wxyz_from_quaternion(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

Eigen::Isometry3d make_isometry(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = t;
  return T;
}

Eigen::Matrix3d half_rotation(const Eigen::Matrix3d& R) {
  Eigen::AngleAxisd aa(R);
  return Eigen::AngleAxisd(0.5 * aa.angle(), aa.axis()).toRotationMatrix();
}

Eigen::Isometry3d fit_rigid(const Matrix3X& src, const Matrix3X& dst, const Eigen::VectorXd& weights) {
  if (src.cols() != dst.cols() || src.cols() != weights.size())
    throw Error("fit_rigid: source, target and weights differ in size");
  const double total = weights.sum();
  if (src.cols() < 3 || !(total > 0)) throw Error("fit_rigid: needs at least 3 weighted points");
  const Eigen::Vector3d mu_s = (src * weights) / total;
  const Eigen::Vector3d mu_d = (dst * weights) / total;
  const Eigen::Matrix3d H = (src.colwise() - mu_s) * weights.asDiagonal() * (dst.colwise() - mu_d).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  T.translation() = mu_d - T.linear() * mu_s;
  return T;
}

Eigen::Isometry3d fit_rigid(const Matrix3X& src, const Matrix3X& dst) {
  return fit_rigid(src, dst, Eigen::VectorXd::Ones(src.cols()));
}

RobustRigidFit fit_rigid_robust(const Matrix3X& src, const Matrix3X& dst, int iterations, double k, double min_scale) {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(src.cols());
  RobustRigidFit fit;
  for (int it = 0;; ++it) {
    fit.transform = fit_rigid(src, dst, w);
    const Eigen::VectorXd r = ((fit.transform * src) - dst).colwise().norm().transpose();
    std::vector<double> sorted(r.data(), r.data() + r.size());
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double cutoff = k * std::max(1.4826 * sorted[sorted.size() / 2], min_scale);
    w = (r.array() <= cutoff).cast<double>();
    fit.inliers = static_cast<Eigen::Index>(w.sum());
    fit.residual_rms = fit.inliers > 0 ? std::sqrt((r.array().square() * w.array()).sum() / w.sum()) : 0.0;
    if (it >= iterations || fit.inliers < 3) break;
  }
  return fit;
}

Matrix3X voxel_downsample(const Matrix3X& points, double voxel, VoxelPoint keep) {
  if (voxel <= 0) return points;
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    Eigen::Index first = 0;
  };
  std::unordered_map<std::uint64_t, Cell> cells;
  cells.reserve(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d v = (points.col(i) / voxel).array().floor();
    const auto k = [](double c) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(c) + (1 << 20)) & 0x1FFFFF; };
    const std::uint64_t key = k(v.x()) | (k(v.y()) << 21) | (k(v.z()) << 42);
    auto [it, fresh] = cells.try_emplace(key);
    if (fresh) it->second.first = i;
    it->second.sum += points.col(i);
    ++it->second.count;
  }
  std::vector<const Cell*> ordered;
  ordered.reserve(cells.size());
  for (const auto& [key, cell] : cells) ordered.push_back(&cell);
  std::sort(ordered.begin(), ordered.end(), [](const Cell* a, const Cell* b) { return a->first < b->first; });
  Matrix3X out(3, static_cast<Eigen::Index>(ordered.size()));
  for (std::size_t i = 0; i < ordered.size(); ++i)
    out.col(static_cast<Eigen::Index>(i)) =
        keep == VoxelPoint::First ? Eigen::Vector3d(points.col(ordered[i]->first)) : Eigen::Vector3d(ordered[i]->sum / ordered[i]->count);
  return out;
}

PrincipalAxes principal_axes(const Matrix3X& points, const std::vector<Eigen::Index>& indices) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto i : indices) mean += points.col(i);
  mean /= static_cast<double>(indices.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto i : indices) scatter += (points.col(i) - mean) * (points.col(i) - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  return {mean, eigen.eigenvalues(), eigen.eigenvectors()};
}

}  // namespace flowcalib
