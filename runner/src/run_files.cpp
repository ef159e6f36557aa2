#include "flowcalib/runner/run_files.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "flowcalib/eval/compare.hpp"
#include "flowcalib/util/atomic_file.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The documents of a config.resolved.yaml by variant, in the file's order: each begins with
// a "---" line and names its variant in a top-level "variant: NAME" line.
std::vector<std::pair<std::string, std::string>> resolved_documents(const fs::path& file) {
  std::vector<std::pair<std::string, std::string>> docs;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line == "---") docs.emplace_back();
    if (docs.empty()) continue;
    if (docs.back().first.empty() && line.starts_with("variant: ")) docs.back().first = line.substr(9);
    docs.back().second += line + "\n";
  }
  std::erase_if(docs, [](const auto& d) { return d.first.empty(); });
  return docs;
}

// A variant folder's file past its first line ("# NAME / VARIANT" in tables.md, the header
// in tables_long.csv) and the blank line after it, if any.
std::string body_of(const fs::path& file) {
  const auto text = read_text(file);
  auto start = text.find('\n');
  if (start == std::string::npos) return {};
  ++start;
  if (text.compare(start, 1, "\n") == 0) ++start;
  return text.substr(start);
}

}  // namespace

std::string write_run_files(const fs::path& out, const std::vector<Experiment>& experiments, bool others_too) {
  auto docs = others_too ? resolved_documents(out / "config.resolved.yaml") : std::vector<std::pair<std::string, std::string>>{};
  for (const auto& e : experiments) {
    const auto doc = "---\n" + e.resolved.to_yaml();
    const auto at = std::find_if(docs.begin(), docs.end(), [&](const auto& d) { return d.first == e.variant; });
    if (at == docs.end()) docs.emplace_back(e.variant, doc);
    else at->second = doc;
  }
  std::erase_if(docs, [&](const auto& d) { return !fs::exists(out / d.first / "metrics.json"); });
  std::string resolved, tables, long_csv = to_long_csv({});
  std::vector<RunSummary> summaries;
  for (const auto& [variant, doc] : docs) {
    resolved += doc;
    tables += "## Variant " + variant + "\n\n" + body_of(out / variant / "tables.md");
    long_csv += body_of(out / variant / "tables_long.csv");
    summaries.push_back(read_run_summary(out / variant / "metrics.json", variant));
  }
  if (summaries.size() > 1) tables += "## Variants side by side\n\n" + to_markdown({comparison_table(summaries)});
  write_file_atomic(out / "config.resolved.yaml", resolved);
  write_file_atomic(out / "tables.md", "# " + experiments.front().name + "\n\n" + tables);
  write_file_atomic(out / "tables_long.csv", long_csv);
  return tables;
}

}  // namespace flowcalib
