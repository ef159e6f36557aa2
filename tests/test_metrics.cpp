#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "flowcalib/eval/metrics.hpp"

using namespace flowcalib;

TEST_CASE("roc_auc of known rankings") {
  CHECK(roc_auc({0.1, 0.2, 0.8, 0.9}, {false, false, true, true}) == Approx(1.0));
  CHECK(roc_auc({0.9, 0.8, 0.2, 0.1}, {false, false, true, true}) == Approx(0.0));
  CHECK(roc_auc({0.5, 0.5, 0.5, 0.5}, {false, true, false, true}) == Approx(0.5));
  CHECK(roc_auc({0.1, 0.4, 0.35, 0.8}, {false, false, true, true}) == Approx(0.75));
  CHECK(std::isnan(roc_auc({0.1, 0.2}, {true, true})));
}

TEST_CASE("the paper's tables count by severity, combination and axis") {
  std::vector<EvalRecord> records;
  const auto add = [&](std::array<bool, 3> perturbed, Eigen::Vector3d angles, bool predicted, std::array<bool, 3> axes) {
    EvalRecord r;
    r.truth.perturbed = perturbed;
    r.truth.angles_deg = angles;
    r.prediction.misaligned = predicted;
    r.prediction.p_global = predicted ? 0.9 : 0.1;
    r.prediction.axis_misaligned = axes;
    records.push_back(r);
  };
  add({false, false, false}, {0.1, 0.2, -0.3}, false, {false, false, false});  // aligned, right
  add({false, false, false}, {0.1, 0.2, -0.3}, true, {false, true, false});    // aligned, false alarm
  add({false, true, false}, {0.1, 0.7, -0.3}, false, {false, false, false});   // pitch, hard, missed
  add({true, false, true}, {3.0, 0.2, 1.5}, true, {true, false, true});        // roll+yaw, easy, found
  const Metrics m = evaluate(records);
  CHECK(m.samples == 4);
  CHECK(m.severity[0].category == "aligned");
  CHECK(m.severity[0].correct == 1);
  CHECK(m.severity[0].incorrect == 1);
  CHECK(m.severity[1].incorrect == 1);  // hard
  CHECK(m.severity[3].correct == 1);    // easy
  CHECK(m.severity[4].percent() == Approx(50.0));
  CHECK(m.combination[1].category == "pitch");
  CHECK(m.combination[1].incorrect == 1);
  CHECK(m.combination[4].category == "roll+yaw");
  CHECK(m.combination[4].correct == 1);
  CHECK(m.axes[kPitch].precision().percent == Approx(0.0));
  CHECK(m.axes[kPitch].recall().percent == Approx(0.0));
  CHECK(m.axes[kRoll].accuracy().percent == Approx(100.0));
  const auto md = tables_markdown(m);
  CHECK_THAT(md, Catch::Contains("| hard | (0.5, 1] | 0 | 1 | 0.00 | [0.00, 79.35] |"));
  CHECK(metrics_json(m)["accuracy"].get<double>() == Approx(50.0));
  CHECK_THAT(tables_latex(m), Catch::Contains("\\toprule"));
}

TEST_CASE("Wilson score intervals: published values, the edges, and the writers") {
  const Rate half = wilson_rate(5, 10);
  CHECK(half.percent == Approx(50.0));
  CHECK(half.low == Approx(23.66).margin(0.01));  // the textbook 95 % interval of 5 in 10
  CHECK(half.high == Approx(76.34).margin(0.01));
  const Rate none = wilson_rate(0, 10);
  CHECK(none.low == 0.0);
  CHECK(none.high == Approx(27.75).margin(0.01));
  CHECK(wilson_rate(10, 10).high == Approx(100.0));
  CHECK(std::isnan(wilson_rate(0, 0).percent));
  CHECK(format_rate(wilson_rate(1353, 1667)) == "81.16 [79.22, 82.97]");  // the paper's total, n = 1667
  CHECK(format_rate({}) == "n/a");
  Table t{"T", {"a", "b"}, {{"x, y", "say \"hi\""}}};
  CHECK(to_csv({t}) == "table,a,b\nT,\"x, y\",\"say \"\"hi\"\"\"\n");
}
