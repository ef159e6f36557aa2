#pragma once
// Preprocessing of one sweep (paper III-B; DESIGN.md section 6 fixes the order): into the
// vehicle frame, invalid points dropped, ego-return and range crop, points in boxes removed,
// the sample's injected rotation applied, RANSAC ground removal, voxel downsampling.
#include <vector>

#include "flowcalib/params.hpp"
#include "flowcalib/types.hpp"

namespace flowcalib {

struct PreprocessOptions {
  std::vector<double> ego_box = {-1.5, -1.2, -1.0, 4.3, 1.2, 2.5};  // own returns: min xyz, max xyz
  double min_range = 2.0;  // metres from the vehicle origin, in xy
  double max_range = 60.0;
  bool remove_boxes = true;
  double box_margin = 0.2;
  double ground_threshold = 0.15;   // RANSAC inlier distance, metres
  int ground_iterations = 200;
  double ground_max_tilt_deg = 10.0;  // the plane's normal within this of the vehicle z axis
  double voxel = 0.3;               // metres; 0 keeps every point
  int min_points = 200;             // fewer non-ground points and the sample is skipped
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
// Drops points with a non-finite coordinate; returns how many.
long drop_invalid(PointCloud& cloud);
// The RANSAC ground plane (PCL) of `points` and the mask of its inliers.
Plane fit_ground(const Matrix3X& points, const PreprocessOptions& options, std::vector<bool>& inlier);
// One point per voxel, in the order of each voxel's first point: the centroid of its points
// or (First) that first point itself, which keeps the points unbiased samples of surfaces.
enum class VoxelPoint { Centroid, First };
Matrix3X voxel_downsample(const Matrix3X& points, double voxel, VoxelPoint keep = VoxelPoint::Centroid);

// `boxes` in the vehicle frame; `injection` rotates the vehicle-frame points (p' = R_e p).
PreprocessedFrame preprocess_sweep(PointCloud cloud, const Eigen::Isometry3d& extrinsic, const std::vector<Box>& boxes,
                                   const Eigen::Matrix3d& injection, const PreprocessOptions& options,
                                   PreprocessStats& stats);

}  // namespace flowcalib
