// The drive stage: robust fusion, the sequential test, unobservable axes, knocks, the
// probability path, its calibration, and the drive protocol end to end.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "flowcalib/data/log_folder.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/runner/drive_eval.hpp"
#include "flowcalib/util/error.hpp"
#include "drive_fixture.hpp"
#include "kitti_fixture.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
using test::csv_rows, test::extrinsic_flag, test::tiny_drive_run, test::vehicle_rotation;
namespace fs = std::filesystem;

namespace {

double gaussian(Rng& rng) {  // Box-Muller
  const double u = std::max(rng.uniform(), 1e-12), v = rng.uniform();
  return std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * v);
}

// A keyframe estimating roll, pitch, yaw = angles + N(0, sigma) noise; yaw unobservable
// when `yaw_seen` is false.
Prediction estimate(const Eigen::Vector3d& angles, double sigma, Rng& rng, bool yaw_seen = true) {
  Prediction p;
  for (std::size_t a = 0; a < 3; ++a) {
    p.angle_deg[a] = angles[static_cast<Eigen::Index>(a)] + sigma * gaussian(rng);
    p.sigma_deg[a] = sigma;
    p.observable[a] = a != 2 || yaw_seen;
  }
  return p;
}

}  // namespace

TEST_CASE("robust fusion is not moved by one wild keyframe") {
  Rng rng(3);
  std::vector<double> values, sigmas;
  for (int i = 0; i < 20; ++i) values.push_back(1.0 + 0.1 * gaussian(rng)), sigmas.push_back(0.1);
  values.push_back(50.0), sigmas.push_back(0.1);
  const auto fused = robust_fusion(values, sigmas, 4);
  CHECK(fused.mean == Approx(1.0).margin(0.06));
  CHECK(fused.sigma < 0.05);
}

TEST_CASE("a held 0.6 degree roll is called misaligned, a 0.2 pitch aligned, an unseen yaw is never guessed") {
  DriveMonitor monitor({}, {}, true);
  Rng rng(5);
  for (int k = 1; k <= 40; ++k) monitor.add(0.5 * k, estimate({0.6, 0.2, 3.0}, 0.1, rng, false));
  const auto& s = monitor.state();
  CHECK(s.axes[0].decision == AxisDecision::Misaligned);
  CHECK(s.axes[0].estimate_deg == Approx(0.6).margin(0.05));
  CHECK(s.axes[0].low_deg < 0.6);
  CHECK(s.axes[0].high_deg > 0.6);
  CHECK(s.axes[1].decision == AxisDecision::Aligned);
  CHECK(s.axes[2].decision == AxisDecision::Unobservable);
  CHECK(std::isnan(s.axes[2].estimate_deg));
  CHECK(s.overall() == AxisDecision::Misaligned);
  CHECK(monitor.changes().empty());
}

TEST_CASE("with a floor the test calls misaligned only past the bound decidable_range gives, and aligned never") {
  DriveCalibration floored;
  floored.floor_deg = {0.3, 0.3, 0.01};
  const auto wide = decidable_range({}, 0.3), narrow = decidable_range({}, 0.01), none = decidable_range({}, 0);
  CHECK(wide.misaligned_above_deg == Approx(0.4 + 0.3 * std::sqrt(2 * std::log(99.0))));
  CHECK(wide.aligned_below_deg < 0);
  CHECK(none.misaligned_above_deg == Approx(0.45));
  CHECK(none.aligned_below_deg == Approx(0.45));
  CHECK(narrow.misaligned_above_deg == Approx(0.45 + 1e-4 * std::log(99.0) / 0.1));  // within the indifference zone
  const auto decision = [&](double roll, double yaw) {
    DriveMonitor monitor({}, floored, true);
    Rng rng(4);
    for (int k = 1; k <= 200; ++k) monitor.add(0.5 * k, estimate({roll, 0.0, yaw}, 0.05, rng));
    return monitor.state().axes;
  };
  CHECK(decision(wide.misaligned_above_deg + 0.08, 0)[0].decision == AxisDecision::Misaligned);
  CHECK(decision(wide.misaligned_above_deg - 0.08, 0)[0].decision == AxisDecision::Undecided);
  const auto axes = decision(0, narrow.aligned_below_deg - 0.03);
  CHECK(axes[0].decision == AxisDecision::Undecided);  // an aligned roll, but its floor leaves it so for good
  CHECK(axes[2].decision == AxisDecision::Aligned);
}

TEST_CASE("a knock in mid-drive is a change point near its time, and the estimate follows it") {
  DriveMonitor monitor({}, {}, true);
  Rng rng(8);
  for (int k = 1; k <= 60; ++k) monitor.add(0.5 * k, estimate({0.1, -0.1, k * 0.5 < 15 ? 0.0 : 2.0}, 0.15, rng));
  REQUIRE(monitor.changes().size() == 1);
  const auto& c = monitor.changes().front();
  CHECK(c.axis == 2);
  CHECK(c.changed_at == Approx(15.0).margin(0.6));
  CHECK(c.detected_at - 15.0 < 4.0);  // 7 keyframes at the clipped score of 3 reach the level of 20
  CHECK(monitor.state().axes[2].estimate_deg == Approx(2.0).margin(0.1));
  CHECK(monitor.state().axes[2].decision == AxisDecision::Misaligned);
  CHECK(monitor.state().axes[0].decision == AxisDecision::Aligned);
}

TEST_CASE("a knock larger than change_deg counts at its own size, on an axis whose keyframes drift together") {
  DriveCalibration c;
  c.correlation = {0.89, 0, 0};  // roll's on the synthetic drives: each keyframe's long-run spread 4.2 sigma
  const auto knock = [&](ChangeDetector detector) {
    DriveOptions o;
    o.change_detector = detector;
    DriveMonitor monitor(o, c, true);
    Rng rng(21);
    for (int k = 1; k <= 60; ++k) monitor.add(0.5 * k, estimate({k * 0.5 < 15 ? 0.0 : 3.0, 0, 0}, 0.3, rng));
    REQUIRE(monitor.changes().size() == 1);
    CHECK(monitor.changes().front().axis == 0);
    CHECK(monitor.state().axes[0].estimate_deg == Approx(3.0).margin(0.3));
    return monitor.changes().front();
  };
  const auto glr = knock(ChangeDetector::Glr);
  CHECK(glr.changed_at == Approx(15.0).margin(1.0));
  CHECK(glr.detected_at - 15.0 < 5.0);
  // The CUSUM scores the shift at change_deg (0.5): about 0.9 a keyframe here, 23 keyframes.
  CHECK(knock(ChangeDetector::Cusum).detected_at - 15.0 > 10.0);
}

TEST_CASE("no one keyframe adds more than change_clip to the change detector: six wild ones are no knock, seven are") {
  const auto run = [](int wild) {
    DriveMonitor monitor({}, {}, true);
    Rng rng(4);
    for (int k = 1; k <= 40; ++k) {
      const bool out = k > 10 && k <= 10 + wild;
      monitor.add(0.5 * k, estimate({out ? 50.0 : 0.0, 0, 0}, 0.1, rng));
    }
    return monitor.changes().size();
  };
  CHECK(run(6) == 0);  // 6 x 3 = 18 < 20
  CHECK(run(7) >= 1);
}

TEST_CASE("probabilities only: log-odds add up to a decision by Wald's thresholds") {
  DriveOptions o;
  Prediction high, low;
  high.p_axis = {0.9, 0.1, 0.5};
  DriveMonitor monitor(o, {}, false);
  monitor.add(0.5, high);
  CHECK(monitor.state().axes[0].decision == AxisDecision::Undecided);
  monitor.add(1.0, high);
  monitor.add(1.5, high);  // 3 log 9 = 6.6 > log(0.99 / 0.01) = 4.6, but 3 keyframes are too few to decide on
  CHECK(monitor.state().axes[0].decision == AxisDecision::Undecided);
  CHECK(monitor.state().axes[0].log_ratio == Approx(3 * std::log(9.0)));
  monitor.add(2.0, high);  // change_min_keyframes: 4
  CHECK(monitor.state().axes[0].decision == AxisDecision::Misaligned);
  CHECK(monitor.state().axes[0].decided_at == 2.0);
  CHECK(monitor.state().axes[1].decision == AxisDecision::Aligned);
  CHECK(monitor.state().axes[2].decision == AxisDecision::Undecided);
  CHECK(std::isnan(monitor.state().axes[0].estimate_deg));
}

TEST_CASE("correlated keyframes are worth fewer, and the calibration measures how much") {
  CHECK(correlated_mean_inflation(1, 0.9) == Approx(1));
  CHECK(correlated_mean_inflation(100000, 0.8) == Approx(9).epsilon(0.01));  // (1 + phi) / (1 - phi)
  Rng rng(11);
  std::vector<DriveRecord> drives;
  for (int d = 0; d < 20; ++d) {
    DriveRecord drive{"d" + std::to_string(d), std::numeric_limits<double>::infinity(), 0, {}};
    double e = 0;
    for (int k = 1; k <= 40; ++k) {
      e = 0.8 * e + 0.6 * gaussian(rng);  // AR(1), unit variance
      DriveKeyframe key{0.5 * k, {}, {}};
      key.prediction.angle_deg = {0.1 * e, 0, 0}, key.prediction.sigma_deg = {0.1, 0.1, 0.1};
      key.prediction.observable = {true, true, false};
      drive.keyframes.push_back(key);
    }
    drives.push_back(drive);
  }
  const auto c = fit_drive_calibration(drives, 4);
  CHECK(c.correlation[0] == Approx(0.8).margin(0.1));
  CHECK(c.correlation[1] == 0);
  CHECK(c.prior[0] == Approx(0.01));
}

TEST_CASE("drive options and calibration files: broken values are one-line errors naming them") {
  DriveOptions o;
  o.aligned_max_deg = 0.6;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("aligned_max_deg < misaligned_min_deg"));
  const auto dir = test::temp_dir("drive-cal");
  test::write(dir / "a.yaml", "floor_deg: [0, 0, 0]\nprior: [0.5, 0.5]\ncorrelation: [0, 0, 0]\n");
  CHECK_THROWS_WITH(load_drive_calibration((dir / "a.yaml").string()), Catch::Contains("a.yaml") && Catch::Contains("3 values"));
  test::write(dir / "b.yaml", "floor: [0, 0, 0]\n");
  CHECK_THROWS_WITH(load_drive_calibration((dir / "b.yaml").string()), Catch::Contains("floor"));
  DriveCalibration c;
  c.correlation = {0.5, 0.25, 0.125}, c.floor_deg = {0.01, 0.02, 0.03};
  test::write(dir / "c.yaml", drive_calibration_yaml(c, "val"));
  const auto back = load_drive_calibration((dir / "c.yaml").string());
  CHECK(back.correlation == c.correlation);
  CHECK(back.floor_deg == c.floor_deg);
  DriveMonitor monitor({}, {}, true);
  Rng rng(1);
  monitor.add(1.0, estimate({0, 0, 0}, 0.1, rng));
  CHECK_THROWS_WITH(monitor.add(1.0, estimate({0, 0, 0}, 0.1, rng)), Catch::Contains("increasing"));
}

TEST_CASE("a knock drive starts aligned and takes its error in its middle half, on its perturbed axes only") {
  InjectionOptions o;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    Rng rng(seed);
    const auto d = draw_drive_truth(o, EvaluationMode::Knock, std::size_t{2}, 20.0, rng);  // pitch
    CHECK_FALSE(d.before.misaligned());
    CHECK(d.after.perturbed == std::array<bool, 3>{false, true, false});
    CHECK(d.knock_time >= 5.0);
    CHECK(d.knock_time <= 15.0);
    CHECK(d.after.angles_deg[0] == d.before.angles_deg[0]);
    CHECK(std::abs(d.after.angles_deg[1]) >= 0.5);
    CHECK(d.at(d.knock_time).angles_deg == d.after.angles_deg);
  }
  Rng rng(1);
  const auto control = draw_drive_truth(o, EvaluationMode::Knock, std::size_t{0}, 20.0, rng);
  CHECK(std::isinf(control.knock_time));
  const auto held = draw_drive_truth(o, EvaluationMode::Drive, std::size_t{7}, 20.0, rng);
  CHECK(held.before.angles_deg == held.after.angles_deg);
  CHECK_THROWS_WITH(evaluation_mode("drives"), Catch::Contains("'drives'") && Catch::Contains("knock"));
}

TEST_CASE("drive mode: one error per test scene, a timeline per drive, Table 4 and the drive metrics") {
  const auto dir = tiny_drive_run("drive");
  const auto predictions = csv_rows(dir / "predictions.csv");
  REQUIRE(predictions.size() == 1 + 2 * 12);
  for (std::size_t i = 2; i < predictions.size(); ++i)
    if (predictions[i][0].substr(0, 11) == predictions[i - 1][0].substr(0, 11))
      CHECK(predictions[i][6] == predictions[i - 1][6]);  // yaw_true held through the drive
  const auto timeline = csv_rows(dir / "timeline.csv");
  CHECK(timeline.size() == 1 + 2 * 12);
  CHECK(timeline[0][2] == "roll_deg");
  const auto drives = csv_rows(dir / "drives.csv");
  REQUIRE(drives.size() == 3);
  for (std::size_t d = 1; d < drives.size(); ++d) {
    CHECK(drives[d][1] == "yaw");
    CHECK(drives[d].back() == "0");      // no change point in a held error
    CHECK(drives[d][15] == "misaligned");  // the verdict: every drive has a yaw error of 0.5 to 5 degrees
  }
  const auto metrics = nlohmann::ordered_json::parse(test::read(dir / "metrics.json"));
  CHECK(metrics["drive"]["mode"] == "drive");
  CHECK(metrics["drive"]["drives"] == 2);
  CHECK(test::read(dir / "tables.md").find("Table 4") != std::string::npos);
  CHECK(fs::exists(dir / "drive_model.yaml"));
  CHECK_NOTHROW(load_drive_calibration((dir / "drive_model.yaml").string()));
}

TEST_CASE("knock mode: each test drive starts aligned and is knocked once, and the change is found") {
  const auto dir = tiny_drive_run("knock");
  const auto predictions = csv_rows(dir / "predictions.csv");
  std::map<std::string, std::set<std::string>> yaw_values;
  for (std::size_t i = 1; i < predictions.size(); ++i) yaw_values[predictions[i][0].substr(0, 11)].insert(predictions[i][6]);
  for (const auto& [drive, values] : yaw_values) CHECK(values.size() == 2);  // before and after the knock
  const auto drives = csv_rows(dir / "drives.csv");
  REQUIRE(drives.size() == 3);
  for (std::size_t d = 1; d < drives.size(); ++d) {
    const double knock = std::stod(drives[d][6]);
    CHECK(knock >= 6.45 / 4);  // the scene's sweeps span 6.45 s
    CHECK(knock <= 6.45 * 3 / 4);
  }
  CHECK(nlohmann::ordered_json::parse(test::read(dir / "metrics.json"))["drive"]["knocks"] == 2);
}

TEST_CASE("flowcalib detect finds a known error in a synthetic drive written as nuScenes, and says how to undo it") {
  const auto model = tiny_drive_run("drive");
  const auto log = test::temp_dir("detect-log") / "log";
  const auto synth = test::run_flowcalib("synth --out " + log.string() + " --scenes 1 --seconds 10.5 --seed 21 --misalign 0,1.0,-2.0");
  REQUIRE(synth.status == 0);
  const auto out = test::temp_dir("detect-out");
  const auto c = test::run_flowcalib("detect --model " + model.string() + " --nuscenes " + log.string() +
                                     " --nuscenes-version v1.0-synthetic --scene synthetic-0 --threads 2 --out " + out.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK(c.output.find("verdict: misaligned (pitch, yaw)") != std::string::npos);
  CHECK(c.output.find("correction: undo roll +0.000") != std::string::npos);
  const auto timeline = csv_rows(out / "timeline.csv");
  REQUIRE(timeline.size() == 1 + 20);
  const auto& last = timeline.back();
  CHECK(last[6] != "misaligned");                          // roll: no error, never called one
  CHECK(std::stod(last[8]) == Approx(1.0).margin(0.2));    // pitch
  CHECK(last[12] == "misaligned");
  CHECK(std::stod(last[14]) == Approx(-2.0).margin(0.15));  // yaw
  CHECK(last[18] == "misaligned");
  CHECK(last[20] == "misaligned");
  // calibrated_sensor.corrected.json: the scene's LIDAR_TOP row, its tokens kept, its rotation the corrected one.
  const auto row = nlohmann::ordered_json::parse(test::read(out / "calibrated_sensor.corrected.json"));
  const auto table = nlohmann::ordered_json::parse(test::read(log / "v1.0-synthetic" / "calibrated_sensor.json"));
  const auto published = std::find_if(table.begin(), table.end(), [&](const auto& r) { return r["token"] == row["token"]; });
  REQUIRE(published != table.end());
  CHECK((*published)["sensor_token"] == row["sensor_token"]);
  for (std::size_t i = 0; i < 3; ++i)  // the cues read rotation: the translation stays
    CHECK(row["translation"][i].get<double>() == Approx((*published)["translation"][i].get<double>()).margin(1e-9));
  const auto corrected = nlohmann::ordered_json::parse(test::read(out / "verdict.json"))["drives"][0]["corrected_calibration"];
  for (std::size_t i = 0; i < 4; ++i) CHECK(row["rotation"][i].get<double>() == Approx(corrected["quaternion_wxyz"][i].get<double>()));
  CHECK(row["rotation"] != (*published)["rotation"]);
}

TEST_CASE("flowcalib detect: a poses file shorter than the point files, a log shorter than a keyframe interval, a missing model") {
  const auto model = tiny_drive_run("drive");
  const auto dir = test::temp_dir("detect-bad");
  fs::create_directories(dir / "points");
  PointCloud cloud;
  cloud.points = Matrix3X::Random(3, 100) * 20;
  for (int i = 0; i < 5; ++i) write_point_file(dir / "points" / ("scan" + std::to_string(i) + ".bin"), cloud);
  test::write(dir / "short.txt", "# time x y z qx qy qz qw\n0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n");
  const auto points = "detect --model " + model.string() + " --points " + (dir / "points").string() + " --extrinsic identity --out " +
                     (dir / "out").string();
  auto c = test::run_flowcalib(points + " --poses " + (dir / "short.txt").string());
  CHECK(c.status == 1);
  CHECK(c.output.find("short.txt: 2 poses for the 5 point files") != std::string::npos);
  std::string poses;
  for (int i = 0; i < 5; ++i) poses += std::to_string(0.05 * i) + " " + std::to_string(i) + " 0 0 0 0 0 1\n";
  test::write(dir / "poses.txt", poses);
  c = test::run_flowcalib(points + " --poses " + (dir / "poses.txt").string());  // 5 sweeps over 0.2 s: no keyframe interval
  CHECK(c.status == 1);
  CHECK(c.output.find("holds 0.20 s of sweeps (5): one keyframe interval, 0.5 s, is the least a log can be judged on") != std::string::npos);
  c = test::run_flowcalib("detect --model " + dir.string() + "/nothing --points " + (dir / "points").string() + " --poses " +
                          (dir / "poses.txt").string() + " --extrinsic identity --out " + (dir / "out").string());
  CHECK(c.status == 1);
  CHECK(c.output.find("config.resolved.yaml is missing") != std::string::npos);
  c = test::run_flowcalib("detect --model " + model.parent_path().string() + " --points " + (dir / "points").string() +
                          " --extrinsic identity --out " + (dir / "out").string());  // a run's folder: its variants are named
  CHECK(c.status == 1);
  CHECK_THAT(c.output, Catch::Contains("is a run's folder, not a variant's: give one of ") && Catch::Contains(model.string()));
  c = test::run_flowcalib(points + " --fail-on always");
  CHECK(c.status == 2);
  CHECK_THAT(c.output, Catch::Contains("--fail-on"));
  const auto bare = "detect --model " + model.string() + " --points " + (dir / "points").string() + " --out " + (dir / "out").string();
  c = test::run_flowcalib(bare);  // no extrinsic is guessed
  CHECK(c.status == 2);
  CHECK_THAT(c.output, Catch::Contains("--points has no calibration beside it") && Catch::Contains("--extrinsic x,y,z,roll,pitch,yaw") &&
                           Catch::Contains("--extrinsic identity on purpose"));
  c = test::run_flowcalib(bare + " --extrinsic 1,2,3,4,5");
  CHECK(c.status == 1);
  CHECK_THAT(c.output, Catch::Contains("--extrinsic: expected 6 finite numbers x,y,z (m), roll,pitch,yaw (deg), got 5"));
  c = test::run_flowcalib(bare + " --extrinsic 1,2,3,4,5,x");
  CHECK(c.status == 2);
  CHECK_THAT(c.output, Catch::Contains("'1,2,3,4,5,x' is neither x,y,z,roll,pitch,yaw (m, deg) nor a file of them, nor identity"));
  fs::create_directories(dir / "log");
  fs::copy(dir / "points", dir / "log" / "points");
  c = test::run_flowcalib("detect --model " + model.string() + " --log " + (dir / "log").string() + " --out " + (dir / "out").string());
  CHECK(c.status == 2);
  CHECK_THAT(c.output, Catch::Contains("log has no extrinsic.txt: write it there, or give the LiDAR's calibration"));
  test::write(dir / "bad_poses.txt", "0 0 0 0 0 0 0\n");
  c = test::run_flowcalib(points + " --poses " + (dir / "bad_poses.txt").string());
  CHECK(c.output.find("bad_poses.txt:1: expected 8 finite numbers") != std::string::npos);
}

namespace {

// A synthetic scene as a folder of KITTI .bin scans with TUM poses; from `knock_time` on the
// scans are turned by `knock` (vehicle frame) as a LiDAR knocked off its mount sees them.
// Returns the scene's true extrinsic.
Eigen::Isometry3d write_point_log(const fs::path& dir, double seconds, const Eigen::Isometry3d& knock = Eigen::Isometry3d::Identity(),
                                  double knock_time = 0) {
  ConfigNode node = ConfigNode::map();
  node.child("train_scenes") = ConfigNode::scalar("1"), node.child("test_scenes") = ConfigNode::scalar("0");
  node.child("seconds") = ConfigNode::scalar(param_text(seconds)), node.child("seed") = ConfigNode::scalar("33");
  const auto data = make_synthetic_dataset(Params(synthetic_param_specs(), node, "dataset"));
  const auto& scene = data->scenes().front();
  fs::create_directories(dir / "scans");
  std::string poses = "# time x y z qx qy qz qw\n";
  for (std::size_t i = 0; i < scene.sweeps.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.bin", i);
    PointCloud cloud = data->load_sweep(0, i);
    if (scene.sweeps[i].timestamp - scene.sweeps[0].timestamp >= knock_time) cloud.transform(scene.extrinsic.inverse() * knock * scene.extrinsic);
    write_point_file(dir / "scans" / name, cloud);
    const auto& T = scene.sweeps[i].ego_pose;
    const Eigen::Quaterniond q(T.linear());
    char line[256];
    std::snprintf(line, sizeof line, "%.6f %.9f %.9f %.9f %.12f %.12f %.12f %.12f\n", scene.sweeps[i].timestamp, T.translation().x(),
                  T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w());
    poses += line;
  }
  test::write(dir / "poses.txt", poses);
  return scene.extrinsic;
}

}  // namespace

TEST_CASE("flowcalib detect on a folder of point files with TUM poses and an extrinsic that is off") {
  const auto model = tiny_drive_run("drive");
  const auto dir = test::temp_dir("detect-points");
  const auto extrinsic = write_point_log(dir, 10.5);
  const Eigen::Isometry3d given = vehicle_rotation(0, 0, 1.5) * extrinsic;  // the extrinsic we are given is 1.5 degrees off in yaw
  const auto c = test::run_flowcalib("detect --model " + model.string() + " --points " + (dir / "scans").string() + " --poses " +
                                     (dir / "poses.txt").string() + extrinsic_flag(given) + " --threads 2 --out " + (dir / "out").string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK(c.output.find("verdict: misaligned (yaw)") != std::string::npos);
  const auto last = csv_rows(dir / "out" / "timeline.csv").back();
  CHECK(std::stod(last[14]) == Approx(1.5).margin(0.15));

  // verdict.json says the same, with the corrected calibration; extrinsic.corrected.txt is it
  // in the extrinsic file's convention, and judged with it the log is no longer misaligned.
  const auto verdict = nlohmann::ordered_json::parse(test::read(dir / "out" / "verdict.json"));
  CHECK(verdict["verdict"] == "misaligned");
  CHECK(verdict["model"]["folder"] == model.string());
  CHECK(verdict["flowcalib"]["version"].is_string());
  REQUIRE(verdict["drives"].size() == 1);
  const auto& drive = verdict["drives"][0];
  CHECK(drive["misaligned_axes"] == nlohmann::ordered_json::array({"yaw"}));
  CHECK(drive["axes"]["yaw"]["decision"] == "misaligned");
  CHECK(drive["axes"]["yaw"]["estimate_deg"].get<double>() == Approx(std::stod(last[14])).margin(1e-3));  // the CSV rounds
  CHECK(drive["axes"]["roll"]["unobservable_because"].is_null());
  const Eigen::Vector3d truth = rpy_from_rotation(extrinsic.linear()) * (180 / M_PI);
  CHECK(drive["corrected_calibration"]["yaw_deg"].get<double>() == Approx(truth.z()).margin(0.15));
  CHECK(drive["published_calibration"]["yaw_deg"].get<double>() == Approx(truth.z() + 1.5).margin(1e-6));
  for (const char* key : {"x_m", "y_m", "z_m"})  // a knock turns the sensor on its mount: the translation stays
    CHECK(drive["corrected_calibration"][key].get<double>() == Approx(drive["published_calibration"][key].get<double>()).margin(1e-9));
  CHECK(drive["corrected_calibration_file"] == "extrinsic.corrected.txt");
  const auto corrected = dir / "out" / "extrinsic.corrected.txt";
  CHECK(read_extrinsic_file(corrected)[5] == Approx(drive["corrected_calibration"]["yaw_deg"].get<double>()).margin(1e-5));
  const auto again = test::run_flowcalib("detect --model " + model.string() + " --points " + (dir / "scans").string() + " --poses " +
                                         (dir / "poses.txt").string() + " --extrinsic " + corrected.string() +
                                         " --threads 2 --fail-on misaligned --out " + (dir / "again").string());
  INFO(again.output);
  CHECK(again.status == 0);
  CHECK(std::abs(std::stod(csv_rows(dir / "again" / "timeline.csv").back()[14])) < 0.15);
  // --fail-on: the exit status says it (3: misaligned).
  const auto gate = test::run_flowcalib("detect --model " + model.string() + " --points " + (dir / "scans").string() + " --poses " +
                                        (dir / "poses.txt").string() + extrinsic_flag(given) + " --fail-on undecided --out " +
                                        (dir / "gate").string());
  CHECK(gate.status == 3);
}

TEST_CASE("flowcalib detect on a log knocked in mid-drive: a change point near the knock and the angle after it") {
  const auto model = tiny_drive_run("drive");
  const auto dir = test::temp_dir("detect-knock");
  const auto extrinsic = write_point_log(dir, 16.5, vehicle_rotation(0, 0, -2.0), 8.0);
  const auto c = test::run_flowcalib("detect --model " + model.string() + " --points " + (dir / "scans").string() + " --poses " +
                                     (dir / "poses.txt").string() + extrinsic_flag(extrinsic) + " --threads 2 --out " + (dir / "out").string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK(c.output.find("change point: yaw changed at 8") != std::string::npos);
  CHECK(c.output.find("verdict: misaligned (yaw)") != std::string::npos);
  const auto last = csv_rows(dir / "out" / "timeline.csv").back();
  CHECK(std::stod(last[14]) == Approx(-2.0).margin(0.15));
}

TEST_CASE("flowcalib detect on a KITTI odometry sequence whose velodyne is 1.2 degrees off in pitch") {
  const auto model = tiny_drive_run("drive");
  SampleTruth error;
  error.angles_deg = Eigen::Vector3d(0, 1.2, 0);
  const test::KittiFixture f(100, 100, 10.5, injection_transform(error, {}));  // 10 s at 10 Hz
  const auto out = test::temp_dir("detect-kitti");
  const auto c = test::run_flowcalib("detect --model " + model.string() + " --kitti " + f.root.string() +
                                     " --sequence 07 --threads 2 --out " + out.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK(c.output.find("kitti-07: 19 keyframes") != std::string::npos);
  CHECK(c.output.find("verdict: misaligned (pitch)") != std::string::npos);
  const auto last = csv_rows(out / "timeline.csv").back();
  CHECK(std::stod(last[8]) == Approx(1.2).margin(0.15));
  // calib.corrected.txt: calib.txt with Tr for the velodyne as it sits, the error undone.
  std::ifstream corrected(out / "calib.corrected.txt");
  std::string line, tr;
  while (std::getline(corrected, line))
    if (line.starts_with("Tr:")) tr = line.substr(3);
  REQUIRE(!tr.empty());
  std::istringstream values(tr);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 4; ++k) values >> T(r, k);
  const Eigen::Matrix3d undone = f.Tr.linear().transpose() * T.topLeftCorner<3, 3>();
  const Eigen::Vector3d rpy = rpy_from_rotation(undone) * (180 / M_PI);
  CHECK(rpy.y() == Approx(-1.2).margin(0.15));
  CHECK(rpy.y() == Approx(-std::stod(last[8])).margin(1e-3));
  CHECK(nlohmann::ordered_json::parse(test::read(out / "verdict.json"))["drives"][0]["corrected_calibration_file"] == "calib.corrected.txt");
}

TEST_CASE("drive CSVs quote a drive's name that holds a comma or a quote") {
  DriveRecord drive{"log, \"A\"", std::numeric_limits<double>::infinity(), 0.5, {{0.5, {}, {}}}};
  const auto outcome = monitor_drive(drive, {}, {}, true);
  const auto timeline = timeline_csv({outcome});
  const std::string quoted = "\"log, \"\"A\"\"\",";
  CHECK(timeline.compare(timeline.find('\n') + 1, quoted.size(), quoted) == 0);
  const auto drives = drives_csv({outcome});
  CHECK(drives.compare(drives.find('\n') + 1, quoted.size(), quoted) == 0);
}
