#pragma once
// Preprocessing of one sweep (paper III-B; docs/PROTOCOL.md section 4 fixes the order): into
// the vehicle frame, invalid points dropped, ego-return and range crop, points in boxes
// removed, the sample's injected rotation applied, ground removal, voxel downsampling.
#include <vector>

#include "flowcalib/config/params.hpp"
#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

// How the ground is removed: one RANSAC plane (ours), or UNION's scheme (Lentsch et al.,
// NeurIPS 2024), which the paper's III-B follows: a ground disk, a global plane, cone-wise
// planes and a distance cut (docs/PROTOCOL.md section 4).
enum class GroundMethod { RansacPlane, Union };

// UNION's ground removal, with the values UNION's code uses on nuScenes. Heights are in the
// vehicle frame; the disk and the cones are centred on the sensor.
struct UnionGroundOptions {
  double disk_radius = 40.0;                 // step 1: disk points lie within this of the sensor (xy), m
  std::vector<double> disk_z = {-1.0, 1.0};  // and between these heights, m (nuScenes: the sensor 1.84 m up +-1 m)
  int sample_points = 250;                   // points per RANSAC trial (steps 2 and 3)
  int trials = 20;                           // RANSAC trials per plane
  double plane_residual = 0.10;              // step 2: a global-plane inlier's |dz|, m
  int cones = 8;                             // step 3: azimuth sectors about the sensor
  int cone_min_points = 500;                 // disk points a cone needs for a plane of its own
  double cone_residual = 0.05;               // a cone-plane inlier's |dz|, m
  double cone_max_rise = 0.15;               // a cone plane this much higher than the global plane at the sensor is refused, m
  double cut = 0.30;                         // ground: at most this far above its cone's plane (or anywhere below), m
  void validate() const;                     // an Error "KEY: what is wrong" (KEY without union_)
};

struct PreprocessOptions {
  std::vector<double> ego_box = {-1.5, -1.2, -1.0, 4.3, 1.2, 2.5};  // own returns: min xyz, max xyz
  double min_range = 2.0;  // metres from the vehicle origin, in xy
  double max_range = 60.0;
  bool remove_boxes = true;
  double box_margin = 0.2;
  GroundMethod ground = GroundMethod::RansacPlane;
  UnionGroundOptions union_ground;
  double ground_threshold = 0.15;   // RANSAC inlier distance, metres
  int ground_iterations = 200;
  double ground_max_tilt_deg = 10.0;  // the plane's normal within this of the vehicle z axis
  // The ground cue's plane from the ground points within |x| <= [0] and |y| <= [1] of the
  // vehicle's origin (the road the car stands on, not the far lane's camber or the kerbs);
  // empty: the whole ground plane the removal fitted.
  std::vector<double> ground_cue_corridor;
  double voxel = 0.3;               // metres; 0 keeps every point
  int min_points = 200;             // fewer non-ground points and the sample is skipped
  void validate() const;            // an Error "KEY: what is wrong" for the first broken constraint
};

PreprocessOptions preprocess_options(const Params& params);  // checked: throws naming the broken constraint
std::vector<ParamSpec> preprocess_param_specs();

struct PreprocessStats {
  long input = 0, invalid = 0, ego = 0, range = 0, boxes = 0, ground = 0, output = 0;
  void add(const PreprocessStats& o);
};

struct PreprocessedFrame {
  Matrix3X points;  // non-ground, vehicle frame (as the possibly miscalibrated sensor sees it)
  Plane ground;
};

// Whether a vehicle-frame point lies in options.ego_box (the car's own returns).
bool in_ego_box(const Eigen::Vector3d& p, const PreprocessOptions& options);
// Drops the points that are not valid (is_valid_point: non-finite or past 100 km); returns how many.
long drop_invalid(PointCloud& cloud);
// The RANSAC ground plane (PCL) of `points` and the mask of its inliers.
Plane fit_ground(const Matrix3X& points, const PreprocessOptions& options, std::vector<bool>& inlier);
// UNION's ground (see UnionGroundOptions) about the sensor at `sensor`: the mask of the
// ground points, and the global plane (its inliers counted) for the ground cue.
Plane fit_ground_union(const Matrix3X& points, const Eigen::Vector3d& sensor, const UnionGroundOptions& options,
                       std::vector<bool>& ground);
// The ground by options.ground: the plane the ground cue reads and the mask of ground points.
Plane remove_ground(const Matrix3X& points, const Eigen::Vector3d& sensor, const PreprocessOptions& options,
                    std::vector<bool>& ground);

// `boxes` in the vehicle frame; `injection` moves the vehicle-frame points to where the
// miscalibrated sensor perceives them (injection_transform).
PreprocessedFrame preprocess_sweep(PointCloud cloud, const Eigen::Isometry3d& extrinsic, const std::vector<Box>& boxes,
                                   const Eigen::Isometry3d& injection, const PreprocessOptions& options,
                                   PreprocessStats& stats);

}  // namespace flowcalib
