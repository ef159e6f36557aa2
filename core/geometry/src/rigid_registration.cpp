#include "flowcalib/geometry/rigid_registration.hpp"

#include <algorithm>

#include "flowcalib/geometry/geometry.hpp"

namespace flowcalib {

PairFlow register_rigid(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint, const RigidStages& stages,
                        const RigidStage& stage) {
  PairFlow out;
  const bool hinted = stages.use_hint && hint.initial_motion;
  Eigen::Isometry3d T = hinted ? *hint.initial_motion : Eigen::Isometry3d::Identity();
  if (!hinted)
    T = stage(voxel_downsample(source, stages.coarse_voxel), voxel_downsample(target, stages.coarse_voxel), T,
              coarse_radius_for(stages, hint.dt), true, out.iterations);
  const Matrix3X fine_source =
      stages.source_voxel > 0 ? voxel_downsample(source, stages.source_voxel, VoxelPoint::First) : source;
  T = stage(fine_source, target, T, stages.fine_radius, !hinted, out.iterations);
  out.transform = T;
  out.flow = ((T.linear() * source).colwise() + T.translation()) - source;
  return out;
}

double coarse_radius_for(const RigidStages& stages, double dt) {
  return std::max(stages.coarse_radius, stages.max_speed * dt);
}

Eigen::Isometry3d scale_motion(const Eigen::Isometry3d& T, double factor) {
  const Eigen::AngleAxisd aa(T.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(factor * aa.angle(), aa.axis()).toRotationMatrix();
  out.translation() = factor * T.translation();
  return out;
}

}  // namespace flowcalib
