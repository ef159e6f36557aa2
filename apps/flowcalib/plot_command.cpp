// `flowcalib plot RUN_DIR... [--out DIR] [--format png,svg]`: a run's figures, or a detect folder's timeline (plots.hpp).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flowcalib/plot/plots.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::cli {

void add_plot_command(CLI::App& app, Globals& g) {
  struct PlotArgs {
    std::vector<std::filesystem::path> runs;
    std::filesystem::path out;
    std::vector<std::string> formats = {"png", "svg"};
    int bins = 10;
  };
  auto a = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand("plot", "draw a run's figures (ROC curves with AUC, a reliability diagram with ECE, angle-error "
                                         "histograms, detection against the injected |angle|; variants overlaid), or a detect "
                                         "folder's timeline (per axis the estimate and its interval over the drive, decisions, change points)");
  cmd->add_option("RUN_DIR", a->runs, "run folders or variant folders, or one detect --out folder")->required();
  cmd->add_option("--out", a->out, "where the figures go (default RUN_DIR/plots for one run folder)")->check(not_empty());
  cmd->add_option("--format", a->formats, "png, svg, pdf")->delimiter(',')->capture_default_str();
  cmd->add_option("--bins", a->bins, "bins of the reliability diagram")->capture_default_str()->check(CLI::Range(1, 1 << 20));
  cmd->callback([a, &g] {
    if (a->out.empty() && a->runs.size() > 1) throw Error("plot: give --out DIR for the figures of several runs");
    PlotOptions options;
    options.formats.clear();
    for (const auto& f : a->formats) options.formats.push_back(plot_format(f));
    options.calibration_bins = a->bins;
    const auto out = a->out.empty() ? a->runs.front() / "plots" : a->out;
    const bool timeline = is_detect_folder(a->runs.front());
    if (timeline && a->runs.size() > 1) throw Error("plot: a detect folder's timeline is drawn alone; name one");
    const auto files = timeline ? write_timeline_plots(a->runs.front(), out, options) : write_plots(a->runs, out, options);
    for (const auto& f : files) std::cout << f.string() << "\n";
    g.note("plot: " + std::to_string(files.size()) + " files in " + out.string());
  });
}

}  // namespace flowcalib::cli
