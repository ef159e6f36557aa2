#include <catch2/catch.hpp>

#include "flow_helpers.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/geometry/rigid_registration.hpp"
#include "flowcalib/pipeline/flow_chain.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/plugin/registry.hpp"

using namespace flowcalib;

namespace {

std::unique_ptr<FlowEstimator> icp(const std::string& yaml = "{}") { return test::flow_plugin("icp", yaml); }
using test::synthetic_frame;

// Returns the flow of a fixed rigid motion, whatever the clouds.
struct RigidFlow final : FlowEstimator {
  Eigen::Isometry3d T;
  PairFlow estimate(const Matrix3X& s, const Matrix3X&, const FlowHint&) override {
    return {((T.linear() * s).colwise() + T.translation()) - s, T, 1};
  }
};

}  // namespace

TEST_CASE("icp recovers a known rigid motion of a synthetic street cloud") {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 0, o.seconds = 2;
  const SyntheticDataset data(o);
  const Matrix3X src = synthetic_frame(data, 10);
  REQUIRE(src.cols() > 1000);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(0.002, -0.003, 0.02);
  T.translation() << -1.1, 0.04, 0.01;
  const Matrix3X dst = (T.linear() * src).colwise() + T.translation();
  const PairFlow pair = icp()->estimate(src, dst, {});
  REQUIRE(pair.transform);
  CHECK((pair.transform->translation() - T.translation()).norm() < 2e-3);
  CHECK(Eigen::AngleAxisd(pair.transform->linear() * T.linear().transpose()).angle() * kRadToDeg < 0.02);
  const Matrix3X expected = dst - src;
  CHECK((pair.flow - expected).colwise().norm().maxCoeff() < 0.01);
}

TEST_CASE("icp follows the ego motion between two sweeps of the synthetic world") {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 0, o.seconds = 2;
  const SyntheticDataset data(o);
  const auto& s = data.scenes()[0];
  const PairFlow pair = icp()->estimate(synthetic_frame(data, 12), synthetic_frame(data, 10), {});
  // Points of sweep 12 seen from sweep 10: x_10 = (P_10^-1 P_12) x_12.
  const Eigen::Isometry3d truth = s.sweeps[10].ego_pose.inverse() * s.sweeps[12].ego_pose;
  CHECK((pair.transform->translation() - truth.translation()).head<2>().norm() < 0.05);
  CHECK(Eigen::AngleAxisd(pair.transform->linear() * truth.linear().transpose()).angle() * kRadToDeg < 0.2);
}

TEST_CASE("ceres_rigid recovers a known rigid motion and follows the ego motion between sweeps") {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 0, o.seconds = 2;
  const SyntheticDataset data(o);
  const Matrix3X src = synthetic_frame(data, 10);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(0.002, -0.003, 0.02);
  T.translation() << -1.1, 0.04, 0.01;
  const PairFlow pair = test::flow_plugin("ceres_rigid")->estimate(src, test::moved(T, src), {});
  REQUIRE(pair.transform);
  CHECK((pair.transform->translation() - T.translation()).norm() < 5e-3);
  CHECK(Eigen::AngleAxisd(pair.transform->linear() * T.linear().transpose()).angle() * kRadToDeg < 0.02);

  const auto& s = data.scenes()[0];
  const PairFlow sweeps = test::flow_plugin("ceres_rigid")->estimate(synthetic_frame(data, 12), synthetic_frame(data, 10), {});
  const Eigen::Isometry3d truth = s.sweeps[10].ego_pose.inverse() * s.sweeps[12].ego_pose;
  CHECK((sweeps.transform->translation() - truth.translation()).head<2>().norm() < 0.05);
  CHECK(Eigen::AngleAxisd(sweeps.transform->linear() * truth.linear().transpose()).angle() * kRadToDeg < 0.2);
  CHECK_THROWS_WITH(test::flow_plugin("ceres_rigid")->estimate(src.leftCols(5), src, {}), Catch::Contains("ceres_rigid: needs at least"));
  CHECK_THROWS_WITH(test::flow_plugin("ceres_rigid", "{loss_scale: 0}"), Catch::Contains("flow.params.loss_scale: must be > 0"));
}

TEST_CASE("keyframes 0.5 s and 9 m apart register without a hint: the coarse radius covers max_speed x dt") {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 0, o.seconds = 2;
  const SyntheticDataset data(o);
  const Matrix3X src = synthetic_frame(data, 10);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // 18 m/s turning 7 degrees a second, 2 Hz
  T.linear() = rotation_from_rpy(0, 0, -3.5 * kDegToRad);
  T.translation() << -9, 0.11, 0;
  const Matrix3X dst = test::moved(T, src);
  FlowHint two_hertz;
  two_hertz.dt = 0.5;
  for (const std::string plugin : {"icp", "ceres_rigid"}) {
    INFO(plugin);
    const auto error_of = [&](const std::string& params) {
      const PairFlow pair = test::flow_plugin(plugin, params)->estimate(src, dst, two_hertz);
      return (pair.transform->translation() - T.translation()).norm();
    };
    CHECK(error_of("{}") < 0.01);
    CHECK(error_of("{max_speed: 0}") > 0.5);  // the coarse radius alone, 2.5 m: out of reach
  }
  CHECK(coarse_radius_for(RigidStages{}, 0) == 2.5);
  CHECK(coarse_radius_for(RigidStages{}, 0.5) == 12.5);
  CHECK_THROWS_WITH(test::flow_plugin("icp", "{max_speed: -1}"), Catch::Contains("flow.params.max_speed: must be >= 0"));
}

TEST_CASE("too few points is a clear error") {
  const Matrix3X tiny = Matrix3X::Random(3, 5);
  CHECK_THROWS_WITH(icp()->estimate(tiny, tiny, {}), Catch::Contains("icp: needs at least"));
}

TEST_CASE("chain_flow anchors every step at the keyframe's points, in time order") {
  RigidFlow backward;  // keyframe points move 1 m forward per step back in time
  backward.T = Eigen::Isometry3d::Identity();
  backward.T.translation() << 1.0, 0.0, 0.0;
  const Matrix3X key = Matrix3X::Random(3, 50);
  const std::vector<Matrix3X> frames = {key, key, key};
  const FlowField f = chain_flow(backward, frames, {0.0, 0.1, 0.2});
  REQUIRE(f.steps.size() == 2);
  CHECK(f.anchor == key);
  CHECK(f.dt == std::vector<double>{0.1, 0.1});
  for (const auto& step : f.steps) CHECK((step.row(0).array() + 1.0).abs().maxCoeff() < 1e-12);  // forward flow -1 m
  CHECK((f.positions(0) - (key.colwise() + Eigen::Vector3d(2, 0, 0))).norm() < 1e-9);
  CHECK(f.positions(2) == key);
}

TEST_CASE("chain_flow refuses non-finite flow") {
  RigidFlow broken;
  broken.T = Eigen::Isometry3d::Identity();
  broken.T.translation() << NAN, 0, 0;
  const Matrix3X key = Matrix3X::Random(3, 10);
  CHECK_THROWS_WITH(chain_flow(broken, {key, key}, {0.0, 0.1}), Catch::Contains("non-finite"));
}

TEST_CASE("scale_motion carries a motion on at constant velocity") {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(0, 0, 0.1);
  T.translation() << 1, 0.1, 0;
  const auto twice = scale_motion(T, 2.0);
  CHECK(rpy_from_rotation(twice.linear()).z() == Approx(0.2));
  CHECK(twice.translation().x() == Approx(2.0));
}
