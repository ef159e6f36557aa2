#pragma once
// Runs an experiment file end to end and writes its run folder (README: experiment files):
// the samples (records.hpp), each variant's detector fitted and evaluated, the drive stage
// (drive_eval.hpp), the tables. Its own library above core, so that what only evaluates
// can change without invalidating a cache of computed samples.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "flowcalib/eval/compare.hpp"
#include "flowcalib/pipeline/records.hpp"

namespace flowcalib {

// How much a run tells on stderr; log.txt always has every line.
enum class Verbosity { Quiet, Normal, Verbose };

struct RunRequest {
  std::filesystem::path file;          // "-": standard input
  std::vector<std::string> overrides;  // "key.path=value"
  std::vector<std::string> sweeps;     // "key.path=a,b,c": a grid of variants over each listed variant
  std::filesystem::path out_dir;       // empty: runs/<experiment name>
  std::optional<std::string> variant;  // run only this one
  std::optional<Shard> shard;          // compute this shard's units into the cache, then stop
  bool print_tables = true;
  std::string command_line;            // what started the run, for its provenance
  Verbosity verbosity = Verbosity::Normal;
};

// Loads, overrides, expands variants and checks everything (plugins included) without
// running; the resolved experiments in variant order.
std::vector<Experiment> load_experiment(const RunRequest& request);
std::vector<RunSummary> run_experiment(const RunRequest& request);

}  // namespace flowcalib
