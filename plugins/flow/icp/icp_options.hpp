#pragma once
#include <Eigen/Geometry>

#include <cstdio>
#include <string>

#include "flowcalib/util/error.hpp"

#include "flowcalib/geometry/types.hpp"
#include "flowcalib/util/thread_pool.hpp"

namespace flowcalib::icp {

enum class Method { PointToPlane, PclPointToPoint };

struct Options {
  Method method = Method::PointToPlane;
  double max_correspondence = 0.3;     // m, fine stage
  double coarse_correspondence = 2.5;  // m, coarse stage (no hint)
  double coarse_voxel = 1.0;           // m
  double max_speed = 25.0;             // m/s: the coarse radius covers max_speed x dt (ours)
  int max_iterations = 30;             // per stage
  double robust_kernel = 0.1;          // m, Tukey's c on point-to-plane residuals
  int normal_neighbours = 20;          // enough to span two LiDAR rings on the ground
  double source_voxel = 0.0;           // m: the fine stage aligns one source point per voxel (0: all)
  bool use_hint = true;
  int min_points = 20;
  int threads = 0;                     // <= 0: one per usable CPU
  void validate() const;               // an Error "KEY: what is wrong" for the first broken constraint
};

struct Alignment {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  // target ~ T source
  int iterations = 0;
};

// An Error unless `min_points` of the source points found a target point within `radius`
// (`near` of them) with a surface normal there (`usable`): clouds that do not overlap (or
// coordinates too large to compare) have no motion to give, nor do targets whose points
// have no plane through their neighbours (too sparse, on a line, all in one place).
inline void require_overlap(long near, long usable, Eigen::Index source_points, double radius, const Options& o) {
  if (usable >= o.min_points) return;
  char within[32];
  std::snprintf(within, sizeof within, "%g", radius);
  const auto counts = " of " + std::to_string(source_points) + " source points have a target point within " + within + " m";
  if (near >= o.min_points)
    throw Error("icp: " + std::to_string(near) + counts + ", but only " + std::to_string(usable) + " of those a surface normal there (min_points " +
                std::to_string(o.min_points) + "): the target's geometry is degenerate (too sparse, on a line or in one place for a plane "
                "through its " + std::to_string(o.normal_neighbours) + " nearest neighbours)");
  throw Error("icp: " + std::to_string(near) + counts + " (min_points " + std::to_string(o.min_points) + "): the clouds do not overlap");
}

// One stage of ICP from `guess` with correspondences up to `radius`.
Alignment align_point_to_plane(const Matrix3X& source, const Matrix3X& target, const Eigen::Isometry3d& guess,
                               double radius, const Options& options, ThreadPool& pool);
Alignment align_pcl_point_to_point(const Matrix3X& source, const Matrix3X& target, const Eigen::Isometry3d& guess,
                                   double radius, const Options& options, ThreadPool& pool);

}  // namespace flowcalib::icp
