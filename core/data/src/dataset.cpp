#include "flowcalib/data/dataset.hpp"

#include <algorithm>

#include "flowcalib/util/rng.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace {

template <typename T>
T median_of(std::vector<T> values) {  // the upper median of a non-empty list
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

}  // namespace

std::uint64_t files_fingerprint(const std::vector<std::filesystem::path>& files) {
  std::uint64_t h = hash_string("files");
  for (const auto& f : files) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(f, ec);
    const auto time = ec ? std::filesystem::file_time_type{} : std::filesystem::last_write_time(f, ec);
    h = mix(h, hash_string(f.string()));
    h = mix(h, ec ? ~0ULL : static_cast<std::uint64_t>(size));
    h = mix(h, static_cast<std::uint64_t>(time.time_since_epoch().count()));
  }
  return h;
}

SplitScenes scenes_by_split(const Dataset& data) {
  SplitScenes out{{"train", {}}, {"val", {}}, {"test", {}}};
  for (const auto& s : data.scenes()) out[s.split].push_back(s.name);
  return out;
}

std::string split_summary(const SplitScenes& splits) {
  std::string out;
  for (const auto* split : {"train", "val", "test"}) {
    const auto& names = splits.at(split);
    std::vector<std::string> shown(names.begin(), names.begin() + static_cast<long>(std::min<std::size_t>(names.size(), 4)));
    if (names.size() > shown.size()) shown.push_back("...");
    out += (out.empty() ? "" : ", ") + std::string(split) + " " + std::to_string(names.size()) +
           (names.empty() ? "" : " (" + join(shown) + ")");
  }
  return out;
}

int sweeps_per_keyframe_interval(const std::vector<SweepInfo>& sweeps) {
  std::vector<int> spans;
  std::size_t last = sweeps.size();
  for (std::size_t i = 0; i < sweeps.size(); ++i)
    if (sweeps[i].keyframe) {
      if (last < sweeps.size()) spans.push_back(static_cast<int>(i - last) + 1);
      last = i;
    }
  return spans.empty() ? 0 : median_of(spans);
}

double sweep_rate_hz(const std::vector<SweepInfo>& sweeps) {
  if (sweeps.size() < 2) return 0;
  std::vector<double> gaps;
  for (std::size_t i = 1; i < sweeps.size(); ++i) gaps.push_back(sweeps[i].timestamp - sweeps[i - 1].timestamp);
  return 1.0 / median_of(gaps);
}

double sweep_rate_hz(const Dataset& data) {
  std::vector<double> rates;
  for (const auto& scene : data.scenes())
    if (scene.sweeps.size() > 1) rates.push_back(sweep_rate_hz(scene.sweeps));
  return rates.empty() ? 0 : median_of(rates);
}

}  // namespace flowcalib
