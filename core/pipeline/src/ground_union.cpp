// UNION's ground removal (Lentsch et al., "UNION: Unsupervised 3D Object Detection using
// Object Appearance-based Pseudo-Classes", NeurIPS 2024), which the paper's III-B follows,
// written from its published description (docs/PROTOCOL.md section 4):
//   1. the ground disk: points within disk_radius of the sensor, between the disk_z heights;
//   2. the global plane: a RANSAC regression of z on (x, y) over the disk;
//   3. per azimuth cone about the sensor, a RANSAC plane of the cone's disk points where the
//      cone has enough of them and the plane is not too high at the sensor, else the global
//      plane; a point at most `cut` above its cone's plane, or anywhere below it, is ground.
// Two differences: UNION stacks the 5 sweeps either side of a sweep first (here each sweep
// stands alone, as the sample's frames are far apart), and it measures the cones' azimuth
// in the global plane's frame (here in the vehicle's, the same for a near-level plane).
#include <Eigen/LU>
#include <cmath>
#include <optional>

#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/util/rng.hpp"

namespace flowcalib {
namespace {

// z = a x + b y + c.
struct HeightPlane {
  Eigen::Vector3d coef = Eigen::Vector3d::Zero();
  [[nodiscard]] double height(double x, double y) const { return coef[0] * x + coef[1] * y + coef[2]; }
  [[nodiscard]] double residual(const Eigen::Vector3d& p) const { return p.z() - height(p.x(), p.y()); }
  [[nodiscard]] double distance_above(const Eigen::Vector3d& p) const {
    return residual(p) / std::sqrt(coef[0] * coef[0] + coef[1] * coef[1] + 1.0);
  }
  [[nodiscard]] Plane plane(Eigen::Index inliers) const {
    const Eigen::Vector3d n(-coef[0], -coef[1], 1.0);
    const double norm = n.norm();
    return {n / norm, -coef[2] / norm, inliers};
  }
};

// The least-squares plane of the first `count` points of `indices`; none when degenerate.
std::optional<HeightPlane> least_squares(const Matrix3X& p, const std::vector<Eigen::Index>& indices, std::size_t count) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3d q = p.col(indices[k]);
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    normal += row * row.transpose();
    rhs += row * q.z();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(normal);
  if (lu.rank() < 3) return std::nullopt;
  return HeightPlane{lu.solve(rhs)};
}

struct PlaneFit {
  HeightPlane plane;
  Eigen::Index inliers = 0;
};

// RANSAC as a regression of z: each trial fits `sample_points` random candidates, the one
// with the most candidates within `residual` wins and is refitted on them.
std::optional<PlaneFit> ransac(const Matrix3X& p, const std::vector<Eigen::Index>& candidates, const UnionGroundOptions& o,
                               double residual, std::uint64_t seed) {
  if (candidates.size() < 3) return std::nullopt;
  const std::size_t k = std::min(candidates.size(), static_cast<std::size_t>(o.sample_points));
  std::vector<Eigen::Index> pool = candidates;
  Rng rng(seed);
  const auto inliers_of = [&](const HeightPlane& h) {
    std::vector<Eigen::Index> in;
    for (const auto i : candidates)
      if (std::abs(h.residual(p.col(i))) <= residual) in.push_back(i);
    return in;
  };
  std::optional<HeightPlane> best;
  std::size_t best_count = 0;
  for (int trial = 0; trial < o.trials; ++trial) {
    for (std::size_t j = 0; j < k; ++j)  // a partial shuffle: the first k are a fresh draw
      std::swap(pool[j], pool[j + static_cast<std::size_t>(rng.uniform() * static_cast<double>(pool.size() - j))]);
    const auto model = least_squares(p, pool, k);
    if (!model) continue;
    const std::size_t count = inliers_of(*model).size();
    if (!best || count > best_count) best = model, best_count = count;
  }
  if (!best) return std::nullopt;
  const auto in = inliers_of(*best);
  const auto refit = in.size() >= 3 ? least_squares(p, in, in.size()) : std::nullopt;
  return PlaneFit{refit ? *refit : *best, static_cast<Eigen::Index>(in.size())};
}

}  // namespace

Plane fit_ground_union(const Matrix3X& points, const Eigen::Vector3d& sensor, const UnionGroundOptions& o,
                       std::vector<bool>& ground) {
  ground.assign(static_cast<std::size_t>(points.cols()), false);
  const auto cone_of = [&](const Eigen::Vector3d& q) {
    const double azimuth = std::atan2(q.y() - sensor.y(), q.x() - sensor.x()) + M_PI;  // [0, 2 pi]
    return std::min(static_cast<int>(azimuth / (2 * M_PI) * o.cones), o.cones - 1);
  };
  std::vector<Eigen::Index> disk;
  std::vector<std::vector<Eigen::Index>> cone_disk(static_cast<std::size_t>(o.cones));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d q = points.col(i);
    if ((q - sensor).head<2>().norm() > o.disk_radius || q.z() < o.disk_z[0] || q.z() > o.disk_z[1]) continue;
    disk.push_back(i);
    cone_disk[static_cast<std::size_t>(cone_of(q))].push_back(i);
  }
  const auto global = ransac(points, disk, o, o.plane_residual, 0);
  if (!global) return Plane{Eigen::Vector3d::UnitZ(), 0.0, 0};  // no ground found: nothing removed
  const double global_height = global->plane.height(sensor.x(), sensor.y());
  std::vector<HeightPlane> cone_plane(cone_disk.size(), global->plane);
  for (std::size_t c = 0; c < cone_disk.size(); ++c) {
    if (cone_disk[c].size() < static_cast<std::size_t>(o.cone_min_points)) continue;
    const auto fit = ransac(points, cone_disk[c], o, o.cone_residual, c + 1);
    if (fit && fit->plane.height(sensor.x(), sensor.y()) - global_height <= o.cone_max_rise) cone_plane[c] = fit->plane;
  }
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d q = points.col(i);
    ground[static_cast<std::size_t>(i)] = cone_plane[static_cast<std::size_t>(cone_of(q))].distance_above(q) <= o.cut;
  }
  return global->plane.plane(global->inliers);
}

}  // namespace flowcalib
