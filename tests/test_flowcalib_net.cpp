// The learned detector and its input plugin, on flows of known miscalibration.
#include <catch2/catch.hpp>

#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "flowcalib/util/error.hpp"
#include "perceived_sample.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;

namespace {

const PluginRegistry& registry() {
  static const PluginRegistry r({FLOWCALIB_PLUGIN_DIR});
  return r;
}

std::unique_ptr<FeatureExtractor> features(const std::string& name, const std::string& params = "{}") {
  const auto& d = registry().find(PluginKind::Features, name);
  return make_features(d, Params(d.params, parse_yaml(params, "test"), "features.params"));
}

std::unique_ptr<Detector> detector(const std::string& params) {
  const auto& d = registry().find(PluginKind::Detector, "flowcalib_net");
  return make_detector(d, Params(d.params, parse_yaml(params, "test"), "detector.params"));
}

// Samples as the pipeline gives them: flow, then the geometric, flow_points and motion_cues blocks.
struct SampleSet {
  std::vector<DetectorSample> samples;
  std::vector<SampleTruth> truths;
  [[nodiscard]] LabelledSamples labelled() const {
    LabelledSamples l;
    for (const auto& s : samples) l.samples.push_back(&s);
    l.truths = truths;
    return l;
  }
};

SampleSet make_set(int n, const std::string& scene, Rng& rng, int flow_points = 64, bool with_ground = false) {
  const auto geometric = features("geometric", "{bins: 36}");
  const auto points = features("flow_points", "{points: " + std::to_string(flow_points) + ", positions: true}");
  const auto cues = features("motion_cues");
  SampleSet set;
  const InjectionOptions o;
  for (int i = 0; i < n; ++i) {
    set.truths.push_back(draw_injection(o, rng));
    auto s = perceived_sample(set.truths.back(), rng.uniform(-2.0, 2.0), rng, with_ground);
    s.id = scene + "-" + std::to_string(i % 10) + "/" + std::to_string(i);
    s.features["geometric"] = geometric->extract(s);
    s.features["flow_points"] = points->extract(s);
    s.features["motion_cues"] = cues->extract(s);
    set.samples.push_back(std::move(s));
  }
  return set;
}

double accuracy(const Detector& d, const SampleSet& set) {
  int right = 0;
  for (std::size_t i = 0; i < set.samples.size(); ++i) right += d.predict(set.samples[i]).misaligned == set.truths[i].misaligned();
  return static_cast<double>(right) / static_cast<double>(set.samples.size());
}

}  // namespace

TEST_CASE("flow_points draws a fixed count of flow vectors, with positions when asked, the same each time") {
  Rng rng(3);
  SampleTruth aligned;
  const auto s = perceived_sample(aligned, 0.0, rng, false);  // 4 steps of 300 points
  const auto plain = features("flow_points", "{points: 100}")->extract(s);
  CHECK(plain.rows() == 100);
  CHECK(plain.cols() == 3);
  CHECK(plain == features("flow_points", "{points: 100}")->extract(s));
  CHECK(plain.col(0).mean() < -1.0);  // static points stream backwards as the car drives on
  const auto with_positions = features("flow_points", "{points: 100, positions: true}")->extract(s);
  CHECK(with_positions.cols() == 6);
  CHECK(with_positions.leftCols(3) == plain);
  const auto many = features("flow_points", "{points: 3000}")->extract(s);  // 1200 vectors: repeats
  CHECK(many.rows() == 3000);
  DetectorSample empty;
  empty.flow.anchor.resize(3, 0);
  CHECK_THROWS_WITH(features("flow_points")->extract(empty), Catch::Contains("no flow vectors"));
  CHECK_THROWS_WITH(features("flow_points", "{points: 0}"), Catch::Contains("features.params.points: 0 is outside [1, 1048576]"));
}

TEST_CASE("motion_cues reads the injected angles from the flow's rigid motion and the ground planes") {
  Rng rng(4);
  SampleTruth truth;
  truth.perturbed = {true, true, true};
  truth.angles_deg = {1.5, -2.0, 1.0};
  const auto cues = features("motion_cues");
  const Eigen::MatrixXf turning = cues->extract(perceived_sample(truth, 3.0, rng, true));
  REQUIRE(turning.rows() == 1);
  REQUIRE(turning.cols() == 9);
  CHECK(turning(0, 0) == Approx(-2.0).margin(0.1));  // translation: pitch, yaw
  CHECK(turning(0, 1) == Approx(1.0).margin(0.1));
  CHECK(turning(0, 2) > 1.0F);
  CHECK(turning(0, 3) == Approx(1.5).margin(0.3));  // rotation axis: roll, pitch
  CHECK(turning(0, 4) == Approx(-2.0).margin(0.3));
  CHECK(turning(0, 5) > 0.0F);
  CHECK(turning(0, 6) == Approx(1.5).margin(0.05));  // ground: roll, pitch
  CHECK(turning(0, 7) == Approx(-2.0).margin(0.05));
  CHECK(turning(0, 8) >= 1.0F);
  const Eigen::MatrixXf straight = cues->extract(perceived_sample(truth, 0.0, rng, false));
  CHECK(straight(0, 1) == Approx(1.0).margin(0.1));
  CHECK(straight(0, 3) == 0.0F);  // no turn, no ground: nothing reads roll
  CHECK(straight(0, 5) == 0.0F);
  CHECK(straight(0, 8) == 0.0F);
  CHECK_THROWS_WITH(features("motion_cues", "{fit_iterations: -1}"), Catch::Contains("features.params.fit_iterations: must be >= 0"));
}

TEST_CASE("flowcalib_net's geometric branch takes several blocks side by side, with motion_cues it reads roll off the ground") {
  Rng rng(8);
  const SampleSet train = make_set(300, "train", rng, 16, true), val = make_set(80, "val", rng, 16, true),
                  test = make_set(200, "test", rng, 16, true);
  FitContext context;
  context.train = train.labelled();
  context.validation = val.labelled();
  const auto accuracy_of = [&](const std::string& blocks) {
    context.output_dir = test::temp_dir("net-blocks");
    auto net = detector("{branches: [geometric], geometric_features: " + blocks + ", max_epochs: 40, head_width: 32, seed: 1, threads: 2}");
    net->fit(context);
    return accuracy(*net, test);
  };
  const double plain = accuracy_of("[geometric]"), with_cues = accuracy_of("[geometric, motion_cues]");
  INFO("geometric " << plain << ", geometric + motion_cues " << with_cues);
  CHECK(with_cues > 0.9);
  CHECK(with_cues > plain + 0.05);
  CHECK(detector("{geometric_features: [geometric, motion_cues]}")->required_features() ==
        std::vector<std::string>{"geometric", "motion_cues", "flow_points"});
  CHECK_THROWS_WITH(detector("{branches: [geometric], geometric_features: [flow_points]}")->fit(context),
                    Catch::Contains("'flow_points' features are 16 x 6, the geometric branch takes one row"));
  CHECK_THROWS_WITH(detector("{geometric_features: []}"), Catch::Contains("geometric_features: name at least one feature plugin"));
}

TEST_CASE("flowcalib_net learns to detect injected angles, the same for a seed, and reloads its model") {
  Rng rng(17);
  const SampleSet train = make_set(400, "train", rng), val = make_set(100, "val", rng), test = make_set(200, "test", rng);
  const auto dir = test::temp_dir("net");
  const std::string params = "{max_epochs: 30, patience: 8, head_width: 32, seed: 3, threads: 2}";
  FitContext context;
  context.train = train.labelled();
  context.validation = val.labelled();
  context.output_dir = dir;
  auto net = detector(params);
  net->fit(context);
  const double acc = accuracy(*net, test);
  CHECK(acc > 0.75);  // 57 % are misaligned: always saying so scores 0.57
  CHECK(std::filesystem::exists(dir / "model.fcm"));
  CHECK(std::filesystem::exists(dir / "training.csv"));

  SECTION("the same seed and threads give the same probabilities") {
    const auto again_dir = test::temp_dir("net-again");
    context.output_dir = again_dir;
    auto again = detector(params);
    again->fit(context);
    for (int i = 0; i < 20; ++i) CHECK(again->predict(test.samples[static_cast<std::size_t>(i)]).p_global == net->predict(test.samples[static_cast<std::size_t>(i)]).p_global);
  }
  SECTION("it reads its feature blocks only: without the flows it fits and predicts the same (reads_flow false)") {
    CHECK_FALSE(net->reads_flow());
    const auto strip = [](SampleSet set) {
      for (auto& s : set.samples) s.flow = FlowField{};
      return set;
    };
    const SampleSet bare_train = strip(train), bare_val = strip(val), bare_test = strip(test);
    FitContext bare;
    bare.train = bare_train.labelled();
    bare.validation = bare_val.labelled();
    bare.output_dir = test::temp_dir("net-bare");
    auto without = detector(params);
    without->fit(bare);
    for (std::size_t i = 0; i < 20; ++i) CHECK(without->predict(bare_test.samples[i]).p_global == net->predict(test.samples[i]).p_global);
  }
  SECTION("model: PATH loads the trained network instead of training") {
    const auto load_dir = test::temp_dir("net-load");
    context.output_dir = load_dir;
    auto loaded = detector("{model: " + (dir / "model.fcm").string() + "}");
    loaded->fit(context);
    for (int i = 0; i < 20; ++i) {
      const auto a = loaded->predict(test.samples[static_cast<std::size_t>(i)]), b = net->predict(test.samples[static_cast<std::size_t>(i)]);
      CHECK(a.p_global == b.p_global);
      CHECK(a.p_axis == b.p_axis);
    }
    CHECK_FALSE(std::filesystem::exists(load_dir / "training.csv"));
    FitContext none;  // a dataset with a test split only: the test samples are checked as they come
    none.output_dir = test::temp_dir("net-load-none");
    auto bare = detector("{model: " + (dir / "model.fcm").string() + "}");
    bare->fit(none);
    CHECK(bare->predict(test.samples[0]).p_global == net->predict(test.samples[0]).p_global);
    Rng other(6);
    const SampleSet wider = make_set(1, "wide", other, 32);
    CHECK_THROWS_WITH(bare->predict(wider.samples[0]), Catch::Contains("the model takes"));
    CHECK_THROWS_WITH(detector("{branches: [geometric], model: " + (dir / "model.fcm").string() + "}")->fit(none),
                      Catch::Contains("the model was made for branches geometric learned"));
  }
  SECTION("fit_thresholds: each output's most accurate threshold on the validation split, kept in the model") {
    const auto fitted_dir = test::temp_dir("net-thresholds");
    context.output_dir = fitted_dir;
    auto fitted = detector("{max_epochs: 30, patience: 8, head_width: 32, seed: 3, threads: 2, fit_thresholds: true}");
    fitted->fit(context);
    for (int i = 0; i < 20; ++i)  // the same network; only the decisions move
      CHECK(fitted->predict(test.samples[static_cast<std::size_t>(i)]).p_global == net->predict(test.samples[static_cast<std::size_t>(i)]).p_global);
    CHECK(accuracy(*fitted, val) >= accuracy(*net, val));
    context.output_dir = test::temp_dir("net-thresholds-load");
    auto loaded = detector("{model: " + (fitted_dir / "model.fcm").string() + "}");
    loaded->fit(context);
    for (const auto& s : test.samples) {
      const auto a = loaded->predict(s), b = fitted->predict(s);
      CHECK(a.misaligned == b.misaligned);
      CHECK(a.axis_misaligned == b.axis_misaligned);
    }
  }
  SECTION("a model made for other features, or other branches, is refused") {
    Rng other(5);
    const SampleSet wider = make_set(4, "wide", other, 32);
    FitContext c2;
    c2.train = wider.labelled();
    c2.output_dir = test::temp_dir("net-wide");
    CHECK_THROWS_WITH(detector("{model: " + (dir / "model.fcm").string() + "}")->fit(c2),
                      Catch::Contains("model.fcm: the model was made for learned features of 64 x 6, this experiment has 32 x 6"));
    CHECK_THROWS_WITH(detector("{branches: [geometric], model: " + (dir / "model.fcm").string() + "}")->fit(c2),
                      Catch::Contains("the model was made for branches geometric learned"));
  }
}

TEST_CASE("flowcalib_net refuses a split of one class, missing features and bad parameters") {
  Rng rng(2);
  SampleSet set = make_set(30, "s", rng);
  for (auto& t : set.truths) t = SampleTruth{};  // all aligned
  FitContext context;
  context.train = set.labelled();
  context.validation = set.labelled();
  context.output_dir = test::temp_dir("net-bad");
  CHECK_THROWS_WITH(detector("{}")->fit(context), Catch::Contains("the training split has only aligned samples (30)"));
  set.samples[0].features.erase("flow_points");
  set.truths[1].perturbed[0] = true;
  context.train = set.labelled();
  CHECK_THROWS_WITH(detector("{}")->fit(context), Catch::Contains("sample s-0/0 has no 'flow_points' features"));
  CHECK(detector("{branches: [learned]}")->required_features() == std::vector<std::string>{"flow_points"});
  CHECK_THROWS_WITH(detector("{branches: [pointnet]}"), Catch::Contains("'pointnet' is not geometric or learned"));
  CHECK_THROWS_WITH(detector("{batch_size: 1}"), Catch::Contains("batch_size: 1 is below 2"));
  CHECK_THROWS_WITH(detector("{lr: 0}"), Catch::Contains("detector.params.lr: must be > 0"));
  CHECK_THROWS_WITH(detector("{pos_weight: balanced}"), Catch::Contains("'balanced' is not one of: none, auto"));
}
