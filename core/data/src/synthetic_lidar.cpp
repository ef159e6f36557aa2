// Ray casting of the synthetic world by a rotating multi-beam LiDAR. Candidate shapes are
// binned by world azimuth once per sweep so each ray tests only the few it can hit.
#include <array>
#include <cmath>
#include <limits>

#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/rng.hpp"

namespace flowcalib {
namespace {

constexpr int kAzimuthBins = 720;
constexpr double kNoHit = std::numeric_limits<double>::infinity();
constexpr double kFoliagePassThrough = 0.35;

// Nearest positive hit of the ray o + t d with a box given by centre, rotation and half size.
double hit_box(const Eigen::Vector3d& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& half,
               const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d lo = R.transpose() * (o - c);
  const Eigen::Vector3d ld = R.transpose() * d;
  double t0 = -kNoHit, t1 = kNoHit;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(ld[k]) < 1e-12) {
      if (std::abs(lo[k]) > half[k]) return kNoHit;
      continue;
    }
    double a = (-half[k] - lo[k]) / ld[k];
    double b = (half[k] - lo[k]) / ld[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return kNoHit;
  }
  return t0 > 0 ? t0 : kNoHit;
}

double hit_cylinder(const WorldShape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double r = s.size.x();
  const double top = s.center.z() + s.size.z();
  const Eigen::Vector2d oc = o.head<2>() - s.center.head<2>();
  const Eigen::Vector2d dd = d.head<2>();
  double best = kNoHit;
  const double a = dd.squaredNorm();
  if (a > 1e-12) {
    const double b = oc.dot(dd);
    const double disc = b * b - a * (oc.squaredNorm() - r * r);
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + t * d.z();
      if (t > 0 && z >= s.center.z() && z <= top) best = t;
    }
  }
  if (std::abs(d.z()) > 1e-12) {  // the top cap
    const double t = (top - o.z()) / d.z();
    if (t > 0 && t < best && (oc + t * dd).squaredNorm() <= r * r) best = t;
  }
  return best;
}

double hit_sphere(const WorldShape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d oc = o - s.center;
  const double b = oc.dot(d);
  const double disc = b * b - (oc.squaredNorm() - s.size.x() * s.size.x());
  if (disc < 0) return kNoHit;
  const double t = -b - std::sqrt(disc);
  return t > 0 ? t : kNoHit;
}

// The first crossing of the ray with the terrain: steps that can never pass the surface
// (the height above it shrinks at most at |d_z| + max slope per metre along the ray).
double hit_terrain(const Terrain& terrain, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double reach) {
  const double rate = -d.z() + terrain.max_slope() * d.head<2>().norm();
  if (rate <= 1e-9) return kNoHit;
  double t = 0;
  for (int i = 0; i < 64 && t <= reach; ++i) {
    const Eigen::Vector3d p = o + t * d;
    const double above = p.z() - terrain.height(p.head<2>());
    if (above < 1e-4) return t;
    t += above / rate;
  }
  return kNoHit;
}

int azimuth_bin(double azimuth) {
  const double u = azimuth / (2 * M_PI) + 0.5;  // atan2 range -> [0, 1]
  return std::clamp(static_cast<int>(u * kAzimuthBins), 0, kAzimuthBins - 1);
}

struct Candidates {
  std::vector<std::vector<int>> bins = std::vector<std::vector<int>>(kAzimuthBins);
  std::vector<Eigen::Matrix3d> rotation;  // of each shape (boxes)
};

Candidates bin_shapes(const SyntheticScene& scene, const Eigen::Vector3d& origin, double reach, double pad) {
  Candidates c;
  c.rotation.resize(scene.shapes.size(), Eigen::Matrix3d::Identity());
  for (std::size_t i = 0; i < scene.shapes.size(); ++i) {
    const auto& s = scene.shapes[i];
    double radius = s.size.x();
    if (s.type == WorldShape::Type::Box) {
      radius = 0.5 * std::hypot(s.size.x(), s.size.y());
      c.rotation[i] = Eigen::AngleAxisd(s.heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    }
    const Eigen::Vector2d rel = s.center.head<2>() - origin.head<2>();
    const double dist = rel.norm();
    if (dist - radius > reach) continue;
    const double half = dist > radius + pad ? std::asin(radius / dist) + pad / dist + 0.01 : M_PI;
    const double center = std::atan2(rel.y(), rel.x());
    const int first = azimuth_bin(std::max(-M_PI, center - half));
    const int span = half >= M_PI ? kAzimuthBins : static_cast<int>(std::ceil(2 * half / (2 * M_PI) * kAzimuthBins)) + 2;
    for (int k = 0; k < std::min(span, kAzimuthBins); ++k)
      c.bins[static_cast<std::size_t>((first + k) % kAzimuthBins)].push_back(static_cast<int>(i));
  }
  return c;
}

}  // namespace

PointCloud cast_sweep(const SyntheticScene& scene, const SyntheticOptions& o, std::size_t sweep) {
  const auto& lidar = o.lidar;
  const double t_sweep = scene.info.sweeps.at(sweep).timestamp;
  const double period = 1.0 / lidar.rate_hz;
  Rng rng(mix(scene.seed, sweep));
  const Eigen::Isometry3d& extrinsic = scene.info.extrinsic;

  std::vector<double> sin_e(static_cast<std::size_t>(lidar.beams)), cos_e(sin_e.size());
  for (int b = 0; b < lidar.beams; ++b) {
    const double e = (lidar.min_elevation_deg +
                      (lidar.max_elevation_deg - lidar.min_elevation_deg) * b / std::max(1, lidar.beams - 1)) *
                     kDegToRad;
    sin_e[static_cast<std::size_t>(b)] = std::sin(e);
    cos_e[static_cast<std::size_t>(b)] = std::cos(e);
  }
  const Eigen::Vector3d mid_origin = (ego_pose_at(scene, t_sweep + 0.5 * period) * extrinsic).translation();
  const Candidates candidates = bin_shapes(scene, mid_origin, lidar.max_range, lidar.motion_distortion ? 1.0 : 0.1);
  // The car's own body (a compact car, rear axle at the origin), in the vehicle frame: the
  // lower body with hood and boot, and the cabin under the sensor. Its returns are real, as
  // nuScenes has them; preprocessing crops them.
  const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 2> body = {{{{1.35, 0.0, 0.55}, {2.05, 0.9, 0.35}},
                                                                           {{1.2, 0.0, 1.2}, {1.0, 0.7, 0.3}}}};
  const double phase = rng.uniform(0.0, 2 * M_PI / lidar.azimuth_steps);

  PointCloud cloud;
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<std::size_t>(lidar.beams * lidar.azimuth_steps));
  for (int j = 0; j < lidar.azimuth_steps; ++j) {
    const double dt_column = lidar.motion_distortion ? period * j / lidar.azimuth_steps : 0.0;
    const Eigen::Isometry3d vehicle = ego_pose_at(scene, t_sweep + dt_column);
    const Eigen::Isometry3d sensor = vehicle * extrinsic;
    const Eigen::Vector3d origin = sensor.translation();
    const auto movers = moving_boxes(scene, t_sweep + dt_column);
    const double azimuth = phase + 2 * M_PI * j / lidar.azimuth_steps;
    const double ca = std::cos(azimuth), sa = std::sin(azimuth);
    for (int b = 0; b < lidar.beams; ++b) {
      const auto ub = static_cast<std::size_t>(b);
      const Eigen::Vector3d ds(cos_e[ub] * ca, cos_e[ub] * sa, sin_e[ub]);
      const Eigen::Vector3d d = sensor.linear() * ds;
      double best = hit_terrain(scene.terrain, origin, d, lidar.max_range);
      float intensity = 8.0F;
      for (const int i : candidates.bins[static_cast<std::size_t>(azimuth_bin(std::atan2(d.y(), d.x())))]) {
        const auto& s = scene.shapes[static_cast<std::size_t>(i)];
        double t = kNoHit;
        switch (s.type) {
          case WorldShape::Type::Box: t = hit_box(s.center, candidates.rotation[static_cast<std::size_t>(i)], 0.5 * s.size, origin, d); break;
          case WorldShape::Type::Cylinder: t = hit_cylinder(s, origin, d); break;
          case WorldShape::Type::Sphere: t = hit_sphere(s, origin, d); break;
        }
        if (t < best && s.foliage) {
          if (rng.chance(kFoliagePassThrough)) continue;
          t += rng.uniform(0.0, 0.6 * s.size.x());
        }
        if (t < best) best = t, intensity = s.intensity;
      }
      for (const auto& m : movers) {
        const double t = hit_box(m.center, m.rotation.toRotationMatrix(), 0.5 * m.size, origin, d);
        if (t < best) best = t, intensity = 70.0F;
      }
      for (const auto& [center, half] : body) {
        const double t = hit_box(vehicle * center, vehicle.linear(), half, origin, d);
        if (t < best) best = t, intensity = 40.0F;
      }
      if (!(best >= lidar.min_range && best <= lidar.max_range) || rng.chance(lidar.dropout)) continue;
      const double range = best + lidar.range_noise * rng.normal();
      points.push_back((ds * range).cast<float>().cast<double>());  // float32, as a point file holds it
      cloud.intensity.push_back(std::clamp(intensity * static_cast<float>(rng.uniform(0.7, 1.3)), 0.0F, 255.0F));
      cloud.ring.push_back(static_cast<std::uint8_t>(b));
      cloud.time.push_back(static_cast<float>(dt_column));
    }
  }
  cloud.points.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) cloud.points.col(static_cast<Eigen::Index>(i)) = points[i];
  return cloud;
}

}  // namespace flowcalib
