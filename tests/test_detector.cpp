#include <catch2/catch.hpp>

#include "calibration.hpp"
#include "fitted.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/geometry/motion_cues.hpp"
#include "flowcalib/nn/nn.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "noise_model.hpp"
#include "perceived_sample.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;

namespace {

// A perceived sample with the motion_cues block motion_geometry reads, and without its flow:
// the detector must not need one.
DetectorSample with_cues(DetectorSample s) {
  s.features["motion_cues"] = cue_block(read_cues(s, CueOptions{}));
  s.flow = FlowField{};
  return s;
}

std::unique_ptr<Detector> make_motion_geometry(const std::string& params) {
  static const PluginRegistry registry({FLOWCALIB_PLUGIN_DIR});
  const auto& d = registry.find(PluginKind::Detector, "motion_geometry");
  return make_detector(d, Params(d.params, parse_yaml(params, "test"), "detector.params"));
}

// Fitted on 300 samples; what it fitted is in `dir`/model.fcm.
std::unique_ptr<Detector> fitted_detector(bool turning, bool with_ground, Rng& rng, const std::string& params = "{}",
                                          const std::filesystem::path& dir = test::temp_dir("mg")) {
  auto detector = make_motion_geometry(params);
  std::vector<DetectorSample> samples;
  std::vector<SampleTruth> truths;
  const InjectionOptions o;
  for (int i = 0; i < 300; ++i) {
    truths.push_back(draw_injection(o, rng));
    samples.push_back(with_cues(perceived_sample(truths.back(), turning ? rng.uniform(1.0, 4.0) : 0.0, rng, with_ground)));
  }
  FitContext context;
  for (const auto& s : samples) context.train.samples.push_back(&s);
  context.train.truths = truths;
  context.output_dir = dir;
  detector->fit(context);
  return detector;
}

}  // namespace

TEST_CASE("motion_geometry detects pitch-only errors from the direction of travel") {
  Rng rng(21);
  const auto detector = fitted_detector(false, false, rng);
  InjectionOptions pitch_only;
  pitch_only.mix = {0, 0, 1, 0, 0, 0, 0, 0};
  int detected = 0, axis = 0;
  double worst_error = 0;
  for (int i = 0; i < 100; ++i) {
    const auto truth = draw_injection(pitch_only, rng);
    const Prediction p = detector->predict(with_cues(perceived_sample(truth, 0.0, rng, false)));
    detected += p.misaligned;
    axis += p.axis_misaligned[kPitch];
    worst_error = std::max(worst_error, std::abs(p.angle_deg[kPitch] - truth.angles_deg[kPitch]));
    CHECK(p.observable[kPitch]);
    CHECK(p.observable[kYaw]);
  }
  CHECK(detected >= 95);
  CHECK(axis >= 95);
  CHECK(worst_error < 0.1);
}

TEST_CASE("a straight drive cannot observe roll from motion, turning or the ground can") {
  Rng rng(22);
  SampleTruth roll;
  roll.perturbed = {true, false, false};
  roll.angles_deg = {2.0, 0.1, -0.1};
  const auto straight = fitted_detector(false, false, rng);
  const Prediction blind = straight->predict(with_cues(perceived_sample(roll, 0.0, rng, false)));
  CHECK_FALSE(blind.observable[kRoll]);
  CHECK(std::isnan(blind.sigma_deg[kRoll]));

  const auto turning = fitted_detector(true, false, rng);
  const Prediction turned = turning->predict(with_cues(perceived_sample(roll, 3.0, rng, false)));
  CHECK(turned.angle_deg[kRoll] == Approx(2.0).margin(0.3));
  CHECK(turned.axis_misaligned[kRoll]);

  const auto ground = fitted_detector(false, true, rng);
  const Prediction seen = ground->predict(with_cues(perceived_sample(roll, 0.0, rng, true)));
  CHECK(seen.angle_deg[kRoll] == Approx(2.0).margin(0.05));
  CHECK(seen.axis_misaligned[kRoll]);
  CHECK(seen.misaligned);
}

TEST_CASE("motion_geometry keeps aligned samples aligned") {
  Rng rng(23);
  const auto detector = fitted_detector(true, true, rng);
  InjectionOptions aligned;
  aligned.mix = {1, 0, 0, 0, 0, 0, 0, 0};
  int false_alarms = 0;
  for (int i = 0; i < 100; ++i)
    false_alarms += detector->predict(with_cues(perceived_sample(draw_injection(aligned, rng), 2.0, rng, true))).misaligned;
  CHECK(false_alarms <= 5);
}

TEST_CASE("motion_geometry names a sample without its motion_cues block, or with a block of the wrong shape") {
  Rng rng(5);
  const auto detector = fitted_detector(true, true, rng);
  const InjectionOptions o;
  auto bare = perceived_sample(draw_injection(o, rng), 1.0, rng, true);
  bare.id = "s-1/2";
  CHECK_THROWS_WITH(detector->predict(bare), Catch::Contains("sample s-1/2 has no 'motion_cues' features"));
  bare.features["motion_cues"] = Eigen::MatrixXf::Zero(1, 8);
  CHECK_THROWS_WITH(detector->predict(bare), Catch::Contains("s-1/2: a motion_cues block is 1 x 9, not 1 x 8"));
  CHECK(detector->required_features() == std::vector<std::string>{"motion_cues"});
  CHECK_FALSE(detector->reads_flow());
}

TEST_CASE("motion_geometry keeps what it fitted, model: PATH predicts the same with no training sample") {
  Rng rng(8);
  const auto dir = test::temp_dir("mg-model");
  const auto fitted = fitted_detector(true, true, rng, "{}", dir);
  REQUIRE(std::filesystem::exists(dir / "model.fcm"));
  const auto loaded = make_motion_geometry("{model: " + (dir / "model.fcm").string() + "}");
  FitContext none;  // no sample at all: a dataset with a test split only
  none.output_dir = test::temp_dir("mg-loaded");
  loaded->fit(none);
  const InjectionOptions o;
  for (int i = 0; i < 30; ++i) {
    const auto s = with_cues(perceived_sample(draw_injection(o, rng), 2.0, rng, true));
    const auto a = fitted->predict(s), b = loaded->predict(s);
    CHECK(a.p_global == b.p_global);
    CHECK(a.misaligned == b.misaligned);
    for (std::size_t k = 0; k < 3; ++k) CHECK(a.angle_deg[k] == b.angle_deg[k]);
  }
  CHECK(test::read(none.output_dir / "model.fcm") == test::read(dir / "model.fcm"));

  const auto other_cues = make_motion_geometry("{use_ground: false, model: " + (dir / "model.fcm").string() + "}");
  CHECK_THROWS_WITH(other_cues->fit(none), Catch::Contains("fitted with other cues"));
  const auto file = dir / "model.fcm";
  std::filesystem::resize_file(file, std::filesystem::file_size(file) / 2);
  CHECK_THROWS_WITH(make_motion_geometry("{model: " + file.string() + "}")->fit(none), Catch::Contains(file.string()));
  CHECK_THROWS_WITH(make_motion_geometry("{}")->fit(none), Catch::Contains("no training samples (to test on a dataset without any, give model: PATH"));
  nn::save_model(dir / "other.fcm", {"flowcalib_net", 2, "{}", {}});  // another detector's model
  CHECK_THROWS_WITH(make_motion_geometry("{model: " + (dir / "other.fcm").string() + "}")->fit(none),
                    Catch::Contains("other.fcm: a model of kind 'flowcalib_net', not 'motion_geometry'"));
  nn::save_model(dir / "old.fcm", {"motion_geometry", 1, "{}", {}});  // an older version
  CHECK_THROWS_WITH(make_motion_geometry("{model: " + (dir / "old.fcm").string() + "}")->fit(none), Catch::Contains("old.fcm: model file version 1, this build reads version 2"));
}

TEST_CASE("Platt scaling recovers a known logistic map, the sigma scale is the errors' standard deviation") {
  namespace mg = flowcalib::motion_geometry;
  Rng rng(12);
  std::vector<double> p;
  std::vector<bool> y;
  for (int i = 0; i < 20000; ++i) {
    const double x = rng.normal() * 2;
    p.push_back(1 / (1 + std::exp(-x)));
    y.push_back(rng.uniform() < 1 / (1 + std::exp(-(2 * x - 1))));  // truth: a = 2, b = -1
  }
  const mg::Platt m = mg::fit_platt(p, y);
  CHECK(m.a == Approx(2).margin(0.1));
  CHECK(m.b == Approx(-1).margin(0.1));
  CHECK(m.apply(0.5) == Approx(1 / (1 + std::exp(1.0))).margin(0.03));
  std::vector<bool> separable;
  for (const double v : p) separable.push_back(v > 0.5);
  const mg::Platt steep = mg::fit_platt(p, separable);  // the ridge keeps it finite
  CHECK(std::isfinite(steep.a));
  CHECK(steep.a > 2);
  CHECK(mg::fit_platt({0.2, 0.7}, {false, true}).a == 1);  // too few: the identity
  CHECK(mg::Platt{}.apply(0.123456789) == 0.123456789);   // the identity exactly
  std::vector<double> z;
  for (int i = 0; i < 20000; ++i) z.push_back(0.5 + 3 * rng.normal());
  CHECK(mg::fit_sigma_scale(z) == Approx(3).margin(0.05));
  CHECK(mg::fit_sigma_scale({1, 2, 3}) == 1);
}

TEST_CASE("motion_geometry's calibrate is kept in its model, and a reloaded model predicts the same") {
  Rng rng(31);
  const auto dir = test::temp_dir("mg-calibrated");
  const auto calibrated = fitted_detector(true, false, rng, "{calibrate: true}", dir);
  const auto text = test::read(dir / "model.fcm");
  CHECK_THAT(text, Catch::Contains("sigma_scale:") && Catch::Contains("platt:"));
  CHECK_THAT(text, !Catch::Contains("global:\n    a: 1\n    b: 0\n"));  // fitted, not the identity
  const auto loaded = make_motion_geometry("{calibrate: true, model: " + (dir / "model.fcm").string() + "}");
  FitContext none;
  none.output_dir = test::temp_dir("mg-calibrated-loaded");
  loaded->fit(none);
  const InjectionOptions o;
  for (int i = 0; i < 20; ++i) {
    const auto s = with_cues(perceived_sample(draw_injection(o, rng), 1.0, rng, false));
    CHECK(loaded->predict(s).p_global == calibrated->predict(s).p_global);
    CHECK(loaded->predict(s).sigma_deg[1] == calibrated->predict(s).sigma_deg[1]);
  }
}

TEST_CASE("the noise fit: gaussian gives weak evidence the variance its residuals have, capped understates it") {
  Rng rng(4);
  std::vector<double> residuals, weights;
  for (int i = 0; i < 2000; ++i) {
    const double w = std::pow(10.0, rng.uniform(-1.5, 1.0));  // weak to strong evidence
    const double sd = std::sqrt(0.5 * 0.5 / w + 0.1 * 0.1);
    const double u = std::max(rng.uniform(), 1e-12), v = rng.uniform();
    residuals.push_back(sd * std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * v));
    weights.push_back(w);
  }
  using namespace flowcalib::motion_geometry;
  const auto gaussian = fit_noise_model(residuals, weights, NoiseFit::Gaussian);
  CHECK(gaussian.s == Approx(0.5).epsilon(0.15));
  CHECK(gaussian.floor == Approx(0.1).epsilon(0.5));
  const auto capped = fit_noise_model(residuals, weights, NoiseFit::Capped);
  CHECK(capped.s <= gaussian.s);
}

// Issue 31: a model.fcm edited to a negative, zero or huge noise scale was taken as it stood.
TEST_CASE("a motion_geometry model whose header holds a number no fit gives is refused, naming it") {
  const auto shipped = test::read(std::filesystem::path(FLOWCALIB_SOURCE_DIR) / "models/synthetic-hdl32e/default/model.fcm");
  const std::string fitted = "s: 0.001\n";  // translation pitch's: the same length each edit
  REQUIRE(shipped.find(fitted) != std::string::npos);
  for (const auto& [edit, expected] : std::vector<std::pair<std::string, std::string>>{
           {"s: -1.00\n", "noise.translation.pitch.s '-1.00' is not within 0 (open) and 1000"},
           {"s: 0.000\n", "noise.translation.pitch.s '0.000' is not within 0 (open)"},
           {"s: 1e308\n", "noise.translation.pitch.s '1e308' is not within"},
           {"s: nan  \n", "noise.translation.pitch.s"}}) {
    auto bytes = shipped;
    bytes.replace(bytes.find(fitted), fitted.size(), edit);
    const auto file = test::temp_dir("model") / "model.fcm";
    test::write(file, bytes);
    INFO(edit);
    CHECK_THROWS_WITH(motion_geometry::load_fitted(file), Catch::Contains(expected));
  }
}
