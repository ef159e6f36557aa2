#pragma once
// What a run records of what produced it (metrics.json's "provenance" block, the first and
// last lines of log.txt): FlowCalib's version and commit, the command line, the host, the
// times, the threads, the dataset's splits, the resolved config, the modules' sources and the
// cache's share.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flowcalib/pipeline/experiment.hpp"

namespace flowcalib {

// Where and when a run began.
struct RunOrigin {
  std::string command_line;  // as typed, each argument shell-quoted ("" when called as a library)
  std::string host;
  std::string started;  // UTC, ISO 8601
  static RunOrigin now(std::string command_line);
};
std::string utc_timestamp();  // "2026-12-17T08:01:02Z"
// A word as a shell reads it back: single-quoted when it holds anything but letters, digits
// and -_./=:,+@%.
std::string shell_word(const std::string& word);
// argv as one line a shell reads back, each argument a shell_word.
std::string shell_command(const std::vector<std::string>& argv);
// A config as "dotted.key" -> value text (lists of scalars as "[a, b]", lists of maps by
// index: "features.0.plugin"), the form in which runs' configs are compared.
std::map<std::string, std::string> flatten_config(const ConfigNode& config);

// What each module's plugin says its code is, where it says (a Python plugin: its class's
// source): "flow", "detector", "features.NAME" -> identity. Recorded in metrics.json's
// provenance ("sources"); detect refuses a model whose modules are not those it was fitted with.
std::map<std::string, std::string> module_sources(const Experiment& e);

struct CacheUse {
  long samples = 0, resumed = 0;  // resumed: read back from the cache
};
nlohmann::ordered_json provenance_json(const RunOrigin& origin, const Experiment& e, int threads, const CacheUse& cache);
// The log's opening line: "flowcalib 0.1.0 (commit) on HOST, started T, N threads: COMMAND".
std::string provenance_line(const RunOrigin& origin, int threads);

}  // namespace flowcalib
