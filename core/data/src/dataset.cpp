#include "flowcalib/data/dataset.hpp"

#include <algorithm>

#include "flowcalib/util/rng.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {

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

}  // namespace flowcalib
