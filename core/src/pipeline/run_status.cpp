#include "flowcalib/run_status.hpp"

#include <simdjson.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <vector>

#include "flowcalib/config.hpp"
#include "flowcalib/error.hpp"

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

void report(std::ostream& s, const fs::path& cache, const Manifest& m) {
  std::vector<bool> done(m.samples, false);
  std::vector<fs::file_time_type> times;
  for (std::size_t i = 0; i < m.samples; ++i) {
    const auto file = cache / (std::to_string(i) + ".rec");
    std::error_code ec;
    const auto time = fs::last_write_time(file, ec);
    if (ec) continue;
    done[i] = true;
    times.push_back(time);
  }
  const auto total_done = static_cast<std::size_t>(std::count(done.begin(), done.end(), true));
  s << "cache " << cache.filename().string() << " (" << join(m.variants) << "): " << total_done << "/" << m.samples << " samples done";
  const double rate = recent_rate(times);
  char line[96];
  if (total_done == m.samples) s << "\n";
  else if (rate > 0) std::snprintf(line, sizeof line, ", %.2f/min lately, eta %.0f s\n", rate, static_cast<double>(m.samples - total_done) / rate * 60), s << line;
  else s << ", rate unknown\n";
  for (int k = 0; k < m.shards; ++k) {
    std::size_t owned = 0;
    std::vector<std::size_t> missing;
    for (std::size_t i = static_cast<std::size_t>(k); i < m.samples; i += static_cast<std::size_t>(m.shards), ++owned)
      if (!done[i]) missing.push_back(i);
    s << "  shard " << k << "/" << m.shards << ": " << owned - missing.size() << "/" << owned << " done";
    s << (missing.empty() ? "\n" : "; missing samples " + ranges(missing) + "\n");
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
