#pragma once
// A small plotting toolkit on Cairo: a figure of panels in a grid, each with axes, ticks,
// labels, a legend, lines, steps and error bars, written as PNG, SVG or PDF from one
// drawing. Private to the plot library.
#include <cairo.h>

#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "flowcalib/plot/plots.hpp"

namespace flowcalib::plot {

using Colour = std::array<double, 3>;
// The i-th colour of a palette that stays apart for up to ten series (Tableau 10).
Colour series_colour(std::size_t i);

struct LegendEntry {
  std::string label;
  Colour colour;
  bool dashed = false;
};

// One panel's data space mapped onto its pixel box.
class Panel {
 public:
  Panel(cairo_t* cr, double x, double y, double width, double height);
  void set_range(double x0, double x1, double y0, double y1);
  void set_labels(std::string title, std::string x_label, std::string y_label);
  void frame();  // background, grid, ticks, labels, title
  void line(const std::vector<double>& xs, const std::vector<double>& ys, const Colour& c, double width = 2.0, bool dashed = false);
  void points(const std::vector<double>& xs, const std::vector<double>& ys, const Colour& c, double radius = 3.5);
  // Vertical error bars from `low` to `high` at each x.
  void error_bars(const std::vector<double>& xs, const std::vector<double>& low, const std::vector<double>& high, const Colour& c);
  // A histogram outline: `counts[i]` over [edges[i], edges[i+1]).
  void steps(const std::vector<double>& edges, const std::vector<double>& counts, const Colour& c);
  void shade_x(double x0, double x1, const Colour& c, double alpha);  // a vertical band
  // In the corner that covers the fewest of the points drawn so far.
  void legend(const std::vector<LegendEntry>& entries);
  void note(const std::string& text);  // a grey line under the title, inside the panel

 private:
  [[nodiscard]] double px(double x) const;
  [[nodiscard]] double py(double y) const;
  void text(const std::string& s, double x, double y, double size, double align_x, double align_y, bool vertical = false);
  void remember(double x, double y);  // a drawn point, in pixels, for the legend's placement
  cairo_t* cr_;
  double left_, top_, width_, height_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  std::string title_, x_label_, y_label_;
  std::vector<std::array<double, 2>> drawn_;
};

// A figure of rows x cols panels with a title; `draw` fills panel (row, col).
struct FigureSpec {
  std::string title;
  int rows = 1, cols = 1;
  int panel_width = 440, panel_height = 360;
  std::vector<LegendEntry> legend;  // one for every panel, in a row under the title
};
using DrawPanels = std::function<void(Panel& panel, int index)>;

// Draws the figure once per format, to `stem` + ".png" / ".svg" / ".pdf", each written
// whole or not at all; the files written.
std::vector<std::filesystem::path> write_figure(const FigureSpec& spec, const DrawPanels& draw, const std::filesystem::path& stem,
                                                const std::vector<PlotFormat>& formats);

}  // namespace flowcalib::plot
