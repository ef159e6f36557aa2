#pragma once
// Evaluation: the paper's three tables (severity, axis combination, per-axis) and what we
// add beside them: ROC AUC, calibration error, angle error.
#include <string>
#include <vector>

#include "flowcalib/types.hpp"

namespace flowcalib {

struct EvalRecord {
  std::string id;
  SampleTruth truth;
  Prediction prediction;
};

struct CountRow {
  std::string category;
  std::string range;  // the rotation error range, as in the paper's tables
  long correct = 0, incorrect = 0;
  [[nodiscard]] double percent() const;  // NaN when the row is empty
};

struct AxisRow {
  std::string axis;
  double accuracy = 0, precision = 0, recall = 0, auc = 0;
  double angle_mae_deg = 0;  // |estimate - truth| over the samples, NaN if not estimated
};

struct Metrics {
  long samples = 0;
  std::vector<CountRow> severity;     // Table 1: aligned, hard, medium, easy, total
  std::vector<CountRow> combination;  // Table 2: misaligned samples detected, per combination
  std::vector<AxisRow> axes;          // Table 3
  double accuracy = 0, auc = 0, ece = 0;
};

Metrics evaluate(const std::vector<EvalRecord>& records, int calibration_bins = 10);
// Area under the ROC curve of `scores` for binary `labels` (ties count half); NaN if one class.
double roc_auc(const std::vector<double>& scores, const std::vector<bool>& labels);

// A table as the writers take it; Markdown, CSV and LaTeX come from the same rows.
struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
std::vector<Table> metric_tables(const Metrics& m);  // the paper's tables 1-3 and a summary
std::string to_markdown(const std::vector<Table>& tables);
std::string to_csv(const std::vector<Table>& tables);
std::string to_latex(const std::vector<Table>& tables);
std::string format_number(double v, int digits = 2);  // "n/a" when not finite

std::string tables_markdown(const Metrics& m);
std::string tables_csv(const Metrics& m);
std::string tables_latex(const Metrics& m);
std::string metrics_json(const Metrics& m);

}  // namespace flowcalib
