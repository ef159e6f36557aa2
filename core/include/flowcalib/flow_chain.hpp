#pragma once
// Chains a pairwise flow estimator over a sample's frames, anchored at the keyframe
// (paper III-D): the keyframe's points are carried back frame by frame, so every step's
// flow is indexed by the same keyframe points.
#include <functional>
#include <string>
#include <vector>

#include "flowcalib/plugin.hpp"

namespace flowcalib {

// `frames` in time order, the keyframe last, taken at `times` (seconds). Each step starts
// from the previous step's motion scaled to its duration. Throws an Error when the
// estimator returns a flow of the wrong size or with non-finite values.
FlowField chain_flow(FlowEstimator& estimator, const std::vector<Matrix3X>& frames, const std::vector<double>& times);

// What every flow estimator checks first: at least `min_points` points in each cloud and
// finite coordinates; an Error starting with `plugin` otherwise.
void check_pair(const std::string& plugin, const Matrix3X& source, const Matrix3X& target, int min_points);

// The stages the rigid estimators (icp, ceres_rigid) share: start from the hint when there
// is one, else align voxel-thinned clouds with a wide radius; then the fine stage, on the
// source thinned to one point per `source_voxel` (0: every point). Flow = T x - x.
struct RigidStages {
  bool use_hint = true;
  double coarse_voxel = 1.0, coarse_radius = 2.5, fine_radius = 0.3, source_voxel = 0.0;
};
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
