// The four figures of a run, every variant overlaid (plots.hpp).
#include "flowcalib/plot/plots.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "figure.hpp"
#include "flowcalib/config/config.hpp"
#include "flowcalib/config/params.hpp"
#include "flowcalib/eval/compare.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

using plot::Panel;

struct Series {
  std::string label;
  std::vector<EvalRecord> records;
  Metrics metrics;
  double aligned_max_deg = NAN;  // injection.aligned_max_deg of its run, when its metrics.json says
};

// The injection's aligned bound from the variant's provenance (NaN for older runs).
double aligned_max_of(const fs::path& metrics_json) {
  std::ifstream in(metrics_json);
  const auto doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded()) throw Error(metrics_json.string() + ": not readable JSON");
  const auto* value = doc.contains("provenance") ? &doc["provenance"]["config"] : nullptr;
  if (value == nullptr || !value->contains("injection.aligned_max_deg")) return NAN;
  return std::strtod((*value)["injection.aligned_max_deg"].get<std::string>().c_str(), nullptr);
}

// The score of the global answer (axis < 0) or of an axis, and its truth.
double score(const EvalRecord& r, int axis) { return axis < 0 ? r.prediction.p_global : r.prediction.p_axis[static_cast<std::size_t>(axis)]; }
bool positive(const EvalRecord& r, int axis) { return axis < 0 ? r.truth.misaligned() : r.truth.perturbed[static_cast<std::size_t>(axis)]; }

// The ROC curve's points, from the highest threshold down (ties step together).
std::pair<std::vector<double>, std::vector<double>> roc_points(const std::vector<EvalRecord>& records, int axis) {
  std::vector<std::pair<double, bool>> s;
  for (const auto& r : records) s.emplace_back(score(r, axis), positive(r, axis));
  std::sort(s.begin(), s.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  const auto pos = static_cast<double>(std::count_if(s.begin(), s.end(), [](const auto& x) { return x.second; }));
  const auto neg = static_cast<double>(s.size()) - pos;
  std::vector<double> fpr = {0}, tpr = {0};
  double tp = 0, fp = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    (s[i].second ? tp : fp) += 1;
    if (i + 1 < s.size() && s[i + 1].first == s[i].first) continue;
    fpr.push_back(neg > 0 ? fp / neg : NAN), tpr.push_back(pos > 0 ? tp / pos : NAN);
  }
  return {fpr, tpr};
}

std::string fixed(double v, int digits) { return format_number(v, digits); }

void roc_figure(const std::vector<Series>& series, const fs::path& stem, const PlotOptions& o, std::vector<fs::path>& written) {
  const plot::FigureSpec spec{"ROC curves: P(misaligned) against the truth, test samples", 2, 2, 440, 360, {}};
  const auto draw = [&](Panel& panel, int index) {
    const int axis = index - 1;
    panel.set_range(0, 1, 0, 1);
    panel.set_labels(axis < 0 ? "global (any axis misaligned)" : std::string(kAxisNames[axis]) + " misaligned",
                     "false positive rate", "true positive rate");
    panel.frame();
    panel.line({0, 1}, {0, 1}, {0.6, 0.6, 0.6}, 1.0, true);
    std::vector<plot::LegendEntry> legend;
    for (std::size_t i = 0; i < series.size(); ++i) {
      const auto [fpr, tpr] = roc_points(series[i].records, axis);
      const auto& m = series[i].metrics;
      const double auc = axis < 0 ? m.auc : m.axes[static_cast<std::size_t>(axis)].auc;
      panel.line(fpr, tpr, plot::series_colour(i));
      legend.push_back({series[i].label + " (AUC " + fixed(auc, 3) + ")", plot::series_colour(i)});
    }
    panel.legend(legend);
  };
  const auto files = plot::write_figure(spec, draw, stem, o.formats);
  written.insert(written.end(), files.begin(), files.end());
}

void reliability_figure(const std::vector<Series>& series, const fs::path& stem, const PlotOptions& o, std::vector<fs::path>& written) {
  const plot::FigureSpec spec{"Reliability of P(misaligned), " + std::to_string(o.calibration_bins) + " equal-width bins", 1, 1, 760, 560, {}};
  const auto draw = [&](Panel& panel, int) {
    panel.set_range(0, 1, 0, 1);
    panel.set_labels("test samples; a point: a bin's mean P and its share misaligned", "predicted P(misaligned)",
                     "observed share misaligned");
    panel.frame();
    panel.line({0, 1}, {0, 1}, {0.6, 0.6, 0.6}, 1.0, true);
    std::vector<plot::LegendEntry> legend;
    const int bins = o.calibration_bins;
    for (std::size_t i = 0; i < series.size(); ++i) {
      std::vector<double> conf(static_cast<std::size_t>(bins)), hits(conf.size()), count(conf.size());
      for (const auto& r : series[i].records) {
        const auto b = static_cast<std::size_t>(std::clamp(static_cast<int>(r.prediction.p_global * bins), 0, bins - 1));
        conf[b] += r.prediction.p_global, hits[b] += r.truth.misaligned(), count[b] += 1;
      }
      std::vector<double> xs, ys;
      for (std::size_t b = 0; b < conf.size(); ++b)
        if (count[b] > 0) xs.push_back(conf[b] / count[b]), ys.push_back(hits[b] / count[b]);
      panel.line(xs, ys, plot::series_colour(i));
      panel.points(xs, ys, plot::series_colour(i));
      legend.push_back({series[i].label + " (ECE " + fixed(series[i].metrics.ece, 3) + ")", plot::series_colour(i)});
    }
    panel.legend(legend);
  };
  const auto files = plot::write_figure(spec, draw, stem, o.formats);
  written.insert(written.end(), files.begin(), files.end());
}

bool gives_angles(const Series& s) {
  return std::any_of(s.records.begin(), s.records.end(), [](const EvalRecord& r) { return std::isfinite(r.prediction.angle_deg[0]); });
}

void angle_error_figure(const std::vector<Series>& series, const fs::path& stem, const PlotOptions& o, std::vector<fs::path>& written) {
  const plot::FigureSpec spec{"Angle error per axis: estimate minus injected angle, test samples", 1, 3, 440, 360, {}};
  const auto draw = [&](Panel& panel, int axis) {
    const auto a = static_cast<std::size_t>(axis);
    std::vector<std::vector<double>> errors(series.size());
    double reach = 0.1;
    for (std::size_t i = 0; i < series.size(); ++i)
      for (const auto& r : series[i].records)
        if (std::isfinite(r.prediction.angle_deg[a])) errors[i].push_back(r.prediction.angle_deg[a] - r.truth.angles_deg[axis]);
    for (auto e : errors) {  // the 98th percentile of |error|, so that one outlier does not squash the rest
      if (e.empty()) continue;
      for (auto& x : e) x = std::abs(x);
      std::sort(e.begin(), e.end());
      reach = std::max(reach, e[static_cast<std::size_t>(0.98 * static_cast<double>(e.size() - 1))]);
    }
    const int bins = 31;
    std::vector<double> edges;
    for (int b = 0; b <= bins; ++b) edges.push_back(-reach + 2 * reach * b / bins);
    std::vector<std::vector<double>> counts(series.size(), std::vector<double>(bins, 0));
    double top = 1;
    for (std::size_t i = 0; i < series.size(); ++i) {
      for (const double e : errors[i]) {
        const int b = std::clamp(static_cast<int>((e + reach) / (2 * reach) * bins), 0, bins - 1);  // the edge bins hold the tails
        top = std::max(top, ++counts[i][static_cast<std::size_t>(b)]);
      }
    }
    panel.set_range(-reach, reach, 0, top * 1.45);
    panel.set_labels(kAxisNames[axis], "estimate - truth (deg)", "test samples");
    panel.frame();
    panel.line({0, 0}, {0, top * 1.45}, {0.6, 0.6, 0.6}, 1.0, true);
    std::vector<plot::LegendEntry> legend;
    for (std::size_t i = 0; i < series.size(); ++i) {
      if (errors[i].empty()) continue;
      panel.steps(edges, counts[i], plot::series_colour(i));
      legend.push_back({series[i].label + " (MAE " + fixed(series[i].metrics.axes[a].angle_mae_deg, 3) + ")", plot::series_colour(i)});
    }
    panel.legend(legend);
  };
  const auto files = plot::write_figure(spec, draw, stem, o.formats);
  written.insert(written.end(), files.begin(), files.end());
}

void detection_figure(const std::vector<Series>& series, const fs::path& stem, const PlotOptions& o, std::vector<fs::path>& written) {
  plot::FigureSpec spec{"Axis called misaligned against the injected |angle| on it (95 % Wilson intervals; green: the aligned band)", 1, 3, 440, 360, {}};
  for (std::size_t i = 0; i < series.size(); ++i) spec.legend.push_back({series[i].label, plot::series_colour(i)});
  const auto draw = [&](Panel& panel, int axis) {
    double reach = 0.5;
    for (const auto& s : series)
      for (const auto& r : s.records) reach = std::max(reach, std::abs(r.truth.angles_deg[axis]));
    const double width = reach > 3 ? 0.5 : 0.25;
    const int bins = static_cast<int>(std::ceil(reach / width - 1e-9));
    panel.set_range(0, bins * width, 0, 100);
    panel.set_labels(kAxisNames[axis], "injected |angle| (deg)", "called misaligned (%)");
    panel.frame();
    double aligned = NAN;
    for (const auto& s : series)
      if (std::isfinite(s.aligned_max_deg)) aligned = s.aligned_max_deg;
    if (std::isfinite(aligned)) panel.shade_x(0, aligned, {0.2, 0.7, 0.3}, 0.12);
    for (std::size_t i = 0; i < series.size(); ++i) {
      std::vector<long> called(static_cast<std::size_t>(bins)), total(called.size());
      for (const auto& r : series[i].records) {
        const int b = std::min(bins - 1, static_cast<int>(std::abs(r.truth.angles_deg[axis]) / width));
        ++total[static_cast<std::size_t>(b)], called[static_cast<std::size_t>(b)] += r.prediction.axis_misaligned[static_cast<std::size_t>(axis)];
      }
      std::vector<double> xs, ys, low, high;
      for (std::size_t b = 0; b < called.size(); ++b) {
        if (total[b] == 0) continue;
        const Rate rate = wilson_rate(called[b], total[b]);
        xs.push_back((static_cast<double>(b) + 0.5) * width), ys.push_back(rate.percent), low.push_back(rate.low), high.push_back(rate.high);
      }
      panel.error_bars(xs, low, high, plot::series_colour(i));
      panel.line(xs, ys, plot::series_colour(i));
      panel.points(xs, ys, plot::series_colour(i));
    }
  };
  const auto files = plot::write_figure(spec, draw, stem, o.formats);
  written.insert(written.end(), files.begin(), files.end());
}

}  // namespace

const char* to_string(PlotFormat f) {
  switch (f) {
    case PlotFormat::Png: return "png";
    case PlotFormat::Svg: return "svg";
    case PlotFormat::Pdf: return "pdf";
  }
  return "?";
}

PlotFormat plot_format(const std::string& name) {
  for (const auto f : {PlotFormat::Png, PlotFormat::Svg, PlotFormat::Pdf})
    if (name == to_string(f)) return f;
  throw Error("plot format '" + name + "' is not one of: png, svg, pdf");
}

void PlotOptions::validate() const {
  if (formats.empty()) throw Error("formats: name at least one of png, svg, pdf");
  if (calibration_bins < 1) throw Error("calibration_bins: must be >= 1");
}

std::vector<fs::path> write_plots(const std::vector<fs::path>& paths, const fs::path& out_dir, const PlotOptions& options) {
  validate_in("plot", options);
  std::vector<Series> series;
  for (const auto& [label, dir] : variant_dirs(paths)) {
    Series s{label, read_predictions(dir / "predictions.csv"), {}, aligned_max_of(dir / "metrics.json")};
    if (s.records.empty()) throw Error((dir / "predictions.csv").string() + ": no test sample to plot");
    s.metrics = evaluate(s.records, options.calibration_bins);
    series.push_back(std::move(s));
  }
  // Labels of one run's variants lose the run's name they all share.
  const auto slash = series.front().label.find('/');
  const bool one_run = slash != std::string::npos && std::all_of(series.begin(), series.end(), [&](const Series& s) {
    return s.label.compare(0, slash + 1, series.front().label, 0, slash + 1) == 0;
  });
  if (one_run)
    for (auto& s : series) s.label = s.label.substr(slash + 1);
  fs::create_directories(out_dir);
  std::vector<fs::path> written;
  roc_figure(series, out_dir / "roc", options, written);
  reliability_figure(series, out_dir / "reliability", options, written);
  std::vector<Series> with_angles;
  std::copy_if(series.begin(), series.end(), std::back_inserter(with_angles), gives_angles);
  if (!with_angles.empty()) angle_error_figure(with_angles, out_dir / "angle_error", options, written);
  detection_figure(series, out_dir / "detection_vs_angle", options, written);
  return written;
}

}  // namespace flowcalib
