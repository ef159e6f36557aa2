#include "figure.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "flowcalib/util/error.hpp"

namespace flowcalib::plot {
namespace {

constexpr double kMarginLeft = 62, kMarginRight = 16, kMarginTop = 34, kMarginBottom = 48, kTitleHeight = 40, kLegendRow = 22;

// Ticks 1, 2 or 5 times a power of ten apart, about five over the range.
std::vector<double> ticks(double lo, double hi) {
  const double raw = (hi - lo) / 5;
  if (!std::isfinite(raw) || !(raw > 0)) return {};  // an infinite step would never pass hi
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= raw) {
      step = m * power;
      break;
    }
  std::vector<double> out;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step) out.push_back(std::abs(t) < 1e-12 * step ? 0 : t);
  return out;
}

std::string tick_label(double v, double spacing) {
  const int digits = spacing >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(spacing) - 1e-9));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The figure's legend: its entries in a row from the left, under the title.
void figure_legend(cairo_t* cr, const std::vector<LegendEntry>& entries, double y) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  double x = 16;
  for (const auto& e : entries) {
    cairo_set_source_rgb(cr, e.colour[0], e.colour[1], e.colour[2]);
    cairo_set_line_width(cr, 2.5);
    cairo_move_to(cr, x, y - 4), cairo_line_to(cr, x + 24, y - 4);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_move_to(cr, x + 30, y);
    cairo_show_text(cr, e.label.c_str());
    cairo_text_extents_t ext;
    cairo_text_extents(cr, e.label.c_str(), &ext);
    x += 30 + ext.x_advance + 24;
  }
}

}  // namespace

Colour series_colour(std::size_t i) {
  static const std::array<Colour, 10> palette = {{{0.122, 0.467, 0.706}, {1.000, 0.498, 0.055}, {0.173, 0.627, 0.173},
                                                  {0.839, 0.153, 0.157}, {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294},
                                                  {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498}, {0.737, 0.741, 0.133},
                                                  {0.090, 0.745, 0.812}}};
  return palette[i % palette.size()];
}

Panel::Panel(cairo_t* cr, double x, double y, double width, double height)
    : cr_(cr), left_(x + kMarginLeft), top_(y + kMarginTop), width_(width - kMarginLeft - kMarginRight),
      height_(height - kMarginTop - kMarginBottom) {}

void Panel::set_range(double x0, double x1, double y0, double y1) {
  x0_ = x0, x1_ = x1 > x0 ? x1 : x0 + 1, y0_ = y0, y1_ = y1 > y0 ? y1 : y0 + 1;
}

void Panel::set_labels(std::string title, std::string x_label, std::string y_label) {
  title_ = std::move(title), x_label_ = std::move(x_label), y_label_ = std::move(y_label);
}

double Panel::px(double x) const { return left_ + (x - x0_) / (x1_ - x0_) * width_; }
double Panel::py(double y) const { return top_ + height_ - (y - y0_) / (y1_ - y0_) * height_; }

void Panel::text(const std::string& s, double x, double y, double size, double align_x, double align_y, bool vertical) {
  cairo_save(cr_);
  cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr_, s.c_str(), &e);
  cairo_translate(cr_, x, y);
  if (vertical) cairo_rotate(cr_, -M_PI / 2);
  cairo_move_to(cr_, -align_x * e.width - e.x_bearing, align_y * e.height);
  cairo_show_text(cr_, s.c_str());
  cairo_restore(cr_);
}

void Panel::frame() {
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_rectangle(cr_, left_, top_, width_, height_);
  cairo_fill(cr_);
  cairo_set_line_width(cr_, 1);
  const auto xt = ticks(x0_, x1_), yt = ticks(y0_, y1_);
  cairo_set_source_rgb(cr_, 0.9, 0.9, 0.9);
  for (const double t : xt) cairo_move_to(cr_, px(t), top_), cairo_line_to(cr_, px(t), top_ + height_);
  for (const double t : yt) cairo_move_to(cr_, left_, py(t)), cairo_line_to(cr_, left_ + width_, py(t));
  cairo_stroke(cr_);
  cairo_set_source_rgb(cr_, 0.2, 0.2, 0.2);
  cairo_rectangle(cr_, left_, top_, width_, height_);
  cairo_stroke(cr_);
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1, ys = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (const double t : xt) {
    cairo_move_to(cr_, px(t), top_ + height_), cairo_line_to(cr_, px(t), top_ + height_ + 4);
    text(tick_label(t, xs), px(t), top_ + height_ + 7, 11, 0.5, 1.0);
  }
  for (const double t : yt) {
    cairo_move_to(cr_, left_ - 4, py(t)), cairo_line_to(cr_, left_, py(t));
    text(tick_label(t, ys), left_ - 7, py(t), 11, 1.0, 0.5);
  }
  cairo_stroke(cr_);
  text(x_label_, left_ + width_ / 2, top_ + height_ + 26, 12, 0.5, 1.0);
  text(y_label_, left_ - 46, top_ + height_ / 2, 12, 0.5, 0.0, true);
  text(title_, left_ + width_ / 2, top_ - 10, 14, 0.5, 0.0);
}

void Panel::remember(double x, double y) {
  if (x >= left_ && x <= left_ + width_ && y >= top_ && y <= top_ + height_) drawn_.push_back({x, y});
}

void Panel::line(const std::vector<double>& xs, const std::vector<double>& ys, const Colour& c, double width, bool dashed) {
  cairo_save(cr_);
  cairo_rectangle(cr_, left_, top_, width_, height_);
  cairo_clip(cr_);
  cairo_set_source_rgb(cr_, c[0], c[1], c[2]);
  cairo_set_line_width(cr_, width);
  const double dash[] = {6, 4};
  cairo_set_dash(cr_, dash, dashed ? 2 : 0, 0);
  bool pen_down = false;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) {
      pen_down = false;
      continue;
    }
    if (pen_down) {  // the segment, every few pixels, as points the legend should not hide
      const double x0 = px(xs[i - 1]), y0 = py(ys[i - 1]), x1 = px(xs[i]), y1 = py(ys[i]);
      const int steps = 1 + static_cast<int>(std::hypot(x1 - x0, y1 - y0) / 6);
      for (int k = 1; k <= steps; ++k) remember(x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps);
    } else {
      remember(px(xs[i]), py(ys[i]));
    }
    pen_down ? cairo_line_to(cr_, px(xs[i]), py(ys[i])) : cairo_move_to(cr_, px(xs[i]), py(ys[i]));
    pen_down = true;
  }
  cairo_stroke(cr_);
  cairo_restore(cr_);
}

void Panel::points(const std::vector<double>& xs, const std::vector<double>& ys, const Colour& c, double radius) {
  cairo_set_source_rgb(cr_, c[0], c[1], c[2]);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
    cairo_new_sub_path(cr_);
    cairo_arc(cr_, px(xs[i]), py(ys[i]), radius, 0, 2 * M_PI);
    remember(px(xs[i]), py(ys[i]));
  }
  cairo_fill(cr_);
}

void Panel::error_bars(const std::vector<double>& xs, const std::vector<double>& low, const std::vector<double>& high, const Colour& c) {
  cairo_set_source_rgb(cr_, c[0], c[1], c[2]);
  cairo_set_line_width(cr_, 1.2);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (!std::isfinite(low[i]) || !std::isfinite(high[i])) continue;
    const double x = px(xs[i]);
    for (double y = py(high[i]); y <= py(low[i]); y += 6) remember(x, y);
    cairo_move_to(cr_, x, py(low[i])), cairo_line_to(cr_, x, py(high[i]));
    cairo_move_to(cr_, x - 3, py(low[i])), cairo_line_to(cr_, x + 3, py(low[i]));
    cairo_move_to(cr_, x - 3, py(high[i])), cairo_line_to(cr_, x + 3, py(high[i]));
  }
  cairo_stroke(cr_);
}

void Panel::steps(const std::vector<double>& edges, const std::vector<double>& counts, const Colour& c) {
  std::vector<double> xs, ys;
  xs.push_back(edges.front()), ys.push_back(0);
  for (std::size_t i = 0; i < counts.size(); ++i) {
    xs.push_back(edges[i]), ys.push_back(counts[i]);
    xs.push_back(edges[i + 1]), ys.push_back(counts[i]);
  }
  xs.push_back(edges.back()), ys.push_back(0);
  line(xs, ys, c, 1.8);
}

void Panel::shade_x(double x0, double x1, const Colour& c, double alpha) {
  cairo_set_source_rgba(cr_, c[0], c[1], c[2], alpha);
  const double a = std::max(px(x0), left_), b = std::min(px(x1), left_ + width_);
  if (b > a) cairo_rectangle(cr_, a, top_, b - a, height_), cairo_fill(cr_);
}

void Panel::legend(const std::vector<LegendEntry>& entries) {
  if (entries.empty()) return;
  cairo_set_font_size(cr_, 11);
  double widest = 0;
  for (const auto& e : entries) {
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, e.label.c_str(), &ext);
    widest = std::max(widest, ext.x_advance);
  }
  const double row = 16, w = widest + 40, h = row * static_cast<double>(entries.size()) + 8;
  double x = 0, y = 0;
  long fewest = -1;
  for (const auto& corner : {std::pair{left_ + width_ - w - 8, top_ + height_ - h - 8}, std::pair{left_ + 8, top_ + 8},
                             std::pair{left_ + width_ - w - 8, top_ + 8}, std::pair{left_ + 8, top_ + height_ - h - 8}}) {
    const auto [cx, cy] = corner;  // plain locals: clang 14 cannot capture a structured binding
    const long covered = std::count_if(drawn_.begin(), drawn_.end(), [&, cx = cx, cy = cy](const auto& p) {
      return p[0] >= cx - 4 && p[0] <= cx + w + 4 && p[1] >= cy - 4 && p[1] <= cy + h + 4;
    });
    if (fewest < 0 || covered < fewest) fewest = covered, x = cx, y = cy;
  }
  cairo_set_source_rgba(cr_, 1, 1, 1, 0.85);
  cairo_rectangle(cr_, x, y, w, h);
  cairo_fill_preserve(cr_);
  cairo_set_source_rgb(cr_, 0.7, 0.7, 0.7);
  cairo_set_line_width(cr_, 0.8);
  cairo_stroke(cr_);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double yy = y + 4 + row * (static_cast<double>(i) + 0.5);
    const auto& c = entries[i].colour;
    cairo_set_source_rgb(cr_, c[0], c[1], c[2]);
    cairo_set_line_width(cr_, 2.2);
    const double dash[] = {5, 3};
    cairo_set_dash(cr_, dash, entries[i].dashed ? 2 : 0, 0);
    cairo_move_to(cr_, x + 6, yy), cairo_line_to(cr_, x + 28, yy);
    cairo_stroke(cr_);
    cairo_set_dash(cr_, dash, 0, 0);
    cairo_set_source_rgb(cr_, 0.1, 0.1, 0.1);
    text(entries[i].label, x + 34, yy, 11, 0.0, 0.35);
  }
}

void Panel::note(const std::string& s) {
  cairo_set_source_rgb(cr_, 0.4, 0.4, 0.4);
  text(s, left_ + width_ / 2, top_ + height_ / 2, 12, 0.5, 0.5);
}

std::vector<std::filesystem::path> write_figure(const FigureSpec& spec, const DrawPanels& draw, const std::filesystem::path& stem,
                                                const std::vector<PlotFormat>& formats) {
  const double header = kTitleHeight + (spec.legend.empty() ? 0 : kLegendRow);
  const double width = spec.cols * spec.panel_width, height = spec.rows * spec.panel_height + header;
  std::vector<std::filesystem::path> written;
  for (const auto format : formats) {
    const auto file = std::filesystem::path(stem.string() + "." + to_string(format));
    const auto tmp = std::filesystem::path(file.string() + ".tmp");
    cairo_surface_t* surface = format == PlotFormat::Png   ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(width), static_cast<int>(height))
                               : format == PlotFormat::Svg ? cairo_svg_surface_create(tmp.c_str(), width, height)
                                                       : cairo_pdf_surface_create(tmp.c_str(), width, height);
    cairo_t* cr = cairo_create(surface);
    cairo_set_source_rgb(cr, 0.97, 0.97, 0.97);
    cairo_paint(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 16);
    cairo_move_to(cr, 14, 26);
    cairo_show_text(cr, spec.title.c_str());
    figure_legend(cr, spec.legend, kTitleHeight + 8);
    for (int i = 0; i < spec.rows * spec.cols; ++i) {
      Panel panel(cr, (i % spec.cols) * spec.panel_width, header + (i / spec.cols) * spec.panel_height, spec.panel_width,
                  spec.panel_height);
      cairo_save(cr);
      draw(panel, i);
      cairo_restore(cr);
    }
    cairo_destroy(cr);
    cairo_surface_flush(surface);
    const auto status = format == PlotFormat::Png ? cairo_surface_write_to_png(surface, tmp.c_str()) : cairo_surface_status(surface);
    cairo_surface_finish(surface);
    const auto finished = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (status != CAIRO_STATUS_SUCCESS || finished != CAIRO_STATUS_SUCCESS) {
      std::filesystem::remove(tmp);
      throw Error(file.string() + ": cannot write (" + cairo_status_to_string(status != CAIRO_STATUS_SUCCESS ? status : finished) + ")");
    }
    std::filesystem::rename(tmp, file);
    written.push_back(file);
  }
  return written;
}

}  // namespace flowcalib::plot
