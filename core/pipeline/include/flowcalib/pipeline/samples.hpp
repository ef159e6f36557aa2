#pragma once
// The sample builder, the paper's point cloud distillation (III-B): a keyframe and the
// sweeps of the interval before it, n_t frames chosen as the farthest-apart time steps.
#include <map>
#include <string>
#include <vector>

#include "flowcalib/data/dataset.hpp"

namespace flowcalib {

struct SampleSpec {
  std::size_t scene = 0;
  std::size_t keyframe = 0;         // sweep index
  std::vector<std::size_t> frames;  // sweep indices in time order, the keyframe last
  std::string id;                   // scene name and keyframe index
  std::string split;
};

// n_frames >= 2 frames per sample spread over the keyframe interval (the previous keyframe
// to this one); every `keyframe_stride`-th keyframe that has a full interval before it. An
// interval of fewer sweeps is left out, or with `fewer_frames` gives a sample of all of them
// (sample.short_intervals: a log of 2 Hz keyframes, logs of several rates in one run).
std::vector<SampleSpec> build_samples(const Dataset& dataset, int n_frames, int keyframe_stride = 1, bool fewer_frames = false);
// The scenes with keyframe intervals of fewer than n_frames sweeps, which build_samples
// leaves out, and how many each has (every one of a 2 Hz log of keyframes for n_frames > 2).
std::map<std::string, int> short_intervals(const Dataset& dataset, int n_frames);

}  // namespace flowcalib
