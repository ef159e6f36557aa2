#pragma once
// Evaluation: the paper's three tables (severity, axis combination, per-axis) and what we
// add beside them: ROC AUC, calibration error, angle error.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

struct EvalRecord {
  std::string id;
  SampleTruth truth;
  Prediction prediction;
};

// A share with its 95 % Wilson score interval, in percent; NaN when there are no trials.
struct Rate {
  double percent = std::nan(""), low = std::nan(""), high = std::nan("");
};
Rate wilson_rate(long successes, long trials);
// "75.88 [73.76, 77.88]", or "n/a".
std::string format_rate(const Rate& rate);

struct CountRow {
  std::string category;
  std::string range;  // the rotation error range, as in the paper's tables
  long correct = 0, incorrect = 0;
  [[nodiscard]] double percent() const;  // NaN when the row is empty
  [[nodiscard]] Rate rate() const { return wilson_rate(correct, correct + incorrect); }
};

struct AxisRow {
  std::string axis;
  long tp = 0, fp = 0, tn = 0, fn = 0;
  double auc = 0;
  double angle_mae_deg = 0;  // |estimate - truth| over the samples, NaN if not estimated
  [[nodiscard]] Rate accuracy() const { return wilson_rate(tp + tn, tp + tn + fp + fn); }
  [[nodiscard]] Rate precision() const { return wilson_rate(tp, tp + fp); }
  [[nodiscard]] Rate recall() const { return wilson_rate(tp, tp + fn); }
};

struct Metrics {
  long samples = 0;
  AxisFrame axis_frame = AxisFrame::Vehicle;  // the axes of Table 2's and Table 3's roll, pitch, yaw
  std::vector<CountRow> severity;     // Table 1: aligned, hard, medium, easy, total
  std::vector<CountRow> combination;  // Table 2: misaligned samples detected, per combination
  std::vector<AxisRow> axes;          // Table 3
  double accuracy = 0, auc = 0, ece = 0;
};

Metrics evaluate(const std::vector<EvalRecord>& records, int calibration_bins = 10);
// Area under the ROC curve of `scores` for binary `labels` (ties count half); NaN if one class.
double roc_auc(const std::vector<double>& scores, const std::vector<bool>& labels);
// The threshold on `scores` that classifies `labels` most accurately (score >= threshold
// is positive); 0.5 when one class is missing.
double best_threshold(const std::vector<double>& scores, const std::vector<bool>& labels);

// A table as the writers take it; Markdown, CSV and LaTeX come from the same rows.
struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
std::vector<Table> metric_tables(const Metrics& m);  // the paper's tables 1-3 and a summary
std::string to_markdown(const std::vector<Table>& tables);
std::string to_csv(const std::vector<Table>& tables);
// RFC 4180: a cell holding a comma, quote or line break is quoted, its quotes doubled.
std::string csv_cell(const std::string& cell);
std::string to_latex(const std::vector<Table>& tables);
// Text as it prints in LaTeX: its special characters escaped, line breaks as spaces.
std::string latex_escape(const std::string& text);
std::string format_number(double v, int digits = 2);  // "n/a" when not finite

std::string tables_markdown(const Metrics& m);
std::string tables_csv(const Metrics& m);
std::string tables_latex(const Metrics& m);
nlohmann::ordered_json metrics_json(const Metrics& m);  // NaN figures are null

// The tables in tidy long form: one row per table, category and metric, with its 95 %
// interval where it has one (NaN: none), so that pandas reads a run as it is.
struct LongRow {
  std::string table, category, metric;
  double value = NAN, low = NAN, high = NAN;
};
std::vector<LongRow> long_rows(const Metrics& m);
// "variant,table,category,metric,value,ci95_low,ci95_high"; an empty cell where NaN.
std::string to_long_csv(const std::vector<std::pair<std::string, std::vector<LongRow>>>& variants);

}  // namespace flowcalib
