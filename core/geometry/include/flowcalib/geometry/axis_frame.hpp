#pragma once
// Roll, pitch and yaw about other axes, for a detector that reasons in the vehicle frame
// while a run's truths are about the LiDAR's (injection.frame: lidar; docs/PROTOCOL.md
// section 3). Angles convert exactly (the rotation is conjugated); what is per axis (flags,
// sigmas, probabilities) follows the nearest axis permutation, so the sensor must be
// mounted along the vehicle's axes, as nuScenes' LIDAR_TOP is (turned -90 degrees in yaw).
#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

// The signed permutation nearest to `axes` (columns: the frame's axes in vehicle
// coordinates); an Error when `axes` is more than 10 degrees from every one.
Eigen::Matrix3d nearest_axis_permutation(const Eigen::Matrix3d& axes);
// `truth` (about `axes`) about the vehicle's axes.
SampleTruth truth_in_vehicle_axes(const SampleTruth& truth, const Eigen::Matrix3d& axes);
// A prediction about the vehicle's axes, about `axes` instead.
Prediction prediction_in_axes(const Prediction& vehicle, const Eigen::Matrix3d& axes);

}  // namespace flowcalib
