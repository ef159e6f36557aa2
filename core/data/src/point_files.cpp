#include "flowcalib/data/point_files.hpp"

#include <fstream>
#include <limits>
#include <vector>

#include "flowcalib/util/error.hpp"
#include "pcd_file.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

PointFormat resolve(const fs::path& file, PointFormat format) {
  if (format != PointFormat::Auto) return format;
  const auto name = file.filename().string();
  if (name.ends_with(".pcd.bin")) return PointFormat::NuScenes;
  if (name.ends_with(".bin")) return PointFormat::Kitti;
  if (name.ends_with(".pcd")) return PointFormat::Pcd;
  throw Error(file.string() + ": unknown point file type (expected .pcd.bin, .bin or .pcd)");
}

std::size_t floats_per_point(PointFormat f) { return f == PointFormat::NuScenes ? 5 : 4; }
const char* format_name(PointFormat f) {
  return f == PointFormat::NuScenes ? "nuScenes .pcd.bin, float32 x5" : "KITTI .bin, float32 x4";
}

}  // namespace

std::uintmax_t point_file_size(const fs::path& file) {
  std::error_code ec;
  const auto status = fs::status(file, ec);
  if (status.type() == fs::file_type::not_found) throw Error(file.string() + ": no such point file");
  if (ec) throw Error(file.string() + ": " + ec.message());
  if (status.type() == fs::file_type::directory) throw Error(file.string() + ": a folder, not a point file");
  if (status.type() != fs::file_type::regular) throw Error(file.string() + ": not a regular file (a device or a pipe?)");
  const auto bytes = fs::file_size(file, ec);
  if (ec) throw Error(file.string() + ": " + ec.message());
  return bytes;
}

PointCloud read_point_file(const fs::path& file, PointFormat format) {
  format = resolve(file, format);
  if (format == PointFormat::Pcd) return read_pcd(file);
  const auto bytes = point_file_size(file);
  const std::size_t stride = floats_per_point(format) * sizeof(float);
  if (bytes % stride != 0)
    throw Error(file.string() + ": size " + std::to_string(bytes) + " bytes is not a multiple of " +
                std::to_string(stride) + " (" + format_name(format) + "); the file is truncated or not of this format");
  if (bytes / stride > kMaxPointsPerFile)
    throw Error(file.string() + ": " + std::to_string(bytes / stride) + " points (" + std::to_string(bytes) + " bytes), more than the " +
                std::to_string(kMaxPointsPerFile) + " a sweep may hold");
  std::vector<float> raw(bytes / sizeof(float));
  std::ifstream in(file, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(bytes)))
    throw Error(file.string() + ": read failed");
  const auto n = static_cast<Eigen::Index>(bytes / stride);
  const std::size_t k = floats_per_point(format);
  PointCloud c;
  c.points.resize(3, n);
  c.intensity.resize(static_cast<std::size_t>(n));
  if (format == PointFormat::NuScenes) c.ring.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const float* p = raw.data() + static_cast<std::size_t>(i) * k;
    c.points.col(i) << p[0], p[1], p[2];
    c.intensity[static_cast<std::size_t>(i)] = p[3];
    if (format != PointFormat::NuScenes) continue;
    // A ring that is no laser's number (NaN, negative, past 255) marks a corrupt point: it is
    // made invalid, and dropped and counted with the others.
    if (p[4] >= 0.0F && p[4] <= 255.0F)
      c.ring[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(p[4]);
    else
      c.points.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  return c;
}

void write_point_file(const fs::path& file, const PointCloud& c, PointFormat format) {
  format = resolve(file, format);
  if (format == PointFormat::Pcd) return write_pcd(file, c);
  const std::size_t k = floats_per_point(format);
  std::vector<float> raw(static_cast<std::size_t>(c.size()) * k, 0.0F);
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    float* p = raw.data() + static_cast<std::size_t>(i) * k;
    for (int d = 0; d < 3; ++d) p[d] = static_cast<float>(c.points(d, i));
    if (!c.intensity.empty()) p[3] = c.intensity[static_cast<std::size_t>(i)];
    if (format == PointFormat::NuScenes && !c.ring.empty()) p[4] = c.ring[static_cast<std::size_t>(i)];
  }
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out.write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size() * sizeof(float))))
    throw Error(file.string() + ": cannot write");
}

}  // namespace flowcalib
