// Scene layout and ego trajectory of the synthetic world: a street with buildings, poles,
// trees and parked cars along a path of straights and curves, driven at varying speed.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/rng.hpp"

namespace flowcalib {
namespace {

constexpr double kLeadIn = 90.0;      // path before the start: the sensor sees 70 m back
constexpr double kRightEdge = -2.5;   // road corridor, lateral metres from the ego lane centre
constexpr double kLeftEdge = 9.5;     // (ego lane, a second lane, an oncoming lane)
constexpr double kMaxLateralAcc = 3.0;

// Curvature per station: straights and constant-radius curves joined by linear ramps.
std::vector<double> plan_curvature(Rng& rng, double length, double step) {
  std::vector<double> kappa;
  const auto push_until = [&](double metres, double from, double to) {
    const int n = std::max(1, static_cast<int>(metres / step));
    for (int i = 0; i < n; ++i) kappa.push_back(from + (to - from) * (i + 1.0) / n);
  };
  push_until(kLeadIn, 0.0, 0.0);
  const double ramp = 8.0;
  const auto arc = [&](double k, double angle) {  // a constant-radius turn between ramps
    push_until(ramp, 0.0, k);
    push_until(std::max(0.0, angle / std::abs(k) - ramp), k, k);
    push_until(ramp, k, 0.0);
  };
  while (static_cast<double>(kappa.size()) * step < length) {
    const double u = rng.uniform();
    if (u < 0.4) {
      push_until(rng.uniform(20.0, 70.0), 0.0, 0.0);
    } else if (u < 0.5) {  // a roundabout: in to the right, round it to the left, out to the right
      const double radius = rng.uniform(14.0, 20.0);
      arc(-1.0 / 25.0, 0.5);
      arc(1.0 / radius, rng.uniform(2.5, 4.0));
      arc(-1.0 / 25.0, 0.5);
    } else {
      const double radius = rng.uniform(20.0, 80.0);
      const double k = (rng.chance(0.5) ? 1.0 : -1.0) / radius;
      arc(k, rng.uniform(20.0, 90.0) * kDegToRad);
    }
  }
  return kappa;
}

Path integrate_path(const std::vector<double>& kappa, double step) {
  Path path;
  path.step = step;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double heading = 0.0;
  path.points.push_back(p);
  path.headings.push_back(heading);
  for (const double k : kappa) {
    const double mid = heading + 0.5 * k * step;
    p += step * Eigen::Vector2d(std::cos(mid), std::sin(mid));
    heading += k * step;
    path.points.push_back(p);
    path.headings.push_back(heading);
  }
  return path;
}

// Stations of the path hashed on a 4 m grid: which station is nearest to a point.
class PathIndex {
 public:
  explicit PathIndex(const Path& path) : path_(path) {
    for (std::size_t i = 0; i < path.points.size(); ++i) cells_[key(cell(path.points[i]))].push_back(i);
  }
  // Lateral offset of p from the path at its nearest station, or NaN when none is near.
  [[nodiscard]] double lateral(const Eigen::Vector2d& p) const {
    const auto c = cell(p);
    double best = 1e18;
    long best_i = -1;
    for (long dx = -4; dx <= 4; ++dx)
      for (long dy = -4; dy <= 4; ++dy) {
        const auto it = cells_.find(key({c.first + dx, c.second + dy}));
        if (it == cells_.end()) continue;
        for (const auto i : it->second) {
          const double d = (path_.points[i] - p).squaredNorm();
          if (d < best) best = d, best_i = static_cast<long>(i);
        }
      }
    if (best_i < 0) return std::nan("");
    const double h = path_.headings[static_cast<std::size_t>(best_i)];
    return (p - path_.points[static_cast<std::size_t>(best_i)]).dot(Eigen::Vector2d(-std::sin(h), std::cos(h)));
  }

 private:
  static std::pair<long, long> cell(const Eigen::Vector2d& p) {
    return {static_cast<long>(std::floor(p.x() / 4.0)), static_cast<long>(std::floor(p.y() / 4.0))};
  }
  static long key(std::pair<long, long> c) { return c.first * 1000003L + c.second; }
  const Path& path_;
  std::unordered_map<long, std::vector<std::size_t>> cells_;
};

// The shape's footprint stays off the road corridor.
bool clear_of_road(const PathIndex& index, const Eigen::Vector2d& center, double heading, double l, double w) {
  const Eigen::Vector2d ax(std::cos(heading), std::sin(heading));
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  const int nl = std::max(1, static_cast<int>(l / 2.0));
  const int nw = std::max(1, static_cast<int>(w / 2.0));
  for (int i = 0; i <= nl; ++i)
    for (int j = 0; j <= nw; ++j) {
      const Eigen::Vector2d p = center + (i / double(nl) - 0.5) * l * ax + (j / double(nw) - 0.5) * w * ay;
      const double lat = index.lateral(p);
      if (std::isfinite(lat) && lat > kRightEdge - 0.3 && lat < kLeftEdge + 0.3) return false;
    }
  return true;
}

struct Placer {
  const Path& path;
  const PathIndex& index;
  SyntheticScene& scene;

  Eigen::Vector2d place(double s, double lateral) const {
    const Eigen::Vector3d a = path.at(s);
    return a.head<2>() + lateral * Eigen::Vector2d(-std::sin(a.z()), std::cos(a.z()));
  }
  // A box of l x w x h standing `base` above the ground at (station, lateral).
  void box(double s, double lateral, double l, double w, double h, double heading_offset, float intensity,
           const char* category, double base = 0.0) {
    const Eigen::Vector2d c = place(s, lateral);
    const double heading = path.at(s).z() + heading_offset;
    if (!clear_of_road(index, c, heading, l, w)) return;
    WorldShape shape;
    shape.type = WorldShape::Type::Box;
    shape.center = {c.x(), c.y(), scene.terrain.height(c) + 0.5 * h + base};
    shape.size = {l, w, h};
    shape.heading = heading;
    shape.intensity = intensity;
    scene.shapes.push_back(shape);
    if (category != nullptr) {
      Box b;
      b.center = shape.center;
      b.size = shape.size;
      b.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
      b.category = category;
      b.instance = "parked-" + std::to_string(scene.parked.size());
      scene.parked.push_back(b);
    }
  }
  void cylinder(double s, double lateral, double radius, double height, float intensity) {
    const Eigen::Vector2d c = place(s, lateral);
    if (!clear_of_road(index, c, 0.0, 2 * radius, 2 * radius)) return;
    WorldShape shape;
    shape.type = WorldShape::Type::Cylinder;
    shape.center = {c.x(), c.y(), scene.terrain.height(c)};
    shape.size = {radius, radius, height};
    shape.intensity = intensity;
    scene.shapes.push_back(shape);
  }
  void bush(Rng& rng, double s, double lateral) {
    const double r = rng.uniform(0.4, 1.0);
    const Eigen::Vector2d c = place(s, lateral);
    if (!clear_of_road(index, c, 0.0, 2 * r, 2 * r)) return;
    WorldShape shape;
    shape.type = WorldShape::Type::Sphere;
    shape.center = {c.x(), c.y(), scene.terrain.height(c) + 0.6 * r};
    shape.size = {r, r, r};
    shape.intensity = 12.0F;
    shape.foliage = true;
    scene.shapes.push_back(shape);
  }
  void tree(Rng& rng, double s, double lateral) {
    const double trunk = rng.uniform(1.8, 3.0);
    const double crown = rng.uniform(1.2, 2.8);
    const Eigen::Vector2d c = place(s, lateral);
    if (!clear_of_road(index, c, 0.0, 2 * crown, 2 * crown)) return;
    cylinder(s, lateral, rng.uniform(0.15, 0.3), trunk + 0.5, 25.0F);
    WorldShape canopy;
    canopy.type = WorldShape::Type::Sphere;
    canopy.center = {c.x(), c.y(), scene.terrain.height(c) + trunk + 0.6 * crown};
    canopy.size = {crown, crown, crown};
    canopy.intensity = 15.0F;
    canopy.foliage = true;
    scene.shapes.push_back(canopy);
  }
};

void lay_out_side(Rng& rng, const Placer& placer_in, double length, double side) {
  Placer placer = placer_in;
  const double edge = side < 0 ? kRightEdge : kLeftEdge;
  const auto out = [&](double d) { return edge + side * d; };
  for (double s = 0.0; s < length;) {  // buildings and open areas
    if (rng.chance(0.15)) {
      s += rng.uniform(20.0, 50.0);
      continue;
    }
    const double l = rng.uniform(8.0, 30.0);
    const double depth = rng.uniform(8.0, 15.0);
    const double setback = rng.uniform(4.0, 10.0), height = rng.uniform(4.0, 18.0);
    const auto intensity = static_cast<float>(rng.uniform(20.0, 60.0));
    placer.box(s + 0.5 * l, out(setback + 0.5 * depth), l, depth, height, 0.0, intensity, nullptr);
    // The facade's relief: a ledge at each floor (horizontal surfaces, as window sills and
    // balconies give) and pillars that stand out of it.
    for (double floor = rng.uniform(2.5, 3.5); floor < height - 0.5; floor += rng.uniform(2.8, 3.4))
      placer.box(s + 0.5 * l, out(setback - 0.2), l, 0.4, 0.2, 0.0, intensity, nullptr, floor);
    for (double p = s + rng.uniform(0.5, 2.0); p < s + l - 0.5; p += rng.uniform(3.0, 6.0))
      placer.box(p, out(setback - 0.15), 0.5, 0.3, height, 0.0, intensity, nullptr);
    s += l + rng.uniform(0.0, 6.0);
  }
  for (double w = 0.0; w < length; w += 40.0) {  // fences and bushes along some stretches
    if (rng.chance(0.3))
      for (double s = w; s < w + 40.0; s += 5.0) placer.box(s + 2.5, out(3.0), 5.0, 0.05, 1.2, 0.0, 35.0F, nullptr);
    if (rng.chance(0.4))
      for (double s = w + rng.uniform(0.0, 5.0); s < w + 40.0; s += rng.uniform(2.0, 5.0)) placer.bush(rng, s, out(3.6));
  }
  for (double s = 0.0; s < length; s += 4.0)  // the curb
    placer.box(s + 2.0, out(0.5), 4.0, 0.3, 0.2, 0.0, 30.0F, nullptr);
  for (double s = rng.uniform(0.0, 20.0); s < length; s += rng.uniform(18.0, 35.0))
    placer.cylinder(s, out(2.5), rng.uniform(0.1, 0.18), rng.uniform(4.0, 9.0), 80.0F);
  for (double w = 0.0; w < length; w += 50.0) {
    if (rng.chance(0.5))
      for (double s = w + rng.uniform(0.0, 10.0); s < w + 50.0; s += rng.uniform(8.0, 15.0))
        placer.tree(rng, s, out(rng.uniform(3.2, 4.0)));
    if (rng.chance(0.5)) {
      double s = w + rng.uniform(0.0, 20.0);
      for (int n = rng.integer(2, 6); n > 0; --n, s += rng.uniform(5.5, 8.0))
        placer.box(s, out(1.2), rng.uniform(4.2, 4.9), rng.uniform(1.75, 1.95), rng.uniform(1.45, 1.75),
                   rng.uniform(-0.05, 0.05), 60.0F, "vehicle.car");
    }
  }
}

// Speed along the path: targets that change every few seconds, capped in curves by the
// lateral acceleration, reached with limited acceleration and jerk.
void drive(Rng& rng, const SyntheticOptions& o, const std::vector<double>& kappa, SyntheticScene& scene) {
  const double dt = scene.track_dt;
  const auto steps = static_cast<std::size_t>(std::ceil(o.seconds / dt)) + 2;
  const auto curvature = [&](double s) {
    const auto i = std::min(kappa.size() - 1, static_cast<std::size_t>(std::max(0.0, s / scene.path.step)));
    return kappa[i];
  };
  double s = scene.start_station;
  double target = rng.chance(0.15) ? 0.0 : rng.uniform(2.0, o.max_speed);
  double v = rng.chance(0.2) ? 0.0 : target;
  double acc = 0.0;
  double next_change = rng.uniform(2.0, 6.0);
  double lane_from = 0.0, lane_to = 0.0, lane_start = -10.0;
  double next_lane_change = rng.chance(0.5) ? rng.uniform(1.0, 8.0) : 1e9;
  const double tilt = o.body_tilt_deg_per_mps2 * kDegToRad;
  const double max_tilt = 0.5 * kDegToRad;
  for (std::size_t i = 0; i < steps; ++i) {
    const double t = static_cast<double>(i) * dt;
    if (t >= next_change) {
      target = rng.chance(0.1) ? 0.0 : rng.uniform(2.0, o.max_speed);
      next_change = t + rng.uniform(3.0, 6.0);
    }
    double limit = target;
    for (double ahead = 0.0; ahead <= 30.0; ahead += 5.0)
      limit = std::min(limit, std::sqrt(kMaxLateralAcc / std::max(1e-6, std::abs(curvature(s + ahead)))));
    const double command = std::clamp(0.8 * (limit - v), -3.0, 2.0);
    acc += (command - acc) * dt / 0.4;
    if (t >= next_lane_change && v > 5.0) {  // to the second lane and back, 3.5 m in about 4 s
      lane_from = lane_to, lane_to = lane_to > 0 ? 0.0 : 3.5, lane_start = t;
      next_lane_change = t + rng.uniform(6.0, 15.0);
    }
    const double f = std::clamp((t - lane_start) / 4.0, 0.0, 1.0), smooth = f * f * (3 - 2 * f);
    const double lane = lane_from + (lane_to - lane_from) * smooth;
    const double lane_rate = (lane_to - lane_from) * 6 * f * (1 - f) / 4.0;  // m/s sideways
    const Eigen::Vector3d a = scene.path.at(s);
    const double lateral_acc = v * v * curvature(s);
    const double heading = a.z() + (v > 0.1 ? std::atan2(lane_rate, v) : 0.0);
    scene.track.push_back({a.x() - lane * std::sin(a.z()), a.y() + lane * std::cos(a.z()), heading,
                           std::clamp(tilt * lateral_acc, -max_tilt, max_tilt), std::clamp(-tilt * acc, -max_tilt, max_tilt)});
    v = std::max(0.0, v + acc * dt);
    s += v * dt;
  }
}

// The camber: across the road, height falls by `camber` per metre from the crown (between
// the two directions) to the kerbs and stays there beyond them.
void stamp_camber(Terrain& t, const Path& path, double camber) {
  t.camber = camber;
  Eigen::Vector2d lo = path.points.front(), hi = lo;
  for (const auto& p : path.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double reach = 20.0;
  t.grid_origin = (lo.array() - reach).floor();
  t.grid_nx = static_cast<int>(hi.x() + reach - t.grid_origin.x()) + 2;
  t.grid_ny = static_cast<int>(hi.y() + reach - t.grid_origin.y()) + 2;
  const double crown = 0.5 * (kRightEdge + kLeftEdge), half = 0.5 * (kLeftEdge - kRightEdge);
  t.camber_outside = -camber * half;
  t.camber_grid.assign(static_cast<std::size_t>(t.grid_nx) * static_cast<std::size_t>(t.grid_ny),
                       static_cast<float>(t.camber_outside));
  std::vector<float> distance(t.camber_grid.size(), 1e9F);  // to the station that set the node
  for (std::size_t k = 0; k < path.points.size(); ++k) {
    const Eigen::Vector2d n(-std::sin(path.headings[k]), std::cos(path.headings[k]));
    for (double lateral = -reach; lateral <= reach; lateral += 0.5) {
      const Eigen::Vector2d p = path.points[k] + lateral * n - t.grid_origin;
      const int i = static_cast<int>(std::lround(p.x())), j = static_cast<int>(std::lround(p.y()));
      if (i < 0 || j < 0 || i >= t.grid_nx || j >= t.grid_ny) continue;
      const auto cell = static_cast<std::size_t>(j) * static_cast<std::size_t>(t.grid_nx) + static_cast<std::size_t>(i);
      // The node's own lateral offset, corrected for rounding it onto the grid.
      const double exact = lateral + (Eigen::Vector2d(i, j) - p).dot(n);
      if (std::abs(exact) >= distance[cell]) continue;
      distance[cell] = static_cast<float>(std::abs(exact));
      t.camber_grid[cell] = static_cast<float>(-camber * std::min(std::abs(exact - crown), half));
    }
  }
}

Terrain make_terrain(Rng& rng, double max_grade) {
  Terrain t;
  for (int i = 0; i < 3; ++i) {
    Terrain::Wave w;
    const double wavelength = rng.uniform(150.0, 400.0), direction = rng.uniform(0.0, 2 * M_PI);
    w.k = (2 * M_PI / wavelength) * Eigen::Vector2d(std::cos(direction), std::sin(direction));
    w.amplitude = rng.uniform(0.3, 1.0) * max_grade / 3.0 / w.k.norm();  // three waves at most max_grade
    w.phase = rng.uniform(0.0, 2 * M_PI);
    t.waves.push_back(w);
  }
  return t;
}

}  // namespace

namespace {

// Bilinear interpolation of the camber grid (0 outside it) and its gradient.
double camber_at(const Terrain& t, const Eigen::Vector2d& p, Eigen::Vector2d* gradient) {
  if (gradient) gradient->setZero();
  const Eigen::Vector2d u = p - t.grid_origin;
  const int i = static_cast<int>(std::floor(u.x())), j = static_cast<int>(std::floor(u.y()));
  if (i < 0 || j < 0 || i + 1 >= t.grid_nx || j + 1 >= t.grid_ny) return t.camber_outside;
  const double fx = u.x() - i, fy = u.y() - j;
  const auto at = [&](int x, int y) { return static_cast<double>(t.camber_grid[static_cast<std::size_t>(y) * t.grid_nx + x]); };
  const double h00 = at(i, j), h10 = at(i + 1, j), h01 = at(i, j + 1), h11 = at(i + 1, j + 1);
  if (gradient) *gradient = {(1 - fy) * (h10 - h00) + fy * (h11 - h01), (1 - fx) * (h01 - h00) + fx * (h11 - h10)};
  return (1 - fx) * (1 - fy) * h00 + fx * (1 - fy) * h10 + (1 - fx) * fy * h01 + fx * fy * h11;
}

}  // namespace

double Terrain::height(const Eigen::Vector2d& p) const {
  double h = camber_at(*this, p, nullptr);
  for (const auto& w : waves) h += w.amplitude * std::sin(w.k.dot(p) + w.phase);
  return h;
}

Eigen::Vector2d Terrain::gradient(const Eigen::Vector2d& p) const {
  Eigen::Vector2d g;
  camber_at(*this, p, &g);
  for (const auto& w : waves) g += w.amplitude * std::cos(w.k.dot(p) + w.phase) * w.k;
  return g;
}

double Terrain::max_slope() const {
  double m = std::sqrt(2.0) * camber;  // a bilinear cell can tilt in both directions
  for (const auto& w : waves) m += w.amplitude * w.k.norm();
  return m;
}

Eigen::Vector3d Path::at(double s) const {
  const double u = std::clamp(s / step, 0.0, static_cast<double>(points.size() - 1));
  const auto i = std::min(points.size() - 2, static_cast<std::size_t>(u));
  const double f = u - static_cast<double>(i);
  const Eigen::Vector2d p = (1 - f) * points[i] + f * points[i + 1];
  return {p.x(), p.y(), (1 - f) * headings[i] + f * headings[i + 1]};
}

Eigen::Isometry3d ego_pose_at(const SyntheticScene& scene, double t) {
  const double u = std::clamp(t / scene.track_dt, 0.0, static_cast<double>(scene.track.size() - 1));
  const auto i = std::min(scene.track.size() - 2, static_cast<std::size_t>(u));
  const double f = u - static_cast<double>(i);
  std::array<double, 5> x{};
  for (int k = 0; k < 5; ++k) x[k] = (1 - f) * scene.track[i][k] + f * scene.track[i + 1][k];
  // On the road surface: its slope along and across the heading, then the body's own tilt.
  const Eigen::Vector2d p(x[0], x[1]);
  const Eigen::Vector2d g = scene.terrain.gradient(p);
  const Eigen::Vector2d forward(std::cos(x[2]), std::sin(x[2])), left(-forward.y(), forward.x());
  const double road_pitch = -std::atan(g.dot(forward)), road_roll = std::atan(g.dot(left));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(road_roll, road_pitch, x[2]) * rotation_from_rpy(x[3], x[4], 0.0);
  T.translation() = Eigen::Vector3d(x[0], x[1], scene.terrain.height(p));
  return T;
}

std::vector<Box> moving_boxes(const SyntheticScene& scene, double t) {
  std::vector<Box> out;
  for (std::size_t i = 0; i < scene.movers.size(); ++i) {
    const auto& m = scene.movers[i];
    const double s = m.station0 + m.speed * t;
    const Eigen::Vector3d a = scene.path.at(s);
    const double heading = a.z() + (m.speed < 0 ? M_PI : 0.0);
    Box b;
    b.center = Eigen::Vector3d(a.x(), a.y(), 0.0) + m.lateral * Eigen::Vector3d(-std::sin(a.z()), std::cos(a.z()), 0.0);
    b.center.z() = scene.terrain.height(b.center.head<2>()) + 0.5 * m.size.z();
    b.size = m.size;
    b.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
    b.moving = true;
    b.category = m.category;
    b.instance = "moving-" + std::to_string(i);
    out.push_back(b);
  }
  return out;
}

SyntheticScene make_synthetic_scene(const SyntheticOptions& o, int index, const std::string& split) {
  Rng rng(mix(o.seed, static_cast<std::uint64_t>(index)));
  SyntheticScene scene;
  scene.seed = mix(o.seed ^ 0x5ce7e, static_cast<std::uint64_t>(index));
  scene.info.name = "synthetic-" + std::to_string(index);
  scene.info.split = split;
  scene.info.extrinsic = make_isometry(
      o.mount_translation, Eigen::Quaterniond(Eigen::AngleAxisd(o.mount_yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ())));
  scene.start_station = kLeadIn;
  scene.terrain = make_terrain(rng, o.max_grade);
  const double length = kLeadIn + o.max_speed * o.seconds + kLeadIn;
  const auto kappa = plan_curvature(rng, length, 0.5);
  scene.path = integrate_path(kappa, 0.5);
  stamp_camber(scene.terrain, scene.path, o.camber);
  drive(rng, o, kappa, scene);

  const PathIndex index_of_path(scene.path);
  const Placer placer{scene.path, index_of_path, scene};
  lay_out_side(rng, placer, scene.path.length(), -1.0);
  lay_out_side(rng, placer, scene.path.length(), +1.0);
  for (int i = 0; i < o.moving_objects; ++i) {
    MovingObject m;
    const bool oncoming = rng.chance(0.5);
    m.lateral = oncoming ? 7.0 : 3.5;
    m.speed = (oncoming ? -1.0 : 1.0) * rng.uniform(4.0, o.max_speed);
    m.station0 = scene.start_station + rng.uniform(-40.0, 80.0);
    m.size = {rng.uniform(4.0, 5.0), rng.uniform(1.75, 2.0), rng.uniform(1.45, 1.9)};
    scene.movers.push_back(m);
  }
  for (int i = 0; i < o.pedestrians + o.cyclists; ++i) {
    MovingObject m;
    const bool walker = i < o.pedestrians, right = rng.chance(0.5);
    m.lateral = walker ? (right ? kRightEdge - 1.5 : kLeftEdge + 1.5) : (right ? kRightEdge + 0.6 : kLeftEdge - 0.6);
    m.speed = (right ? 1.0 : -1.0) * (walker ? rng.uniform(0.8, 1.8) : rng.uniform(3.0, 7.0));
    m.station0 = scene.start_station + rng.uniform(-30.0, 60.0);
    m.size = walker ? Eigen::Vector3d(0.6, 0.6, rng.uniform(1.5, 1.9)) : Eigen::Vector3d(1.8, 0.6, 1.7);
    m.category = walker ? "human.pedestrian.adult" : "vehicle.bicycle";
    scene.movers.push_back(m);
  }

  const double period = 1.0 / o.lidar.rate_hz;
  const auto sweeps = static_cast<std::size_t>(std::floor(o.seconds / period + 1e-9));
  for (std::size_t k = 0; k < sweeps; ++k) {
    SweepInfo sweep;
    sweep.timestamp = static_cast<double>(k) * period;
    sweep.ego_pose = ego_pose_at(scene, sweep.timestamp);
    sweep.keyframe = k % static_cast<std::size_t>(o.sweeps_per_keyframe()) == 0;
    scene.info.sweeps.push_back(sweep);
  }
  return scene;
}

}  // namespace flowcalib
