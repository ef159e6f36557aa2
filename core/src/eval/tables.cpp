// The metrics as Markdown, CSV, LaTeX and JSON: one table model, several writers.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "flowcalib/metrics.hpp"

namespace flowcalib {
namespace {

std::string fmt(double v, int digits = 2) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

std::string format_number(double v, int digits) { return fmt(v, digits); }

std::vector<Table> metric_tables(const Metrics& m) {
  Table severity{"Table 1: global detection by severity", {"Category", "Rot. error (deg)", "Correct", "Incorrect", "Correct %"}, {}};
  for (const auto& r : m.severity)
    severity.rows.push_back({r.category, r.range, std::to_string(r.correct), std::to_string(r.incorrect), fmt(r.percent())});
  Table comb{"Table 2: misaligned samples detected, by perturbed axes", {"Axes", "Correct", "Incorrect", "Share correct %"}, {}};
  for (const auto& r : m.combination)
    comb.rows.push_back({r.category, std::to_string(r.correct), std::to_string(r.incorrect), fmt(r.percent())});
  Table axes{"Table 3: per-axis detection", {"Axis", "Accuracy", "Precision", "Recall", "ROC AUC", "Angle MAE (deg)"}, {}};
  for (const auto& r : m.axes)
    axes.rows.push_back({r.axis, fmt(r.accuracy), fmt(r.precision), fmt(r.recall), fmt(r.auc, 3), fmt(r.angle_mae_deg, 3)});
  Table summary{"Summary", {"Samples", "Accuracy %", "ROC AUC", "ECE"}, {}};
  summary.rows.push_back({std::to_string(m.samples), fmt(m.accuracy), fmt(m.auc, 3), fmt(m.ece, 3)});
  return {severity, comb, axes, summary};
}

namespace {

std::string join(const std::vector<std::string>& cells, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? sep : "") + cells[i];
  return out;
}

}  // namespace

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

std::string to_csv(const std::vector<Table>& tables) {
  std::ostringstream out;
  for (const auto& t : tables) {
    out << "table," << join(t.header, ",") << "\n";
    for (const auto& row : t.rows) out << '"' << t.title << "\"," << join(row, ",") << "\n";
  }
  return out.str();
}

std::string to_latex(const std::vector<Table>& tables) {
  const auto escaped = [](const std::vector<std::string>& cells) {
    std::vector<std::string> out;
    for (const auto& c : cells) {
      std::string e;
      for (const char ch : c) e += (ch == '_' || ch == '%' || ch == '&' || ch == '#') ? std::string("\\") + ch : std::string(1, ch);
      out.push_back(e);
    }
    return out;
  };
  std::ostringstream out;
  for (const auto& t : tables) {
    out << "% " << t.title << "\n\\begin{tabular}{l" << std::string(t.header.size() - 1, 'r') << "}\n\\toprule\n"
        << join(escaped(t.header), " & ") << " \\\\\n\\midrule\n";
    for (const auto& row : t.rows) out << join(escaped(row), " & ") << " \\\\\n";
    out << "\\bottomrule\n\\end{tabular}\n\n";
  }
  return out.str();
}

std::string tables_markdown(const Metrics& m) { return to_markdown(metric_tables(m)); }
std::string tables_csv(const Metrics& m) { return to_csv(metric_tables(m)); }
std::string tables_latex(const Metrics& m) { return to_latex(metric_tables(m)); }

std::string metrics_json(const Metrics& m) {
  const auto num = [](double v) { return std::isfinite(v) ? fmt(v, 6) : std::string("null"); };
  const auto rows = [&](const std::vector<CountRow>& rs) {
    std::string s = "[";
    for (std::size_t i = 0; i < rs.size(); ++i)
      s += std::string(i ? ", " : "") + "{\"category\": \"" + rs[i].category + "\", \"correct\": " +
           std::to_string(rs[i].correct) + ", \"incorrect\": " + std::to_string(rs[i].incorrect) +
           ", \"percent\": " + num(rs[i].percent()) + "}";
    return s + "]";
  };
  std::ostringstream out;
  out << "{\n  \"samples\": " << m.samples << ",\n  \"accuracy\": " << num(m.accuracy) << ",\n  \"roc_auc\": "
      << num(m.auc) << ",\n  \"ece\": " << num(m.ece) << ",\n  \"severity\": " << rows(m.severity)
      << ",\n  \"combination\": " << rows(m.combination) << ",\n  \"axes\": [";
  for (std::size_t i = 0; i < m.axes.size(); ++i) {
    const auto& a = m.axes[i];
    out << (i ? ", " : "") << "{\"axis\": \"" << a.axis << "\", \"accuracy\": " << num(a.accuracy)
        << ", \"precision\": " << num(a.precision) << ", \"recall\": " << num(a.recall) << ", \"roc_auc\": "
        << num(a.auc) << ", \"angle_mae_deg\": " << num(a.angle_mae_deg) << "}";
  }
  out << "]\n}\n";
  return out.str();
}

}  // namespace flowcalib
