// `flowcalib slurm`: an experiment as a Slurm array job (one task a shard, each
// `flowcalib run --shard K/N` into the run's cache) and a merge job that runs after all of
// them (afterok) and fits and writes the tables (docs/CLUSTER.md).
#include <boost/dll/runtime_symbol_info.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "commands.hpp"
#include "flowcalib/runner/provenance.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::cli {
namespace {
namespace fs = std::filesystem;

struct SlurmOptions {
  int shards = 4;
  int cpus_per_task = 2;
  std::string mem = "4G", time = "24:00:00", partition, account;
  bool submit = false;
};

// A value of an #SBATCH line: one line of printable characters (Slurm reads no quoting there).
const std::string& directive_value(const std::string& value, const char* what) {
  if (std::any_of(value.begin(), value.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; }))
    throw Error(std::string("slurm: ") + what + " holds a line break or control character, which an #SBATCH line cannot");
  return value;
}

std::string header(const SlurmOptions& o, const std::string& name, const fs::path& log) {
  directive_value(name, "the experiment's name"), directive_value(log.string(), "the out folder");
  std::ostringstream s;
  s << "#!/bin/bash\n#SBATCH --job-name=" << name << "\n#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n#SBATCH --mem=" << o.mem
    << "\n#SBATCH --time=" << o.time << "\n#SBATCH --output=" << log.string() << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.account.empty()) s << "#SBATCH --account=" << o.account << "\n";
  return s.str();
}

// The `flowcalib run` command of every job: absolute paths, the same --set and --variant.
std::string run_command(const RunRequest& r, const fs::path& out) {
  std::string cmd = shell_word(boost::dll::program_location().string()) + " run " + shell_word(fs::absolute(r.file).string()) +
                    " --out " + shell_word(out.string());
  for (const auto& o : r.overrides) cmd += " --set " + shell_word(o);
  for (const auto& sweep : r.sweeps) cmd += " --sweep " + shell_word(sweep);
  if (r.variant) cmd += " --variant " + shell_word(*r.variant);
  return cmd;
}

// Slurm's own grammar for an option's value (sbatch(1)); what it is, for the error.
CLI::Validator slurm_grammar(const char* pattern, const std::string& what) {
  return CLI::Validator(
      [re = std::regex(pattern), what](std::string& value) { return std::regex_match(value, re) ? std::string() : "not " + what; }, "");
}

bool on_path(const std::string& tool) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && access((fs::path(dir) / tool).c_str(), X_OK) == 0) return true;
  return false;
}

// Runs a command; its output, or an Error with it when it fails.
std::string output_of(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw Error("slurm: cannot run " + command);
  std::string output;
  char buffer[256];
  while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
  const int status = pclose(pipe);
  while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
  if (status != 0) throw Error("slurm: `" + command + "` failed: " + output);
  return output;
}

void write_slurm_jobs(const SlurmOptions& o, const RunRequest& request) {
  if (request.shard) throw Error("slurm: --shard is the array job's; give --shards N");
  if (request.file == "-") throw Error("slurm: the jobs read the experiment file again: give its path, not -");
  const auto experiments = load_experiment(request);  // every error now, not on the cluster
  const fs::path out = fs::absolute(request.out_dir.empty() ? fs::path("runs") / experiments.front().name : request.out_dir);
  const fs::path dir = out / "slurm";
  fs::create_directories(dir);
  const std::string name = "flowcalib-" + experiments.front().name;
  // The jobs start where sbatch ran (the slurm folder): they go where this command runs, so
  // that a relative path of --set (or of the file's _base_) means what it means here.
  const std::string here = "cd " + shell_word(fs::current_path().string()) + "\n";
  const std::string shards = header(o, name + "-shards", dir / "shard-%a.out") + "#SBATCH --array=0-" +
                             std::to_string(o.shards - 1) + "\n" + here + "exec " + run_command(request, out) +
                             " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(o.shards) + "\"\n";
  const std::string merge = header(o, name + "-merge", dir / "merge.out") + here + "exec " + run_command(request, out) + "\n";
  const std::string submit =
      "#!/bin/bash\n# Submits the shards, then the merge once they all end well. To run some shards again (those\n"
      "# `flowcalib status` reports missing): " + dir.string() + "/submit.sh K[,K...]\n"
      "set -euo pipefail\ncd " + shell_word(dir.string()) + "\narray=()\n[[ $# -gt 0 ]] && array=(--array=\"$1\")\n"
      "shards=$(sbatch --parsable \"${array[@]}\" shards.sbatch)\nshards=${shards%%;*}\n"
      "merge=$(sbatch --parsable --dependency=afterok:\"$shards\" merge.sbatch)\necho \"shards $shards merge ${merge%%;*}\"\n";
  write_file_atomic(dir / "shards.sbatch", shards);
  write_file_atomic(dir / "merge.sbatch", merge);
  write_file_atomic(dir / "submit.sh", submit);
  fs::permissions(dir / "submit.sh", fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  std::cout << "slurm: " << o.shards << " shards of " << experiments.front().name << " (" << o.cpus_per_task << " CPUs, " << o.mem
            << " each) and a merge job written to " << dir.string() << "\n";
  if (!o.submit) {
    std::cout << "submit with " << (dir / "submit.sh").string() << "\n";
    return;
  }
  if (!on_path("sbatch"))
    throw Error("slurm: sbatch is not on the PATH; the scripts were still written: submit them with " + (dir / "submit.sh").string() +
                " where Slurm is");
  const auto jobs = output_of(shell_word((dir / "submit.sh").string()));
  write_file_atomic(dir / "jobs.txt", jobs + "\n");
  std::cout << "submitted: " << jobs << " (array 0-" << o.shards - 1 << "; the merge runs afterok)\n";
}

}  // namespace

void add_slurm_command(CLI::App& app, Globals&) {
  auto o = std::make_shared<SlurmOptions>();
  auto request = std::make_shared<RunRequest>();
  auto* slurm = app.add_subcommand("slurm", "write OUT/slurm/: an array job of N shards and a merge job after them; "
                                            "--submit submits both (sbatch) and prints their ids");
  add_experiment_options(*slurm, *request, true);
  slurm->add_option("--shards", o->shards, "array tasks")->capture_default_str()->check(CLI::Range(1, Shard::kMaxShards));
  slurm->add_option("--cpus-per-task", o->cpus_per_task, "CPUs of each task")->capture_default_str()->check(CLI::Range(1, 1 << 20));
  slurm->add_option("--mem", o->mem, "memory of each task: a number, with K, M, G or T")
      ->capture_default_str()
      ->check(slurm_grammar("[0-9]+[KMGT]?", "a Slurm memory size (a number, with K, M, G or T: 4G)"));
  slurm->add_option("--time", o->time, "time limit of each task: [days-]hours:minutes:seconds, minutes, ...")
      ->capture_default_str()
      ->check(slurm_grammar("([0-9]+-)?[0-9]+(:[0-9]+){0,2}|UNLIMITED|INFINITE",
                            "a Slurm time (minutes, minutes:seconds, hours:minutes:seconds, days-hours[:minutes[:seconds]])"));
  const auto names = slurm_grammar("[A-Za-z0-9_.+-]+(,[A-Za-z0-9_.+-]+)*", "a Slurm name (letters, digits, _ . + -; a comma between several)");
  slurm->add_option("--partition", o->partition, "Slurm partition")->check(names);
  slurm->add_option("--account", o->account, "Slurm account")->check(names);
  slurm->add_flag("--submit", o->submit, "submit the jobs (sbatch must be on the PATH)");
  slurm->callback([o, request] { write_slurm_jobs(*o, *request); });
}

}  // namespace flowcalib::cli
