#pragma once
// Runs side by side (`flowcalib compare`, and the variants table of a run): one column per
// run or variant, one row per figure of the paper's tables and ours.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "flowcalib/eval/metrics.hpp"

namespace flowcalib {

struct RunSummary {
  std::string label;
  long train_samples = 0, test_samples = 0, skipped = 0;
  double fit_seconds = 0, seconds_per_sample = 0;
  Metrics metrics;
  std::string drive_tables;  // Markdown of the drive stage's tables (drive and knock modes)
  std::vector<LongRow> long_rows;  // its tables in long form (tables_long.csv)
  // The resolved config, flattened ("flow.plugin" -> "icp"), and the dataset's scene names
  // per split as "splits.train" etc.: metrics.json's provenance; empty for runs from before it.
  std::map<std::string, std::string> config;
};

// A variant's metrics.json, as the runner writes it; an Error names the file and the field.
RunSummary read_run_summary(const std::filesystem::path& metrics_json, std::string label);
// Each path is a variant folder (it has metrics.json) or a run folder, whose variants are
// taken in the order of its config.resolved.yaml (else by name), labelled run/variant.
std::vector<RunSummary> collect_runs(const std::vector<std::filesystem::path>& paths);
// The same variant folders as (label, folder), without reading them.
std::vector<std::pair<std::string, std::filesystem::path>> variant_dirs(const std::vector<std::filesystem::path>& paths);
Table comparison_table(const std::vector<RunSummary>& runs);
// What makes columns incomparable, one line each: different datasets (dataset.* or
// splits.* differ), different protocols (sample.*, injection.*, evaluation.*), columns
// without provenance.
std::vector<std::string> comparison_warnings(const std::vector<RunSummary>& runs);
// The config keys in which the columns differ, with each column's value ("-": not set).
Table config_differences(const std::vector<RunSummary>& runs);

}  // namespace flowcalib
