#include <catch2/catch.hpp>

#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/geometry/kdtree.hpp"
#include "flowcalib/util/rng.hpp"
#include "flowcalib/util/thread_pool.hpp"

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

TEST_CASE("the KD-tree finds neighbours within a bound, lazy normals are the plane's, none along a line, the same on 2 threads") {
  Rng rng(9);
  Matrix3X p(3, 400 + 30);
  for (int i = 0; i < 400; ++i) {  // a plane z = 0.1 x, lightly jittered
    const double x = (i % 20) * 0.5 + rng.uniform(-0.05, 0.05), y = (i / 20) * 0.5 + rng.uniform(-0.05, 0.05);
    p.col(i) << x, y, 0.1 * x;
  }
  for (int i = 0; i < 30; ++i) p.col(400 + i) << 0.2 * i, 100.0, 0.0;  // a line, far from the plane
  const KdTree tree(p);
  const auto [j, d2] = tree.nearest(p.col(210) + Eigen::Vector3d(0, 0, 0.01), 0.01);
  CHECK(j == 210);
  CHECK(d2 == Approx(1e-4));
  CHECK(tree.nearest(Eigen::Vector3d(5, 50, 0), 1.0).first == -1);

  const LazyNormals lazy(tree, 20);
  const Eigen::Vector3d plane = Eigen::Vector3d(-0.1, 0, 1).normalized();
  CHECK(std::abs(lazy(210).dot(plane)) > 0.999);
  CHECK(lazy(415).squaredNorm() == 0.0);  // neighbours along a line fix no plane
  const LazyNormals shared(tree, 20);
  Matrix3X once(3, p.cols()), twice(3, p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) once.col(i) = lazy(i);
  ThreadPool pool(2);
  pool.run(8, [&](int task) {  // both threads ask for every normal, in different orders
    for (Eigen::Index k = 0; k < p.cols(); ++k) {
      const Eigen::Index i = task % 2 ? k : p.cols() - 1 - k;
      const Eigen::Vector3d n = shared(i);
      if (task == 0) twice.col(i) = n;
    }
  });
  CHECK(once == twice);
}
