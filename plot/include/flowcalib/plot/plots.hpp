#pragma once
// The pictures of a run (README: plots): ROC curves, global and per axis, with AUC; a
// reliability diagram with ECE; angle-error histograms per axis where the detector gives
// angles; the detection rate against the injected |angle| per axis. Every variant of a run
// is overlaid in each figure. Drawn with Cairo, as PNG, SVG or PDF.
#include <filesystem>
#include <string>
#include <vector>

#include "flowcalib/eval/metrics.hpp"

namespace flowcalib {

enum class PlotFormat { Png, Svg, Pdf };
const char* to_string(PlotFormat f);
PlotFormat plot_format(const std::string& name);  // "png", "svg", "pdf"; an Error naming the others

// A variant's test predictions read back from its predictions.csv (RFC 4180, the runner's
// columns; "nan" where a value is none); an Error names the file and the line.
std::vector<EvalRecord> read_predictions(const std::filesystem::path& csv);

struct PlotOptions {
  std::vector<PlotFormat> formats = {PlotFormat::Png, PlotFormat::Svg};
  int calibration_bins = 10;  // the reliability diagram's, as evaluation.calibration_bins
  void validate() const;      // an Error "KEY: what is wrong" for the first broken constraint
};

// The figures of the run or variant folders in `paths` (as `compare` takes them), written to
// `out_dir`: roc, reliability, angle_error (when a variant gives angles), detection_vs_angle,
// each in every format. The files written.
std::vector<std::filesystem::path> write_plots(const std::vector<std::filesystem::path>& paths, const std::filesystem::path& out_dir,
                                               const PlotOptions& options = {});

// A `flowcalib detect` output folder (timeline.csv and verdict.json in it).
bool is_detect_folder(const std::filesystem::path& dir);

// detect's timeline: per drive one figure, `timeline` (`timeline_K` for the K-th of several),
// per axis a panel of the estimate and its 95 % interval over the drive, shaded where the axis
// stood decided misaligned (red) or aligned (green), the threshold of P(|angle| > t) dashed,
// change points as vertical lines; a line breaks where an axis had no estimate. The files written.
std::vector<std::filesystem::path> write_timeline_plots(const std::filesystem::path& detect_out, const std::filesystem::path& out_dir,
                                                        const PlotOptions& options = {});

}  // namespace flowcalib
