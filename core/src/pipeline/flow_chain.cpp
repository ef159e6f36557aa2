#include "flowcalib/flow_chain.hpp"

#include "flowcalib/error.hpp"
#include "flowcalib/geometry.hpp"
#include "flowcalib/preprocess.hpp"

namespace flowcalib {

void check_pair(const std::string& plugin, const Matrix3X& source, const Matrix3X& target, int min_points) {
  if (source.cols() < min_points || target.cols() < min_points)
    throw Error(plugin + ": needs at least " + std::to_string(min_points) + " points in each cloud, got " +
                std::to_string(source.cols()) + " and " + std::to_string(target.cols()));
  if (!source.allFinite() || !target.allFinite()) throw Error(plugin + ": non-finite point coordinates");
}

PairFlow register_rigid(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint, const RigidStages& stages,
                        const RigidStage& stage) {
  PairFlow out;
  const bool hinted = stages.use_hint && hint.initial_motion;
  Eigen::Isometry3d T = hinted ? *hint.initial_motion : Eigen::Isometry3d::Identity();
  if (!hinted)
    T = stage(voxel_downsample(source, stages.coarse_voxel), voxel_downsample(target, stages.coarse_voxel), T,
              stages.coarse_radius, true, out.iterations);
  const Matrix3X fine_source =
      stages.source_voxel > 0 ? voxel_downsample(source, stages.source_voxel, VoxelPoint::First) : source;
  T = stage(fine_source, target, T, stages.fine_radius, !hinted, out.iterations);
  out.transform = T;
  out.flow = ((T.linear() * source).colwise() + T.translation()) - source;
  return out;
}

Eigen::Isometry3d scale_motion(const Eigen::Isometry3d& T, double factor) {
  const Eigen::AngleAxisd aa(T.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(factor * aa.angle(), aa.axis()).toRotationMatrix();
  out.translation() = factor * T.translation();
  return out;
}

FlowField chain_flow(FlowEstimator& estimator, const std::vector<Matrix3X>& frames, const std::vector<double>& times) {
  if (frames.size() < 2) throw Error("flow: a sample needs at least 2 frames");
  if (times.size() != frames.size()) throw Error("flow: one timestamp per frame is needed");
  FlowField field;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) field.dt.push_back(times[k + 1] - times[k]);
  field.anchor = frames.back();
  field.steps.resize(frames.size() - 1);
  Matrix3X current = field.anchor;  // the anchored points, in frame k + 1
  FlowHint hint;
  for (std::size_t k = frames.size() - 1; k-- > 0;) {
    // Backward: where each anchored point of frame k + 1 was in frame k.
    const PairFlow pair = estimator.estimate(current, frames[k], hint);
    if (pair.flow.cols() != current.cols())
      throw Error("flow: the estimator returned " + std::to_string(pair.flow.cols()) + " vectors for " +
                  std::to_string(current.cols()) + " points");
    if (!pair.flow.allFinite()) throw Error("flow: the estimator returned non-finite flow");
    field.steps[k] = -pair.flow;
    const Matrix3X previous = current + pair.flow;
    const auto motion = pair.transform ? *pair.transform : fit_rigid_robust(current, previous).transform;
    if (k > 0) hint.initial_motion = scale_motion(motion, field.dt[k - 1] / field.dt[k]);
    current = previous;
  }
  return field;
}

}  // namespace flowcalib
