#pragma once
#include <Eigen/Geometry>

#include "flowcalib/types.hpp"

namespace flowcalib::icp {

enum class Method { PointToPlane, PclPointToPoint };

struct Options {
  Method method = Method::PointToPlane;
  double max_correspondence = 0.6;     // m, fine stage
  double coarse_correspondence = 2.5;  // m, coarse stage (no hint)
  double coarse_voxel = 1.0;           // m
  int max_iterations = 30;             // per stage
  double robust_kernel = 0.1;          // m, Tukey's c on point-to-plane residuals
  int normal_neighbours = 10;
  bool use_hint = true;
  int min_points = 20;
};

struct Alignment {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  // target ~ T source
  int iterations = 0;
};

// One stage of ICP from `guess` with correspondences up to `radius`.
Alignment align_point_to_plane(const Matrix3X& source, const Matrix3X& target, const Eigen::Isometry3d& guess,
                               double radius, const Options& options);
Alignment align_pcl_point_to_point(const Matrix3X& source, const Matrix3X& target, const Eigen::Isometry3d& guess,
                                   double radius, const Options& options);

}  // namespace flowcalib::icp
