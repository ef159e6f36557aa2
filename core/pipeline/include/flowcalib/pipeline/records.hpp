#pragma once
// A run's samples computed: preprocessing, injection, flow and features of each, cached by
// a hash of everything that decides them (the runner, runner/, fits and evaluates on them).
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "flowcalib/data/dataset.hpp"
#include "flowcalib/pipeline/experiment.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/pipeline/sample_record.hpp"
#include "flowcalib/pipeline/samples.hpp"

namespace flowcalib {

// Shard `index` of `count` disjoint shares of a run's work units (a sample's flows and
// features): sample i of an upstream configuration belongs to shard i % count, the same for
// every variant, and a round-robin that mixes costly scenes with cheap ones.
struct Shard {
  static constexpr int kMaxShards = 10000;
  int index = 0, count = 1;
  static Shard parse(const std::string& text);  // "K/N" with 0 <= K < N <= kMaxShards; an Error naming the text
  [[nodiscard]] bool owns(std::size_t unit) const { return static_cast<int>(unit % static_cast<std::size_t>(count)) == index; }
  [[nodiscard]] std::string label() const;  // "K/N"
};

// Everything that decides a sample's flow and features, as text to hash (the cache key).
std::string upstream_key(const Experiment& e);
// The samples of the experiment: every keyframe's, the test split cut to
// sample.max_test_samples (the first in scene order) when that is set.
std::vector<SampleSpec> experiment_samples(const Experiment& e, const Dataset& data);

// How compute_records works through a run's samples.
struct ComputeOptions {
  std::optional<Shard> shard;  // only this shard's units, into the cache alone: the result is empty
  bool keep_flows = true;      // false: records keep features, planes and axes, not the flow
};

// Preprocessing, injection, flow and features of every sample of `data`, in sample order,
// on run.threads workers; with run.cache, each record is kept in `cache_dir` and reused (a
// file there that does not read back whole is logged and computed again).
std::vector<SampleRecord> compute_records(const Experiment& e, const Dataset& data, const std::filesystem::path& cache_dir,
                                          const std::function<void(const std::string&)>& log, const ComputeOptions& options = {});
// How many samples were skipped, by reason.
std::map<std::string, long> count_skips(const std::vector<SampleRecord>& records);

}  // namespace flowcalib
