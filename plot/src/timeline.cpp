// A detect folder's timeline drawn (plots.hpp): timeline.csv read back through the Fast C++
// CSV Parser, one figure per drive, one panel per axis.
#define CSV_IO_NO_THREAD
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"  // its error type copies file names with strncpy
#include <libfccp/csv.h>
#pragma GCC diagnostic pop

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "figure.hpp"
#include "flowcalib/config/params.hpp"
#include "flowcalib/config/scalars.hpp"
#include "flowcalib/plot/plots.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

constexpr plot::Colour kMisaligned = {0.839, 0.153, 0.157}, kAligned = {0.173, 0.627, 0.173}, kChange = {0.58, 0.40, 0.74};

struct AxisTrack {
  std::vector<double> estimate, low, high;  // NaN where the axis had no evidence yet
  std::vector<std::string> decision;
};

struct DriveTrack {
  std::string name;
  std::vector<double> time;
  std::array<AxisTrack, 3> axes;
  std::vector<std::pair<int, double>> changes;  // axis, the change point's time
};

// An empty cell (no estimate) as NaN; anything else a number, or an Error naming the line.
double cell_number(const std::string& cell, const std::string& where) {
  double v = NAN;
  if (!cell.empty() && !scalar_double(cell, v) && cell != "nan") throw Error(where + ": '" + cell + "' is not a number");
  return v;
}

// "roll@3.500 yaw@7.000": the change points detected at a keyframe.
void read_changes(const std::string& cell, const std::string& where, DriveTrack& d) {
  std::istringstream in(cell);
  for (std::string item; in >> item;) {
    const auto at = item.find('@');
    const auto axis = std::find(kAxisNames.begin(), kAxisNames.end(), item.substr(0, at == std::string::npos ? 0 : at));
    if (at == std::string::npos || axis == kAxisNames.end()) throw Error(where + ": change '" + item + "' is not AXIS@TIME");
    d.changes.emplace_back(static_cast<int>(axis - kAxisNames.begin()), cell_number(item.substr(at + 1), where));
  }
}

std::vector<DriveTrack> read_timeline(const fs::path& csv) {
  std::vector<DriveTrack> drives;
  try {
    io::CSVReader<22, io::trim_chars<>, io::double_quote_escape<',', '"'>> in(csv.string());
    in.read_header(io::ignore_no_column, "drive", "time", "roll_deg", "roll_low_deg", "roll_high_deg", "roll_p_misaligned",
                   "roll_decision", "roll_keyframes", "pitch_deg", "pitch_low_deg", "pitch_high_deg", "pitch_p_misaligned",
                   "pitch_decision", "pitch_keyframes", "yaw_deg", "yaw_low_deg", "yaw_high_deg", "yaw_p_misaligned",
                   "yaw_decision", "yaw_keyframes", "decision", "change");
    std::string drive, time, est[3], low[3], high[3], p[3], decision[3], keyframes[3], overall, change;
    while (in.read_row(drive, time, est[0], low[0], high[0], p[0], decision[0], keyframes[0], est[1], low[1], high[1], p[1],
                       decision[1], keyframes[1], est[2], low[2], high[2], p[2], decision[2], keyframes[2], overall, change)) {
      const std::string where = csv.string() + ":" + std::to_string(in.get_file_line());
      if (drives.empty() || drives.back().name != drive) drives.push_back({drive, {}, {}, {}});
      auto& d = drives.back();
      d.time.push_back(cell_number(time, where));
      for (std::size_t a = 0; a < 3; ++a) {
        d.axes[a].estimate.push_back(cell_number(est[a], where));
        d.axes[a].low.push_back(cell_number(low[a], where));
        d.axes[a].high.push_back(cell_number(high[a], where));
        d.axes[a].decision.push_back(decision[a]);
      }
      read_changes(change, where, d);
    }
  } catch (const io::error::base& e) {
    throw Error(csv.string() + ": " + e.what());
  }
  if (drives.empty()) throw Error(csv.string() + ": no keyframe to plot");
  return drives;
}

// The threshold of P(|angle| > t) from verdict.json, to draw the zone's middle.
double threshold_of(const fs::path& verdict_json) {
  std::ifstream in(verdict_json);
  const auto doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded()) throw Error(verdict_json.string() + ": not readable JSON");
  const auto drives = doc.value("drives", nlohmann::json::array());
  return drives.empty() ? 0.45 : drives.front().value("p_threshold_deg", 0.45);
}

void draw_axis(plot::Panel& panel, const DriveTrack& d, std::size_t a, double threshold) {
  const auto& t = d.axes[a];
  double y0 = -threshold - 0.1, y1 = threshold + 0.1;
  for (std::size_t k = 0; k < d.time.size(); ++k)
    if (std::isfinite(t.low[k]) && std::isfinite(t.high[k])) y0 = std::min(y0, t.low[k]), y1 = std::max(y1, t.high[k]);
  const double pad = 0.08 * (y1 - y0), end = d.time.back() + (d.time.size() > 1 ? d.time[1] - d.time[0] : 0.5);
  panel.set_range(0, end, y0 - pad, y1 + pad);
  panel.set_labels(kAxisNames[a], "time driven (s)", "angle (deg)");
  panel.frame();
  for (std::size_t k = 0; k < d.time.size(); ++k) {
    const double next = k + 1 < d.time.size() ? d.time[k + 1] : end;
    if (t.decision[k] == "misaligned") panel.shade_x(d.time[k], next, kMisaligned, 0.15);
    if (t.decision[k] == "aligned") panel.shade_x(d.time[k], next, kAligned, 0.15);
  }
  const plot::Colour grey = {0.55, 0.55, 0.55}, colour = plot::series_colour(0);
  for (const double y : {-threshold, threshold}) panel.line({0, end}, {y, y}, grey, 1.0, true);
  panel.line(d.time, t.low, colour, 1.0, true);
  panel.line(d.time, t.high, colour, 1.0, true);
  panel.line(d.time, t.estimate, colour, 2.0);
  for (const auto& [axis, when] : d.changes)
    if (static_cast<std::size_t>(axis) == a) panel.line({when, when}, {y0 - pad, y1 + pad}, kChange, 1.5, true);
  if (std::none_of(t.estimate.begin(), t.estimate.end(), [](double v) { return std::isfinite(v); })) panel.note("unobservable throughout");
}

}  // namespace

bool is_detect_folder(const fs::path& dir) { return fs::is_regular_file(dir / "timeline.csv") && fs::is_regular_file(dir / "verdict.json"); }

std::vector<fs::path> write_timeline_plots(const fs::path& detect_out, const fs::path& out_dir, const PlotOptions& options) {
  validate_in("plot", options);
  const auto drives = read_timeline(detect_out / "timeline.csv");
  const double threshold = threshold_of(detect_out / "verdict.json");
  fs::create_directories(out_dir);
  std::vector<fs::path> written;
  for (std::size_t i = 0; i < drives.size(); ++i) {
    const auto& d = drives[i];
    const plot::Colour blue = plot::series_colour(0);
    const plot::FigureSpec spec{"flowcalib detect: " + d.name, 3, 1, 880, 220,
                                {{"estimate", blue}, {"95 % interval", blue, true}, {"|angle| = " + format_number(threshold, 2) + " deg", {0.55, 0.55, 0.55}, true},
                                 {"decided misaligned", kMisaligned}, {"decided aligned", kAligned}, {"change point", kChange, true}}};
    const auto stem = out_dir / (drives.size() == 1 ? std::string("timeline") : "timeline_" + std::to_string(i + 1));
    const auto files = plot::write_figure(spec, [&](plot::Panel& panel, int a) { draw_axis(panel, d, static_cast<std::size_t>(a), threshold); },
                                          stem, options.formats);
    written.insert(written.end(), files.begin(), files.end());
  }
  return written;
}

}  // namespace flowcalib
