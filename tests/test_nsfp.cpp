#include <catch2/catch.hpp>

#include "flow_helpers.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"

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

TEST_CASE("nsfp gives the same flow for the same seed and thread count") {
  const auto [src, dst] = rigid_pair(700);
  const std::string params = "{max_iterations: 15, filter_size: 32, layer_size: 3, threads: 2}";
  const PairFlow a = test::flow_plugin("nsfp", params)->estimate(src, dst, {});
  const PairFlow b = test::flow_plugin("nsfp", params)->estimate(src, dst, {});
  CHECK(a.iterations == 15);
  CHECK(a.flow == b.flow);
  const PairFlow other = test::flow_plugin("nsfp", "{max_iterations: 15, filter_size: 32, layer_size: 3, threads: 2, seed: 2}")
                             ->estimate(src, dst, {});
  CHECK(other.flow != a.flow);
}

TEST_CASE("nsfp warm start continues from the previous pair of a chain") {
  const auto [src, dst] = rigid_pair(1024);
  const std::string small = "filter_size: 64, layer_size: 4, points: 1024";
  auto warm = test::flow_plugin("nsfp", "{warm_start: true, " + small + "}");
  const PairFlow first = warm->estimate(src, dst, {});
  FlowHint chain;
  chain.initial_motion = step_motion();
  const PairFlow second = warm->estimate(src, dst, chain);
  const PairFlow fresh = warm->estimate(src, dst, {});  // no hint: a new chain starts cold
  CHECK(second.iterations < first.iterations);
  CHECK(fresh.iterations == first.iterations);
  CHECK((second.flow - (dst - src)).colwise().norm().mean() < 0.05);
}

TEST_CASE("nsfp variants beyond the reference: no cycle term, distance-transform loss") {
  const auto [src, dst] = rigid_pair(2048);
  for (const std::string params : {"{cycle: false, max_iterations: 800}", "{loss: distance_transform, max_iterations: 800}"}) {
    const PairFlow pair = test::flow_plugin("nsfp", params)->estimate(src, dst, {});
    const double epe = (pair.flow - (dst - src)).colwise().norm().mean();
    INFO(params << ": EPE " << epe << " m after " << pair.iterations << " iterations");
    CHECK(epe < 0.05);
  }
}

TEST_CASE("nsfp refuses tiny and non-finite clouds and a loss that turns non-finite") {
  const auto [src, dst] = rigid_pair(200);
  CHECK_THROWS_WITH(test::flow_plugin("nsfp")->estimate(src.leftCols(10), dst, {}), Catch::Contains("nsfp: needs at least 32 points"));
  Matrix3X bad = src;
  bad(1, 7) = NAN;
  CHECK_THROWS_WITH(test::flow_plugin("nsfp")->estimate(bad, dst, {}), Catch::Contains("non-finite point coordinates"));
  // Steps of 1e30 overflow float32 within a few iterations.
  CHECK_THROWS_WITH(test::flow_plugin("nsfp", "{lr: 1.0e30, filter_size: 16, layer_size: 2}")->estimate(src, dst, {}),
                    Catch::Contains("nsfp: the loss turned non-finite at iteration"));
  CHECK_THROWS_WITH(test::flow_plugin("nsfp", "{patience: 0}"), Catch::Contains("flow.params.patience: must be >= 1"));
}
