#pragma once
// LiDAR point files: nuScenes .pcd.bin (float32 x5: x, y, z, intensity, ring) and KITTI
// .bin (float32 x4: x, y, z, reflectance), little-endian, in the sensor frame; and PCD
// (DATA ascii or binary; x, y, z and intensity are read).
#include <filesystem>

#include "flowcalib/types.hpp"

namespace flowcalib {

enum class PointFormat { Auto, NuScenes, Kitti, Pcd };

// Auto picks by name: "*.pcd.bin" is nuScenes, any other "*.bin" KITTI, "*.pcd" PCD. A
// missing, truncated or malformed file is an Error naming the file.
PointCloud read_point_file(const std::filesystem::path& file, PointFormat format = PointFormat::Auto);
void write_point_file(const std::filesystem::path& file, const PointCloud& cloud, PointFormat format = PointFormat::Auto);

}  // namespace flowcalib
