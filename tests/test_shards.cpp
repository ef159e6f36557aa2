// Runs spread over processes: shards fill one cache and the merge gives the tables of one
// process, byte for byte; the cache survives corruption, concurrent writers, an install
// prefix and a changed config; `threads: 0` counts the CPUs the process may use.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <set>

#include "flowcalib/runner/provenance.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;

namespace {

constexpr int kSamples = 12;  // of tests/data/two_variants.yaml

fs::path experiment_file() { return fs::path(FLOWCALIB_SOURCE_DIR) / "tests" / "data" / "two_variants.yaml"; }

test::Command run(const fs::path& out, const std::string& extra = "", const std::string& environment = "") {
  return test::run_flowcalib("run " + experiment_file().string() + " --out " + out.string() + " --set run.threads=2 " + extra,
                             environment);
}

// The "metrics" object of a variant's metrics.json: what must not depend on how the run was cut.
std::string metrics_of(const fs::path& variant_dir) {
  const auto json = nlohmann::ordered_json::parse(test::read(variant_dir / "metrics.json"));
  REQUIRE(json.contains("metrics"));
  return json["metrics"].dump(2);
}

std::vector<fs::path> cache_files(const fs::path& run_dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(run_dir / "cache"))
    if (entry.path().extension() == ".rec") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

const fs::path& one_process_run() {
  static const fs::path out = [] {
    const auto dir = test::temp_dir("one") / "run";
    const auto c = run(dir);
    INFO(c.output);
    REQUIRE(c.status == 0);
    return dir;
  }();
  return out;
}

}  // namespace

TEST_CASE("1, 2 and 3 shards then a merge give the tables of one process, byte for byte") {
  const auto& one = one_process_run();
  for (const int shards : {1, 2, 3}) {
    INFO(shards << " shards");
    const auto out = test::temp_dir("sharded") / "run";
    for (int k = 0; k < shards; ++k) {
      const auto c = run(out, "--shard " + std::to_string(k) + "/" + std::to_string(shards));
      INFO(c.output);
      REQUIRE(c.status == 0);
      CHECK_THAT(c.output, Catch::Contains("shard " + std::to_string(k) + "/" + std::to_string(shards) + " done"));
      CHECK_FALSE(fs::exists(out / "with_ground" / "predictions.csv"));  // a shard fits nothing
      if (k == 0) CHECK(cache_files(out).size() == static_cast<std::size_t>((kSamples + shards - 1) / shards));
    }
    CHECK(cache_files(out).size() == static_cast<std::size_t>(kSamples));
    const auto merge = run(out);
    INFO(merge.output);
    REQUIRE(merge.status == 0);
    CHECK_THAT(merge.output, Catch::Contains(std::to_string(kSamples) + " samples resumed"));
    for (const auto* variant : {"with_ground", "motion_only"}) {
      CHECK(test::read(out / variant / "predictions.csv") == test::read(one / variant / "predictions.csv"));
      CHECK(metrics_of(out / variant) == metrics_of(one / variant));
    }
  }
}

TEST_CASE("a shard is named K/N with 0 <= K < N, and anything else is a one-line error") {
  const auto out = test::temp_dir("bad-shard") / "run";
  for (const auto* bad : {"3/2", "0/0", "-1/4", "2/2", "1", "a/2", "1/b", "1/2/3"}) {
    const auto c = run(out, std::string("--shard ") + bad);
    INFO(c.output);
    CHECK(c.status == 1);
    CHECK_THAT(c.output, Catch::Contains(std::string("--shard '") + bad + "'"));
    CHECK(std::count(c.output.begin(), c.output.end(), '\n') == 1);
  }
  CHECK_FALSE(fs::exists(out / "cache"));
}

TEST_CASE("a truncated or corrupt cache file is logged and computed again, never used") {
  const auto out = test::temp_dir("corrupt") / "run";
  REQUIRE(run(out).status == 0);
  const auto files = cache_files(out);
  REQUIRE(files.size() == static_cast<std::size_t>(kSamples));
  fs::resize_file(files[0], fs::file_size(files[0]) / 2);
  {
    std::fstream f(files[1], std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(files[1]) - 5));
    f.put('\x7f');
  }
  test::write(files[2], "");
  const auto c = run(out);
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.output, Catch::Contains(files[0].string() + ": truncated") && Catch::Contains("checksum mismatch") &&
                           Catch::Contains(files[2].string() + ": truncated (0 bytes)") && Catch::Contains("computing it again"));
  CHECK_THAT(c.output, Catch::Contains(std::to_string(kSamples - 3) + " samples resumed"));
  for (const auto* variant : {"with_ground", "motion_only"})
    CHECK(test::read(out / variant / "predictions.csv") == test::read(one_process_run() / variant / "predictions.csv"));
  const auto again = run(out);
  CHECK_THAT(again.output, Catch::Contains(std::to_string(kSamples) + " samples resumed"));
  CHECK_THAT(again.output, !Catch::Contains("computing it again"));
}

TEST_CASE("processes writing one cache at once leave every file whole") {
  const auto out = test::temp_dir("concurrent") / "run";
  const std::string one = std::string(FLOWCALIB_BIN) + " run " + experiment_file().string() + " --out " + out.string() +
                          " --shard 0/1 > /dev/null 2>&1";
  REQUIRE(std::system(("(" + one + ") & (" + one + ") & (" + one + ") & wait").c_str()) == 0);
  REQUIRE(cache_files(out).size() == static_cast<std::size_t>(kSamples));
  for (const auto& entry : fs::directory_iterator(cache_files(out).front().parent_path()))
    CHECK(entry.path().string().find(".tmp") == std::string::npos);
  const auto merge = run(out);
  INFO(merge.output);
  CHECK_THAT(merge.output, Catch::Contains(std::to_string(kSamples) + " samples resumed"));
  CHECK(test::read(out / "with_ground" / "predictions.csv") == test::read(one_process_run() / "with_ground" / "predictions.csv"));
}

TEST_CASE("a shard of a changed config computes into its own keys") {
  const auto out = test::temp_dir("changed") / "run";
  REQUIRE(run(out, "--shard 0/2").status == 0);
  const auto before = cache_files(out);
  REQUIRE(run(out, "--shard 1/2 --set run.seed=8").status == 0);
  const auto after = cache_files(out);
  CHECK(after.size() == before.size() + static_cast<std::size_t>(kSamples / 2));
  std::set<fs::path> folders;
  for (const auto& f : after) folders.insert(f.parent_path());
  CHECK(folders.size() == 2);
  for (const auto& f : before) CHECK(std::find(after.begin(), after.end(), f) != after.end());
}

TEST_CASE("the same build installed elsewhere reuses the build tree's cache") {
  const auto dir = test::temp_dir("prefix");
  const auto out = dir / "run";
  REQUIRE(run(out).status == 0);
  const auto install = "cmake --install " + std::string(FLOWCALIB_BUILD_DIR) + " --prefix " + (dir / "prefix").string() + " > " +
                       (dir / "install.log").string() + " 2>&1";
  REQUIRE(std::system(install.c_str()) == 0);
  const auto installed = dir / "prefix" / "bin" / "flowcalib";
  REQUIRE(fs::exists(installed));
  const auto out_file = dir / "installed.txt";
  const auto cmd = installed.string() + " run " + experiment_file().string() + " --out " + out.string() + " > " + out_file.string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto output = test::read(out_file);
  INFO(output);
  CHECK_THAT(output, Catch::Contains(std::to_string(kSamples) + " samples resumed"));
  CHECK(test::read(out / "with_ground" / "predictions.csv") == test::read(one_process_run() / "with_ground" / "predictions.csv"));
}

TEST_CASE("threads: 0 means the CPUs this process may use, not the machine's cores") {
  const auto out = test::temp_dir("threads") / "run";
  const std::string zero = "--set run.threads=0";
  if (std::system("taskset -c 0 true > /dev/null 2>&1") == 0) {
    const auto pinned = test::run_flowcalib("run " + experiment_file().string() + " --out " + out.string() + " " + zero, "taskset -c 0");
    INFO(pinned.output);
    CHECK_THAT(pinned.output, Catch::Contains("samples on 1 threads"));
  }
  const auto slurm = run(out, zero, "SLURM_CPUS_PER_TASK=1");
  INFO(slurm.output);
  CHECK_THAT(slurm.output, Catch::Contains("samples on 1 threads"));
}

TEST_CASE("flowcalib slurm writes an array job and a merge job, and says so when sbatch is missing") {
  const auto out = test::temp_dir("slurm") / "run";
  const auto c = test::run_flowcalib("slurm " + experiment_file().string() + " --shards 3 --cpus-per-task 1 --mem 2G --time 30 --out " +
                                         out.string() + " --set run.seed=9 --submit",
                                     "PATH=/nonexistent");
  INFO(c.output);
  CHECK(c.status == 1);
  CHECK_THAT(c.output, Catch::Contains("sbatch is not on the PATH; the scripts were still written"));
  const auto shards = test::read(out / "slurm" / "shards.sbatch");
  CHECK_THAT(shards, Catch::Contains("#SBATCH --array=0-2") && Catch::Contains("#SBATCH --cpus-per-task=1") &&
                         Catch::Contains("#SBATCH --mem=2G") && Catch::Contains("--shard \"${SLURM_ARRAY_TASK_ID}/3\"") &&
                         Catch::Contains("--set run.seed=9"));
  const auto merge = test::read(out / "slurm" / "merge.sbatch");
  CHECK_THAT(merge, Catch::Contains(" run " + shell_word(experiment_file().string()) + " --out " + shell_word(out.string())));
  CHECK_THAT(merge, !Catch::Contains("--shard"));
  CHECK_THAT(merge, Catch::Contains("\ncd " + shell_word(fs::current_path().string()) + "\nexec "));  // relative paths mean what they mean here
  CHECK_THAT(test::read(out / "slurm" / "submit.sh"), Catch::Contains("--dependency=afterok:"));
  // Usage errors (exit 2) name the flag; --shard belongs to the array job (exit 1).
  for (const auto& [bad, status] : std::vector<std::pair<std::string, int>>{
           {"--shards 0", 2}, {"--cpus-per-task 0", 2}, {"--shards x", 2}, {"--shard 0/2", 1},
           // Issue 31: values that would have written a shell line or a directive into the job scripts.
           {"--mem " + shell_word("4G\ntouch injected"), 2}, {"--time " + shell_word("30\n#SBATCH --wrap=touch"), 2},
           {"--partition " + shell_word("gpu\ntouch injected"), 2}, {"--account " + shell_word("lab;touch injected"), 2},
           {"--set " + shell_word("name=\"a\\n#SBATCH --wrap=touch\""), 1}}) {
    const auto b = test::run_flowcalib("slurm " + experiment_file().string() + " " + bad + " --out " + out.string());
    INFO(b.output);
    CHECK(b.status == status);
    CHECK_THAT(b.output, Catch::Contains(bad.find("name=") != std::string::npos ? "the experiment's name holds a line break" : bad.substr(0, bad.find(' '))));
    CHECK(std::count(b.output.begin(), b.output.end(), '\n') == 1);
  }
  CHECK_THAT(test::read(out / "slurm" / "merge.sbatch"), !Catch::Contains("injected") && !Catch::Contains("--wrap"));
}

TEST_CASE("flowcalib status counts the samples done and missing per shard") {
  const auto out = test::temp_dir("status") / "run";
  REQUIRE(run(out, "--shard 1/3").status == 0);
  const auto s = test::run_flowcalib("status " + out.string());
  INFO(s.output);
  REQUIRE(s.status == 0);
  CHECK_THAT(s.output, Catch::Contains("(with_ground, motion_only): 4/12 samples done") && Catch::Contains("shard 0/3: 0/4 done; missing samples 0 3 6 9, rate unknown") &&
                           Catch::Contains("shard 1/3: 4/4 done\n") && Catch::Contains("shard 2/3: 0/4 done; missing samples 2 5 8 11"));
  const auto none = test::run_flowcalib("status " + (out / "nope").string());
  CHECK(none.status == 1);
  CHECK_THAT(none.output, Catch::Contains("no run cache here"));
}

TEST_CASE("a shard killed mid-run leaves no cache file half written") {
  const auto out = test::temp_dir("killed") / "run";
  const std::string shard = std::string(FLOWCALIB_BIN) + " run " + experiment_file().string() + " --out " + out.string() +
                            " --shard 0/1 > /dev/null 2>&1";
  for (const auto* after : {"0.4", "0.8", "1.2"}) std::system(("timeout -s KILL " + std::string(after) + " " + shard).c_str());
  const auto merge = run(out);
  INFO(merge.output);
  REQUIRE(merge.status == 0);
  // Every file there read back whole (a kill mid-write leaves only a temporary, removed).
  CHECK_THAT(merge.output, !Catch::Contains("computing it again"));
  CHECK(test::read(out / "with_ground" / "predictions.csv") == test::read(one_process_run() / "with_ground" / "predictions.csv"));
}
