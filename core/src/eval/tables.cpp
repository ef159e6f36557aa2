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
  const auto ci = [&](const Rate& r) { return "[" + num(r.low) + ", " + num(r.high) + "]"; };
  const auto rows = [&](const std::vector<CountRow>& rs) {
    std::string s = "[";
    for (std::size_t i = 0; i < rs.size(); ++i)
      s += std::string(i ? ", " : "") + "{\"category\": \"" + rs[i].category + "\", \"correct\": " +
           std::to_string(rs[i].correct) + ", \"incorrect\": " + std::to_string(rs[i].incorrect) +
           ", \"percent\": " + num(rs[i].percent()) + ", \"ci95\": " + ci(rs[i].rate()) + "}";
    return s + "]";
  };
  std::ostringstream out;
  out << "{\n  \"samples\": " << m.samples << ",\n  \"axis_frame\": \"" << to_string(m.axis_frame)
      << "\",\n  \"accuracy\": " << num(m.accuracy) << ",\n  \"roc_auc\": " << num(m.auc) << ",\n  \"ece\": " << num(m.ece)
      << ",\n  \"severity\": " << rows(m.severity) << ",\n  \"combination\": " << rows(m.combination) << ",\n  \"axes\": [";
  for (std::size_t i = 0; i < m.axes.size(); ++i) {
    const auto& a = m.axes[i];
    out << (i ? ", " : "") << "{\"axis\": \"" << a.axis << "\", \"tp\": " << a.tp << ", \"fp\": " << a.fp << ", \"tn\": " << a.tn
        << ", \"fn\": " << a.fn << ", \"accuracy\": " << num(a.accuracy().percent) << ", \"accuracy_ci95\": " << ci(a.accuracy())
        << ", \"precision\": " << num(a.precision().percent) << ", \"recall\": " << num(a.recall().percent)
        << ", \"roc_auc\": " << num(a.auc) << ", \"angle_mae_deg\": " << num(a.angle_mae_deg) << "}";
  }
  out << "]\n}\n";
  return out.str();
}

}  // namespace flowcalib
