#include <catch2/catch.hpp>

#include "flowcalib/geometry.hpp"
#include "flowcalib/rng.hpp"

using namespace flowcalib;

TEST_CASE("rotation_from_rpy is Rz(yaw) Ry(pitch) Rx(roll) about the vehicle axes") {
  const double r = 0.1, p = -0.2, y = 0.3;
  Eigen::Matrix3d Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r);
  Ry << std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p);
  Rz << std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1;
  CHECK((rotation_from_rpy(r, p, y) - Rz * Ry * Rx).norm() < 1e-12);
  // A positive pitch turns the forward axis down; a positive yaw turns it left.
  CHECK(rotation_from_rpy(0, 0.1, 0).col(0).z() < 0);
  CHECK(rotation_from_rpy(0, 0, 0.1).col(0).y() > 0);
}

TEST_CASE("rpy_from_rotation inverts rotation_from_rpy") {
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d rpy(rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3));
    const Eigen::Vector3d back = rpy_from_rotation(rotation_from_rpy(rpy));
    CHECK((rotation_from_rpy(back) - rotation_from_rpy(rpy)).norm() < 1e-9);
    CHECK((back - rpy).norm() < 1e-9);
  }
}

TEST_CASE("quaternions in (w, x, y, z) order round-trip to rotations") {
  // 90 degrees about z: nuScenes' LIDAR_TOP mounting is about -90.
  const auto q = quaternion_from_wxyz({std::sqrt(0.5), 0, 0, std::sqrt(0.5)});
  CHECK((q.toRotationMatrix() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm() < 1e-12);
  const auto back = wxyz_from_quaternion(q);
  CHECK(back[0] == Approx(std::sqrt(0.5)));
  CHECK(back[3] == Approx(std::sqrt(0.5)));
  CHECK_THROWS_WITH(quaternion_from_wxyz({1, 0, 0}), Catch::Contains("4 values"));
  CHECK_THROWS_WITH(quaternion_from_wxyz({0, 0, 0, 0}), Catch::Contains("zero"));
}

TEST_CASE("fit_rigid recovers a known motion, and the robust fit ignores outliers") {
  Rng rng(5);
  Matrix3X src(3, 400);
  for (Eigen::Index i = 0; i < src.cols(); ++i) src.col(i) << rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(0, 5);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(0.01, -0.02, 0.05);
  T.translation() << -1.2, 0.05, 0.02;
  Matrix3X dst = (T.linear() * src).colwise() + T.translation();
  CHECK((fit_rigid(src, dst).matrix() - T.matrix()).norm() < 1e-9);
  for (Eigen::Index i = 0; i < 60; ++i) dst.col(i) += Eigen::Vector3d(rng.uniform(-3, 3), rng.uniform(-3, 3), 2.0);
  const auto robust = fit_rigid_robust(src, dst);
  CHECK((robust.transform.matrix() - T.matrix()).norm() < 1e-6);
  CHECK(robust.inliers == 340);
  CHECK((fit_rigid(src, dst).matrix() - T.matrix()).norm() > 1e-2);  // the plain fit is pulled off
}

TEST_CASE("half_rotation has half the angle about the same axis") {
  const Eigen::Matrix3d R = rotation_from_rpy(0.2, -0.1, 0.4);
  const Eigen::Matrix3d H = half_rotation(R);
  CHECK((H * H - R).norm() < 1e-12);
}
