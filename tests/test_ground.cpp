#include <catch2/catch.hpp>
#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "keyframe.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;

namespace {

long count(const std::vector<bool>& mask) { return std::count(mask.begin(), mask.end(), true); }

// The real keyframe in the vehicle frame as preprocessing leaves it before the ground:
// the car's own returns, the range crop and the points in its 69 boxes removed.
Matrix3X keyframe_before_ground() {
  PointCloud c = test::keyframe_cloud();
  const Eigen::Isometry3d extrinsic = test::keyframe_extrinsic();
  std::vector<Box> boxes;
  for (const auto& b : test::keyframe_boxes()) boxes.push_back(b.transformed(extrinsic));
  c.transform(extrinsic);
  const PreprocessOptions o;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d p = c.points.col(i);
    const double r = p.head<2>().norm();
    if (in_ego_box(p, o) || r < o.min_range || r > o.max_range) continue;
    if (std::any_of(boxes.begin(), boxes.end(), [&](const Box& b) { return b.contains(p, o.box_margin); })) continue;
    keep.push_back(i);
  }
  return c.select(keep).points;
}

// An estimate that shares nothing with either method: per 2 m cell the lowest point, taken
// as the ground where it lies within 1 m of the car's own ground level; a point within
// `cut` of the lowest point of its cell and of the cells around it is ground.
long lowest_point_ground(const Matrix3X& p, double cut) {
  std::map<std::pair<int, int>, double> lowest;
  const auto cell = [](const Eigen::Vector3d& q) {
    return std::pair<int, int>{static_cast<int>(std::floor(q.x() / 2)), static_cast<int>(std::floor(q.y() / 2))};
  };
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const auto [it, fresh] = lowest.try_emplace(cell(p.col(i)), p(2, i));
    if (!fresh) it->second = std::min(it->second, p(2, i));
  }
  long ground = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const auto [cx, cy] = cell(p.col(i));
    double floor = INFINITY;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        if (const auto it = lowest.find({cx + dx, cy + dy}); it != lowest.end()) floor = std::min(floor, it->second);
    ground += std::abs(floor) < 1.0 && p(2, i) - floor <= cut;
  }
  return ground;
}

}  // namespace

TEST_CASE("UNION's ground removal on the real keyframe removes as many points as an independent estimate") {
  const Matrix3X p = keyframe_before_ground();
  PreprocessOptions o;
  o.ground = GroundMethod::Union;
  const Eigen::Vector3d sensor = test::keyframe_extrinsic().translation();
  std::vector<bool> ground;
  const Plane plane = remove_ground(p, sensor, o, ground);
  const long removed = count(ground), estimate = lowest_point_ground(p, o.union_ground.cut);
  INFO("points " << p.cols() << ", union removes " << removed << ", the lowest-point estimate " << estimate);
  CHECK(std::abs(removed - estimate) < 0.1 * estimate);
  CHECK(plane.inliers > 0);
  CHECK(plane.normal.z() > std::cos(3 * kDegToRad));  // the road is near level
  CHECK(std::abs(plane.offset) < 0.3);               // and near the ego frame's z = 0
  std::vector<bool> one_plane;
  o.ground = GroundMethod::RansacPlane;
  (void)remove_ground(p, sensor, o, one_plane);
  INFO("one RANSAC plane removes " << count(one_plane));
  CHECK(count(one_plane) < removed);
}

TEST_CASE("on sloped and cambered synthetic roads, UNION's cone-wise planes keep fewer ground points than one plane") {
  SyntheticOptions world;
  world.max_grade = 0.08;  // twice the default slope and camber
  world.camber = 0.04;
  world.lidar.motion_distortion = false;  // so that one pose places every point in the world
  PreprocessOptions o;
  long truth = 0, kept_union = 0, kept_plane = 0, kept_plane_same_cut = 0, removed_union = 0;
  std::map<double, long> wrong;  // points removed that are not ground (kerbs, the foot of walls), by cut
  for (int s = 0; s < 3; ++s) {
    const auto scene = make_synthetic_scene(world, s, "test");
    for (const std::size_t sweep : {20, 90, 160}) {
      PointCloud c = cast_sweep(scene, world, sweep);
      c.transform(scene.info.extrinsic);
      std::vector<Eigen::Index> keep;
      for (Eigen::Index i = 0; i < c.size(); ++i) {
        const double r = c.points.col(i).head<2>().norm();
        if (!in_ego_box(c.points.col(i), o) && r >= o.min_range && r <= o.max_range) keep.push_back(i);
      }
      const Matrix3X p = c.select(keep).points;
      const Eigen::Isometry3d pose = scene.info.sweeps[sweep].ego_pose;
      std::vector<bool> on_ground(static_cast<std::size_t>(p.cols()));
      for (Eigen::Index i = 0; i < p.cols(); ++i) {
        const Eigen::Vector3d w = pose * Eigen::Vector3d(p.col(i));
        on_ground[static_cast<std::size_t>(i)] = std::abs(w.z() - scene.terrain.height(w.head<2>())) < 0.08;
      }
      const Eigen::Vector3d sensor = scene.info.extrinsic.translation();
      const auto kept = [&](GroundMethod method, double threshold) {
        o.ground = method;
        o.ground_threshold = threshold;
        std::vector<bool> ground;
        (void)remove_ground(p, sensor, o, ground);
        long n = 0;
        for (std::size_t i = 0; i < ground.size(); ++i) {
          n += on_ground[i] && !ground[i];
          wrong[method == GroundMethod::Union ? -1.0 : threshold] += ground[i] && !on_ground[i];
          removed_union += method == GroundMethod::Union && ground[i];
        }
        return n;
      };
      truth += count(on_ground);
      kept_union += kept(GroundMethod::Union, 0.15);
      kept_plane += kept(GroundMethod::RansacPlane, 0.15);
      kept_plane_same_cut += kept(GroundMethod::RansacPlane, o.union_ground.cut);
    }
  }
  INFO("ground points " << truth << "; kept by union " << kept_union << ", by one plane " << kept_plane << " (at union's 0.30 m: "
                        << kept_plane_same_cut << "); not ground but removed: union " << wrong[-1.0] << ", one plane "
                        << wrong[0.15] << " (at 0.30 m: " << wrong[o.union_ground.cut] << ")");
  CHECK(kept_union < kept_plane);
  CHECK(kept_union < kept_plane_same_cut);
  CHECK(kept_union < 0.01 * truth);
  // The price: its 0.30 m cut takes kerbs and the foot of walls, and its planes, fitted to
  // 250 points at a time, lean on what stands in the disk (up to 1 m above the road within
  // 20 m here); one plane at the same cut takes 13,692 such points.
  CHECK(wrong[-1.0] < 0.25 * removed_union);
}

TEST_CASE("a RANSAC ground that finds no plane says nothing on stderr and returns no plane") {
  const Matrix3X two = Matrix3X::Random(3, 2);
  std::vector<bool> inlier;
  const auto log = test::temp_dir("pclquiet") / "stderr.txt";
  std::fflush(stderr);
  const int saved = ::dup(2), file = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(file, 2);
  const Plane plane = fit_ground(two, PreprocessOptions{}, inlier);
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(file), ::close(saved);
  CHECK(plane.inliers == 0);
  CHECK(test::read(log).empty());
}

TEST_CASE("on a cambered synthetic road the ground cue's corridor plane reads the lane the car stands on, the whole plane the crown") {
  SyntheticOptions world;
  world.max_grade = 0;
  world.camber = 0.04;  // 2.3 degrees from the crown to the kerb
  world.lidar.azimuth_steps = 540;
  const auto scene = make_synthetic_scene(world, 0, "test");
  PreprocessOptions whole, corridor;
  corridor.ground_cue_corridor = {15, 2};
  const auto roll_of = [](const Plane& p) { return -std::asin(p.normal.y()) * kRadToDeg; };
  double whole_roll = 0, corridor_roll = 0;
  const std::vector<std::size_t> sweeps = {20, 90, 160};
  for (const auto sweep : sweeps) {
    PreprocessStats stats;
    const auto cloud = cast_sweep(scene, world, sweep);
    const auto identity = Eigen::Isometry3d::Identity();
    whole_roll += roll_of(preprocess_sweep(cloud, scene.info.extrinsic, {}, identity, whole, stats).ground) / 3;
    const auto near = preprocess_sweep(cloud, scene.info.extrinsic, {}, identity, corridor, stats).ground;
    CHECK(near.inliers > 500);
    corridor_roll += roll_of(near) / 3;
  }
  INFO("roll of the whole plane " << whole_roll << ", of the corridor's " << corridor_roll);
  CHECK(std::abs(whole_roll) > 1.0);
  CHECK(std::abs(corridor_roll) < 0.3);
  CHECK_THROWS_WITH([] {
    PreprocessOptions o;
    o.ground_cue_corridor = {15};
    o.validate();
  }(), Catch::Contains("ground_cue_corridor: expected [half length, half width]"));
}
