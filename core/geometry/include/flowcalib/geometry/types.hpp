#pragma once
// The plain data types that flow between the pipeline's stages (docs/ARCHITECTURE.md).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace flowcalib {

using Matrix3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

// A LiDAR cloud. Positions are columns; the optional channels are empty or one per point.
struct PointCloud {
  Matrix3X points;
  std::vector<float> intensity;
  std::vector<std::uint8_t> ring;
  std::vector<float> time;  // seconds relative to the sweep's timestamp

  [[nodiscard]] Eigen::Index size() const { return points.cols(); }
  [[nodiscard]] bool empty() const { return points.cols() == 0; }
  // The points at `indices`, channels included.
  [[nodiscard]] PointCloud select(const std::vector<Eigen::Index>& indices) const;
  void transform(const Eigen::Isometry3d& T);
};

// An oriented box: centre, size (length along heading, width, height), heading about z.
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  // l, w, h
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  bool moving = false;
  std::string category;
  std::string instance;  // the same object in every sweep, "" when unknown

  [[nodiscard]] bool contains(const Eigen::Vector3d& p, double margin = 0.0) const;
  [[nodiscard]] Box transformed(const Eigen::Isometry3d& T) const;
};

// A plane n . x + d = 0 with |n| = 1 and n_z > 0.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Eigen::Index inliers = 0;
};

// Scene flow of one sample, anchored at the keyframe's points (paper III-C, III-D):
// steps[k] moves every anchored point from its position in selected frame k to frame k+1,
// frames in time order, the keyframe last.
struct FlowField {
  Matrix3X anchor;              // keyframe points
  std::vector<Matrix3X> steps;  // one per consecutive pair of selected frames
  std::vector<double> dt;       // seconds per step

  // Positions of the anchored points in frame k (k = steps.size() is the keyframe).
  [[nodiscard]] Matrix3X positions(std::size_t k) const;
};

// One step of flow between two clouds, as a flow estimator returns it, and what it may start from.
struct PairFlow {
  Matrix3X flow;                               // one vector per source point, source -> target
  std::optional<Eigen::Isometry3d> transform;  // set by rigid estimators: flow = T x - x
  int iterations = 0;
};

struct FlowHint {
  // A guess of the motion source -> target (e.g. the previous step's), when there is one.
  std::optional<Eigen::Isometry3d> initial_motion;
  double dt = 0;  // seconds from the source's sweep to the target's (0: not known)
};

// Named feature blocks; each row of a block is one vector (one row for global features).
using FeatureSet = std::map<std::string, Eigen::MatrixXf>;

enum Axis : int { kRoll = 0, kPitch = 1, kYaw = 2 };
inline constexpr std::array<const char*, 3> kAxisNames = {"roll", "pitch", "yaw"};

// The frame whose axes a sample's roll, pitch and yaw are about (injection.frame,
// docs/PROTOCOL.md section 3): the vehicle's (x forward, y left, z up) or the LiDAR's own
// (nuScenes LIDAR_TOP: x right, y forward, z up), roll about x, pitch about y, yaw about z.
enum class AxisFrame { Vehicle, Lidar };
const char* to_string(AxisFrame frame);

// What was injected into a sample (docs/PROTOCOL.md section 3); degrees.
struct SampleTruth {
  Eigen::Vector3d angles_deg = Eigen::Vector3d::Zero();
  std::array<bool, 3> perturbed = {false, false, false};
  AxisFrame frame = AxisFrame::Vehicle;
  [[nodiscard]] bool misaligned() const { return perturbed[0] || perturbed[1] || perturbed[2]; }
};

// The axis combinations, in the order of `InjectionOptions::mix`; a truth's is the one of its
// perturbed axes.
inline constexpr std::array<const char*, 8> kCombinations = {
    "aligned", "roll", "pitch", "yaw", "roll+pitch", "roll+yaw", "pitch+yaw", "roll+pitch+yaw"};
std::string combination_name(const SampleTruth& truth);
// aligned, or by the largest |angle|: hard (0.5, 1], medium (1, 2], easy (2, 5] degrees.
std::string severity_name(const SampleTruth& truth);

// What a detector sees of one sample: the flow, the features and the ground planes
// preprocessing fitted on each selected frame (in time order, the keyframe last), all in
// the vehicle frame, and the axes its answer is about.
struct DetectorSample {
  std::string id;
  FlowField flow;
  FeatureSet features;
  std::vector<Plane> ground;
  // The run's axes in vehicle coordinates: column a is the axis of angle a (roll, pitch,
  // yaw). The identity with injection.frame: vehicle, the LiDAR's mounting rotation with
  // lidar. A detector that reasons in the vehicle frame converts (axis_frame.hpp).
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
};

// A detector's answer for one sample. Angles are estimates (degrees) where the detector
// makes them; sigma is NaN and observable false where it does not.
struct Prediction {
  double p_global = 0.0;
  bool misaligned = false;
  std::array<double, 3> p_axis = {0, 0, 0};
  std::array<bool, 3> axis_misaligned = {false, false, false};
  std::array<double, 3> angle_deg = {0, 0, 0};
  std::array<double, 3> sigma_deg = {0, 0, 0};
  std::array<bool, 3> observable = {false, false, false};
};

}  // namespace flowcalib
