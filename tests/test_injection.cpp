#include <catch2/catch.hpp>
#include <algorithm>
#include <map>

#include "flowcalib/geometry.hpp"
#include "flowcalib/injection.hpp"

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
  const std::vector<std::string> bad = {"mix: [1, 2]", "min_deg: 0.3", "mix: [0, 0, 0, 0, 0, 0, 0, 0]"};
  for (const auto& text : bad) {
    const Params p(injection_param_specs(), parse_yaml(text, "f.yaml"), "injection");
    CHECK_THROWS_WITH(injection_options(p), Catch::Contains("injection"));
  }
}
