#include "flowcalib/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>


namespace flowcalib {
namespace {

double ratio(double a, double b) { return b > 0 ? a / b : std::nan(""); }

}  // namespace

Rate wilson_rate(long successes, long trials) {
  if (trials <= 0) return {};
  constexpr double z = 1.959963984540054;  // the normal's 97.5 % quantile
  const double n = static_cast<double>(trials), p = static_cast<double>(successes) / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  return {100 * p, 100 * std::max(0.0, centre - half), 100 * std::min(1.0, centre + half)};
}

double CountRow::percent() const { return 100.0 * ratio(static_cast<double>(correct), static_cast<double>(correct + incorrect)); }

double roc_auc(const std::vector<double>& scores, const std::vector<bool>& labels) {
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] < scores[b]; });
  double rank_sum = 0;
  long positives = 0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j < order.size() && scores[order[j]] == scores[order[i]]) ++j;
    const double mid_rank = 0.5 * static_cast<double>(i + j - 1) + 1.0;  // ties share the mean rank
    for (std::size_t k = i; k < j; ++k)
      if (labels[order[k]]) rank_sum += mid_rank, ++positives;
    i = j;
  }
  const auto negatives = static_cast<long>(scores.size()) - positives;
  if (positives == 0 || negatives == 0) return std::nan("");
  const auto p = static_cast<double>(positives);
  return (rank_sum - p * (p + 1) / 2) / (p * static_cast<double>(negatives));
}

double best_threshold(const std::vector<double>& scores, const std::vector<bool>& labels) {
  const long positives = std::count(labels.begin(), labels.end(), true);
  if (positives == 0 || positives == static_cast<long>(labels.size())) return 0.5;
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] < scores[b]; });
  // Threshold below order[i]: samples before i are negative, the rest positive.
  long correct = positives, best_correct = positives;
  double best = scores[order[0]] - 1e-9;
  for (std::size_t i = 0; i < order.size(); ++i) {
    correct += labels[order[i]] ? -1 : 1;
    const bool tie = i + 1 < order.size() && scores[order[i + 1]] == scores[order[i]];
    if (!tie && correct > best_correct) {
      best_correct = correct;
      best = i + 1 < order.size() ? 0.5 * (scores[order[i]] + scores[order[i + 1]]) : scores[order[i]] + 1e-9;
    }
  }
  return best;
}

Metrics evaluate(const std::vector<EvalRecord>& records, int calibration_bins) {
  Metrics m;
  m.samples = static_cast<long>(records.size());
  if (!records.empty()) m.axis_frame = records.front().truth.frame;
  const std::vector<std::pair<std::string, std::string>> severities = {
      {"aligned", "[-0.4, 0.4]"}, {"hard", "(0.5, 1]"}, {"medium", "(1, 2]"}, {"easy", "(2, 5]"}};
  for (const auto& [name, range] : severities) m.severity.push_back({name, range, 0, 0});
  for (std::size_t c = 1; c < kCombinations.size(); ++c) m.combination.push_back({kCombinations[c], "", 0, 0});
  CountRow total{"total", "", 0, 0};
  std::vector<double> p_global;
  std::vector<bool> y_global;
  for (const auto& r : records) {
    const bool truth = r.truth.misaligned();
    const bool right = r.prediction.misaligned == truth;
    const auto sev = severity_name(r.truth);
    for (auto& row : m.severity)
      if (row.category == sev) (right ? row.correct : row.incorrect)++;
    (right ? total.correct : total.incorrect)++;
    if (truth) {
      const auto comb = combination_name(r.truth);
      for (auto& row : m.combination)
        if (row.category == comb) (r.prediction.misaligned ? row.correct : row.incorrect)++;
    }
    p_global.push_back(r.prediction.p_global);
    y_global.push_back(truth);
  }
  m.severity.push_back(total);
  m.accuracy = total.percent();
  m.auc = roc_auc(p_global, y_global);

  for (int a = 0; a < 3; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    long tp = 0, fp = 0, tn = 0, fn = 0, estimated = 0;
    double abs_error = 0;
    std::vector<double> scores;
    std::vector<bool> labels;
    for (const auto& r : records) {
      const bool t = r.truth.perturbed[ua], p = r.prediction.axis_misaligned[ua];
      (t ? (p ? tp : fn) : (p ? fp : tn))++;
      scores.push_back(r.prediction.p_axis[ua]);
      labels.push_back(t);
      if (std::isfinite(r.prediction.sigma_deg[ua])) {
        abs_error += std::abs(r.prediction.angle_deg[ua] - r.truth.angles_deg[a]);
        ++estimated;
      }
    }
    AxisRow row;
    row.axis = kAxisNames[ua];
    row.tp = tp, row.fp = fp, row.tn = tn, row.fn = fn;
    row.auc = roc_auc(scores, labels);
    row.angle_mae_deg = estimated ? abs_error / static_cast<double>(estimated) : std::nan("");
    m.axes.push_back(row);
  }

  // Expected calibration error of P(misaligned) over equal-width bins.
  const int bins = std::max(1, calibration_bins);
  std::vector<double> conf(static_cast<std::size_t>(bins)), hits(conf.size()), count(conf.size());
  for (std::size_t i = 0; i < p_global.size(); ++i) {
    const auto b = static_cast<std::size_t>(std::clamp(static_cast<int>(p_global[i] * bins), 0, bins - 1));
    conf[b] += p_global[i], hits[b] += y_global[i] ? 1.0 : 0.0, count[b] += 1;
  }
  for (std::size_t b = 0; b < conf.size(); ++b)
    if (count[b] > 0) m.ece += std::abs(conf[b] - hits[b]) / static_cast<double>(std::max<std::size_t>(1, p_global.size()));
  return m;
}

}  // namespace flowcalib
