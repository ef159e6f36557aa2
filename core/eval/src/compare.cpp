#include "flowcalib/eval/compare.hpp"

#include <simdjson.h>

#include <algorithm>
#include <fstream>

#include "flowcalib/config/config.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

namespace dom = simdjson::dom;

double number(dom::element e) {
  if (e.is_null()) return std::nan("");
  double v = 0;
  if (e.get_double().get(v) == simdjson::SUCCESS) return v;
  return static_cast<double>(e.get_int64().value());
}

std::vector<CountRow> count_rows(dom::array rows) {
  std::vector<CountRow> out;
  for (dom::element r : rows)
    out.push_back({std::string(std::string_view(r["category"])), "", r["correct"].get_int64().value(), r["incorrect"].get_int64().value()});
  return out;
}

// The variant names of a run folder in run order: the `variant: NAME` lines of its resolved config.
std::vector<std::string> variant_order(const fs::path& run) {
  std::vector<std::string> names;
  std::ifstream in(run / "config.resolved.yaml");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("variant: ", 0) == 0) names.push_back(line.substr(9));
  return names;
}

void read_provenance(dom::element doc, RunSummary& s) {
  dom::element p;
  if (doc["provenance"].get(p) != simdjson::SUCCESS) return;
  for (const auto field : dom::object(p["config"])) s.config[std::string(field.key)] = std::string(std::string_view(field.value));
  for (const auto split : dom::object(p["dataset"]["splits"])) {
    std::string names;
    for (dom::element n : dom::array(split.value["names"])) names += (names.empty() ? "" : ", ") + std::string(std::string_view(n));
    s.config["splits." + std::string(split.key)] = names;
  }
}

// The keys whose values are not the same in every column (a key a column lacks counts as differing).
std::vector<std::string> differing_keys(const std::vector<RunSummary>& runs) {
  std::map<std::string, int> seen;
  for (const auto& r : runs)
    for (const auto& [k, v] : r.config) ++seen[k];
  std::vector<std::string> out;
  for (const auto& [key, count] : seen) {
    const auto& k = key;  // clang 14 cannot capture a structured binding
    const bool differs = count != static_cast<int>(runs.size()) ||
                         std::any_of(runs.begin(), runs.end(), [&](const RunSummary& r) { return r.config.at(k) != runs.front().config.at(k); });
    if (differs) out.push_back(key);
  }
  return out;
}

}  // namespace

RunSummary read_run_summary(const fs::path& metrics_json, std::string label) {
  dom::parser parser;
  dom::element doc;
  if (const auto err = parser.load(metrics_json.string()).get(doc))
    throw Error(metrics_json.string() + ": not readable JSON (" + simdjson::error_message(err) + ")");
  RunSummary s;
  s.label = std::move(label);
  try {
    s.train_samples = doc["train_samples"].get_int64().value();
    s.test_samples = doc["test_samples"].get_int64().value();
    for (const auto field : dom::object(doc["skipped"])) s.skipped += field.value.get_int64().value();
    s.fit_seconds = number(doc["fit_seconds"]);
    s.seconds_per_sample = number(doc["seconds_per_test_sample"]);
    const dom::element m = doc["metrics"];
    s.metrics.samples = m["samples"].get_int64().value();
    const std::string_view frame = m["axis_frame"];
    if (frame != "vehicle" && frame != "lidar") throw Error(metrics_json.string() + ": axis_frame '" + std::string(frame) + "' is not vehicle or lidar");
    s.metrics.axis_frame = frame == "lidar" ? AxisFrame::Lidar : AxisFrame::Vehicle;
    s.metrics.accuracy = number(m["accuracy"]);
    s.metrics.auc = number(m["roc_auc"]);
    s.metrics.ece = number(m["ece"]);
    s.metrics.severity = count_rows(m["severity"]);
    s.metrics.combination = count_rows(m["combination"]);
    for (dom::element a : dom::array(m["axes"]))
      s.metrics.axes.push_back({std::string(std::string_view(a["axis"])), a["tp"].get_int64().value(), a["fp"].get_int64().value(),
                                a["tn"].get_int64().value(), a["fn"].get_int64().value(), number(a["roc_auc"]),
                                number(a["angle_mae_deg"])});
    read_provenance(doc, s);
  } catch (const simdjson::simdjson_error& e) {
    throw Error(metrics_json.string() + ": not a run's metrics.json (" + e.what() + ")");
  }
  s.long_rows = long_rows(s.metrics);
  return s;
}

std::vector<std::pair<std::string, fs::path>> variant_dirs(const std::vector<fs::path>& paths) {
  std::vector<std::pair<std::string, fs::path>> out;
  for (const auto& p : paths) {
    if (fs::exists(p / "metrics.json")) {
      out.emplace_back(p.filename().string(), p);
      continue;
    }
    if (!fs::is_directory(p)) throw Error(p.string() + ": no such run folder");
    std::vector<std::string> variants = variant_order(p);
    if (variants.empty()) {
      for (const auto& entry : fs::directory_iterator(p))
        if (fs::exists(entry.path() / "metrics.json")) variants.push_back(entry.path().filename().string());
      std::sort(variants.begin(), variants.end());
    }
    const auto before = out.size();
    for (const auto& v : variants)
      if (fs::exists(p / v / "metrics.json")) out.emplace_back(p.filename().string() + "/" + v, p / v);
    if (out.size() == before) throw Error(p.string() + ": neither a variant's metrics.json nor variant folders with one");
  }
  return out;
}

std::vector<RunSummary> collect_runs(const std::vector<fs::path>& paths) {
  std::vector<RunSummary> out;
  for (const auto& [label, dir] : variant_dirs(paths)) out.push_back(read_run_summary(dir / "metrics.json", label));
  return out;
}

Table comparison_table(const std::vector<RunSummary>& runs) {
  Table t{"Comparison", {"Metric"}, {}};
  for (const auto& r : runs) t.header.push_back(r.label);
  const auto row = [&](const std::string& name, auto&& cell) {
    std::vector<std::string> cells = {name};
    for (const auto& r : runs) cells.push_back(cell(r));
    t.rows.push_back(std::move(cells));
  };
  const auto count = [](long v) { return std::to_string(v); };
  row("axes of roll, pitch, yaw", [](const RunSummary& r) { return std::string(to_string(r.metrics.axis_frame)); });
  row("train samples", [&](const RunSummary& r) { return count(r.train_samples); });
  row("test samples", [&](const RunSummary& r) { return count(r.test_samples); });
  row("skipped samples", [&](const RunSummary& r) { return count(r.skipped); });
  row("accuracy % [95 % CI]", [](const RunSummary& r) {
    return format_rate(r.metrics.severity.empty() ? Rate{} : r.metrics.severity.back().rate());
  });
  row("ROC AUC", [](const RunSummary& r) { return format_number(r.metrics.auc, 3); });
  row("calibration error (ECE)", [](const RunSummary& r) { return format_number(r.metrics.ece, 3); });
  const auto percent_of = [](const std::vector<CountRow>& rows, const std::string& category) {
    for (const auto& c : rows)
      if (c.category == category) return format_rate(c.rate());
    return format_rate({});
  };
  for (const char* sev : {"aligned", "hard", "medium", "easy"})
    row(std::string("correct %, ") + sev, [&](const RunSummary& r) { return percent_of(r.metrics.severity, sev); });
  if (!runs.empty())
    for (const auto& c : runs.front().metrics.combination)
      row("detected %, " + c.category + " perturbed", [&](const RunSummary& r) { return percent_of(r.metrics.combination, c.category); });
  for (std::size_t a = 0; a < 3; ++a) {
    const std::string axis = kAxisNames[a];
    const auto rate_cell = [&](Rate (AxisRow::*field)() const) {
      return [=](const RunSummary& r) { return a < r.metrics.axes.size() ? format_rate((r.metrics.axes[a].*field)()) : "n/a"; };
    };
    row(axis + " accuracy %", rate_cell(&AxisRow::accuracy));
    row(axis + " precision %", rate_cell(&AxisRow::precision));
    row(axis + " recall %", rate_cell(&AxisRow::recall));
    row(axis + " ROC AUC", [=](const RunSummary& r) { return a < r.metrics.axes.size() ? format_number(r.metrics.axes[a].auc, 3) : "n/a"; });
  }
  row("s / test sample", [](const RunSummary& r) { return format_number(r.seconds_per_sample, 3); });
  row("fit s", [](const RunSummary& r) { return format_number(r.fit_seconds, 1); });
  return t;
}

std::vector<std::string> comparison_warnings(const std::vector<RunSummary>& runs) {
  std::vector<std::string> out, without;
  std::vector<RunSummary> with;
  for (const auto& r : runs) (r.config.empty() ? without.push_back(r.label) : with.push_back(r));
  if (!without.empty()) out.push_back("no provenance in " + join(without) + " (written by an older FlowCalib): dataset and protocol not checked");
  const auto keys = differing_keys(with);
  const auto under = [&](std::initializer_list<const char*> prefixes) {
    std::vector<std::string> found;
    for (const auto& k : keys)
      if (std::any_of(prefixes.begin(), prefixes.end(), [&](const char* p) { return k.starts_with(p); })) found.push_back(k);
    return found;
  };
  const auto dataset = under({"dataset.", "splits."});
  auto protocol = under({"sample.", "injection.", "evaluation."});
  std::erase_if(protocol, [](const std::string& k) { return k.starts_with("evaluation.plots"); });  // which figures, not how judged
  if (!dataset.empty()) out.push_back("the columns come from different datasets (they differ in " + join(dataset) + ")");
  if (!protocol.empty()) out.push_back("the columns follow different protocols (they differ in " + join(protocol) + ")");
  return out;
}

Table config_differences(const std::vector<RunSummary>& runs) {
  Table t{"Config keys that differ", {"Key"}, {}};
  for (const auto& r : runs) t.header.push_back(r.label);
  for (const auto& key : differing_keys(runs)) {
    std::vector<std::string> cells = {key};
    for (const auto& r : runs) cells.push_back(r.config.count(key) ? r.config.at(key) : "-");
    t.rows.push_back(std::move(cells));
  }
  return t;
}

}  // namespace flowcalib
