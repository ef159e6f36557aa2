// Bad input and failures that must never lose or mix results (issue 18): each case a
// defect found by a bad-input sweep, kept as a regression test.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>

#include "flowcalib/data/point_files.hpp"
#include "flowcalib/runner/drive_eval.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;

TEST_CASE("a rerun that fails leaves the earlier results and their config as they were, and logs its error") {
  const auto file = test::experiment_file(test::kTinyExperiment);
  const auto out = file.parent_path() / "run";
  REQUIRE(test::run_flowcalib("-q run " + file.string() + " --out " + out.string()).status == 0);
  const auto config = test::read(out / "config.resolved.yaml");
  const auto metrics = test::read(out / "default" / "metrics.json");
  const auto failed = test::run_flowcalib("-q run " + file.string() + " --set dataset.train_scenes=0 --out " + out.string());
  INFO(failed.output);
  CHECK(failed.status == 1);
  CHECK(test::read(out / "config.resolved.yaml") == config);
  CHECK(test::read(out / "default" / "metrics.json") == metrics);
  const auto log = test::read(out / "log.txt");
  CHECK_THAT(log, Catch::Contains("error: ") && Catch::Contains("are as they were"));
  CHECK_FALSE(fs::exists(out / ".incomplete" / "default" / "metrics.json"));
}

TEST_CASE("an experiment or variant name that is not one folder name is refused") {
  for (const auto& [extra, expected] : std::vector<std::pair<std::string, std::string>>{
           {"--set name=../../x", "name: '../../x' is not a folder name"},
           {"--set name=..", "name: '..' is not a folder name"},
           {"--set 'variants={a/b: {}}'", "variant name: 'a/b' is not a folder name"}}) {
    const auto file = test::experiment_file(test::kTinyExperiment);
    const auto c = test::run_flowcalib("validate " + file.string() + " " + extra);
    INFO(c.output);
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::Contains(expected));
  }
  const auto dir = test::experiment_file(test::kTinyExperiment).parent_path();
  const auto swept = test::run_flowcalib("validate " + (dir / "exp.yaml").string() + " --sweep dataset.dataroot=a/b");
  CHECK_THAT(swept.output, Catch::Contains("dataroot=a_b"));  // a path as a value names one folder
}

TEST_CASE("flow refuses to write over its input, and a write past the size limit leaves no temporary file") {
  const auto dir = test::temp_dir("flowout");
  PointCloud cloud;
  cloud.points = Matrix3X::Random(3, 3000) * 20.0;
  write_point_file(dir / "a.bin", cloud);
  write_point_file(dir / "b.bin", cloud);
  const auto before = test::read(dir / "a.bin");
  const auto over = test::run_flowcalib("flow " + (dir / "a.bin").string() + " " + (dir / "b.bin").string() + " --plugin icp --out " +
                                        (dir / "a.bin").string());
  CHECK(over.status == 1);
  CHECK_THAT(over.output, Catch::Contains("is the input"));
  CHECK(test::read(dir / "a.bin") == before);
  const auto limited = test::run_flowcalib("flow " + (dir / "a.bin").string() + " " + (dir / "b.bin").string() + " --plugin icp --out " +
                                               (dir / "f.bin").string(),
                                           "ulimit -f 8 &&");  // 8 blocks of 512 bytes: 36 kB of flow cannot be written
  INFO(limited.output);
  CHECK(limited.status == 1);
  CHECK_THAT(limited.output, Catch::Contains("f.bin: cannot write"));
  for (const auto& entry : fs::directory_iterator(dir)) CHECK(entry.path().string().find(".tmp") == std::string::npos);
}

TEST_CASE("synth does not write a dataset over another") {
  const auto dir = test::temp_dir("synthover");
  test::write(dir / "keep.txt", "mine");
  const auto c = test::run_flowcalib("synth --out " + dir.string() + " --scenes 1 --seconds 1");
  CHECK(c.status == 1);
  CHECK_THAT(c.output, Catch::Contains("exists and is not empty"));
  CHECK(test::read(dir / "keep.txt") == "mine");
}

TEST_CASE("an override of a variant reaches it and is checked like the file") {
  const auto file = test::experiment_file(test::kTinyExperiment + "variants: {a: {}, b: {sample.frames: 2}}\n");
  const auto typo = test::run_flowcalib("validate " + file.string() + " --set variants.b.dataset.nope=1");
  INFO(typo.output);
  CHECK(typo.status == 1);
  CHECK_THAT(typo.output, Catch::Contains("unknown key") && Catch::Contains("nope"));
  const auto added = test::run_flowcalib("validate " + file.string() + " --set 'variants.c={sample.frames: 4}'");
  CHECK_THAT(added.output, Catch::Contains("3 variant(s): a b c"));
}

TEST_CASE("core's integer keys below their least value are named, never clamped") {
  const auto file = test::experiment_file(test::kTinyExperiment);
  for (const auto& [set, expected] : std::vector<std::pair<std::string, std::string>>{
           {"run.threads=-1", "run.threads: -1 is below 0"},
           {"sample.frames=1", "sample.frames: 1 is below 2"},
           {"sample.keyframe_stride=0", "sample.keyframe_stride: 0 is below 1"},
           {"preprocessing.min_points=-5", "preprocessing.min_points: -5 is below 0"},
           {"evaluation.calibration_bins=0", "evaluation.calibration_bins: 0 is below 1"}}) {
    const auto c = test::run_flowcalib("validate " + file.string() + " --set " + set);
    INFO(c.output);
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::Contains(expected));
  }
}

TEST_CASE("icp refuses clouds that do not overlap instead of returning no motion, flow refuses points past 100 km") {
  const auto dir = test::temp_dir("icpfar");
  PointCloud a, far, huge;
  a.points = Matrix3X::Random(3, 3000) * 20.0;
  far.points = a.points.colwise() + Eigen::Vector3d(100, 0, 0);
  huge.points = a.points * 1e28;
  write_point_file(dir / "a.bin", a);
  write_point_file(dir / "far.bin", far);
  write_point_file(dir / "huge.bin", huge);
  const auto refused = test::run_flowcalib("flow " + (dir / "a.bin").string() + " " + (dir / "huge.bin").string() + " --plugin icp --out " +
                                           (dir / "f.bin").string());
  CHECK(refused.status == 1);
  CHECK_THAT(refused.output, Catch::Contains("huge.bin: 3000 points with non-finite coordinates or beyond 100 km"));
  for (const auto* target : {"far.bin"})
    for (const auto* method : {"point_to_plane", "pcl_point_to_point"}) {
      const auto c = test::run_flowcalib("flow " + (dir / "a.bin").string() + " " + (dir / target).string() + " --plugin icp --set method=" +
                                         method + " --out " + (dir / "f.bin").string());
      INFO(target << " " << method << "\n" << c.output);
      CHECK(c.status == 1);
      CHECK_THAT(c.output, Catch::Contains("the clouds do not overlap"));
    }
  // Issue 31: clouds on one line overlap everywhere, but no plane fits a point's neighbours.
  PointCloud line;
  line.points = Matrix3X::Zero(3, 500);
  line.points.row(0) = Eigen::RowVectorXd::LinSpaced(500, 0, 50);
  write_point_file(dir / "line.bin", line);
  const auto degenerate = test::run_flowcalib("flow " + (dir / "line.bin").string() + " " + (dir / "line.bin").string() +
                                              " --plugin icp --out " + (dir / "f.bin").string());
  CHECK(degenerate.status == 1);
  CHECK_THAT(degenerate.output, Catch::Contains("51 of 51 source points have a target point within") &&  // voxelised
                                    Catch::Contains("the target's geometry is degenerate"));
}

TEST_CASE("a dataset regenerated or repaired in place is never served from a stale cache") {
  const auto dir = test::temp_dir("stale");
  const auto data = dir / "data";
  const auto synth = [&](int seed) {
    fs::remove_all(data);
    return test::run_flowcalib("-q synth --out " + data.string() + " --scenes 3 --seconds 2.5 --seed " + std::to_string(seed)).status;
  };
  const auto file = test::experiment_file(test::kTinyExperiment);
  const std::string on_data = " --set dataset.source=nuscenes --set dataset.dataroot=" + data.string() +
                              " --set dataset.version=v1.0-synthetic --set dataset.test_scene_names=[synthetic-2]";
  const auto run = [&](const fs::path& out) { return test::run_flowcalib("run " + file.string() + on_data + " --out " + out.string()); };
  REQUIRE(synth(4) == 0);
  REQUIRE(run(dir / "run").status == 0);
  const auto first = test::read(dir / "run" / "default" / "predictions.csv");
  REQUIRE(synth(5) == 0);  // another world at the same dataroot
  const auto again = run(dir / "run");
  INFO(again.output);
  REQUIRE(again.status == 0);
  CHECK_THAT(again.output, Catch::Contains("was computed from other data") && !Catch::Contains("resumed"));
  REQUIRE(run(dir / "fresh").status == 0);
  const auto regenerated = test::read(dir / "run" / "default" / "predictions.csv");
  CHECK(regenerated != first);
  CHECK(regenerated == test::read(dir / "fresh" / "default" / "predictions.csv"));
  // One keyframe's file rewritten: the samples that read it are computed again, the rest resumed.
  std::vector<fs::path> sweeps;
  for (const auto& entry : fs::recursive_directory_iterator(data / "samples"))
    if (entry.is_regular_file()) sweeps.push_back(entry.path());
  std::sort(sweeps.begin(), sweeps.end());
  REQUIRE(!sweeps.empty());
  fs::last_write_time(sweeps[3], fs::last_write_time(sweeps[3]) + std::chrono::seconds(5));
  const auto touched = run(dir / "run");
  CHECK_THAT(touched.output, Catch::Contains("was computed from other data") && Catch::Contains("resumed"));
}

TEST_CASE("a second run into a folder another run holds stops at once, naming the first, shards share it") {
  const auto file = test::experiment_file(test::kTinyExperiment);
  const auto out = file.parent_path() / "run";
  fs::create_directories(out);
  const int fd = ::open((out / ".lock").c_str(), O_RDWR | O_CREAT, 0644);  // as a running `flowcalib run` holds it
  REQUIRE(fd >= 0);
  REQUIRE(::flock(fd, LOCK_EX) == 0);
  REQUIRE(::write(fd, "4242 on elsewhere\n", 18) == 18);
  const auto second = test::run_flowcalib("run " + file.string() + " --out " + out.string());
  CHECK(second.status == 1);
  CHECK_THAT(second.output, Catch::Contains("another run is writing into this folder (pid 4242 on elsewhere"));
  CHECK_FALSE(fs::exists(out / "log.txt"));  // it touched nothing
  REQUIRE(::flock(fd, LOCK_UN) == 0);
  REQUIRE(::flock(fd, LOCK_SH) == 0);  // a shard holds it: other shards may run, a whole run may not
  CHECK(test::run_flowcalib("run " + file.string() + " --out " + out.string() + " --shard 0/2").status == 0);
  CHECK(test::run_flowcalib("run " + file.string() + " --out " + out.string()).status == 1);
  ::close(fd);
  CHECK(test::run_flowcalib("run " + file.string() + " --out " + out.string()).status == 0);
}

TEST_CASE("unclear inputs get errors that name the file, key or value") {
  const auto dir = test::temp_dir("unclear");
  test::write(dir / "empty.yaml", "");
  test::write(dir / "binary.yaml", std::string("\x7f" "ELF\x02\x01\x01\0\0\0", 10) + "\xff\xfe");
  test::write(dir / "device_base.yaml", "_base_: /dev/zero\n");  // read whole, it would fill memory
  const auto file = test::experiment_file(test::kTinyExperiment);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {(dir / "empty.yaml").string(), "empty.yaml: an empty experiment file"},
      {(dir / "binary.yaml").string(), "binary.yaml: not a text file (byte 7 is NUL)"},
      {dir.string(), ": a folder, not an experiment file"},
      {"/dev/zero", "/dev/zero: not a regular file"},
      {(dir / "device_base.yaml").string(), "_base_ file '/dev/zero' is not a regular file"},
      {file.string() + " --set injection.min_deg=6", "injection.min_deg: aligned_max_deg 0.4, min_deg 6, max_deg 5: needs"},
      {file.string() + " --set flow.plugin=/usr/lib/x86_64-linux-gnu/libm.so.6", "libm.so.6: not a FlowCalib plugin"},
      {file.string() + " --set detector.params.model=/nowhere/model.fcm", "detector.params.model: '/nowhere/model.fcm' is not a file"},
      {file.string() + " --set flow.params.max_iterations=x", "--set flow.params.max_iterations: flow.params.max_iterations: 'x' is not an integer"},
      {file.string() + " --set 'flow.params={max_iteratons: 3}'", "--set flow.params: unknown key 'flow.params.max_iteratons'"},
      {file.string() + " --set 'sample.frames=[1, 2]'", "sample.frames: expected an integer"},
      {file.string() + " --set dataset.train_scenes=-2", "dataset.train_scenes: -2 is below 0"}};
  for (const auto& [args, expected] : cases) {
    const auto c = test::run_flowcalib("validate " + args);
    INFO(args << "\n" << c.output);
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::StartsWith("flowcalib: error: ") && Catch::Contains(expected));
    CHECK(std::count(c.output.begin(), c.output.end(), '\n') == 1);
  }
}

TEST_CASE("the temporaries of a process killed mid-write are removed, a live one's and another host's stay") {
  const auto dir = test::temp_dir("stale_tmp");
  char host[256] = {};
  REQUIRE(gethostname(host, sizeof host - 1) == 0);
  const std::string here = std::string("x.rec.tmp.") + host + ".";
  test::write(dir / (here + "4000000.1"), "dead");  // above Linux's default pid_max: no such process
  test::write(dir / (here + std::to_string(getpid()) + ".1"), "alive");
  test::write(dir / "x.rec.tmp.another-host.4000000.1", "elsewhere");
  CHECK(remove_stale_temporaries(dir) == 1);
  CHECK_FALSE(fs::exists(dir / (here + "4000000.1")));
  CHECK(fs::exists(dir / (here + std::to_string(getpid()) + ".1")));
  CHECK(fs::exists(dir / "x.rec.tmp.another-host.4000000.1"));
}

// Issue 31, data loss: detect --out at a variant folder replaced its model.fcm.
TEST_CASE("detect writes no model anywhere and refuses a run's folder for its verdict") {
  const auto run = test::temp_dir("shipped") / "synthetic-hdl64e";
  fs::copy(fs::path(FLOWCALIB_SOURCE_DIR) / "models" / "synthetic-hdl64e", run, fs::copy_options::recursive);
  const auto model = test::read(run / "default" / "model.fcm");
  const auto log = (fs::path(FLOWCALIB_SOURCE_DIR) / "tests/data/real/kitti-raw-straight").string();
  const auto into = test::run_flowcalib("detect --model " + (run / "default").string() + " --log " + log + " --out " + (run / "default").string());
  CHECK(into.status == 1);
  CHECK_THAT(into.output, Catch::Contains("holds a run's model.fcm: give a folder of its own for the verdict"));
  CHECK(test::read(run / "default" / "model.fcm") == model);
  CHECK_FALSE(fs::exists(run / "default" / "timeline.csv"));
  const auto out = test::temp_dir("verdict");
  const auto fresh = test::run_flowcalib("detect --model " + (run / "default").string() + " --log " + log + " --out " + out.string());
  INFO(fresh.output);
  CHECK(fresh.status == 0);
  CHECK(fs::exists(out / "timeline.csv"));
  CHECK_FALSE(fs::exists(out / "model.fcm"));
}

// Issue 31, data loss: a variant named after a run file replaced it (cache, slurm) or broke the run's end.
TEST_CASE("a variant may not take the name of a file or folder of the run's own") {
  for (const char* name : {"cache", "slurm", "plots", "log.txt", "tables.md", "tables_long.csv", ".incomplete", ".lock", "config.resolved.yaml"}) {
    INFO(name);
    const auto file = test::experiment_file(test::kTinyExperiment);
    const auto c = test::run_flowcalib("validate " + file.string() + " --set 'variants={\"" + std::string(name) + "\": {}}'");
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::Contains("variant name: '" + std::string(name) + "' is the run folder's own"));
  }
  const auto file = test::experiment_file(test::kTinyExperiment);
  CHECK(test::run_flowcalib("validate " + file.string() + " --set 'variants={cached: {}, log: {}}'").status == 0);
}

// Issue 31, data loss: `run --variant X` into a folder of others rewrote its config and tables with X alone.
TEST_CASE("a run of one variant into a folder of others keeps theirs in the run's config and tables") {
  const auto file = fs::path(FLOWCALIB_SOURCE_DIR) / "tests" / "data" / "two_variants.yaml";
  const auto out = test::temp_dir("one-variant") / "run";
  REQUIRE(test::run_flowcalib("-q run " + file.string() + " --out " + out.string()).status == 0);
  const auto long_rows = test::read(out / "tables_long.csv");
  const auto again = test::run_flowcalib("-q run " + file.string() + " --variant motion_only --out " + out.string());
  REQUIRE(again.status == 0);
  const auto config = test::read(out / "config.resolved.yaml");
  CHECK(config.find("variant: with_ground") < config.find("variant: motion_only"));  // the file's order stays
  const auto tables = test::read(out / "tables.md");
  CHECK(tables.find("## Variant with_ground") < tables.find("## Variant motion_only"));
  CHECK_THAT(tables, Catch::Contains("## Variants side by side") && Catch::Contains("| with_ground | motion_only |"));
  CHECK(test::read(out / "tables_long.csv") == long_rows);  // the same samples, the same fit: the same figures
  CHECK(fs::exists(out / "with_ground" / "config.resolved.yaml"));
  const auto shown = test::run_flowcalib("detect --model " + (out / "with_ground").string() + " --log " +
                                         (fs::path(FLOWCALIB_SOURCE_DIR) / "tests/data/real/kitti-raw-straight").string() + " --out " +
                                         (out.parent_path() / "verdict").string());
  INFO(shown.output);
  CHECK(shown.status == 0);
}

// Issue 31, security: a run followed links planted in its out folder (the log appended
// elsewhere, the lock created elsewhere, the cache kept elsewhere).
TEST_CASE("a run refuses links planted in its out folder and writes nothing through them") {
  const auto file = test::experiment_file(test::kTinyExperiment);
  for (const char* name : {"log.txt", ".lock", "cache", "tables.md", "default"}) {
    INFO(name);
    const auto dir = test::temp_dir("planted");
    const auto out = dir / "run", elsewhere = dir / "elsewhere";
    fs::create_directories(out);
    if (std::string(name) == "cache" || std::string(name) == "default") fs::create_directories(elsewhere);
    else test::write(elsewhere, "someone's file\n");
    fs::create_symlink(elsewhere, out / name);
    const auto c = test::run_flowcalib("-q run " + file.string() + " --out " + out.string());
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::Contains((out / name).string() + ": is a symbolic link"));
    if (fs::is_directory(elsewhere)) CHECK(fs::is_empty(elsewhere));
    else CHECK(test::read(elsewhere) == "someone's file\n");
  }
  // A file written atomically is never written through a link at its temporary's name either.
  const auto dir = test::temp_dir("planted-open");
  test::write(dir / "target", "kept\n");
  fs::create_symlink(dir / "target", dir / "link");
  CHECK_THROWS_WITH(open_own_file(dir / "link", O_WRONLY | O_APPEND), Catch::Contains("link: is a symbolic link"));
  CHECK(test::read(dir / "target") == "kept\n");
}

namespace {

// `csv` with the cell of `column` in its first row set to `value`.
std::string with_cell(const std::string& csv, const std::string& column, const std::string& value) {
  std::vector<std::string> lines;
  std::stringstream in(csv);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const auto cells = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
    return out;
  };
  const auto header = cells(lines.at(0));
  auto row = cells(lines.at(1));
  row.at(static_cast<std::size_t>(std::find(header.begin(), header.end(), column) - header.begin())) = value;
  std::string out = lines[0] + "\n";
  for (std::size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + row[i];
  out += "\n";
  for (std::size_t i = 2; i < lines.size(); ++i) out += lines[i] + "\n";
  return out;
}

}  // namespace

// Issue 31, hang: plot looped forever on an infinite probability (its axis ticks never passed it).
TEST_CASE("plot refuses predictions it cannot draw, naming the line: a probability outside 0 to 1, a label not 0 or 1, a row twice") {
  const auto file = test::experiment_file(test::kTinyExperiment);
  const auto out = file.parent_path() / "run";
  REQUIRE(test::run_flowcalib("-q run " + file.string() + " --set 'evaluation.plots=[]' --out " + out.string()).status == 0);
  const auto csv = test::read(out / "default" / "predictions.csv");
  const auto first_row = csv.substr(csv.find('\n') + 1, csv.find('\n', csv.find('\n') + 1) - csv.find('\n'));
  for (const auto& [edited, expected] : std::vector<std::pair<std::string, std::string>>{
           {with_cell(csv, "p_global", "nan"), "predictions.csv:2: probability 'nan' is not within 0 and 1"},
           {with_cell(csv, "p_global", "inf"), "predictions.csv:2: probability 'inf' is not within 0 and 1"},
           {with_cell(csv, "p_roll", "2.5"), "probability '2.5' is not within 0 and 1"},
           {with_cell(csv, "misaligned_pred", "7"), "predictions.csv:2: label '7' is not 0 or 1"},
           {with_cell(csv, "roll_true", "inf"), "angle 'inf' is not finite"},
           {csv + first_row, "is in the file twice"}}) {
    INFO(expected);
    test::write(out / "default" / "predictions.csv", edited);
    const auto c = test::run_flowcalib("plot " + (out / "default").string() + " --out " + (out / "plots").string());
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::Contains(expected));
  }
}

// Issue 31: bounds and sweeps. A shard count of 2^31 made status eat gigabytes, a grid of
// 100,000 variants made validate; a key swept twice, or one that makes no variant, gave
// variants that were all the same run; a quoted comma split a value.
TEST_CASE("shard counts and sweep grids are bounded, and a sweep that would make the same run twice is refused") {
  const auto file = test::experiment_file(test::kTinyExperiment).string();
  std::string hundred, thousand;
  for (int i = 0; i < 100; ++i) hundred += (i ? "," : "") + std::to_string(i);
  for (int i = 0; i < 1000; ++i) thousand += (i ? "," : "") + std::to_string(i);
  for (const auto& [args, expected] : std::vector<std::pair<std::string, std::string>>{
           {"run " + file + " --shard 0/2147483647", "--shard '0/2147483647': at most 10000 shards"},
           {"validate " + file + " --sweep run.seed=" + hundred + " --sweep dataset.seed=" + thousand, "--sweep: more than 1000 variants"},
           {"validate " + file + " --sweep run.seed=1,2 --sweep run.seed=3", "--sweep run.seed: swept twice"},
           {"validate " + file + " --sweep run.seed=1,2,1", "--sweep run.seed: the value '1' is given twice"},
           {"validate " + file + " --sweep name=a,b", "--sweep name: name cannot be swept"},
           {"validate " + file + " --sweep 'variants.x={},{}'", "--sweep variants.x: variants cannot be swept"},
           {"validate " + file + " --sweep plugin_paths=[a],[b]", "--sweep plugin_paths: plugin_paths cannot be swept"}}) {
    INFO(args);
    const auto c = test::run_flowcalib(args);
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::Contains(expected));
  }
  const auto too_many = test::run_flowcalib("slurm " + file + " --shards 20000");
  CHECK(too_many.status == 2);
  CHECK_THAT(too_many.output, Catch::Contains("--shards"));
  const auto quoted = test::run_flowcalib("validate " + file + " --sweep 'description=\"a, b\",c'");
  CHECK(quoted.status == 0);
  CHECK_THAT(quoted.output, Catch::Contains("2 variant(s): description=a, b description=c"));
}

// Issue 31, unclear inputs: each now one line naming what is wrong, never a line of a file
// that is not the user's experiment file, never a hang on a pipe.
TEST_CASE("overrides, bases, point files and drive models that are not what they should be get one-line errors naming them") {
  const auto file = test::experiment_file(test::kTinyExperiment);
  const auto dir = file.parent_path();
  test::write(dir / "shadow", "root:$y$j9T$secret:19000:0:99999:7:::\n");
  test::write(dir / "base_shadow.yaml", "_base_: shadow\n" + test::kTinyExperiment);
  ::mkfifo((dir / "pipe.yaml").c_str(), 0600);
  test::write(dir / "base_pipe.yaml", "_base_: pipe.yaml\n" + test::kTinyExperiment);
  for (const auto& [args, expected] : std::vector<std::pair<std::string, std::string>>{
           {file.string() + " --set 'a.b={x: 1}'", "--set a.b: unknown key 'a'"},
           {file.string() + " --set preprocessing..voxel=1", "--set preprocessing..voxel: '' is not a key"},
           {file.string() + " --set ../etc.x=1", "--set ../etc.x: '' is not a key"},
           {(dir / "base_shadow.yaml").string(), "_base_ file '" + (dir / "shadow").string() + "' is not a .yaml or .yml file"},
           {(dir / "base_pipe.yaml").string(), "_base_ file '" + (dir / "pipe.yaml").string() + "' is not a regular file"}}) {
    INFO(args);
    const auto c = test::run_flowcalib("validate " + args);
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::Contains(expected) && !Catch::Contains("secret"));
    CHECK(std::count(c.output.begin(), c.output.end(), '\n') == 1);
  }
  fs::create_directories(dir / "folder.bin");
  fs::create_symlink(dir / "loop_b.bin", dir / "loop_a.bin");
  fs::create_symlink(dir / "loop_a.bin", dir / "loop_b.bin");
  {
    std::ofstream sparse(dir / "sparse.bin");
  }
  fs::resize_file(dir / "sparse.bin", (std::uintmax_t{1} << 24) * 16 + 16);  // sparse: no disk used
  for (const auto& [path, expected] : std::vector<std::pair<fs::path, std::string>>{
           {dir / "folder.bin", "folder.bin: a folder, not a point file"},
           {"/dev/zero", "/dev/zero: not a regular file"},
           {dir / "loop_a.bin", "loop_a.bin: Too many levels of symbolic links"},
           {dir / "sparse.bin", "sparse.bin: 16777217 points (268435472 bytes), more than the 16777216 a sweep may hold"}}) {
    CHECK_THROWS_WITH(read_point_file(path, PointFormat::Kitti), Catch::Contains(expected));
  }
  test::write(dir / "drive_model.yaml", "");
  CHECK_THROWS_WITH(load_drive_calibration((dir / "drive_model.yaml").string()), Catch::Contains("drive_model.yaml: empty, not a drive_model.yaml"));
}
