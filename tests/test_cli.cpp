// The command line end to end: a small run writes its folder, and every kind of bad input
// ends with a one-line error naming the file, key or value, and a non-zero exit.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>

#include "flow_helpers.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;

namespace {

const std::string& kTiny = test::kTinyExperiment;
fs::path experiment(const std::string& text) { return test::experiment_file(text); }

std::string last_line(const std::string& s) {
  auto end = s.find_last_not_of('\n');
  auto start = s.rfind('\n', end);
  return s.substr(start == std::string::npos ? 0 : start + 1, end - (start == std::string::npos ? 0 : start + 1) + 1);
}

}  // namespace

TEST_CASE("flowcalib run writes the run folder and prints the three tables") {
  const auto file = experiment(kTiny);
  const auto out = file.parent_path() / "run";
  const auto c = test::run_flowcalib("run " + file.string() + " --out " + out.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.output, Catch::Contains("Table 1") && Catch::Contains("Table 2") && Catch::Contains("Table 3"));
  for (const auto* f : {"config.resolved.yaml", "log.txt", "tables.md", "default/predictions.csv", "default/metrics.json",
                        "default/tables.csv", "default/tables.md", "default/tables.tex"})
    CHECK(fs::exists(out / f));
  std::ifstream csv(out / "default" / "predictions.csv");
  const std::string header((std::istreambuf_iterator<char>(csv)), {});
  CHECK(std::count(header.begin(), header.end(), '\n') == 1 + 4);  // 4 test keyframes in 2.5 s
  // A second run resumes from the cache and gives the same predictions.
  const auto again = test::run_flowcalib("run " + file.string() + " --out " + out.string());
  CHECK_THAT(again.output, Catch::Contains("resumed"));
  std::ifstream csv2(out / "default" / "predictions.csv");
  CHECK(std::string((std::istreambuf_iterator<char>(csv2)), {}) == header);
}

TEST_CASE("flowcalib synth writes a dataset that runs through the nuScenes reader") {
  const auto dir = test::temp_dir("synth");
  const auto w = test::run_flowcalib("synth --out " + (dir / "data").string() + " --scenes 3 --seconds 2.5 --seed 4 --set azimuth_steps=360");
  INFO(w.output);
  REQUIRE(w.status == 0);
  CHECK_THAT(w.output, Catch::Contains("3 scenes, 15 keyframes"));
  const auto file = experiment(kTiny);
  const auto r = test::run_flowcalib("run " + file.string() + " --out " + (dir / "run").string() +
                                     " --set dataset.source=nuscenes --set dataset.dataroot=" + (dir / "data").string() +
                                     " --set dataset.version=v1.0-synthetic --set dataset.test_scene_names=[synthetic-2]");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("dataset.train_scenes belongs to source synthetic; ignored"));
  CHECK_THAT(r.output, Catch::Contains("variant default: 8 train, 4 test samples"));
  const auto bad = test::run_flowcalib("synth --out " + (dir / "x").string() + " --scenes many");
  CHECK(bad.status == 2);
  CHECK_THAT(bad.output, Catch::Contains("--scenes: 'many' is not a whole number of 1 or more"));
}

TEST_CASE("a run reads its dataset once for all variants with the same dataset section") {
  const auto dir = test::temp_dir("one_dataset");
  REQUIRE(test::run_flowcalib("-q synth --out " + (dir / "data").string() + " --scenes 3 --seconds 2.5 --seed 4 --set azimuth_steps=360").status == 0);
  const auto file = experiment(kTiny);
  const std::string nuscenes = " --set dataset.source=nuscenes --set dataset.dataroot=" + (dir / "data").string() +
                               " --set dataset.version=v1.0-synthetic --set dataset.test_scene_names=[synthetic-2]";
  const auto reads = [](const std::string& text) {  // the note of each time the tables are read
    const std::string note = "dataset nuscenes: 3 scenes read in";
    std::size_t n = 0;
    for (auto at = text.find(note); at != std::string::npos; at = text.find(note, at + 1)) ++n;
    return n;
  };
  const auto r = test::run_flowcalib("run " + file.string() + " --out " + (dir / "run").string() + nuscenes +
                                     " --sweep detector.params.observable_sigma_deg=0.8,1,1.2");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(reads(test::read(dir / "run" / "log.txt")) == 1);
  CHECK_THAT(r.output, Catch::Contains("variant observable_sigma_deg=1.2: 8 train, 4 test samples"));
  const auto v = test::run_flowcalib("validate " + file.string() + nuscenes + " --sweep dataset.val_fraction=0.1,0.2 --sweep detector.params.observable_sigma_deg=0.8,1");
  INFO(v.output);
  CHECK(v.status == 0);
  CHECK(reads(v.output) == 2);  // two dataset sections among four variants
}

TEST_CASE("a sample whose cloud preprocessing empties is skipped and counted") {
  const auto file = experiment(kTiny + "preprocessing: {min_range: 50, max_range: 51}\n");
  const auto out = file.parent_path() / "run";
  const auto c = test::run_flowcalib("run " + file.string() + " --out " + out.string());
  CHECK(c.status != 0);  // nothing left to fit on
  CHECK_THAT(c.output, Catch::Contains("no test sample left (12 skipped; the commonest reason, 12 of them: fewer than 200 points after "
                                       "preprocessing)"));  // on stderr, not only in log.txt
  const auto s = test::run_flowcalib("run " + file.string() + " --out " + out.string() +
                                     " --set preprocessing.min_points=0 --set preprocessing.min_range=2 --set preprocessing.max_range=60");
  CHECK(s.status == 0);
}

TEST_CASE("a sample whose features come out non-finite is skipped and counted by the plugin's name") {
  const auto file = experiment(R"(name: nan
plugin_paths: [)" + std::string(FLOWCALIB_TEST_PLUGIN_DIR) + R"(]
run: {threads: 2}
dataset: {source: synthetic, train_scenes: 2, test_scenes: 2, seconds: 2.5}
sample: {frames: 3}
flow: {plugin: icp}
features: [{plugin: geometric}, {plugin: motion_cues}, {plugin: test_nan_features}]
detector: {plugin: motion_geometry}
)");
  const auto out = file.parent_path() / "run";
  const auto c = test::run_flowcalib("run " + file.string() + " --out " + out.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  const std::string metrics = test::read(out / "default" / "metrics.json");
  CHECK_THAT(metrics, Catch::Contains("\"non-finite features from test_nan_features\": "));
  CHECK_THAT(c.output, Catch::Contains(" skipped") && !Catch::Contains(", 0 skipped"));
}

TEST_CASE("bad experiment files give one-line errors and a non-zero exit") {
  struct Case {
    std::string text, extra, expected;
  };
  const std::vector<Case> cases = {
      {"name: x\nflow: {plugin: icp\n", "", "exp.yaml:3: malformed YAML"},
      {kTiny + "preprocesing: {voxel: 0.2}\n", "", "unknown key 'preprocesing'; did you mean 'preprocessing'?"},
      {kTiny, "--set flow.params.max_iteratons=3", "did you mean 'flow.params.max_iterations'?"},
      {kTiny, "--set flow.params.max_iterations=many", "'many' is not an integer"},
      {kTiny, "--set flow.plugin=nsfp_nope", "unknown flow plugin 'nsfp_nope'; available: ceres_rigid, icp, nsfp"},
      {kTiny + "plugin_paths: [does/not/exist]\n", "", "plugin folder"},
      {kTiny, "--set detector.plugin=" + std::string(FLOWCALIB_TEST_PLUGIN_DIR) + "/flowcalib_not_a_plugin.so",
       "not a FlowCalib plugin"},
      {kTiny, "--set dataset.source=kitti",
       "dataset.source: unknown dataset plugin 'kitti'; available: kitti_odometry, logs, nuscenes, point_folder, synthetic"},
      {kTiny, "--set flow.params.max_iterations=0", "plugin 'icp': flow.params.max_iterations: must be >= 1"},
      {kTiny, "--set injection.min_deg=0.2", "injection.min_deg: aligned_max_deg 0.4, min_deg 0.2, max_deg 5: needs 0 <= aligned_max_deg < min_deg <= max_deg"},
      // Each options struct validates itself; its key comes out told about its section.
      {kTiny, "--set preprocessing.union_disk_radius=0", "preprocessing.union_disk_radius: must be > 0"},
      {kTiny, "--set drive.false_alarm=0.7", "drive.false_alarm: must lie in (0, 0.5)"},
      {kTiny, "--set 'features=[{plugin: motion_cues, params: {fit_iterations: -1}}]'", "plugin 'motion_cues': features[0].params.fit_iterations: must be >= 0"},
      {kTiny, "--set dataset.test_scenes=0", "variant 'default': the dataset has no test scene (train"},
  };
  for (const auto& c : cases) {
    const auto file = experiment(c.text);
    const auto r = test::run_flowcalib("validate " + file.string() + " " + c.extra);
    INFO(c.expected << "\n" << r.output);
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains(c.expected));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK_THAT(last_line(r.output), Catch::StartsWith("flowcalib: error: "));
  }
  const auto usage = test::run_flowcalib("validate " + experiment(kTiny).string() + " --variant nope");
  CHECK(usage.status == 2);  // validate has no --variant: a usage error, one line
  CHECK_THAT(usage.output, Catch::StartsWith("flowcalib: usage error: ") && Catch::Contains("--variant"));
  CHECK(std::count(usage.output.begin(), usage.output.end(), '\n') == 1);
}

TEST_CASE("a plugin whose factory throws stops the run with its name") {
  const auto dir = test::temp_dir("throwing");
  fs::copy_file(fs::path(FLOWCALIB_TEST_PLUGIN_DIR) / "flowcalib_test_throwing.so", dir / "flowcalib_test_throwing.so");
  const auto file = experiment(kTiny + "plugin_paths: [" + dir.string() + "]\n");
  const auto r = test::run_flowcalib("run " + file.string() + " --out " + (file.parent_path() / "run").string() +
                                     " --set detector.plugin=test_throwing");
  CHECK(r.status != 0);
  CHECK_THAT(last_line(r.output), Catch::Contains("plugin 'test_throwing' failed to start: out of coffee"));
}

TEST_CASE("flowcalib plugins lists the shipped plugins and describes their parameters") {
  const auto list = test::run_flowcalib("plugins");
  CHECK(list.status == 0);
  CHECK_THAT(list.output, Catch::Contains("flow\ticp") && Catch::Contains("features\tgeometric") &&
                              Catch::Contains("detector\tmotion_geometry") && Catch::Contains("dataset\tnuscenes") &&
                              Catch::Contains("dataset\tsynthetic") && Catch::Contains("dataset\tkitti_odometry") &&
                              Catch::Contains("dataset\tpoint_folder"));
  const auto n = test::run_flowcalib("plugins describe nuscenes");
  CHECK(n.status == 0);
  CHECK_THAT(n.output, Catch::Contains("dataroot (string") && Catch::Contains("official_splits (bool, default true)"));
  const auto d = test::run_flowcalib("plugins describe motion_geometry");
  CHECK(d.status == 0);
  CHECK_THAT(d.output, Catch::Contains("use_ground (bool, default true)"));
  const auto u = test::run_flowcalib("plugins describe nope");
  CHECK(u.status != 0);
  CHECK_THAT(u.output, Catch::Contains("available: "));
  const auto sections = test::run_flowcalib("sections");
  CHECK(sections.status == 0);
  CHECK_THAT(sections.output, Catch::Contains("frame (string, default vehicle) one of: vehicle lidar") &&
                                  Catch::Contains("magnitude (string, default per_axis) one of: per_axis per_sample") &&
                                  Catch::Contains("ground (string, default ransac_plane) one of: ransac_plane union"));
  CHECK_THAT(test::run_flowcalib("plugins describe geometric").output,
             Catch::Contains("scalars (string, default paper) one of: paper all"));
  CHECK_THAT(test::run_flowcalib("plugins describe flowcalib_net").output,
             Catch::Contains("pos_weight (string, default none) one of: none auto") && Catch::Contains("fit_thresholds (bool, default false)"));
}

TEST_CASE("flowcalib sections --json and plugins describe NAME --json give the same tables to machines, defaults typed") {
  const auto param = [](const nlohmann::ordered_json& params, const std::string& name) {
    const auto p = std::find_if(params.begin(), params.end(), [&](const auto& q) { return q["name"] == name; });
    REQUIRE(p != params.end());
    return *p;
  };
  const auto sections = test::run_flowcalib("-q sections --json");
  REQUIRE(sections.status == 0);
  const auto s = nlohmann::ordered_json::parse(sections.output);
  const auto frame = param(s["injection"], "frame");
  CHECK(frame["type"] == "string");
  CHECK(frame["default"] == "vehicle");
  CHECK(frame["choices"] == nlohmann::ordered_json::array({"vehicle", "lidar"}));
  CHECK(param(s["drive"], "change_threshold")["default"] == 20.0);
  CHECK(param(s["drive"], "change_min_keyframes")["default"] == 4);
  CHECK(param(s["injection"], "mix")["default"].size() == 8);
  const auto described = test::run_flowcalib("-q plugins describe motion_geometry --json");
  REQUIRE(described.status == 0);
  const auto d = nlohmann::ordered_json::parse(described.output);
  REQUIRE(d.size() == 1);
  CHECK(d[0]["kind"] == "detector");
  CHECK(param(d[0]["params"], "use_ground")["default"] == true);
  CHECK(param(d[0]["params"], "noise_fit")["choices"] == nlohmann::ordered_json::array({"capped", "gaussian"}));
}

TEST_CASE("FLOWCALIB_PLUGIN_PATH adds a user's plugin folder") {
  const auto dir = test::temp_dir("envpath");
  fs::copy_file(fs::path(FLOWCALIB_TEST_PLUGIN_DIR) / "flowcalib_test_zero_flow.so", dir / "flowcalib_test_zero_flow.so");
  const auto r = test::run_flowcalib("plugins", "FLOWCALIB_PLUGIN_PATH=" + dir.string());
  CHECK(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("flow\ttest_zero_flow"));
  const auto missing = test::run_flowcalib("plugins", "FLOWCALIB_PLUGIN_PATH=/no/such/dir");
  CHECK(missing.status != 0);
  CHECK_THAT(missing.output, Catch::Contains("plugin folder '/no/such/dir' does not exist"));
}

TEST_CASE("papercuts: flowcalib help, an unknown option before the command, synth --scenes, detect --nuscenes-version") {
  const auto help = test::run_flowcalib("help");
  CHECK(help.status == 0);
  CHECK(help.output == test::run_flowcalib("--help").output);
  const auto detect_help = test::run_flowcalib("help detect");
  CHECK(detect_help.status == 0);
  CHECK(detect_help.output == test::run_flowcalib("detect --help").output);
  CHECK_THAT(detect_help.output, Catch::Contains("--nuscenes-version") && Catch::Contains("--fail-on"));
  CHECK(test::run_flowcalib("help frob").status == 2);
  const auto option = test::run_flowcalib("--frobnicate");
  CHECK(option.status == 2);
  CHECK_THAT(option.output, Catch::Contains("unknown option '--frobnicate'"));
  const auto dir = test::temp_dir("papercuts");
  for (const char* scenes : {"0", "abc", "1.5"}) {
    const auto synth = test::run_flowcalib("synth --out " + (dir / "s").string() + " --scenes " + scenes);
    CHECK(synth.status == 2);
    CHECK_THAT(synth.output, Catch::Contains("--scenes"));
    CHECK(!fs::exists(dir / "s"));
  }
}

TEST_CASE("flowcalib picture draws a sweep, and bad flags are named") {
  const auto dir = test::temp_dir("picture");
  const auto ok = test::run_flowcalib("picture --out " + (dir / "s.png").string() + " --sweep 40");
  CHECK(ok.status == 0);
  CHECK(fs::file_size(dir / "s.png") > 10000);
  const auto bad = test::run_flowcalib("picture --out " + (dir / "s.png").string() + " --sweep forty");
  CHECK(bad.status != 0);
  CHECK(bad.status == 2);
  CHECK_THAT(bad.output, Catch::Contains("--sweep = forty"));
  const auto far = test::run_flowcalib("picture --out " + (dir / "s.png").string() + " --sweep 9999");
  CHECK_THAT(far.output, Catch::Contains("--sweep 9999 is outside"));
}

TEST_CASE("the benchmarks run and write their JSON") {
  const auto dir = test::temp_dir("bench");
  const auto synth = test::run_flowcalib("bench synth --sweeps 6 --threads 2 --out " + (dir / "s.json").string());
  CHECK(synth.status == 0);
  CHECK_THAT(synth.output, Catch::Contains("\"sweeps_per_second\": "));
  CHECK(fs::exists(dir / "s.json"));
  const auto nu = test::run_flowcalib("bench nuscenes --scenes 3 --dir " + (dir / "tables").string());
  INFO(nu.output);
  CHECK(nu.status == 0);
  const auto index = nlohmann::ordered_json::parse(nu.output);
  CHECK(index["scenes"] == 3);
  CHECK(index["lidar_sweeps"] == 1200);
  const auto flow = test::run_flowcalib("bench flow --pairs 1 --plugins icp --out " + (dir / "f.json").string());
  INFO(flow.output);
  CHECK(flow.status == 0);
  CHECK_THAT(flow.output, Catch::Contains("\"label\": \"icp_rigid\"") && Catch::Contains("\"epe3d_m\": "));
  CHECK(fs::exists(dir / "f.json"));
  const auto train = test::run_flowcalib("bench train --samples 40 --params \"{max_epochs: 2, patience: 5}\"");
  INFO(train.output);
  CHECK(train.status == 0);
  CHECK_THAT(train.output, Catch::Contains("\"train_samples\": 40") && Catch::Contains("\"epochs\": 2"));
  CHECK(test::run_flowcalib("bench nope").status != 0);
}

TEST_CASE("flowcalib flow writes float32 x3 per source point, and bad input is named") {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 0, o.seconds = 1;
  const SyntheticDataset data(o);
  PointCloud src;
  src.points = test::synthetic_frame(data, 5).leftCols(4000);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(0.0, 0.002, 0.01);
  T.translation() << -0.5, 0.02, 0.0;
  PointCloud dst;
  dst.points = test::moved(T, src.points);
  const auto dir = test::temp_dir("flowcmd");
  write_point_file(dir / "a.bin", src);
  write_point_file(dir / "b.pcd", dst);
  const auto r = test::run_flowcalib("flow " + (dir / "a.bin").string() + " " + (dir / "b.pcd").string() +
                                     " --out " + (dir / "f.bin").string());  // icp unless --plugin names another, as in Python
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("4000 source points, 4000 target points, icp"));
  std::ifstream in(dir / "f.bin", std::ios::binary);
  std::vector<float> raw((std::istreambuf_iterator<char>(in)), {});
  Eigen::Matrix3Xf flow(3, 4000);
  REQUIRE(fs::file_size(dir / "f.bin") == 4000 * 3 * sizeof(float));
  std::ifstream(dir / "f.bin", std::ios::binary).read(reinterpret_cast<char*>(flow.data()), 4000 * 3 * sizeof(float));
  CHECK((flow.cast<double>() - (dst.points - src.points)).colwise().norm().maxCoeff() < 0.01);

  const auto nsfp = test::run_flowcalib("flow " + (dir / "a.bin").string() + " " + (dir / "b.pcd").string() +
                                        " --plugin nsfp --set max_iterations=3 --set filter_size=16 --out " + (dir / "g.bin").string());
  CHECK(nsfp.status == 0);
  CHECK_THAT(nsfp.output, Catch::Contains("nsfp, 3 iterations"));

  test::write(dir / "short.bin", std::string(4 * 4 * 10 + 6, '\0'));
  const std::vector<std::pair<std::string, std::string>> bad = {
      {(dir / "short.bin").string() + " " + (dir / "b.pcd").string() + " --plugin icp --out x", "short.bin: size 166 bytes"},
      {(dir / "a.bin").string() + " " + (dir / "b.pcd").string() + " --plugin raft --out x", "unknown flow plugin 'raft'"},
      {(dir / "a.bin").string() + " " + (dir / "b.pcd").string() + " --plugin icp", "--out is required"},
      {(dir / "a.bin").string() + " " + (dir / "b.pcd").string() + " --plugin icp --set max_iteration=3 --out x",
       "max_iteration"},
      {(dir / "a.bin").string() + " " + (dir / "none.pcd").string() + " --plugin icp --out x", "none.pcd: no such point file"}};
  for (const auto& [args, expected] : bad) {
    const auto e = test::run_flowcalib("flow " + args);
    INFO(e.output);
    CHECK(e.status != 0);
    CHECK_THAT(e.output, Catch::Contains(expected));
  }
}

TEST_CASE("the shipped experiment files validate") {
  for (const auto* f : {"experiments/quickstart.yaml", "experiments/ablation_branches.yaml", "experiments/paper_protocol.yaml",
                        "experiments/paper_protocol_vehicle_axes.yaml", "experiments/paper_nsfp.yaml"}) {
    const auto r = test::run_flowcalib(std::string("validate ") + FLOWCALIB_SOURCE_DIR + "/" + f);
    INFO(r.output);
    CHECK(r.status == 0);
  }
}

TEST_CASE("flowcalib_net runs as variants on shared flows, its model is reused, and compare sets runs side by side") {
  const auto file = experiment(R"(name: net
run: {threads: 2}
dataset: {source: synthetic, train_scenes: 3, val_scenes: 1, test_scenes: 1, seconds: 2.5, azimuth_steps: 360}
sample: {frames: 3}
flow: {plugin: icp}
features: [{plugin: geometric}, {plugin: flow_points, params: {points: 32}}, {plugin: motion_cues}]
detector: {plugin: motion_geometry}
variants:
  both: {detector: {plugin: flowcalib_net, params: {max_epochs: 3, head_width: 16}}}
  geometric_only: {detector: {plugin: flowcalib_net, params: {max_epochs: 3, head_width: 16, branches: [geometric]}}}
  motion_geometry: {}
)");
  const auto out = file.parent_path() / "run";
  const auto c = test::run_flowcalib("run " + file.string() + " --out " + out.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.output, Catch::Contains("variant geometric_only reuses the flows of") && Catch::Contains("Variants side by side"));
  CHECK(fs::exists(out / "both" / "model.fcm"));
  CHECK(fs::exists(out / "both" / "training.csv"));

  const auto reuse = test::run_flowcalib("run " + file.string() + " --variant both --out " + (file.parent_path() / "reuse").string() +
                                         " --set detector.params.model=" + (out / "both" / "model.fcm").string());
  INFO(reuse.output);
  CHECK(reuse.status == 0);
  CHECK_THAT(reuse.output, Catch::Contains("nothing trained"));
  const auto wrong = test::run_flowcalib("run " + file.string() + " --variant geometric_only --out " + (file.parent_path() / "wrong").string() +
                                         " --set detector.params.model=" + (out / "both" / "model.fcm").string());
  CHECK(wrong.status != 0);
  CHECK_THAT(last_line(wrong.output), Catch::Contains("model.fcm: the model was made for branches geometric learned"));

  const auto cmp = test::run_flowcalib("compare " + out.string() + " " + (file.parent_path() / "reuse" / "both").string() + " --out " +
                                       (file.parent_path() / "cmp").string());
  INFO(cmp.output);
  CHECK(cmp.status == 0);
  CHECK_THAT(cmp.output, Catch::Contains("| Metric | run/both | run/geometric_only | run/motion_geometry | both |") &&
                             Catch::Contains("| pitch recall % |") && Catch::Contains("| correct %, hard |") &&
                             Catch::Contains("| detected %, roll+pitch+yaw perturbed |") && Catch::Contains("| yaw ROC AUC |") &&
                             Catch::Contains("| axes of roll, pitch, yaw | vehicle | vehicle | vehicle | vehicle |") &&
                             Catch::Contains("| accuracy % [95 % CI] |"));
  for (const auto* f : {"comparison.md", "comparison.csv", "comparison.tex"}) CHECK(fs::exists(file.parent_path() / "cmp" / f));
  // Intervals hold commas: Python's csv reader must see every row as wide as its table's header.
  const std::string check_widths =
      "import csv, sys\n"
      "for f in sys.argv[1:]:\n"
      "    width = None\n"
      "    for row in csv.reader(open(f, newline='')):\n"
      "        if row[0] == 'table' or row[0] == 'Metric': width = len(row)\n"
      "        elif len(row) != width: sys.exit(f + ': a row of ' + str(len(row)) + ' cells under a header of ' + str(width))\n";
  test::write(file.parent_path() / "widths.py", check_widths);
  const std::string csv_files = (out / "both" / "tables.csv").string() + " " + (file.parent_path() / "cmp" / "comparison.csv").string();
  CHECK(std::system(("python3 " + (file.parent_path() / "widths.py").string() + " " + csv_files).c_str()) == 0);
  std::ifstream tex(file.parent_path() / "cmp" / "comparison.tex");
  CHECK_THAT(std::string((std::istreambuf_iterator<char>(tex)), {}), Catch::Contains("run/geometric\\_only"));
  CHECK_THAT(last_line(test::run_flowcalib("compare " + (file.parent_path() / "nothing").string()).output),
             Catch::Contains("nothing: no such run folder"));
  CHECK(test::run_flowcalib("compare").status != 0);
}

TEST_CASE("a detector branch whose feature plugin the experiment does not list is named before anything runs") {
  std::string text = kTiny;
  text.replace(text.find("detector: {plugin: motion_geometry}"), 35, "detector: {plugin: flowcalib_net, params: {branches: [learned]}}");
  const auto file = experiment(text);
  const auto c = test::run_flowcalib("validate " + file.string());
  CHECK(c.status != 0);
  CHECK_THAT(last_line(c.output), Catch::Contains("detector 'flowcalib_net' needs the feature block 'flow_points'") &&
                                      Catch::Contains("it lists: geometric"));
}
