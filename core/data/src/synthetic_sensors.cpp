// The synthetic world's sensors (synthetic_world.hpp, SensorPreset): nominal data-sheet
// values, docs/SYNTHETIC_WORLD.md "Sensors" gives their sources and what is approximated.
#include <cmath>

#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace {

struct Preset {
  LidarModel lidar;
  Eigen::Vector3d mount;
  double mount_yaw_deg;
};

Preset preset(SensorPreset p) {
  Preset out{LidarModel{}, {0.943713, 0.0, 1.84023}, -90.0};  // HDL-32E as nuScenes' LIDAR_TOP
  auto& l = out.lidar;
  switch (p) {
    case SensorPreset::Hdl32e:
      break;
    case SensorPreset::Hdl64e:  // KITTI's: 1.73 m up, 0.81 m ahead of the IMU (taken over the rear axle)
      l.beams = 64, l.min_elevation_deg = -24.9, l.max_elevation_deg = 2.0, l.rate_hz = 10, l.azimuth_steps = 1800, l.max_range = 80;
      out.mount = {0.81, -0.31, 1.73}, out.mount_yaw_deg = 0;
      break;
    case SensorPreset::Os1_64:  // Ouster OS1-64 (gen 1), 1024 columns at 10 Hz, on a roof
      l.beams = 64, l.min_elevation_deg = -16.6, l.max_elevation_deg = 16.6, l.rate_hz = 10, l.azimuth_steps = 1024, l.max_range = 80;
      out.mount = {1.2, 0.0, 1.9}, out.mount_yaw_deg = 0;
      break;
    case SensorPreset::Vlp16:  // Velodyne VLP-16 (Puck), 0.2 degree columns at 10 Hz, on a roof
      l.beams = 16, l.min_elevation_deg = -15, l.max_elevation_deg = 15, l.rate_hz = 10, l.azimuth_steps = 1800, l.max_range = 80;
      out.mount = {1.2, 0.0, 1.8}, out.mount_yaw_deg = 0;
      break;
  }
  return out;
}

}  // namespace

const std::vector<std::pair<SensorPreset, std::string>>& sensor_preset_names() {
  static const std::vector<std::pair<SensorPreset, std::string>> names = {
      {SensorPreset::Hdl32e, "hdl32e"}, {SensorPreset::Hdl64e, "hdl64e"}, {SensorPreset::Os1_64, "os1_64"}, {SensorPreset::Vlp16, "vlp16"}};
  return names;
}

void SensorChoice::validate() const {
  if (beams < 0) throw Error("beams: " + std::to_string(beams) + " is below 0 (0: the sensor's)");
  if (!elevations_deg.empty() && (elevations_deg.size() != 2 || !(elevations_deg[0] < elevations_deg[1]) ||
                                  !(elevations_deg[0] > -90) || !(elevations_deg[1] < 90)))
    throw Error("elevations_deg: expected [lowest, highest] degrees, -90 < lowest < highest < 90 ([]: the sensor's)");
  if (!(rate_hz >= 0) || rate_hz > 100) throw Error("rate_hz: " + param_text(rate_hz) + " is not within 0 (the sensor's) and 100 Hz");
  if (azimuth_steps < 0) throw Error("azimuth_steps: " + std::to_string(azimuth_steps) + " is below 0 (0: the sensor's)");
  if (azimuth_steps > 0 && azimuth_steps < 8) throw Error("azimuth_steps: must be at least 8");
  if (!(max_range >= 0)) throw Error("max_range: must be >= 0 (0: the sensor's)");
  if (!mount.empty() && (mount.size() != 4 || !std::isfinite(mount[0] + mount[1] + mount[2] + mount[3]) || !(mount[2] > 0)))
    throw Error("mount: expected [x, y, z, yaw], metres and degrees, z above 0 ([]: the sensor's)");
}

void apply_sensor(const SensorChoice& c, SyntheticOptions& o) {
  const Preset p = preset(c.preset);
  const double range_noise = o.lidar.range_noise, dropout = o.lidar.dropout;
  const bool distortion = o.lidar.motion_distortion;
  o.lidar = p.lidar;
  o.lidar.range_noise = range_noise, o.lidar.dropout = dropout, o.lidar.motion_distortion = distortion;
  o.mount_translation = p.mount, o.mount_yaw_deg = p.mount_yaw_deg;
  if (c.beams > 0) o.lidar.beams = c.beams;
  if (!c.elevations_deg.empty()) o.lidar.min_elevation_deg = c.elevations_deg[0], o.lidar.max_elevation_deg = c.elevations_deg[1];
  if (c.rate_hz > 0) o.lidar.rate_hz = c.rate_hz;
  if (c.azimuth_steps > 0) o.lidar.azimuth_steps = c.azimuth_steps;
  if (c.max_range > 0) o.lidar.max_range = c.max_range;
  if (!c.mount.empty()) o.mount_translation = {c.mount[0], c.mount[1], c.mount[2]}, o.mount_yaw_deg = c.mount[3];
}

int SyntheticOptions::sweeps_per_keyframe() const { return std::max(1, static_cast<int>(std::lround(0.5 * lidar.rate_hz))); }

}  // namespace flowcalib
