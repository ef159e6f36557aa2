#include "flowcalib/pipeline/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "flowcalib/data/point_files.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {

void PreprocessStats::add(const PreprocessStats& o) {
  input += o.input, invalid += o.invalid, ego += o.ego, range += o.range;
  boxes += o.boxes, ground += o.ground, output += o.output;
}

namespace {

const ParamTable<PreprocessOptions>& table() {
  static const auto instance = [] {
    ParamTable<PreprocessOptions> t;
    t.add("min_range", [](auto& o) -> auto& { return o.min_range; }, "drop points nearer than this to the vehicle origin (xy), m")
        .add("max_range", [](auto& o) -> auto& { return o.max_range; }, "drop points farther than this (xy), m")
        .add("ego_box", [](auto& o) -> auto& { return o.ego_box; },
             "the car's own returns: min x, y, z, max x, y, z in the vehicle frame")
        .add("remove_boxes", [](auto& o) -> auto& { return o.remove_boxes; }, "remove the points inside the dataset's boxes")
        .add("box_margin", [](auto& o) -> auto& { return o.box_margin; }, "grow each box by this on every side, m")
        .add_enum("ground", [](auto& o) -> auto& { return o.ground; },
                  {{GroundMethod::RansacPlane, "ransac_plane"}, {GroundMethod::Union, "union"}},
                  "ground removal: one RANSAC plane (ours), or UNION's ground disk, global plane and cone-wise "
                  "planes (the paper's III-B)")
        .add("ground_threshold", [](auto& o) -> auto& { return o.ground_threshold; }, "ransac_plane: ground inlier distance, m")
        .add("ground_iterations", [](auto& o) -> auto& { return o.ground_iterations; }, "ransac_plane: RANSAC iterations")
        .add("ground_max_tilt_deg", [](auto& o) -> auto& { return o.ground_max_tilt_deg; },
             "ransac_plane: the ground normal lies within this angle of the vehicle z axis")
        .add("union_disk_radius", [](auto& o) -> auto& { return o.union_ground.disk_radius; },
             "union: the ground disk's radius about the sensor (xy), m")
        .add("union_disk_z", [](auto& o) -> auto& { return o.union_ground.disk_z; },
             "union: the ground disk's lowest and highest z, vehicle frame, m (KITTI's frame is the sensor's: [-2.73, -0.73])")
        .add("union_sample_points", [](auto& o) -> auto& { return o.union_ground.sample_points; },
             "union: points per RANSAC trial")
        .add("union_trials", [](auto& o) -> auto& { return o.union_ground.trials; }, "union: RANSAC trials per plane")
        .add("union_plane_residual", [](auto& o) -> auto& { return o.union_ground.plane_residual; },
             "union: inlier |dz| of the global plane, m")
        .add("union_cones", [](auto& o) -> auto& { return o.union_ground.cones; }, "union: azimuth sectors about the sensor")
        .add("union_cone_min_points", [](auto& o) -> auto& { return o.union_ground.cone_min_points; },
             "union: disk points a cone needs to fit its own plane (else the global plane)")
        .add("union_cone_residual", [](auto& o) -> auto& { return o.union_ground.cone_residual; },
             "union: inlier |dz| of a cone's plane, m")
        .add("union_cone_max_rise", [](auto& o) -> auto& { return o.union_ground.cone_max_rise; },
             "union: a cone plane higher than the global plane at the sensor by more than this is refused, m")
        .add("union_cut", [](auto& o) -> auto& { return o.union_ground.cut; },
             "union: a point at most this far above its cone's plane (or below it) is ground, m")
        .add("ground_cue_corridor", [](auto& o) -> auto& { return o.ground_cue_corridor; },
             "[half length, half width], m: the ground cue's plane refitted on the ground points this near the vehicle's "
             "origin in x and y (ours; []: the plane the ground removal fitted, over the whole range)")
        .add("voxel", [](auto& o) -> auto& { return o.voxel; }, "voxel size of the downsampling, m (0: off)")
        .add("min_points", [](auto& o) -> auto& { return o.min_points; }, "a frame with fewer non-ground points skips its sample");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> preprocess_param_specs() { return table().specs(); }

PreprocessOptions preprocess_options(const Params& p) { return table().read(p); }

void PreprocessOptions::validate() const {
  if (ego_box.size() != 6) throw Error("ego_box: expected 6 values, got " + std::to_string(ego_box.size()));
  if (!(max_range > min_range)) throw Error("max_range: must exceed min_range");
  if (!(ground_threshold > 0)) throw Error("ground_threshold: must be > 0");
  if (ground_iterations < 1) throw Error("ground_iterations: must be >= 1");
  if (!(voxel >= 0)) throw Error("voxel: must be >= 0");
  if (!ground_cue_corridor.empty() && (ground_cue_corridor.size() != 2 || !(ground_cue_corridor[0] > 0) || !(ground_cue_corridor[1] > 0)))
    throw Error("ground_cue_corridor: expected [half length, half width], both above 0 m ([]: off)");
  try {
    union_ground.validate();
  } catch (const Error& e) {
    throw Error(std::string("union_") + e.what());  // the section's keys of UNION's ground
  }
}

void UnionGroundOptions::validate() const {
  if (!(disk_radius > 0)) throw Error("disk_radius: must be > 0");
  if (disk_z.size() != 2 || !(disk_z[0] < disk_z[1])) throw Error("disk_z: expected [lowest, highest] with lowest < highest");
  if (sample_points < 3) throw Error("sample_points: must be >= 3 (a plane)");
  if (trials < 1) throw Error("trials: must be >= 1");
  if (!(plane_residual > 0)) throw Error("plane_residual: must be > 0");
  if (!(cone_residual > 0)) throw Error("cone_residual: must be > 0");
  if (cones < 1) throw Error("cones: must be >= 1");
  if (cone_min_points < 3) throw Error("cone_min_points: must be >= 3");
  if (!std::isfinite(cone_max_rise)) throw Error("cone_max_rise: must be a number");
  if (!std::isfinite(cut)) throw Error("cut: must be a number");
}

namespace {

// The least-squares plane of the ground points within the corridor (the normal: the
// smallest principal axis of their scatter, up); no plane (0 inliers) for fewer than 30.
Plane corridor_plane(const Matrix3X& points, const std::vector<bool>& ground, const std::vector<double>& corridor) {
  std::vector<Eigen::Index> near;
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    if (ground[static_cast<std::size_t>(i)] && std::abs(points(0, i)) <= corridor[0] && std::abs(points(1, i)) <= corridor[1]) near.push_back(i);
  Plane plane;
  if (near.size() < 30) return plane;
  const auto pca = principal_axes(points, near);
  const Eigen::Vector3d n = pca.axes.col(0).z() < 0 ? Eigen::Vector3d(-pca.axes.col(0)) : Eigen::Vector3d(pca.axes.col(0));
  plane.normal = n;
  plane.offset = -n.dot(pca.mean);
  plane.inliers = static_cast<Eigen::Index>(near.size());
  return plane;
}

}  // namespace

Plane remove_ground(const Matrix3X& points, const Eigen::Vector3d& sensor, const PreprocessOptions& o,
                    std::vector<bool>& ground) {
  if (o.ground == GroundMethod::Union) return fit_ground_union(points, sensor, o.union_ground, ground);
  return fit_ground(points, o, ground);
}

long drop_invalid(PointCloud& cloud) {
  std::vector<Eigen::Index> keep;
  keep.reserve(static_cast<std::size_t>(cloud.size()));
  for (Eigen::Index i = 0; i < cloud.size(); ++i)
    if (is_valid_point(cloud.points.col(i))) keep.push_back(i);
  const long dropped = static_cast<long>(cloud.size()) - static_cast<long>(keep.size());
  if (dropped > 0) cloud = cloud.select(keep);
  return dropped;
}

bool in_ego_box(const Eigen::Vector3d& p, const PreprocessOptions& o) {
  const auto& b = o.ego_box;
  return p.x() >= b[0] && p.y() >= b[1] && p.z() >= b[2] && p.x() <= b[3] && p.y() <= b[4] && p.z() <= b[5];
}

PreprocessedFrame preprocess_sweep(PointCloud cloud, const Eigen::Isometry3d& extrinsic, const std::vector<Box>& boxes,
                                   const Eigen::Isometry3d& injection, const PreprocessOptions& o,
                                   PreprocessStats& stats) {
  PreprocessStats s;
  s.input = cloud.size();
  s.invalid = drop_invalid(cloud);
  cloud.transform(extrinsic);
  std::vector<Eigen::Index> keep;
  keep.reserve(static_cast<std::size_t>(cloud.size()));
  for (Eigen::Index i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points.col(i);
    if (in_ego_box(p, o)) {
      ++s.ego;
      continue;
    }
    const double r = p.head<2>().norm();
    if (r < o.min_range || r > o.max_range) {
      ++s.range;
      continue;
    }
    if (o.remove_boxes && std::any_of(boxes.begin(), boxes.end(), [&](const Box& b) { return b.contains(p, o.box_margin); })) {
      ++s.boxes;
      continue;
    }
    keep.push_back(i);
  }
  Matrix3X points(3, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) points.col(static_cast<Eigen::Index>(i)) = injection * cloud.points.col(keep[i]);

  PreprocessedFrame frame;
  if (points.cols() >= 3) {
    std::vector<bool> ground;
    frame.ground = remove_ground(points, injection * extrinsic.translation(), o, ground);
    if (!o.ground_cue_corridor.empty()) frame.ground = corridor_plane(points, ground, o.ground_cue_corridor);
    Matrix3X rest(3, points.cols());
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < points.cols(); ++i)
      if (!ground[static_cast<std::size_t>(i)]) rest.col(n++) = points.col(i);
    s.ground = points.cols() - n;
    points = rest.leftCols(n);
  }
  frame.points = voxel_downsample(points, o.voxel);
  s.output = frame.points.cols();
  stats.add(s);
  return frame;
}

}  // namespace flowcalib
