#pragma once
// Rigid registration in stages, as the rigid flow estimators (icp, ceres_rigid) run it: a
// coarse alignment unless a hint is trusted, then a fine one; and motions rescaled in time.
#include <functional>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

// The stages the rigid estimators (icp, ceres_rigid) share: start from the hint when there
// is one, else align voxel-thinned clouds with a wide radius; then the fine stage, on the
// source thinned to one point per `source_voxel` (0: every point). Flow = T x - x.
// The coarse radius covers what the vehicle can travel between the two sweeps, `max_speed`
// times the hint's dt, where that is wider than `coarse_radius`: ICP from the identity finds
// a motion only within its radius, and keyframes 0.5 s apart are 3-4 m apart in town
// (docs/RESULTS.md, "Yaw at a turn").
struct RigidStages {
  bool use_hint = true;
  double coarse_voxel = 1.0, coarse_radius = 2.5, fine_radius = 0.3, source_voxel = 0.0, max_speed = 25.0;
};
// The coarse stage's radius for a pair `dt` seconds apart (0: not known).
double coarse_radius_for(const RigidStages& stages, double dt);
// One stage: the motion from `guess` with correspondences up to `radius`, adding its
// iterations to `iterations`; `from_far` is set when the start may be far off.
using RigidStage = std::function<Eigen::Isometry3d(const Matrix3X& source, const Matrix3X& target,
                                                   const Eigen::Isometry3d& guess, double radius, bool from_far,
                                                   int& iterations)>;
PairFlow register_rigid(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint, const RigidStages& stages,
                        const RigidStage& stage);

// The motion T carried on at constant velocity for `factor` times as long.
Eigen::Isometry3d scale_motion(const Eigen::Isometry3d& T, double factor);

}  // namespace flowcalib
