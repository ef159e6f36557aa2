#pragma once
// LiDAR point files: nuScenes .pcd.bin (float32 x5: x, y, z, intensity, ring) and KITTI
// .bin (float32 x4: x, y, z, reflectance), little-endian, in the sensor frame; and PCD
// (DATA ascii or binary; x, y, z and intensity are read).
#include <filesystem>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

enum class PointFormat { Auto, NuScenes, Kitti, Pcd };

// The largest |coordinate| of a valid point, metres in the sensor's frame: a LiDAR sees a few
// hundred metres; a value past 100 km is a corrupt one, dropped as a NaN is (and refused by
// `flowcalib flow`), never fed to a registration that would square it past a double's range.
constexpr double kMaxPointCoordinate = 1e5;
inline bool is_valid_point(const Eigen::Vector3d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxPointCoordinate; }

// Auto picks by name: "*.pcd.bin" is nuScenes, any other "*.bin" KITTI, "*.pcd" PCD. A
// missing, truncated or malformed file is an Error naming the file.
PointCloud read_point_file(const std::filesystem::path& file, PointFormat format = PointFormat::Auto);
void write_point_file(const std::filesystem::path& file, const PointCloud& cloud, PointFormat format = PointFormat::Auto);

}  // namespace flowcalib
