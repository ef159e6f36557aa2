#include "flowcalib/pipeline/flow_chain.hpp"

#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/geometry/rigid_registration.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {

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
    hint.dt = field.dt[k];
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
