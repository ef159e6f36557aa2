#pragma once
// Chains a pairwise flow estimator over a sample's frames, anchored at the keyframe
// (paper III-D): the keyframe's points are carried back frame by frame, so every step's
// flow is indexed by the same keyframe points.
#include <functional>
#include <string>
#include <vector>

#include "flowcalib/plugin/plugin.hpp"

namespace flowcalib {

// `frames` in time order, the keyframe last, taken at `times` (seconds). Each step starts
// from the previous step's motion scaled to its duration. Throws an Error when the
// estimator returns a flow of the wrong size or with non-finite values.
FlowField chain_flow(FlowEstimator& estimator, const std::vector<Matrix3X>& frames, const std::vector<double>& times);

}  // namespace flowcalib
