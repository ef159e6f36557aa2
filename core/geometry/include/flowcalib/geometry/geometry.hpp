#pragma once
// Rotations about the vehicle axes (x forward, y left, z up) and rigid fits.
#include <Eigen/Geometry>
#include <vector>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

inline constexpr double kDegToRad = 0.017453292519943295;
inline constexpr double kRadToDeg = 57.29577951308232;

// R = Rz(yaw) Ry(pitch) Rx(roll); radians.
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);
// Inverse of rotation_from_rpy with pitch in [-pi/2, pi/2]: (roll, pitch, yaw).
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);

// Quaternions in the nuScenes order (w, x, y, z).
Eigen::Quaterniond quaternion_from_wxyz(const std::vector<double>& wxyz);
std::vector<double> wxyz_from_quaternion(const Eigen::Quaterniond& q);
Eigen::Isometry3d make_isometry(const Eigen::Vector3d& t, const Eigen::Quaterniond& q);

// The rotation halfway from identity to R (same axis, half the angle).
Eigen::Matrix3d half_rotation(const Eigen::Matrix3d& R);

// Least-squares rigid motion T with dst ~ T src (Kabsch / Umeyama without scale).
Eigen::Isometry3d fit_rigid(const Matrix3X& src, const Matrix3X& dst);
Eigen::Isometry3d fit_rigid(const Matrix3X& src, const Matrix3X& dst, const Eigen::VectorXd& weights);

struct RobustRigidFit {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  double residual_rms = 0.0;  // metres, over the inliers
  Eigen::Index inliers = 0;
};
// Rigid fit that re-weights points whose residual exceeds k times a robust scale
// (median absolute residual) for `iterations` rounds: flows of moving or mismatched
// points do not pull the motion.
RobustRigidFit fit_rigid_robust(const Matrix3X& src, const Matrix3X& dst, int iterations = 4,
                                double k = 3.0, double min_scale = 0.01);

// One point per voxel, in the order of each voxel's first point: the centroid of its points
// or (First) that first point itself, which keeps the points unbiased samples of surfaces.
enum class VoxelPoint { Centroid, First };
Matrix3X voxel_downsample(const Matrix3X& points, double voxel, VoxelPoint keep = VoxelPoint::Centroid);

// The mean of the points at `indices` (at least one) and the principal axes of their scatter:
// eigenvalues ascending, the eigenvectors' columns in that order (the first a plane's normal).
struct PrincipalAxes {
  Eigen::Vector3d mean;
  Eigen::Vector3d eigenvalues;
  Eigen::Matrix3d axes;
};
PrincipalAxes principal_axes(const Matrix3X& points, const std::vector<Eigen::Index>& indices);

}  // namespace flowcalib
