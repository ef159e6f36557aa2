#pragma once
// Runs an experiment file end to end and writes its run folder (README: experiment files).
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "flowcalib/atomic_file.hpp"
#include "flowcalib/compare.hpp"
#include "flowcalib/dataset.hpp"
#include "flowcalib/experiment.hpp"
#include "flowcalib/metrics.hpp"
#include "flowcalib/preprocess.hpp"

namespace flowcalib {

struct RunRequest {
  std::filesystem::path file;
  std::vector<std::string> overrides;  // "key.path=value"
  std::filesystem::path out_dir;       // empty: runs/<experiment name>
  std::optional<std::string> variant;  // run only this one
  bool print_tables = true;
};

// What one sample became; a skipped sample keeps its reason and no input.
struct SampleRecord {
  std::string id, split;
  SampleTruth truth;
  DetectorSample input;
  PreprocessStats stats;
  std::string skip_reason;
  double seconds = 0;  // preprocessing, flow and features
};


// Loads, overrides, expands variants and checks everything (plugins included) without
// running; the resolved experiments in variant order.
std::vector<Experiment> load_experiment(const RunRequest& request);
std::vector<RunSummary> run_experiment(const RunRequest& request);

// Preprocessing, injection, flow and features of every sample of `data`, in sample order,
// on run.threads workers; with run.cache, each record is kept in `cache_dir` and reused.
std::vector<SampleRecord> compute_records(const Experiment& e, const Dataset& data, const std::filesystem::path& cache_dir,
                                          const std::function<void(const std::string&)>& log);
// How many samples were skipped, by reason.
std::map<std::string, long> count_skips(const std::vector<SampleRecord>& records);

}  // namespace flowcalib
