#include "flowcalib/pipeline/samples.hpp"

#include <algorithm>
#include <cmath>

#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace {

std::vector<std::size_t> keyframes_of(const SceneInfo& scene) {
  std::vector<std::size_t> keyframes;
  for (std::size_t i = 0; i < scene.sweeps.size(); ++i)
    if (scene.sweeps[i].keyframe) keyframes.push_back(i);
  return keyframes;
}

}  // namespace

std::vector<SampleSpec> build_samples(const Dataset& dataset, int n_frames, int keyframe_stride, bool fewer_frames) {
  if (n_frames < 2) throw Error("sample.frames: needs at least 2 frames, got " + std::to_string(n_frames));
  if (keyframe_stride < 1) throw Error("sample.keyframe_stride: must be >= 1");
  std::vector<SampleSpec> out;
  const auto& scenes = dataset.scenes();
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const auto keyframes = keyframes_of(scenes[s]);
    for (std::size_t k = 1; k < keyframes.size(); k += static_cast<std::size_t>(keyframe_stride)) {
      const std::size_t first = keyframes[k - 1], last = keyframes[k];
      const auto span = static_cast<double>(last - first);
      if (span + 1 < n_frames && !fewer_frames) continue;  // fewer sweeps in the interval than frames asked for
      const int frames = std::min(n_frames, static_cast<int>(span) + 1);
      SampleSpec spec;
      spec.scene = s;
      spec.keyframe = last;
      spec.split = scenes[s].split;
      spec.id = scenes[s].name + "/" + std::to_string(k);
      // f_select: the farthest-apart time steps, evenly spread over the interval.
      for (int j = 0; j < frames; ++j)
        spec.frames.push_back(first + static_cast<std::size_t>(std::lround(span * j / (frames - 1))));
      out.push_back(std::move(spec));
    }
  }
  return out;
}

std::map<std::string, int> short_intervals(const Dataset& dataset, int n_frames) {
  std::map<std::string, int> out;
  for (const auto& scene : dataset.scenes()) {
    const auto keyframes = keyframes_of(scene);
    for (std::size_t k = 1; k < keyframes.size(); ++k)
      if (static_cast<int>(keyframes[k] - keyframes[k - 1]) + 1 < n_frames) ++out[scene.name];
  }
  return out;
}

}  // namespace flowcalib
