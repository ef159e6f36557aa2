#include "flowcalib/pipeline/samples.hpp"

#include <cmath>

#include "flowcalib/util/error.hpp"

namespace flowcalib {

std::vector<SampleSpec> build_samples(const Dataset& dataset, int n_frames, int keyframe_stride) {
  if (n_frames < 2) throw Error("sample.frames: needs at least 2 frames, got " + std::to_string(n_frames));
  if (keyframe_stride < 1) throw Error("sample.keyframe_stride: must be >= 1");
  std::vector<SampleSpec> out;
  const auto& scenes = dataset.scenes();
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    std::vector<std::size_t> keyframes;
    for (std::size_t i = 0; i < scenes[s].sweeps.size(); ++i)
      if (scenes[s].sweeps[i].keyframe) keyframes.push_back(i);
    for (std::size_t k = 1; k < keyframes.size(); k += static_cast<std::size_t>(keyframe_stride)) {
      const std::size_t first = keyframes[k - 1], last = keyframes[k];
      const auto span = static_cast<double>(last - first);
      if (span + 1 < n_frames) continue;  // fewer sweeps in the interval than frames asked for
      SampleSpec spec;
      spec.scene = s;
      spec.keyframe = last;
      spec.split = scenes[s].split;
      spec.id = scenes[s].name + "/" + std::to_string(k);
      // f_select: the farthest-apart time steps, evenly spread over the interval.
      for (int j = 0; j < n_frames; ++j)
        spec.frames.push_back(first + static_cast<std::size_t>(std::lround(span * j / (n_frames - 1))));
      out.push_back(std::move(spec));
    }
  }
  return out;
}

}  // namespace flowcalib
