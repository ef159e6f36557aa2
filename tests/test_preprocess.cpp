#include <catch2/catch.hpp>

#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/util/rng.hpp"

using namespace flowcalib;

namespace {
// A flat ground (z = 0) and a wall at x = 20, in the vehicle frame.
PointCloud ground_and_wall(Rng& rng, int n_ground = 4000, int n_wall = 2000) {
  PointCloud c;
  c.points.resize(3, n_ground + n_wall);
  for (int i = 0; i < n_ground; ++i) c.points.col(i) << rng.uniform(-40, 40), rng.uniform(-40, 40), 0.01 * rng.normal();
  for (int i = 0; i < n_wall; ++i) c.points.col(n_ground + i) << 20, rng.uniform(-10, 10), rng.uniform(0.5, 8);
  return c;
}
}  // namespace

TEST_CASE("NaN points are dropped and counted") {
  Rng rng(1);
  PointCloud c = ground_and_wall(rng, 100, 50);
  c.intensity.assign(150, 1.0F);
  c.points(0, 3) = std::nan("");
  c.points(2, 7) = INFINITY;
  CHECK(drop_invalid(c) == 2);
  CHECK(c.size() == 148);
  CHECK(c.intensity.size() == 148);
  CHECK(c.points.allFinite());
}

TEST_CASE("RANSAC finds the ground of a tilted cloud and its normal tilts by the injected angles") {
  Rng rng(2);
  PointCloud c = ground_and_wall(rng);
  const PreprocessOptions o;
  SampleTruth t;
  t.angles_deg = {1.5, -2.0, 0.0};  // roll, pitch
  const Eigen::Matrix3d R = rotation_from_rpy(t.angles_deg * kDegToRad);
  const Matrix3X tilted = R * c.points;
  std::vector<bool> inlier;
  const Plane plane = fit_ground(tilted, o, inlier);
  CHECK(plane.inliers >= 3990);
  CHECK(std::count(inlier.begin(), inlier.end(), true) == plane.inliers);
  CHECK((plane.normal - R.col(2)).norm() < 1e-3);  // R_e e_z
}

TEST_CASE("preprocess_sweep crops, removes boxes and ground, and counts each") {
  Rng rng(3);
  PointCloud c = ground_and_wall(rng);
  const int extra = 300;
  c.points.conservativeResize(3, c.size() + extra);
  for (int i = 0; i < extra; ++i) c.points.col(c.size() - extra + i) << 10 + rng.uniform(-1, 1), 5 + rng.uniform(-0.5, 0.5), rng.uniform(0.3, 1.5);
  Box car;
  car.center = {10, 5, 0.9};
  car.size = {2.5, 1.5, 1.4};
  PreprocessOptions o;
  o.voxel = 0;
  o.box_margin = 0;
  PreprocessStats stats;
  const auto frame = preprocess_sweep(c, Eigen::Isometry3d::Identity(), {car}, Eigen::Isometry3d::Identity(), o, stats);
  CHECK(stats.boxes == extra);
  CHECK(stats.range > 0);
  CHECK(stats.ground > 3000);
  CHECK(stats.output == frame.points.cols());
  CHECK(stats.input == stats.ego + stats.range + stats.boxes + stats.ground + stats.output);
  for (Eigen::Index i = 0; i < frame.points.cols(); ++i) CHECK(frame.points(0, i) == Approx(20));  // only the wall
}

TEST_CASE("an empty cloud leaves an empty frame rather than a crash") {
  PreprocessStats stats;
  const auto frame = preprocess_sweep(PointCloud{}, Eigen::Isometry3d::Identity(), {}, Eigen::Isometry3d::Identity(), {}, stats);
  CHECK(frame.points.cols() == 0);
  CHECK(stats.output == 0);
}

TEST_CASE("voxel downsampling keeps one centroid per occupied voxel, deterministically") {
  Matrix3X p(3, 4);
  p << 0.1, 0.2, 1.1, 1.2, 0.1, 0.2, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0;
  const Matrix3X v = voxel_downsample(p, 1.0);
  REQUIRE(v.cols() == 2);
  CHECK(v(0, 0) == Approx(0.15));
  CHECK(v(0, 1) == Approx(1.15));
}
