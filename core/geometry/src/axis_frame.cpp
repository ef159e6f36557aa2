#include "flowcalib/geometry/axis_frame.hpp"

#include <cmath>

#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace {

constexpr double kMaxMountDeg = 10.0;

// vehicle_axis[i]: the vehicle axis that axis i of the frame lies along.
std::array<std::size_t, 3> vehicle_axis_of(const Eigen::Matrix3d& axes) {
  const Eigen::Matrix3d P = nearest_axis_permutation(axes);
  std::array<std::size_t, 3> out{};
  for (Eigen::Index i = 0; i < 3; ++i) {
    Eigen::Index j = 0;
    P.col(i).cwiseAbs().maxCoeff(&j);
    out[static_cast<std::size_t>(i)] = static_cast<std::size_t>(j);
  }
  return out;
}

Eigen::Vector3d conjugated_angles_deg(const Eigen::Vector3d& angles_deg, const Eigen::Matrix3d& to) {
  return rpy_from_rotation(to * rotation_from_rpy(angles_deg * kDegToRad) * to.transpose()) * kRadToDeg;
}

}  // namespace

Eigen::Matrix3d nearest_axis_permutation(const Eigen::Matrix3d& axes) {
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < 3; ++i) {
    Eigen::Index j = 0;
    axes.col(i).cwiseAbs().maxCoeff(&j);
    P(j, i) = axes(j, i) > 0 ? 1.0 : -1.0;
  }
  const double off_deg = Eigen::AngleAxisd(Eigen::Matrix3d(P.transpose() * axes)).angle() * kRadToDeg;
  if (std::abs(P.determinant() - 1.0) > 1e-9 || !(off_deg <= kMaxMountDeg))
    throw Error("the LiDAR's axes are not along the vehicle's (" + std::to_string(off_deg) +
                " degrees from the nearest axis permutation, at most " + std::to_string(kMaxMountDeg) +
                "): per-axis results cannot be told in the other frame; use injection.frame: vehicle");
  return P;
}

SampleTruth truth_in_vehicle_axes(const SampleTruth& truth, const Eigen::Matrix3d& axes) {
  if (axes == Eigen::Matrix3d::Identity()) return truth;
  const auto vehicle_axis = vehicle_axis_of(axes);
  SampleTruth out = truth;
  out.frame = AxisFrame::Vehicle;
  out.angles_deg = conjugated_angles_deg(truth.angles_deg, axes);
  for (std::size_t i = 0; i < 3; ++i) out.perturbed[vehicle_axis[i]] = truth.perturbed[i];
  return out;
}

Prediction prediction_in_axes(const Prediction& vehicle, const Eigen::Matrix3d& axes) {
  if (axes == Eigen::Matrix3d::Identity()) return vehicle;
  const auto vehicle_axis = vehicle_axis_of(axes);
  Prediction out = vehicle;
  const Eigen::Vector3d angles =
      conjugated_angles_deg(Eigen::Vector3d(vehicle.angle_deg[0], vehicle.angle_deg[1], vehicle.angle_deg[2]), axes.transpose());
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = vehicle_axis[i];
    out.angle_deg[i] = angles[static_cast<Eigen::Index>(i)];
    out.sigma_deg[i] = vehicle.sigma_deg[j];
    out.observable[i] = vehicle.observable[j];
    out.p_axis[i] = vehicle.p_axis[j];
    out.axis_misaligned[i] = vehicle.axis_misaligned[j];
  }
  return out;
}

}  // namespace flowcalib
