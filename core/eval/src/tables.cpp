// The metrics as Markdown, CSV, LaTeX and JSON: one table model, several writers.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "flowcalib/eval/metrics.hpp"

#include <nlohmann/json.hpp>

#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace {

std::string fmt(double v, int digits = 2) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string interval(const Rate& r) { return std::isfinite(r.percent) ? "[" + fmt(r.low) + ", " + fmt(r.high) + "]" : "n/a"; }

}  // namespace

std::string format_number(double v, int digits) { return fmt(v, digits); }

std::string format_rate(const Rate& r) { return std::isfinite(r.percent) ? fmt(r.percent) + " " + interval(r) : "n/a"; }

std::vector<Table> metric_tables(const Metrics& m) {
  const std::string axes_of = m.axis_frame == AxisFrame::Lidar ? " (axes of the LiDAR frame)" : " (axes of the vehicle frame)";
  const std::string ci = "95 % CI";
  Table severity{"Table 1: global detection by severity", {"Category", "Rot. error (deg)", "Correct", "Incorrect", "Correct %", ci}, {}};
  for (const auto& r : m.severity)
    severity.rows.push_back({r.category, r.range, std::to_string(r.correct), std::to_string(r.incorrect), fmt(r.percent()), interval(r.rate())});
  Table comb{"Table 2: misaligned samples detected, by perturbed axes" + axes_of, {"Axes", "Correct", "Incorrect", "Share correct %", ci}, {}};
  for (const auto& r : m.combination)
    comb.rows.push_back({r.category, std::to_string(r.correct), std::to_string(r.incorrect), fmt(r.percent()), interval(r.rate())});
  Table axes{"Table 3: per-axis detection" + axes_of,
             {"Axis", "Accuracy", ci, "Precision", ci, "Recall", ci, "ROC AUC", "Angle MAE (deg)"}, {}};
  for (const auto& r : m.axes)
    axes.rows.push_back({r.axis, fmt(r.accuracy().percent), interval(r.accuracy()), fmt(r.precision().percent), interval(r.precision()),
                         fmt(r.recall().percent), interval(r.recall()), fmt(r.auc, 3), fmt(r.angle_mae_deg, 3)});
  Table summary{"Summary", {"Samples", "Accuracy %", ci, "ROC AUC", "ECE", "Axes"}, {}};
  const Rate total = m.severity.empty() ? Rate{} : m.severity.back().rate();
  summary.rows.push_back({std::to_string(m.samples), fmt(m.accuracy), interval(total), fmt(m.auc, 3), fmt(m.ece, 3), to_string(m.axis_frame)});
  return {severity, comb, axes, summary};
}

std::string to_markdown(const std::vector<Table>& tables) {
  std::ostringstream out;
  for (const auto& t : tables) {
    out << "### " << t.title << "\n\n| " << join(t.header, " | ") << " |\n|";
    for (std::size_t i = 0; i < t.header.size(); ++i) out << (i ? " ---: |" : " --- |");
    out << "\n";
    for (const auto& row : t.rows) out << "| " << join(row, " | ") << " |\n";
    out << "\n";
  }
  return out.str();
}

std::string csv_cell(const std::string& cell) {
  if (cell.find_first_of(",\"\r\n") == std::string::npos) return cell;
  std::string out = "\"";
  for (const char c : cell) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string to_csv(const std::vector<Table>& tables) {
  std::ostringstream out;
  const auto line = [&](const std::string& first, const std::vector<std::string>& cells) {
    out << csv_cell(first);
    for (const auto& c : cells) out << ',' << csv_cell(c);
    out << "\n";
  };
  for (const auto& t : tables) {
    line("table", t.header);
    for (const auto& row : t.rows) line(t.title, row);
  }
  return out.str();
}

std::string latex_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '\\': out += "\\textbackslash{}"; break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '_': case '%': case '&': case '#': case '$': case '{': case '}': out += std::string("\\") + c; break;
      case '\n': case '\r': out += ' '; break;
      default: out += c;
    }
  }
  return out;
}

std::string to_latex(const std::vector<Table>& tables) {
  const auto escaped = [](const std::vector<std::string>& cells) {
    std::vector<std::string> out;
    for (const auto& c : cells) out.push_back(latex_escape(c));
    return out;
  };
  std::ostringstream out;
  for (const auto& t : tables) {
    out << "% " << latex_escape(t.title) << "\n\\begin{tabular}{l" << std::string(t.header.size() - 1, 'r') << "}\n\\toprule\n"
        << join(escaped(t.header), " & ") << " \\\\\n\\midrule\n";
    for (const auto& row : t.rows) out << join(escaped(row), " & ") << " \\\\\n";
    out << "\\bottomrule\n\\end{tabular}\n\n";
  }
  return out.str();
}

std::string tables_markdown(const Metrics& m) { return to_markdown(metric_tables(m)); }
std::string tables_csv(const Metrics& m) { return to_csv(metric_tables(m)); }
std::string tables_latex(const Metrics& m) { return to_latex(metric_tables(m)); }

namespace {

nlohmann::ordered_json count_rows_json(const std::vector<CountRow>& rows) {
  auto out = nlohmann::ordered_json::array();
  for (const auto& r : rows)
    out.push_back({{"category", r.category}, {"correct", r.correct}, {"incorrect", r.incorrect}, {"percent", r.percent()},
                   {"ci95", {r.rate().low, r.rate().high}}});
  return out;
}

}  // namespace

nlohmann::ordered_json metrics_json(const Metrics& m) {
  auto axes = nlohmann::ordered_json::array();
  for (const auto& a : m.axes)
    axes.push_back({{"axis", a.axis}, {"tp", a.tp}, {"fp", a.fp}, {"tn", a.tn}, {"fn", a.fn},
                    {"accuracy", a.accuracy().percent}, {"accuracy_ci95", {a.accuracy().low, a.accuracy().high}},
                    {"precision", a.precision().percent}, {"recall", a.recall().percent}, {"roc_auc", a.auc},
                    {"angle_mae_deg", a.angle_mae_deg}});
  return {{"samples", m.samples}, {"axis_frame", to_string(m.axis_frame)}, {"accuracy", m.accuracy}, {"roc_auc", m.auc},
          {"ece", m.ece}, {"severity", count_rows_json(m.severity)}, {"combination", count_rows_json(m.combination)},
          {"axes", axes}};
}

std::vector<LongRow> long_rows(const Metrics& m) {
  std::vector<LongRow> out;
  const auto rate = [&](const std::string& table, const std::string& category, const std::string& metric, const Rate& r) {
    out.push_back({table, category, metric, r.percent, r.low, r.high});
  };
  const auto value = [&](const std::string& table, const std::string& category, const std::string& metric, double v) {
    out.push_back({table, category, metric, v, NAN, NAN});
  };
  const auto counts = [&](const std::string& table, const std::vector<CountRow>& rows) {
    for (const auto& r : rows) {
      value(table, r.category, "correct", static_cast<double>(r.correct));
      value(table, r.category, "incorrect", static_cast<double>(r.incorrect));
      rate(table, r.category, "correct_percent", r.rate());
    }
  };
  counts("severity", m.severity);
  counts("combination", m.combination);
  for (const auto& a : m.axes) {
    rate("axes", a.axis, "accuracy_percent", a.accuracy());
    rate("axes", a.axis, "precision_percent", a.precision());
    rate("axes", a.axis, "recall_percent", a.recall());
    value("axes", a.axis, "roc_auc", a.auc);
    value("axes", a.axis, "angle_mae_deg", a.angle_mae_deg);
  }
  const Rate total = m.severity.empty() ? Rate{} : m.severity.back().rate();
  value("summary", "all", "samples", static_cast<double>(m.samples));
  rate("summary", "all", "accuracy_percent", total);
  value("summary", "all", "roc_auc", m.auc);
  value("summary", "all", "ece", m.ece);
  return out;
}

std::string to_long_csv(const std::vector<std::pair<std::string, std::vector<LongRow>>>& variants) {
  const auto number = [](double v) {
    if (!std::isfinite(v)) return std::string();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return std::string(buf);
  };
  std::string csv = "variant,table,category,metric,value,ci95_low,ci95_high\n";
  for (const auto& [variant, rows] : variants)
    for (const auto& r : rows)
      csv += csv_cell(variant) + "," + csv_cell(r.table) + "," + csv_cell(r.category) + "," + csv_cell(r.metric) + "," +
             number(r.value) + "," + number(r.low) + "," + number(r.high) + "\n";
  return csv;
}

}  // namespace flowcalib
