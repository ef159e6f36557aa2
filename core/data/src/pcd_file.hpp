#pragma once
#include <filesystem>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

PointCloud read_pcd(const std::filesystem::path& file);
void write_pcd(const std::filesystem::path& file, const PointCloud& cloud);  // DATA binary, x y z intensity

}  // namespace flowcalib
