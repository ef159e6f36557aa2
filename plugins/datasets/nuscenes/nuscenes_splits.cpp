// The official scene splits of the nuScenes devkit (nuscenes/utils/splits.py), stored as
// ranges of scene numbers. v1.0-trainval holds exactly the official train and val scenes, so
// only val needs listing; v1.0-test is all test; v1.0-mini lists its two val scenes.
#include <array>
#include <charconv>
#include <utility>

#include "nuscenes_dataset.hpp"

namespace flowcalib {
namespace {

using Range = std::pair<int, int>;

constexpr std::array<Range, 26> kTrainvalVal{{
    {3, 3},     {12, 18},   {35, 36},   {38, 39},   {92, 110},  {221, 221}, {268, 278},
    {329, 332}, {344, 346}, {519, 524}, {552, 565}, {625, 627}, {629, 630}, {632, 638},
    {770, 771}, {775, 775}, {777, 778}, {780, 784}, {794, 800}, {802, 802}, {904, 917},
    {919, 931}, {962, 963}, {966, 969}, {971, 972}, {1059, 1073}}};
constexpr std::array<Range, 2> kMiniVal{{{103, 103}, {916, 916}}};

std::optional<int> scene_number(std::string_view name) {
  constexpr std::string_view prefix = "scene-";
  if (!name.starts_with(prefix)) return std::nullopt;
  int n = 0;
  const auto* end = name.data() + name.size();
  const auto [ptr, ec] = std::from_chars(name.data() + prefix.size(), end, n);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return n;
}

template <std::size_t N>
bool in_ranges(const std::array<Range, N>& ranges, int n) {
  for (const auto& [lo, hi] : ranges)
    if (n >= lo && n <= hi) return true;
  return false;
}

}  // namespace

std::optional<std::string> nuscenes_official_split(std::string_view version, std::string_view scene_name) {
  if (version == "v1.0-test") return "test";
  const auto n = scene_number(scene_name);
  if (!n) return std::nullopt;
  if (version == "v1.0-trainval") return in_ranges(kTrainvalVal, *n) ? "val" : "train";
  if (version == "v1.0-mini") return in_ranges(kMiniVal, *n) ? "val" : "train";
  return std::nullopt;
}

}  // namespace flowcalib
