// flowcalib flow SRC DST --plugin NAME [--set k=v] --out FLOW: the scene flow between two
// point files, written as float32 x3 per source point (source -> target).
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flowcalib/config/config.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::cli {
namespace {

Matrix3X finite_points(const std::filesystem::path& file) {
  const auto cloud = read_point_file(file);
  if (cloud.size() == 0) throw Error(file.string() + ": no points");
  long bad = 0;
  for (Eigen::Index i = 0; i < cloud.size(); ++i) bad += !is_valid_point(cloud.points.col(i));
  if (bad > 0) throw Error(file.string() + ": " + std::to_string(bad) + " points with non-finite coordinates or beyond 100 km");
  return cloud.points;
}

struct FlowArgs {
  std::string source, target, plugin = "icp", out;
  std::vector<std::string> overrides;
};

void flow(const FlowArgs& a) {
  for (const auto* input : {&a.source, &a.target}) {
    std::error_code ec;
    if (std::filesystem::equivalent(a.out, *input, ec)) throw Error("flow: --out " + a.out + " is the input " + *input + "; give another file");
  }
  ConfigNode params = ConfigNode::map({"flowcalib flow --set", 0});
  for (const auto& o : a.overrides) apply_override(params, o);
  const auto& plugin = a.plugin;
  const auto& out = a.out;
  const PluginRegistry registry(PluginRegistry::default_search_path());
  const auto& d = registry.find(PluginKind::Flow, plugin);
  auto estimator = make_flow(d, Params(d.params, params, "flow.params"));
  const Matrix3X source = finite_points(a.source), target = finite_points(a.target);
  const auto t0 = std::chrono::steady_clock::now();
  const PairFlow result = estimator->estimate(source, target, {});
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (result.flow.cols() != source.cols() || !result.flow.allFinite())
    throw Error(plugin + ": returned a flow of the wrong size or with non-finite values");
  const Eigen::Matrix3Xf flow = result.flow.cast<float>();
  write_file_atomic(out, std::string(reinterpret_cast<const char*>(flow.data()), static_cast<std::size_t>(flow.size()) * sizeof(float)));
  std::cout << std::fixed << std::setprecision(1) << out << ": " << source.cols() << " source points, "
            << target.cols() << " target points, " << plugin << ", " << result.iterations << " iterations, " << ms
            << " ms; mean |flow| " << std::setprecision(4) << result.flow.colwise().norm().mean() << " m\n";
}

}  // namespace

void add_flow_command(CLI::App& app, Globals&) {
  auto a = std::make_shared<FlowArgs>();
  auto* cmd = app.add_subcommand("flow", "scene flow between two point files (.bin, .pcd.bin, .pcd), written as float32 x3 per "
                                         "source point");
  cmd->add_option("SRC", a->source, "the source cloud")->required();
  cmd->add_option("DST", a->target, "the target cloud")->required();
  cmd->add_option("--plugin", a->plugin, "a flow plugin (flowcalib plugins lists them), as flowcalib.flow in Python")->capture_default_str();
  cmd->add_option("--set", a->overrides, "a parameter of the plugin: key=value; repeatable")->type_name("KEY=VALUE")->allow_extra_args(false);
  cmd->add_option("--out", a->out, "the flow file")->required()->check(not_empty());
  cmd->callback([a] { flow(*a); });
}

}  // namespace flowcalib::cli
