#pragma once
#include <cstdint>
#include <filesystem>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

// A sweep of the densest LiDARs holds a few hundred thousand points: a file claiming more
// than this is refused before anything is allocated.
constexpr std::size_t kMaxPointsPerFile = std::size_t{1} << 24;
// The size of a point file that can be read: an Error naming it unless it is a regular file
// (a folder, a device, a loop of links, none at all each said so).
std::uintmax_t point_file_size(const std::filesystem::path& file);

PointCloud read_pcd(const std::filesystem::path& file);
void write_pcd(const std::filesystem::path& file, const PointCloud& cloud);  // DATA binary, x y z intensity

}  // namespace flowcalib
