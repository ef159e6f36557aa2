#include <catch2/catch.hpp>
#include <algorithm>
#include <map>

#include "flowcalib/geometry/axis_frame.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/util/error.hpp"
#include "keyframe.hpp"

using namespace flowcalib;

TEST_CASE("injected angles follow the protocol: ranges, signs, combinations, severities") {
  const InjectionOptions o;
  Rng rng(11);
  std::map<std::string, int> combos, severities;
  int positive = 0, perturbed = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const auto t = draw_injection(o, rng);
    ++combos[combination_name(t)];
    ++severities[severity_name(t)];
    for (int a = 0; a < 3; ++a) {
      const double v = std::abs(t.angles_deg[a]);
      if (t.perturbed[static_cast<std::size_t>(a)]) {
        REQUIRE(v >= 0.5);
        REQUIRE(v <= 5.0);
        ++perturbed;
        positive += t.angles_deg[a] > 0;
      } else {
        REQUIRE(v <= 0.4);
      }
    }
  }
  // The paper's mix: 714 aligned of 1667, pitch-only 93, all three 321.
  CHECK(combos["aligned"] / double(n) == Approx(714.0 / 1667).margin(0.01));
  CHECK(combos["pitch"] / double(n) == Approx(93.0 / 1667).margin(0.005));
  CHECK(combos["roll+pitch+yaw"] / double(n) == Approx(321.0 / 1667).margin(0.01));
  CHECK(combos.size() == 8);
  CHECK(positive / double(perturbed) == Approx(0.5).margin(0.01));
  CHECK(severities["aligned"] == combos["aligned"]);
  // |angle| ~ U[0.5, 5]: a single perturbed axis is hard with probability 0.5/4.5.
  CHECK(severities["hard"] > 0);
  CHECK(severities["medium"] > severities["hard"]);
  CHECK(severities["easy"] > severities["medium"]);
}

TEST_CASE("severity follows the largest angle") {
  SampleTruth t;
  t.perturbed = {false, true, false};
  t.angles_deg = {0.3, -0.9, 0.1};
  CHECK(severity_name(t) == "hard");
  t.angles_deg[1] = 1.5;
  CHECK(severity_name(t) == "medium");
  t.angles_deg[1] = -2.5;
  CHECK(severity_name(t) == "easy");
  CHECK(combination_name(t) == "pitch");
}

TEST_CASE("the applied rotation is R_e = Rz(yaw) Ry(pitch) Rx(roll) of the drawn angles") {
  SampleTruth t;
  t.angles_deg = {1.0, -2.0, 3.0};
  const Eigen::Matrix3d R = injection_rotation(t);
  CHECK((rpy_from_rotation(R) * kRadToDeg - t.angles_deg).norm() < 1e-9);
  // A pitched sensor sees a point ahead of the car higher or lower: p' = R_e p.
  t.angles_deg = {0, 1.0, 0};
  const Eigen::Vector3d ahead = injection_rotation(t) * Eigen::Vector3d(10, 0, 0);
  CHECK(ahead.z() == Approx(-10 * std::sin(kDegToRad)));
}

TEST_CASE("exact combinations hold the mix's counts, by largest remainder, shuffled by the seed") {
  const InjectionOptions paper;
  Rng rng(7);
  const auto all = exact_combinations(paper, 1667, rng);
  std::vector<std::size_t> count(kCombinations.size());
  for (const auto c : all) ++count[c];
  CHECK(count == std::vector<std::size_t>{714, 112, 93, 117, 100, 109, 101, 321});
  CHECK(std::count(all.begin(), all.begin() + 714, 0U) < 500);  // shuffled, not in blocks
  Rng again(7);
  CHECK(exact_combinations(paper, 1667, again) == all);
  Rng small(1);
  const auto hundred = exact_combinations(paper, 100, small);
  CHECK(hundred.size() == 100);
  CHECK(std::count(hundred.begin(), hundred.end(), 0U) == 43);  // 714 / 1667 x 100 = 42.8
  const SampleTruth roll_yaw = draw_injection(paper, 5, rng);
  CHECK(combination_name(roll_yaw) == "roll+yaw");
  CHECK(std::abs(roll_yaw.angles_deg[0]) >= 0.5);
  CHECK(std::abs(roll_yaw.angles_deg[1]) <= 0.4);
}

TEST_CASE("bad injection settings are refused with the key") {
  const std::vector<std::string> bad = {"mix: [1, 2]", "min_deg: 0.3", "mix: [0, 0, 0, 0, 0, 0, 0, 0]", "frame: sensor",
                                        "magnitude: shared"};
  for (const auto& text : bad) {
    CHECK_THROWS_WITH(injection_options(Params(injection_param_specs(), parse_yaml(text, "f.yaml"), "injection")),
                      Catch::Contains("injection"));
  }
}

namespace {

// Shares of hard (0.5, 1], medium (1, 2] and easy (2, 5] over `n` misaligned samples drawn
// in the mix's proportions.
std::array<double, 3> severity_shares(const InjectionOptions& o, int n) {
  Rng rng(3);
  std::map<std::string, int> count;
  const auto combinations = exact_combinations(o, static_cast<std::size_t>(n), rng);
  for (const auto c : combinations) ++count[severity_name(draw_injection(o, c, rng))];
  return {count["hard"] / double(n), count["medium"] / double(n), count["easy"] / double(n)};
}

}  // namespace

TEST_CASE("severity shares over 10,000 misaligned draws: per_sample 1/9, 2/9, 6/9, per_axis by its own formula") {
  InjectionOptions o;
  o.mix[0] = 0;  // misaligned samples only: 322 with one axis perturbed, 310 with two, 321 with three
  o.magnitude = Magnitude::PerSample;
  // One |alpha| ~ U[0.5, 5] for the sample: P(hard) = 0.5 / 4.5, P(medium) = 1 / 4.5. The
  // paper's Table 1 counts 217 hard and 109 medium of 953: 2/9 and 1/9, the rows swapped.
  const auto shared = severity_shares(o, 10000);
  const double margin = 0.015;  // about 4.5 standard errors at 10,000 draws
  CHECK(shared[0] == Approx(1.0 / 9).margin(margin));
  CHECK(shared[1] == Approx(2.0 / 9).margin(margin));
  CHECK(shared[2] == Approx(6.0 / 9).margin(margin));
  // Each axis its own |alpha|, scored by the largest: P(max <= x) = ((x - 0.5) / 4.5)^k for k
  // perturbed axes.
  o.magnitude = Magnitude::PerAxis;
  const auto own = severity_shares(o, 10000);
  const std::array<double, 3> k_axes = {322.0 / 953, 310.0 / 953, 321.0 / 953};
  std::array<double, 3> expected = {0, 0, 0};
  for (int k = 1; k <= 3; ++k) {
    const double w = k_axes[static_cast<std::size_t>(k - 1)];
    const double hard = std::pow(0.5 / 4.5, k), up_to_medium = std::pow(1.5 / 4.5, k);
    expected[0] += w * hard, expected[1] += w * (up_to_medium - hard), expected[2] += w * (1 - up_to_medium);
  }
  CHECK(expected[0] == Approx(40.0 / 953).margin(0.001));  // the 40 / 114 / 799 of the count
  for (std::size_t b = 0; b < 3; ++b) CHECK(own[b] == Approx(expected[b]).margin(margin));
}

TEST_CASE("per_sample: the perturbed axes share one |angle|, their signs drawn apart") {
  InjectionOptions o;
  o.magnitude = Magnitude::PerSample;
  Rng rng(5);
  int opposite = 0;
  for (int i = 0; i < 400; ++i) {
    const auto t = draw_injection(o, 7, rng);  // all three
    CHECK(std::abs(t.angles_deg[0]) == Approx(std::abs(t.angles_deg[1])));
    CHECK(std::abs(t.angles_deg[1]) == Approx(std::abs(t.angles_deg[2])));
    opposite += (t.angles_deg[0] > 0) != (t.angles_deg[1] > 0);
  }
  CHECK(opposite > 150);
  CHECK(opposite < 250);
}

TEST_CASE("a rotation about the real keyframe LiDAR's x axis is a vehicle pitch, about the sensor") {
  const Eigen::Isometry3d extrinsic = test::keyframe_extrinsic();  // x right, y forward, z up
  const InjectionFrame lidar = injection_frame(AxisFrame::Lidar, extrinsic);
  SampleTruth t;
  t.frame = AxisFrame::Lidar;
  t.perturbed = {true, false, false};
  t.angles_deg = {2.0, 0.0, 0.0};  // "roll" about the LiDAR's x: the vehicle's -y
  const Eigen::Isometry3d T = injection_transform(t, lidar);
  const Eigen::Vector3d rpy = rpy_from_rotation(T.linear()) * kRadToDeg;
  CHECK(rpy.x() == Approx(0.0).margin(0.03));
  CHECK(rpy.y() == Approx(-2.0).margin(0.03));  // nose up: a point ahead rises
  CHECK(rpy.z() == Approx(0.0).margin(0.03));
  CHECK((T * Eigen::Vector3d(20, 0, 0)).z() > 0.6);
  CHECK((T * extrinsic.translation() - extrinsic.translation()).norm() < 1e-12);  // the sensor stays put
  // The points in the sensor frame are rotated as Eq. 1 has it: x_s -> R x_s.
  const Eigen::Vector3d x_s(3, 7, -1);
  CHECK((T * (extrinsic * x_s) - extrinsic * (injection_rotation(t) * x_s)).norm() < 1e-12);
  // The same truth told in the vehicle's axes, and a vehicle-frame answer told in the LiDAR's.
  const SampleTruth v = truth_in_vehicle_axes(t, lidar.axes);
  CHECK(v.frame == AxisFrame::Vehicle);
  CHECK(v.perturbed == std::array<bool, 3>{false, true, false});
  CHECK((v.angles_deg - rpy).norm() < 1e-9);
  Prediction p;
  p.angle_deg = {0.1, -2.0, 0.3};
  p.sigma_deg = {0.5, 0.05, 0.2};
  p.p_axis = {0.2, 0.99, 0.4};
  p.axis_misaligned = {false, true, false};
  const Prediction l = prediction_in_axes(p, lidar.axes);
  CHECK(l.angle_deg[0] == Approx(2.0).margin(0.03));
  CHECK(l.angle_deg[1] == Approx(0.1).margin(0.03));  // LiDAR pitch: about its y, the vehicle's x
  CHECK(l.sigma_deg == std::array<double, 3>{0.05, 0.5, 0.2});
  CHECK(l.axis_misaligned == std::array<bool, 3>{true, false, false});
  // The vehicle frame keeps today's injection: about the vehicle's origin.
  t.frame = AxisFrame::Vehicle;
  CHECK(injection_transform(t, injection_frame(AxisFrame::Vehicle, extrinsic)).translation().norm() == 0.0);
}

TEST_CASE("a LiDAR mounted off the vehicle's axes cannot tell per-axis results in the other frame") {
  const Eigen::Matrix3d turned = Eigen::AngleAxisd(45 * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CHECK_THROWS_WITH(nearest_axis_permutation(turned), Catch::Contains("45.0") && Catch::Contains("injection.frame: vehicle"));
  CHECK(nearest_axis_permutation(Eigen::AngleAxisd(-88 * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix())(0, 1) == 1.0);
}
