// `flowcalib picture`: one synthetic sweep drawn from above and from the side (Cairo), in
// the vehicle frame, coloured by height; points the preprocessing would drop are grey.
#include <cairo.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::cli {
namespace {

void colour_by_height(cairo_t* cr, double z) {
  const double u = std::clamp((z + 0.5) / 6.0, 0.0, 1.0);  // ground blue-green, high red
  cairo_set_source_rgb(cr, u, 0.35 + 0.5 * (1 - std::abs(2 * u - 1)), 1 - u);
}

struct PictureArgs {
  std::string out;
  int seed = 1, sweep = 100;
};

void picture(const PictureArgs& a) {
  const auto& out = a.out;
  const int seed = a.seed, sweep = a.sweep;
  SyntheticOptions o;
  o.seed = static_cast<std::uint64_t>(seed), o.train_scenes = 1, o.test_scenes = 0;
  const SyntheticDataset data(o);
  const auto& scene = data.scenes()[0];
  if (sweep < 0 || static_cast<std::size_t>(sweep) >= scene.sweeps.size())
    throw Error("picture: --sweep " + std::to_string(sweep) + " is outside 0.." + std::to_string(scene.sweeps.size() - 1));
  PointCloud cloud = data.load_sweep(0, static_cast<std::size_t>(sweep));
  cloud.transform(scene.extrinsic);

  const int width = 1200, top_h = 1200, side_h = 300;
  const double range = 60.0, scale = width / (2 * range);
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, top_h + side_h);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 0.05, 0.05, 0.08);
  cairo_paint(cr);
  for (Eigen::Index i = 0; i < cloud.size(); ++i) {  // from above: x up the page, y to the left
    const Eigen::Vector3d p = cloud.points.col(i);
    if (p.head<2>().cwiseAbs().maxCoeff() > range) continue;
    colour_by_height(cr, p.z());
    cairo_rectangle(cr, width / 2.0 - p.y() * scale, top_h / 2.0 - p.x() * scale, 1.6, 1.6);
    cairo_fill(cr);
  }
  for (Eigen::Index i = 0; i < cloud.size(); ++i) {  // from the side: x to the right, z up
    const Eigen::Vector3d p = cloud.points.col(i);
    if (std::abs(p.x()) > range || std::abs(p.y()) > 15.0) continue;
    colour_by_height(cr, p.z());
    cairo_rectangle(cr, width / 2.0 + p.x() * scale, top_h + side_h - 40 - p.z() * 2 * scale, 1.4, 1.4);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
  cairo_move_to(cr, 10, 24);
  cairo_set_font_size(cr, 18);
  const std::string title = "synthetic sweep " + std::to_string(sweep) + " (seed " + std::to_string(seed) + "), " +
                            std::to_string(cloud.size()) + " points; above: 120 m x 120 m; below: side, |y| < 15 m, z x2";
  cairo_show_text(cr, title.c_str());
  cairo_destroy(cr);
  const auto status = cairo_surface_write_to_png(surface, out.c_str());
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) throw Error(out + ": cannot write the PNG");
  std::cout << out << ": " << cloud.size() << " points\n";
}

}  // namespace

void add_picture_command(CLI::App& app, Globals&) {
  auto a = std::make_shared<PictureArgs>();
  auto* cmd = app.add_subcommand("picture", "draw one synthetic sweep from above and from the side");
  cmd->add_option("--out", a->out, "the PNG file")->required()->check(not_empty());
  cmd->add_option("--seed", a->seed, "the world's seed")->capture_default_str();
  cmd->add_option("--sweep", a->sweep, "the sweep's index in the first scene")->capture_default_str();
  cmd->callback([a] { picture(*a); });
}

}  // namespace flowcalib::cli
