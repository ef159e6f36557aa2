#include "flowcalib/pipeline/run_status.hpp"

#include <simdjson.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <sstream>
#include <vector>

#include "flowcalib/config/config.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

struct Manifest {
  std::string experiment;
  std::vector<std::string> variants;
  std::size_t samples = 0;
  int shards = 1;
};

Manifest read_manifest(const fs::path& file) {
  simdjson::dom::parser parser;
  simdjson::dom::element doc;
  if (const auto err = parser.load(file.string()).get(doc))
    throw Error(file.string() + ": not readable JSON (" + simdjson::error_message(err) + ")");
  try {
    Manifest m;
    m.experiment = std::string(std::string_view(doc["experiment"]));
    for (const auto v : simdjson::dom::array(doc["variants"])) m.variants.emplace_back(std::string_view(v));
    m.samples = static_cast<std::size_t>(doc["samples"].get_int64().value());
    m.shards = static_cast<int>(doc["shards"].get_int64().value());
    if (m.shards < 1) throw Error(file.string() + ": shards " + std::to_string(m.shards));
    return m;
  } catch (const simdjson::simdjson_error& e) {
    throw Error(file.string() + ": not a cache manifest (" + e.what() + ")");
  }
}

// Units a minute over the newest (at most 50) finished units, from their files' times.
double recent_rate(std::vector<fs::file_time_type> times) {
  if (times.size() < 2) return 0;
  std::sort(times.begin(), times.end());
  const std::size_t first = times.size() > 50 ? times.size() - 50 : 0;
  const double span = std::chrono::duration<double>(times.back() - times[first]).count();
  return span > 0 ? static_cast<double>(times.size() - 1 - first) / span * 60 : 0;
}

std::string ranges(const std::vector<std::size_t>& units) {
  std::string out;
  for (std::size_t i = 0; i < units.size() && i < 20; ++i) out += (i ? " " : "") + std::to_string(units[i]);
  return units.size() > 20 ? out + " ..." : out;
}

// ", R/min lately, eta T s" from the finished units' times, "" when none is missing.
std::string pace(const std::vector<fs::file_time_type>& times, std::size_t missing) {
  if (missing == 0) return "";
  const double rate = recent_rate(times);
  if (!(rate > 0)) return ", rate unknown";
  char line[96];
  std::snprintf(line, sizeof line, ", %.2f/min lately, eta %.0f s", rate, static_cast<double>(missing) / rate * 60);
  return line;
}

void report(std::ostream& s, const fs::path& cache, const Manifest& m) {
  std::vector<std::optional<fs::file_time_type>> finished(m.samples);
  for (std::size_t i = 0; i < m.samples; ++i) {
    std::error_code ec;
    const auto time = fs::last_write_time(cache / (std::to_string(i) + ".rec"), ec);
    if (!ec) finished[i] = time;
  }
  // The samples done, their times and those missing, of every stride-th sample from `first`.
  const auto tally = [&](std::size_t first, std::size_t stride, std::vector<fs::file_time_type>& times, std::vector<std::size_t>& missing) {
    for (std::size_t i = first; i < m.samples; i += stride) {
      if (finished[i]) times.push_back(*finished[i]);
      else missing.push_back(i);
    }
  };
  std::vector<fs::file_time_type> times;
  std::vector<std::size_t> missing;
  tally(0, 1, times, missing);
  s << "cache " << cache.filename().string() << " (" << join(m.variants) << "): " << times.size() << "/" << m.samples
    << " samples done" << pace(times, missing.size()) << "\n";
  for (int k = 0; k < m.shards; ++k) {
    std::vector<fs::file_time_type> shard_times;
    std::vector<std::size_t> shard_missing;
    tally(static_cast<std::size_t>(k), static_cast<std::size_t>(m.shards), shard_times, shard_missing);
    s << "  shard " << k << "/" << m.shards << ": " << shard_times.size() << "/" << shard_times.size() + shard_missing.size() << " done";
    if (!shard_missing.empty()) s << "; missing samples " << ranges(shard_missing) << pace(shard_times, shard_missing.size());
    s << "\n";
  }
}

}  // namespace

std::string run_status(const fs::path& run_dir) {
  std::vector<fs::path> manifests;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(run_dir / "cache", ec))
    if (fs::exists(entry.path() / "manifest.json")) manifests.push_back(entry.path() / "manifest.json");
  if (manifests.empty()) throw Error(run_dir.string() + ": no run cache here (cache/*/manifest.json)");
  std::sort(manifests.begin(), manifests.end());
  std::ostringstream s;
  const auto first = read_manifest(manifests.front());
  s << "run " << run_dir.string() << ": experiment " << first.experiment << "\n";
  for (const auto& file : manifests) report(s, file.parent_path(), read_manifest(file));
  return s.str();
}

}  // namespace flowcalib
