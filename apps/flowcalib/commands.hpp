#pragma once
// The commands of the `flowcalib` program, each a CLI11 subcommand that its file registers.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "flowcalib/runner/runner.hpp"

namespace flowcalib::cli {

// What every command shares: the command line as typed, -q/-v, and the exit code a command
// sets when it ends well but with something to report (`plugins` with broken libraries: 1).
struct Globals {
  std::vector<std::string> argv;
  int quiet = 0, verbose = 0;
  int exit_code = 0;
  [[nodiscard]] Verbosity verbosity() const {
    return quiet > 0 ? Verbosity::Quiet : verbose > 0 ? Verbosity::Verbose : Verbosity::Normal;
  }
  // A progress or status line on stderr, unless -q.
  void note(const std::string& line) const;
};

// The experiment arguments of run, validate and slurm: FILE (or - for standard input),
// --set and --sweep; with run options also --out, --variant, --shard.
void add_experiment_options(CLI::App& command, RunRequest& request, bool run_options);

void add_run_commands(CLI::App& app, Globals& g);      // run, validate, status (commands.cpp)
void add_info_commands(CLI::App& app, Globals& g);     // plugins, sections (commands.cpp)
void add_schema_command(CLI::App& app, Globals& g);    // schema_command.cpp
void add_docs_commands(CLI::App& app, Globals& g);     // man, completion (docs_command.cpp)
void add_data_commands(CLI::App& app, Globals& g);     // synth, compare (commands.cpp)
void add_slurm_command(CLI::App& app, Globals& g);     // slurm_command.cpp
void add_detect_command(CLI::App& app, Globals& g);    // detect_command.cpp
void add_flow_command(CLI::App& app, Globals& g);      // flow_command.cpp
void add_picture_command(CLI::App& app, Globals& g);   // picture.cpp
void add_plot_command(CLI::App& app, Globals& g);      // plot_command.cpp
void add_bench_command(CLI::App& app, Globals& g);     // bench.cpp

// A check for options that name a path or a value: an empty one is a usage error.
const CLI::Validator& not_empty();

// "R,P,Y" degrees; an Error naming the flag otherwise.
Eigen::Vector3d parse_angles(const std::string& flag, const std::string& text);

}  // namespace flowcalib::cli
