// Log folders (log_folder.hpp), the logs dataset, and flowcalib detect on them: the real
// development logs' first sweeps (tests/data/real/) and hand-made broken ones.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <set>

#include "drive_fixture.hpp"
#include "flowcalib/data/log_folder.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/data/sensor_identity.hpp"
#include "flowcalib/runner/drive_eval.hpp"
#include "flowcalib/util/error.hpp"
#include "logs_dataset.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;

namespace {

const fs::path kReal = fs::path(FLOWCALIB_SOURCE_DIR) / "tests" / "data" / "real";

// A copy of a real log in a fresh folder, without the parts named in `drop`.
fs::path copy_log(const std::string& log, const std::vector<std::string>& drop = {}) {
  const auto dir = test::temp_dir("log") / log;
  fs::copy(kReal / log, dir, fs::copy_options::recursive);
  for (const auto& part : drop) fs::remove(dir / part);
  return dir;
}

// A log folder of `n` small clouds named 000000.bin..., with the given times.txt text.
fs::path tiny_log(int n, const std::string& times, const std::string& extrinsic = "0,0,1.8,0,0,0\n") {
  const auto dir = test::temp_dir("tiny") / "log";
  fs::create_directories(dir / "points");
  PointCloud cloud;
  cloud.points = Matrix3X::Random(3, 50) * 10;
  for (int i = 0; i < n; ++i) write_point_file(dir / "points" / (std::to_string(100000 + i) + ".bin"), cloud);
  if (!times.empty()) test::write(dir / "times.txt", times);
  if (!extrinsic.empty()) test::write(dir / "extrinsic.txt", extrinsic);
  return dir;
}

std::string times_at(double rate, int n, double start = 0) {
  std::string out;
  for (int i = 0; i < n; ++i) out += std::to_string(start + i / rate) + "\n";
  return out;
}

std::string error_of(const LogSources& s) {
  try {
    (void)read_log(s);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// The patterns printed here are in docs/SYNTHETIC_WORLD.md, "Telling the sensor from its sweeps".
TEST_CASE("a real log's sensor is told from its beams, nuScenes' an HDL-32E and KITTI's an HDL-64E, and a cloud without beams is none") {
  // The logs' copies keep every k-th point in file order, which drops whole rings: an
  // eighth of the first sweep of each, every point in it, is in tests/data/real-beams.
  for (const auto& [file, expected] : {std::pair{"nuscenes-scene-0523.pcd.bin", SensorPreset::Hdl32e},
                                       {"kitti-raw-straight.bin", SensorPreset::Hdl64e}, {"kitti-raw-stopping.bin", SensorPreset::Hdl64e}}) {
    const auto pattern = beam_pattern({read_point_file(kReal.parent_path() / "real-beams" / file)});
    const auto name = file;
    INFO(name << ": " << pattern.rings << " rings, " << pattern.spacing_deg << " deg apart, highest " << pattern.highest_deg << ", "
              << pattern.returns << " returns");
    CHECK(matching_preset(pattern) == expected);
  }
  PointCloud scattered;
  scattered.points = Matrix3X::Random(3, 20000) * 30;
  const auto pattern = beam_pattern({scattered});
  CHECK(pattern.returns > 500);
  CHECK_FALSE(matching_preset(pattern));
  CHECK_FALSE(matching_preset(beam_pattern({PointCloud{}})));
}

TEST_CASE("a real log folder reads with its published calibration, times and poses") {
  const auto log = read_log(log_folder_sources(kReal / "kitti-raw-straight"));
  CHECK(log.name == "kitti-raw-straight");
  REQUIRE(log.files.size() == 6);
  CHECK(log.sweeps[5].timestamp == Approx(0.5));
  CHECK(log.extrinsic.translation().x() == Approx(0.810544));
  CHECK(log.sweeps[1].ego_pose.translation().x() == Approx(0.748652));
  CHECK(log.notes.empty());
  CHECK(log.index_files.size() == 3);  // poses, times, extrinsic
  const auto nuscenes = read_log(log_folder_sources(kReal / "nuscenes-scene-0523"));
  CHECK(nuscenes.files.front().filename() == "000000.pcd.bin");
  CHECK(read_point_file(nuscenes.files.front()).size() > 10000);
}

TEST_CASE("without poses a log's times come from times.txt, without either from an assumed rate, and the log says so") {
  auto log = read_log(log_folder_sources(copy_log("kitti-raw-stopping", {"poses.tum"})));
  CHECK(log.sweeps[3].timestamp == Approx(0.3));
  CHECK(log.sweeps[3].ego_pose.isApprox(Eigen::Isometry3d::Identity()));
  REQUIRE(log.notes.size() == 1);
  CHECK_THAT(log.notes[0], Catch::Contains("no poses: the vehicle's motion comes from the scans"));
  auto sources = log_folder_sources(copy_log("kitti-raw-stopping", {"poses.tum", "times.txt"}));
  sources.assumed_rate_hz = 20;
  log = read_log(sources);
  CHECK(log.sweeps[3].timestamp == Approx(0.15));
  CHECK_THAT(log.notes[0], Catch::Contains("sweeps taken 0.05 s apart (20 Hz assumed)"));
}

TEST_CASE("keyframes fall every 0.5 s of sweep time at 2, 10 and 20 Hz, and on jittered times") {
  for (const auto& [rate, every] : {std::pair{2.0, 1}, {10.0, 5}, {20.0, 10}}) {
    std::vector<SweepInfo> sweeps(static_cast<std::size_t>(rate * 3) + 1);
    for (std::size_t i = 0; i < sweeps.size(); ++i) sweeps[i].timestamp = 100 + static_cast<double>(i) / rate;
    mark_keyframes(sweeps, 0.5);
    for (std::size_t i = 0; i < sweeps.size(); ++i) CHECK(sweeps[i].keyframe == (i % static_cast<std::size_t>(every) == 0));
    CHECK(sweeps_per_keyframe_interval(sweeps) == every + 1);
    CHECK(sweep_rate_hz(sweeps) == Approx(rate));
  }
  const auto log = read_log(log_folder_sources(kReal / "nuscenes-scene-0523"));  // 0, 0.501, 0.952 s
  auto sweeps = log.sweeps;
  mark_keyframes(sweeps, 0.5);
  CHECK((sweeps[0].keyframe && sweeps[1].keyframe && sweeps[2].keyframe));
  CHECK(sweeps_per_keyframe_interval(sweeps) == 2);
}

TEST_CASE("broken log folders are one-line errors naming the file and what is wrong") {
  const auto dir = test::temp_dir("broken");
  fs::create_directories(dir / "empty" / "points");
  CHECK_THROWS_WITH(log_folder_sources(dir), Catch::Contains("not a log folder (no points/ in it)"));
  CHECK_THAT(error_of(log_folder_sources(dir / "empty")), Catch::Contains("points: no point files (.bin, .pcd.bin, .pcd)"));

  auto mixed = tiny_log(3, "");
  fs::copy(kReal / "kitti-raw-straight" / "points" / "000000.pcd", mixed / "points" / "100003.pcd");
  CHECK_THAT(error_of(log_folder_sources(mixed)), Catch::Contains("point files of mixed formats (100000.bin and 100003.pcd)"));

  auto short_poses = copy_log("kitti-raw-straight");
  test::write(short_poses / "poses.tum", "0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n");
  CHECK_THAT(error_of(log_folder_sources(short_poses)), Catch::Contains("poses.tum: 2 poses for the 6 point files"));

  CHECK_THAT(error_of(log_folder_sources(tiny_log(3, "0\n0.1\n0.1\n"))), Catch::Contains("times.txt:3: time 0.1 does not increase on 0.1"));
  CHECK_THAT(error_of(log_folder_sources(tiny_log(3, "0\n0.1\n"))), Catch::Contains("times.txt: 2 times for the 3 point files"));
  CHECK_THAT(error_of(log_folder_sources(tiny_log(3, "0\n0.1\n1.7\n"))),
             Catch::Contains("times.txt: a gap of 1.6 s after sweep 1 (at 0.1 s), more than 1 s"));
  CHECK_THAT(error_of(log_folder_sources(tiny_log(2, "0\n0.1\n", "0,0,1.8,0,0\n"))),
             Catch::Contains("extrinsic.txt: expected 6 finite numbers x,y,z (m), roll,pitch,yaw (deg), got 5"));
  CHECK_THAT(error_of(log_folder_sources(tiny_log(2, "0\n0.1\n", "0,0,1.8,nan,0,0\n"))),
             Catch::Contains("extrinsic.txt:1: a value that is not a finite number"));
  CHECK_THAT(error_of(log_folder_sources(tiny_log(2, "0\n0.1\n", ""))), Catch::Contains("log: no extrinsic"));

  auto disagree = copy_log("kitti-raw-straight");
  test::write(disagree / "times.txt", times_at(20, 6));
  CHECK_THAT(error_of(log_folder_sources(disagree)), Catch::Contains("poses.tum: pose 1 is 0.1 s after the first"));
}

TEST_CASE("the logs dataset splits logs by name and cuts each into scenes that share their boundary keyframe") {
  const auto root = test::temp_dir("logs");
  for (const auto& [name, n] : {std::pair{"a", 41}, {"b", 21}, {"c", 11}}) {
    const auto dir = tiny_log(n, times_at(10, n, 5));
    fs::rename(dir, root / name);
  }
  LogsOptions o;
  o.logs = {root.string()};
  o.test_logs = {"b"};
  o.seconds = 2;
  const LogsDataset data(o);
  std::vector<std::string> names, splits;
  for (const auto& s : data.scenes()) names.push_back(s.name), splits.push_back(s.split);
  CHECK(names == std::vector<std::string>{"a-0", "a-1", "b-0", "c-0"});
  CHECK(splits == std::vector<std::string>{"train", "train", "test", "train"});
  CHECK(data.scenes()[0].sweeps.size() == 21);  // 0 to 2 s
  CHECK(data.scenes()[1].sweeps.front().timestamp == data.scenes()[0].sweeps.back().timestamp);
  CHECK(data.sweep_files(1, 0).front().filename() == "100020.bin");
  CHECK(data.scenes()[3].sweeps.size() == 11);  // a scene shorter than `seconds` at a log's end

  o.copies = 3;  // each stretch three drives of its own
  std::vector<std::string> copied;
  const LogsDataset copies(o);
  for (const auto& s : copies.scenes()) copied.push_back(s.name);
  CHECK(copied == std::vector<std::string>{"a-0", "a-0~1", "a-0~2", "a-1", "a-1~1", "a-1~2", "b-0", "b-0~1", "b-0~2", "c-0", "c-0~1", "c-0~2"});
  o.copies = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("copies: 0 is not within 1 and 1000"));
  o.copies = 1;

  o.train_logs = {"a"};
  CHECK_THROWS_WITH(LogsDataset(o), Catch::Contains("log 'c' is in none of train_logs, val_logs, test_logs"));
  o.train_logs = {"a", "z"};
  CHECK_THROWS_WITH(LogsDataset(o), Catch::Contains("dataset.train_logs: no log named 'z' (the logs: a, b, c)"));
  o.train_logs = {"a", "b"};
  CHECK_THROWS_WITH(LogsDataset(o), Catch::Contains("dataset.test_logs: log 'b' is in train already"));
  o.train_logs.clear();
  o.logs = {root.string(), (root / "a").string()};
  CHECK_THROWS_WITH(LogsDataset(o), Catch::Contains("two logs named 'a'"));
  o.logs = {(root / "missing").string()};
  CHECK_THROWS_WITH(LogsDataset(o), Catch::Contains("missing is not a folder"));
}

namespace {

// The last row of timeline.csv of `flowcalib detect --log LOG` with `flags` (the shipped model
// but for a --model among them), after checking it ran.
std::vector<std::string> detect_log(const fs::path& log, const std::string& flags = "") {
  const auto out = test::temp_dir("detect-real");
  const auto c = test::run_flowcalib("detect --log " + log.string() + flags + " --out " + out.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  return test::csv_rows(out / "timeline.csv").back();
}

constexpr std::array<std::size_t, 3> kEstimateColumn = {2, 8, 14};  // roll_deg, pitch_deg, yaw_deg of timeline.csv
const std::array<const char*, 3> kRealLogs = {"nuscenes-scene-0523", "kitti-raw-straight", "kitti-raw-stopping"};

}  // namespace

TEST_CASE("flowcalib detect --log judges each real log as its dataset calibrated it, the same with or without poses") {
  for (const auto* name : kRealLogs) {
    INFO(name);
    const auto with = detect_log(kReal / name);
    const auto without = detect_log(copy_log(name, {"poses.tum"}));
    for (const auto column : kEstimateColumn) CHECK(with[column] == without[column]);
  }
  const auto out = test::temp_dir("detect-rate");
  const auto c = test::run_flowcalib("detect --log " + (kReal / "nuscenes-scene-0523").string() + " --out " + out.string());
  // The copy keeps every other point in file order, so every other ring: no preset is alike.
  CHECK_THAT(c.output, Catch::Contains("note: no sensor preset has beams like this log's (16 rings, ") &&
                           Catch::Contains("(shipped: synthetic-hdl32e/default") &&
                           Catch::Contains("nuscenes-scene-0523: 2.0 Hz sweeps, 2 a keyframe interval: 2 frames a sample, where the "
                                           "model takes 5 (the model was fitted on 20.0 Hz sweeps)"));
  // The beams of KITTI's sweeps tell its HDL-64E: the shipped model of its twin, fitted at
  // its rate; --sensor names one without looking.
  const auto told = test::run_flowcalib("detect --log " + (kReal / "kitti-raw-straight").string() + " --out " + (out / "told").string());
  CHECK(told.status == 0);
  CHECK_THAT(told.output, Catch::Contains("sensor: hdl64e, told from the log's beams (beams 0.3") &&
                              Catch::Contains("(shipped: synthetic-hdl64e/default") && !Catch::Contains("the model was fitted on"));
  const auto kitti = test::run_flowcalib("detect --log " + (kReal / "kitti-raw-straight").string() + " --sensor vlp16 --out " + (out / "kitti").string());
  CHECK(kitti.status == 0);
  CHECK_THAT(kitti.output, Catch::Contains("(shipped: synthetic-vlp16/default") && !Catch::Contains("told from"));
  const auto none = test::run_flowcalib("detect --log " + (kReal / "kitti-raw-straight").string() + " --sensor hdl128 --out " + (out / "none").string());
  CHECK(none.status == 1);
  CHECK_THAT(none.output, Catch::Contains("no shipped model for --sensor hdl128") && Catch::Contains("(there are: hdl32e, hdl64e, os1_64, vlp16)"));
  // Each keyframe's cues as they read before the model's references: where the zero goes.
  const auto cues = test::csv_rows(out / "cues.csv");
  REQUIRE(cues.size() == 3);  // a header and the log's two keyframes
  CHECK(cues[0][8] == "ground_roll_deg");
  CHECK(cues[0][11] == "ground_offset_m");
  CHECK(std::stod(cues[2][10]) == 2);  // both frames of the sample had a ground plane
  CHECK(std::abs(std::stod(cues[2][11])) < 0.3);  // nuScenes' vehicle origin is on the ground
  // Three keyframes are too few to decide: undecided, which --fail-on undecided makes exit 4;
  // to the HDL-32E's model the stopping drive's yaw is unobservable, and verdict.json says why.
  const auto gate = test::run_flowcalib("detect --log " + (kReal / "kitti-raw-stopping").string() +
                                        " --sensor hdl32e --fail-on undecided --out " + (out / "gate").string());
  INFO(gate.output);
  CHECK_THAT(gate.output, Catch::Contains("an axis is called misaligned only above ") &&
                              Catch::Contains("and aligned only below - / - / - deg"));
  CHECK(gate.status == 4);
  const auto verdict = nlohmann::ordered_json::parse(test::read(out / "gate" / "verdict.json"));
  CHECK(verdict["verdict"] == "undecided");
  const auto& yaw = verdict["drives"][0]["axes"]["yaw"];
  CHECK(yaw["decision"] == "unobservable");
  CHECK_THAT(yaw["unobservable_because"].get<std::string>(), Catch::Equals("none of its 3 keyframes had evidence enough from the direction of travel (too weak in the 3 that had some)"));
  CHECK(verdict["model"]["shipped"] == true);
  CHECK(fs::exists(out / "gate" / "extrinsic.corrected.txt"));
}

TEST_CASE("a 1 degree rotation of a real log's extrinsic about each vehicle axis moves that axis's estimate by 1 degree") {
  int measured = 0;
  for (const auto* name : kRealLogs) {
    const auto published = read_log(log_folder_sources(kReal / name)).extrinsic;
    const auto base = detect_log(kReal / name);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      Eigen::Vector3d degrees = Eigen::Vector3d::Zero();
      degrees[static_cast<Eigen::Index>(axis)] = 1.0;
      const auto moved = detect_log(kReal / name, test::extrinsic_flag(test::vehicle_rotation(degrees.x(), degrees.y(), degrees.z()) * published));
      INFO(name << ", " << kAxisNames[axis] << ": " << base[kEstimateColumn[axis]] << " -> " << moved[kEstimateColumn[axis]]);
      if (base[kEstimateColumn[axis]] == "" || moved[kEstimateColumn[axis]] == "") continue;  // not observable on this log
      CHECK(std::stod(moved[kEstimateColumn[axis]]) - std::stod(base[kEstimateColumn[axis]]) == Approx(1.0).margin(0.15));
      ++measured;
    }
  }
  CHECK(measured == 9);  // every axis: yaw on kitti-raw-stopping from its one moving keyframe (the HDL-64E's model, told from its beams)
}

namespace {

// The protocol on the real logs: fitted on one KITTI drive, calibrated on the nuScenes one,
// tested on the other KITTI drive, each sample with an error of the paper's mix injected.
// Keyframes 0.2 s apart so that the few sweeps of tests/data/real give the noise fit its
// five samples (0.5 s as the paper's, the default, on logs of one's own).
std::string real_logs_experiment() {
  return "name: real-logs\nrun: {threads: 2}\n"
         "dataset: {source: logs, logs: [" + kReal.string() + "], train_logs: [kitti-raw-stopping], val_logs: [nuscenes-scene-0523], "
         "test_logs: [kitti-raw-straight], seconds: 1, keyframe_interval: 0.2}\n"
         "sample: {frames: 2}\n"
         "injection: {mix: [714, 112, 93, 117, 100, 109, 101, 321]}\n"
         "flow: {plugin: icp}\nfeatures: [{plugin: motion_cues}]\n"
         "detector: {plugin: motion_geometry, params: {calibrate: true, noise_fit: gaussian}}\n"
         "evaluation: {mode: drive}\n";
}

}  // namespace

TEST_CASE("the protocol runs on the logs dataset of the real logs, and detect uses the model it fits") {
  const auto file = test::experiment_file(real_logs_experiment());
  const auto run = file.parent_path() / "run";
  const auto c = test::run_flowcalib("run " + file.string() + " --out " + run.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.output, Catch::Contains("splits: train 2 (kitti-raw-stopping-0, kitti-raw-stopping-1), val 1 (nuscenes-scene-0523-0), "
                                       "test 1 (kitti-raw-straight-0)") &&
                           Catch::Contains("7 train, 2 test samples, 0 skipped"));
  for (const auto* f : {"model.fcm", "drive_model.yaml", "drives.csv", "timeline.csv"}) CHECK(fs::exists(run / "default" / f));
  CHECK_THAT(test::read(run / "tables.md"), Catch::Contains("Table 4: misaligned drives detected by time driven"));
  const auto rows = test::csv_rows(run / "default" / "predictions.csv");
  REQUIRE(rows.size() == 3);
  for (std::size_t r = 1; r < rows.size(); ++r) {  // an error injected, its pitch and yaw read on a real straight drive
    INFO(rows[r][0]);
    CHECK(rows[r][7] == "1");
    CHECK(std::stod(rows[r][17]) == Approx(std::stod(rows[r][5])).margin(1.0));
    CHECK(std::stod(rows[r][18]) == Approx(std::stod(rows[r][6])).margin(1.0));
  }

  const auto out = file.parent_path() / "detect";
  const auto d = test::run_flowcalib("detect --log " + (kReal / "kitti-raw-straight").string() + " --model " + (run / "default").string() +
                                     " --out " + out.string());
  INFO(d.output);
  REQUIRE(d.status == 0);
  CHECK_THAT(d.output, Catch::Contains("loaded " + (run / "default" / "model.fcm").string()) &&
                           Catch::Contains("kitti-raw-straight: 2 keyframes over 0.40 s"));  // the model's 0.2 s keyframes

  const auto v = test::run_flowcalib("validate " + file.string() + " --set dataset.keyframe_interval=0.5 --set sample.frames=5");
  CHECK_THAT(v.output, Catch::Contains("sample.frames 5: 2 keyframe intervals hold fewer sweeps and give no sample (nuscenes-scene-0523-0: 2)"));
}

TEST_CASE("refit_references takes each cue's zero from known-good drives and keeps the shipped model's scales") {
  const auto shipped = fs::path(FLOWCALIB_BUILD_DIR) / "share/flowcalib/models/synthetic-hdl32e/default";
  const auto experiment = [&](const std::string& params) {
    return "_base_: " + (fs::path(FLOWCALIB_SOURCE_DIR) / "models/synthetic-hdl32e.yaml").string() +
           "\nname: references\nrun: {threads: 2}\n"
           "dataset: {source: logs, logs: [" + (kReal / "kitti-raw-stopping").string() + ", " + (kReal / "kitti-raw-straight").string() +
           "], train_logs: [kitti-raw-stopping], test_logs: [kitti-raw-straight]}\n"
           "injection: {mix: [1, 0, 0, 0, 0, 0, 0, 0], aligned_max_deg: 0}\nevaluation: {mode: keyframe}\n"
           "detector: {params: " + params + "}\n";
  };
  const auto file = test::experiment_file(experiment("{model: " + (shipped / "model.fcm").string() + ", refit_references: true}"));
  const auto run = file.parent_path() / "run";
  const auto c = test::run_flowcalib("run " + file.string() + " --variant default --out " + run.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.output, Catch::Contains("motion_geometry: references refitted on 3 training samples: translation pitch 0.15 -> ") &&
                           Catch::Contains("ground roll -0.94 -> "));
  // The drive it was refitted on now reads as aligned where the shipped model read its pitch.
  const auto shipped_reads = detect_log(kReal / "kitti-raw-stopping");
  const auto refitted_reads = detect_log(kReal / "kitti-raw-stopping", " --model " + (run / "default").string());
  CHECK(std::stod(shipped_reads[kEstimateColumn[1]]) < -0.4);
  for (const auto axis : {0, 1}) CHECK(std::abs(std::stod(refitted_reads[kEstimateColumn[axis]])) < 0.25);

  const auto bad = test::experiment_file(experiment("{refit_references: true}"));
  const auto b = test::run_flowcalib("validate " + bad.string());
  CHECK(b.status == 1);
  CHECK_THAT(b.output, Catch::Contains("refit_references: needs model: PATH"));
}

TEST_CASE("experiments/real_logs.yaml: a real log copied into drives with injected errors, judged by the shipped model and its drive stage") {
  const auto source = fs::path(FLOWCALIB_SOURCE_DIR);
  const auto out = test::temp_dir("real-logs") / "run";
  const auto c = test::run_flowcalib("run " + (source / "experiments/real_logs.yaml").string() + " --variant nuscenes --out " + out.string() +
                                     " --set variants.nuscenes.dataset.logs=[" + (kReal / "nuscenes-scene-0523").string() + "]" +
                                     " --set detector.params.model=" + (source / "models/synthetic-hdl32e/default/model.fcm").string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.output, Catch::Contains("test 20 (nuscenes-scene-0523-0, nuscenes-scene-0523-0~1,") &&
                           Catch::Contains("drive stage: nothing to fit it on; " + (source / "models/synthetic-hdl32e/default/drive_model.yaml").string()));
  const auto drives = test::csv_rows(out / "nuscenes" / "drives.csv");
  CHECK(drives.size() == 21);
  std::set<std::string> errors;  // each copy its own injected error
  for (std::size_t d = 1; d < drives.size(); ++d) errors.insert(drives[d][3] + drives[d][4] + drives[d][5]);
  CHECK(errors.size() == 20);
  const auto shipped = load_drive_calibration((source / "models/synthetic-hdl32e/default/drive_model.yaml").string());
  const auto used = load_drive_calibration((out / "nuscenes" / "drive_model.yaml").string());
  CHECK(used.floor_deg == shipped.floor_deg);
  CHECK(used.correlation == shipped.correlation);
}

TEST_CASE("experiments/real_floor.yaml fits the drive stage on the other real logs, of other rates, and detect --drive-model takes it") {
  const auto source = fs::path(FLOWCALIB_SOURCE_DIR);
  const auto out = test::temp_dir("real-floor") / "run";
  const auto model = source / "models/synthetic-hdl32e/default";
  const auto logs = "[" + (kReal / "nuscenes-scene-0523").string() + "," + (kReal / "kitti-raw-straight").string() + "," +
                    (kReal / "kitti-raw-stopping").string() + "]";
  const auto c = test::run_flowcalib("run " + (source / "experiments/real_floor.yaml").string() + " --variant kitti_stopping --out " +
                                     out.string() + " --set dataset.logs=" + logs + " --set detector.params.model=" + (model / "model.fcm").string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.output, !Catch::Contains("give no sample"));  // the 2 Hz nuScenes keyframes give samples of 2 frames
  const auto fitted = load_drive_calibration((out / "kitti_stopping" / "drive_model.yaml").string());
  CHECK(fitted.floor_deg[0] > 0.3);  // the nuScenes log's roll (+1.05 on its first second), not the synthetic floor of 0
  CHECK(load_drive_calibration((model / "drive_model.synthetic.yaml").string()).floor_deg[0] == 0);
  const auto shipped_stage = load_drive_calibration((model / "drive_model.yaml").string());  // fitted on the whole real logs
  CHECK(shipped_stage.floor_deg[0] > 0.3);
  CHECK_THAT(shipped_stage.fitted_on, Catch::StartsWith("real logs nuscenes-scene-0523, kitti-raw-straight, kitti-raw-stopping"));
  CHECK(test::read(out / "kitti_stopping" / "drive_model.yaml").find("fitted_on: \"val\"") != std::string::npos);

  // detect with that drive stage: the same estimate, its interval widened by the floor.
  const auto interval = [&](const std::string& extra, const std::string& name) {
    const auto dir = test::temp_dir("real-floor") / name;
    const auto d = test::run_flowcalib("detect --log " + (kReal / "nuscenes-scene-0523").string() + " --out " + dir.string() + extra);
    INFO(d.output);
    REQUIRE(d.status == 0);
    const auto rows = test::csv_rows(dir / "timeline.csv");
    return std::array<double, 3>{std::stod(rows.back()[2]), std::stod(rows.back()[3]), std::stod(rows.back()[4])};
  };
  const auto shipped = interval(" --drive-model " + (model / "drive_model.synthetic.yaml").string(), "shipped");
  const auto floored = interval(" --drive-model " + (out / "kitti_stopping" / "drive_model.yaml").string(), "floored");
  CHECK(floored[0] == Approx(shipped[0]));
  CHECK(floored[2] - floored[1] > shipped[2] - shipped[1] + 1.0);
  CHECK(floored[1] < 0);  // the interval now holds the published calibration's zero

  // The same file through a run's drive.calibration; a missing one is an error naming it.
  const auto again = test::run_flowcalib("run " + (source / "experiments/real_floor.yaml").string() + " --variant kitti_stopping --out " +
                                         (out.parent_path() / "again").string() + " --set dataset.logs=" + logs + " --set detector.params.model=" +
                                         (model / "model.fcm").string() + " --set drive.calibration=" + (out / "kitti_stopping" / "drive_model.yaml").string());
  INFO(again.output);
  REQUIRE(again.status == 0);
  CHECK(load_drive_calibration((out.parent_path() / "again" / "kitti_stopping" / "drive_model.yaml").string()).floor_deg == fitted.floor_deg);
  const auto missing = test::run_flowcalib("run " + (source / "experiments/real_floor.yaml").string() + " --out " + (out.parent_path() / "missing").string() +
                                           " --set drive.calibration=/no/such/drive_model.yaml");
  CHECK(missing.status != 0);
  CHECK_THAT(missing.output, Catch::Contains("drive.calibration: /no/such/drive_model.yaml: no such file"));
}
