#include <catch2/catch.hpp>
#include <map>

#include "flowcalib/data/nuscenes_writer.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/runner/runner.hpp"
#include "nuscenes_dataset.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;

namespace {

// The synthetic world with one sweep blanked, as a broken file would leave it.
class BlankedSweep final : public Dataset {
 public:
  BlankedSweep(const SyntheticOptions& o, std::size_t sweep) : inner_(o), sweep_(sweep) {}
  [[nodiscard]] const std::vector<SceneInfo>& scenes() const override { return inner_.scenes(); }
  [[nodiscard]] PointCloud load_sweep(std::size_t scene, std::size_t sweep) const override {
    if (scene == 0 && sweep == sweep_) return {};
    PointCloud c = inner_.load_sweep(scene, sweep);
    c.points(0, 0) = std::nan("");  // and one NaN per sweep, to be dropped and counted
    return c;
  }
  [[nodiscard]] std::vector<Box> boxes(std::size_t scene, std::size_t sweep) const override {
    return inner_.boxes(scene, sweep);
  }

 private:
  SyntheticDataset inner_;
  std::size_t sweep_;
};

Experiment tiny_experiment(const std::string& extra = "", const std::vector<std::string>& overrides = {}) {
  const auto dir = test::temp_dir("runner");
  test::write(dir / "exp.yaml", "dataset: {train_scenes: 1, test_scenes: 1, seconds: 2}\nsample: {frames: 3}\n"
                                "flow: {plugin: icp}\nfeatures: [{plugin: geometric}, {plugin: motion_cues}]\n"
                                "detector: {plugin: motion_geometry}\n" + (extra.empty() ? "run: {cache: false}\n" : extra));
  RunRequest r;
  r.file = dir / "exp.yaml";
  r.overrides = overrides;
  return load_experiment(r).front();
}

}  // namespace

TEST_CASE("a sample whose sweep preprocessing leaves empty is skipped and counted, the rest go on") {
  const auto e = tiny_experiment();
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 1, o.seconds = 2;
  const BlankedSweep data(o, 10);  // sweep 10 ends one keyframe interval and starts the next
  const auto records = compute_records(e, data, test::temp_dir("cache"), [](const std::string&) {});
  REQUIRE(records.size() == 6);
  const auto skips = count_skips(records);
  REQUIRE(skips.size() == 1);
  CHECK(skips.begin()->second == 2);
  CHECK_THAT(skips.begin()->first, Catch::Contains("points after preprocessing"));
  CHECK(records[0].skip_reason.size() > 0);
  CHECK(records[1].skip_reason.size() > 0);
  CHECK(records[2].skip_reason.empty());
  CHECK(records[2].stats.invalid == 3);  // one NaN in each of its 3 frames
  CHECK(records[2].input.flow.steps.size() == 2);
  CHECK(records[2].input.features.at("geometric").cols() == 14 + 3 * 72);
}

TEST_CASE("the same seed gives the same samples on 1 or 2 threads") {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 1, o.seconds = 2;
  const SyntheticDataset data(o);
  const auto one = compute_records(tiny_experiment("run: {threads: 1, cache: false}\n"), data, test::temp_dir("c1"),
                                   [](const std::string&) {});
  const auto two = compute_records(tiny_experiment("run: {threads: 2, cache: false}\n"), data, test::temp_dir("c2"),
                                   [](const std::string&) {});
  REQUIRE(one.size() == two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    CHECK(one[i].truth.angles_deg == two[i].truth.angles_deg);
    for (std::size_t k = 0; k < one[i].input.flow.steps.size(); ++k)
      CHECK(one[i].input.flow.steps[k] == two[i].input.flow.steps[k]);
  }
  // Another seed injects other errors.
  const auto other = compute_records(tiny_experiment("run: {seed: 99, cache: false}\n"), data, test::temp_dir("c3"),
                                     [](const std::string&) {});
  CHECK(other[0].truth.angles_deg != one[0].truth.angles_deg);
}

TEST_CASE("exact_mix gives each split the mix's proportions exactly, max_test_samples cuts the test split") {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 2, o.seconds = 2;
  const SyntheticDataset data(o);
  const auto e = tiny_experiment("", {"dataset.test_scenes=2", "sample.max_test_samples=4", "injection.exact_mix=true",
                                      "injection.mix=[2, 1, 1, 0, 0, 0, 0, 0]", "run.cache=false"});
  const auto records = compute_records(e, data, test::temp_dir("c-exact"), [](const std::string&) {});
  std::map<std::string, std::map<std::string, int>> count;  // split -> combination -> samples
  for (const auto& r : records) ++count[r.split][combination_name(r.truth)];
  CHECK(count["test"] == std::map<std::string, int>{{"aligned", 2}, {"roll", 1}, {"pitch", 1}});
  CHECK(count["train"] == std::map<std::string, int>{{"aligned", 1}, {"roll", 1}, {"pitch", 1}});  // 3 x (2, 1, 1) / 4
  CHECK_THROWS_WITH(tiny_experiment("", {"sample.max_test_samples=-1"}), Catch::Contains("sample.max_test_samples: -1 is below 0"));
}

TEST_CASE("the synthetic source and the same world written as nuScenes and read back give identical samples") {
  SyntheticOptions so;
  so.train_scenes = 2, so.test_scenes = 1, so.seconds = 2, so.lidar.azimuth_steps = 360;  // a coarse LiDAR: sweeps compared, not fitted
  const SyntheticDataset synthetic(so);
  const auto root = test::temp_dir("identical");
  write_nuscenes(synthetic, root);
  NuScenesOptions no;
  no.dataroot = root.string();
  no.version = "v1.0-synthetic";
  no.test_scene_names = {"synthetic-2"};
  const NuScenesDataset read(no);
  // Two frames a sample: the keyframes, whose boxes the tables hold exactly (sweeps between
  // keyframes get interpolated boxes, as the devkit gives them).
  const auto e = tiny_experiment("", {"sample.frames=2"});
  const auto a = compute_records(e, synthetic, test::temp_dir("ca"), [](const std::string&) {});
  const auto b = compute_records(e, read, test::temp_dir("cb"), [](const std::string&) {});
  REQUIRE(a.size() == 9);
  REQUIRE(b.size() == a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].id == b[i].id);
    CHECK(a[i].split == b[i].split);
    CHECK(a[i].truth.angles_deg == b[i].truth.angles_deg);
    CHECK(a[i].input.flow.anchor == b[i].input.flow.anchor);
    REQUIRE(a[i].input.flow.steps.size() == 1);
    CHECK(a[i].input.flow.steps[0] == b[i].input.flow.steps[0]);
    CHECK(a[i].input.features.at("geometric") == b[i].input.features.at("geometric"));
  }
}

TEST_CASE("a flow estimator that fails skips its samples with the reason, counted, and the run goes on") {
  const auto e = tiny_experiment("run: {cache: false}\n", {"flow.plugin=nsfp", "flow.params={lr: 1.0e30, filter_size: 8, layer_size: 1}"});
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 1, o.seconds = 2;
  const SyntheticDataset data(o);
  const auto records = compute_records(e, data, test::temp_dir("cache-nsfp"), [](const std::string&) {});
  REQUIRE(records.size() == 6);
  long skipped = 0;
  for (const auto& [reason, count] : count_skips(records)) {
    CHECK_THAT(reason, Catch::StartsWith("flow failed: nsfp: the loss turned non-finite"));
    skipped += count;
  }
  CHECK(skipped == 6);
}

TEST_CASE("every shipped flow plugin carries samples through the pipeline") {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 1, o.seconds = 2;
  const SyntheticDataset data(o);
  for (const std::string flow : {"flow.plugin=ceres_rigid", "flow.plugin=nsfp"}) {
    const auto e = tiny_experiment("run: {cache: false}\n",
                                   {flow, flow.ends_with("nsfp") ? "flow.params={points: 256, filter_size: 16, layer_size: 2, max_iterations: 30}"
                                                                 : "flow.params={}"});
    const auto records = compute_records(e, data, test::temp_dir("cache-" + flow), [](const std::string&) {});
    REQUIRE(records.size() == 6);
    INFO(flow);
    CHECK(count_skips(records).empty());
    CHECK(records[3].input.flow.steps.size() == 2);
    CHECK(records[3].input.flow.steps[0].allFinite());
  }
}

TEST_CASE("a feature plugin runs twice under block names of its own: the paper's 14 scalars lead the 21 of `all`") {
  const auto e = tiny_experiment(
      "run: {cache: false}\n", {"features=[{plugin: geometric}, {plugin: geometric, name: geometric_all, params: {scalars: all}}, {plugin: motion_cues}]"});
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 1, o.seconds = 2;
  const auto records = compute_records(e, SyntheticDataset(o), test::temp_dir("c-named"), [](const std::string&) {});
  const auto& paper = records[2].input.features.at("geometric");
  const auto& all = records[2].input.features.at("geometric_all");
  REQUIRE(paper.cols() == 14 + 3 * 72);
  REQUIRE(all.cols() == 21 + 3 * 72);
  CHECK(paper.leftCols(14) == all.leftCols(14));
  CHECK(paper.rightCols(3 * 72) == all.rightCols(3 * 72));
  CHECK_THROWS_WITH(tiny_experiment("", {"features=[{plugin: geometric}, {plugin: geometric}]"}),
                    Catch::Contains("a second block named 'geometric'"));
  CHECK_THROWS_WITH(tiny_experiment("", {"flow={plugin: icp, name: x}"}), Catch::Contains("unknown key 'flow.name'"));
}

TEST_CASE("with injection.frame: lidar each sample carries the LiDAR's axes, in memory and through the cache") {
  const auto e = tiny_experiment("run: {cache: true}\n", {"injection.frame=lidar", "injection.magnitude=per_sample",
                                                          "preprocessing.ground=union"});
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 1, o.seconds = 2;
  const SyntheticDataset data(o);
  const auto cache = test::temp_dir("c-lidar");
  const auto fresh = compute_records(e, data, cache, [](const std::string&) {});
  const auto resumed = compute_records(e, data, cache, [](const std::string&) {});
  CHECK(count_skips(fresh).empty());
  REQUIRE(resumed.size() == fresh.size());
  for (const auto* records : {&fresh, &resumed})
    for (const auto& r : *records) {
      CHECK(r.truth.frame == AxisFrame::Lidar);
      CHECK((r.input.axes - data.scenes()[0].extrinsic.linear()).norm() < 1e-12);
    }
  CHECK(resumed[3].truth.angles_deg == fresh[3].truth.angles_deg);
}
