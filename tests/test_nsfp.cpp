#include <catch2/catch.hpp>

#include "flowcalib/error.hpp"
#include "flowcalib/geometry.hpp"
#include "flow_helpers.hpp"

using namespace flowcalib;

namespace {

Eigen::Isometry3d step_motion() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(0.001, -0.002, 0.01);
  T.translation() << -0.6, 0.03, 0.01;
  return T;
}

// A street cloud of about n points from the synthetic world, and the same cloud moved.
std::pair<Matrix3X, Matrix3X> rigid_pair(Eigen::Index n) {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 0, o.seconds = 1;
  const SyntheticDataset data(o);
  const Matrix3X all = test::synthetic_frame(data, 5);
  Matrix3X src(3, n);
  for (Eigen::Index i = 0; i < n; ++i) src.col(i) = all.col(i * (all.cols() / n));
  return {src, test::moved(step_motion(), src)};
}

}  // namespace

TEST_CASE("nsfp recovers a rigid motion of a street cloud to a few centimetres") {
  const auto [src, dst] = rigid_pair(2048);
  const PairFlow pair = test::flow_plugin("nsfp", "{max_iterations: 800}")->estimate(src, dst, {});
  const Matrix3X expected = dst - src;
  const double epe = (pair.flow - expected).colwise().norm().mean();
  INFO("EPE " << epe << " m after " << pair.iterations << " iterations");
  CHECK(epe < 0.05);
}
