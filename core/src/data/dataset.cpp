#include "flowcalib/dataset.hpp"

#include "flowcalib/rng.hpp"

#include <algorithm>

#include "flowcalib/error.hpp"
#include "flowcalib/kitti.hpp"
#include "flowcalib/nuscenes.hpp"
#include "flowcalib/point_folder.hpp"
#include "flowcalib/synthetic_world.hpp"

namespace flowcalib {

const std::vector<std::string>& dataset_sources() {
  static const std::vector<std::string> sources = {"synthetic", "nuscenes", "kitti_odometry", "point_folder"};
  return sources;
}

std::vector<ParamSpec> dataset_param_specs(const std::string& source) {
  std::vector<ParamSpec> specs = {{"source", ParamType::String, "synthetic", "where the scenes come from", dataset_sources()}};
  const auto more = source == "nuscenes"         ? nuscenes_param_specs()
                    : source == "kitti_odometry" ? kitti_param_specs()
                    : source == "point_folder"   ? point_folder_param_specs()
                                                 : synthetic_param_specs();
  specs.insert(specs.end(), more.begin(), more.end());
  return specs;
}

std::unique_ptr<Dataset> make_dataset(const Params& params) {
  const auto source = params.get_string("source");
  if (source == "synthetic") return make_synthetic_dataset(params);
  if (source == "nuscenes") return make_nuscenes_dataset(params);
  if (source == "kitti_odometry") return make_kitti_dataset(params);
  if (source == "point_folder") return make_point_folder_dataset(params);
  throw Error("dataset.source: unknown source '" + source + "'; one of: " + join(dataset_sources()));
}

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
