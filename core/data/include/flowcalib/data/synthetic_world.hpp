#pragma once
// A procedural street seen by a ray-cast rotating LiDAR (dataset.source: synthetic).
// Deterministic from a seed: the same options give the same sweeps on any thread count.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "flowcalib/data/dataset.hpp"

namespace flowcalib {

struct LidarModel {
  int beams = 32;                  // HDL-32E, as on nuScenes LIDAR_TOP
  double min_elevation_deg = -30.67;
  double max_elevation_deg = 10.67;
  int azimuth_steps = 1085;        // per turn: about 34k points a sweep, as nuScenes has
  double rate_hz = 20.0;
  double max_range = 70.0;         // metres
  double min_range = 0.3;
  double range_noise = 0.02;       // metres, 1 sigma
  double dropout = 0.02;           // share of returns lost
  bool motion_distortion = true;   // cast each azimuth column from the pose at its own time (nuScenes does not de-skew)
};

// The rotating LiDARs the synthetic world can twin (docs/SYNTHETIC_WORLD.md, "Sensors"):
// nominal data-sheet beams, rate, columns and range, mounted as on a car that carries one.
enum class SensorPreset { Hdl32e, Hdl64e, Os1_64, Vlp16 };
const std::vector<std::pair<SensorPreset, std::string>>& sensor_preset_names();

// A preset with what the user's sensor has otherwise: 0 or empty keeps the preset's.
struct SensorChoice {
  SensorPreset preset = SensorPreset::Hdl32e;
  int beams = 0;
  std::vector<double> elevations_deg;  // the lowest and highest beam, degrees
  double rate_hz = 0;
  int azimuth_steps = 0;               // columns a turn
  double max_range = 0;                // metres
  std::vector<double> mount;           // x, y, z (m, the vehicle's origin on the ground below the rear axle), yaw (deg)
  void validate() const;               // an Error "KEY: what is wrong"
};

struct SyntheticOptions;
// options.lidar and its mounting as `choice` makes them.
void apply_sensor(const SensorChoice& choice, SyntheticOptions& options);

struct SyntheticOptions {
  std::uint64_t seed = 1;
  int train_scenes = 8;
  int val_scenes = 0;
  int test_scenes = 8;
  double seconds = 10.0;  // per scene
  double max_speed = 14.0;       // m/s
  int moving_objects = 4;   // cars
  int pedestrians = 4;      // on the pavements
  int cyclists = 1;         // at the kerb
  double body_tilt_deg_per_mps2 = 0.08;  // body pitch / roll per m/s^2 of acceleration
  double max_grade = 0.04;               // steepest road slope (rise over run)
  double camber = 0.02;                  // road slope from the crown to the kerb
  LidarModel lidar;
  // Sensor -> vehicle: nuScenes LIDAR_TOP, 1.84 m up, turned -90 degrees in yaw.
  Eigen::Vector3d mount_translation{0.943713, 0.0, 1.84023};
  double mount_yaw_deg = -90.0;
  // Throws an Error naming the first key out of range ("seconds: 0.5 is below 1 s, ...").
  void validate() const;
  // Keyframes 0.5 s apart, as nuScenes' (2 Hz): 10 sweeps at 20 Hz, 5 at 10 Hz.
  [[nodiscard]] int sweeps_per_keyframe() const;
};

// One primitive of the world; boxes turn about z only.
struct WorldShape {
  enum class Type { Box, Cylinder, Sphere } type = Type::Box;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // Box: centre; Cylinder: base; Sphere: centre
  Eigen::Vector3d size = Eigen::Vector3d::Ones();    // Box: l, w, h; Cylinder: radius, -, height; Sphere: radius
  double heading = 0.0;
  float intensity = 30.0F;
  bool foliage = false;  // returns scatter and drop out
};

struct MovingObject {
  double station0 = 0.0;  // along the path, metres
  double speed = 0.0;     // along the path; negative drives against it
  double lateral = 0.0;
  Eigen::Vector3d size{4.5, 1.9, 1.6};
  std::string category = "vehicle.car";
};

// The ground's height, world frame: a sum of long waves (road grade of a few percent) plus
// the road's camber, which falls from the crown between the carriageways to the kerbs and
// is kept on a 1 m grid along the path (bilinear between its nodes).
struct Terrain {
  struct Wave {
    Eigen::Vector2d k = Eigen::Vector2d::Zero();  // rad/m
    double amplitude = 0, phase = 0;
  };
  std::vector<Wave> waves;
  double camber = 0;  // slope across the road, rise over run
  Eigen::Vector2d grid_origin = Eigen::Vector2d::Zero();
  int grid_nx = 0, grid_ny = 0;
  std::vector<float> camber_grid;  // height offsets, row-major in y
  double camber_outside = 0;       // the offset off the grid: the kerbs' level

  [[nodiscard]] double height(const Eigen::Vector2d& p) const;
  [[nodiscard]] Eigen::Vector2d gradient(const Eigen::Vector2d& p) const;
  [[nodiscard]] double max_slope() const;  // bound of |gradient|
};

// A planned path: stations every `step` metres with position and heading.
struct Path {
  double step = 0.5;
  std::vector<Eigen::Vector2d> points;
  std::vector<double> headings;
  [[nodiscard]] double length() const { return step * static_cast<double>(points.size() - 1); }
  // Position and heading at station s (clamped to the path), linear between stations.
  [[nodiscard]] Eigen::Vector3d at(double s) const;  // x, y, heading
};

struct SyntheticScene {
  SceneInfo info;
  std::uint64_t seed = 0;  // of the scene's sensor noise
  Path path;
  Terrain terrain;
  std::vector<WorldShape> shapes;  // static
  std::vector<Box> parked;         // boxes of the static cars among the shapes (world frame)
  std::vector<MovingObject> movers;
  double track_dt = 0.01;                  // ego state every track_dt seconds from t = 0:
  std::vector<std::array<double, 5>> track;  // x, y, heading, body roll, body pitch
  double start_station = 0.0;               // where the ego car starts along the path
};

SyntheticScene make_synthetic_scene(const SyntheticOptions& options, int index, const std::string& split);
std::vector<Box> moving_boxes(const SyntheticScene& scene, double t);
Eigen::Isometry3d ego_pose_at(const SyntheticScene& scene, double t);
PointCloud cast_sweep(const SyntheticScene& scene, const SyntheticOptions& options, std::size_t sweep);

std::vector<ParamSpec> synthetic_param_specs();
std::unique_ptr<Dataset> make_synthetic_dataset(const Params& params);

class SyntheticDataset final : public Dataset {
 public:
  explicit SyntheticDataset(SyntheticOptions options);
  [[nodiscard]] const std::vector<SceneInfo>& scenes() const override { return infos_; }
  [[nodiscard]] PointCloud load_sweep(std::size_t scene, std::size_t sweep) const override;
  [[nodiscard]] std::vector<Box> boxes(std::size_t scene, std::size_t sweep) const override;

 private:
  SyntheticOptions options_;
  std::vector<SyntheticScene> scenes_;
  std::vector<SceneInfo> infos_;
};

}  // namespace flowcalib
