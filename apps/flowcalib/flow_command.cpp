// flowcalib flow SRC DST --plugin NAME [--set k=v] --out FLOW: the scene flow between two
// point files, written as float32 x3 per source point (source -> target).
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "flowcalib/config.hpp"
#include "flowcalib/error.hpp"
#include "flowcalib/point_files.hpp"
#include "flowcalib/registry.hpp"

namespace flowcalib::cli {
namespace {

Matrix3X finite_points(const std::filesystem::path& file) {
  const auto cloud = read_point_file(file);
  if (cloud.size() == 0) throw Error(file.string() + ": no points");
  const auto bad = (!cloud.points.array().isFinite()).colwise().any().count();
  if (bad > 0) throw Error(file.string() + ": " + std::to_string(bad) + " points with non-finite coordinates");
  return cloud.points;
}

}  // namespace

int flow(const Args& args) {
  std::vector<std::string> files;
  std::string plugin, out;
  ConfigNode params = ConfigNode::map({"flowcalib flow --set", 0});
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw Error(args[i] + ": expects a value");
      return args[++i];
    };
    if (args[i] == "--plugin") plugin = value();
    else if (args[i] == "--out") out = value();
    else if (args[i] == "--set") apply_override(params, value());
    else if (args[i].starts_with("-")) throw Error("flow: unknown option '" + args[i] + "'");
    else files.push_back(args[i]);
  }
  if (files.size() != 2 || plugin.empty() || out.empty())
    throw Error("usage: flowcalib flow SRC DST --plugin NAME [--set key=value ...] --out FLOW");
  const PluginRegistry registry(PluginRegistry::default_search_path());
  const auto& d = registry.find(PluginKind::Flow, plugin);
  auto estimator = make_flow(d, Params(d.params, params, "flow.params"));
  const Matrix3X source = finite_points(files[0]), target = finite_points(files[1]);
  const auto t0 = std::chrono::steady_clock::now();
  const PairFlow result = estimator->estimate(source, target, {});
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (result.flow.cols() != source.cols() || !result.flow.allFinite())
    throw Error(plugin + ": returned a flow of the wrong size or with non-finite values");
  const Eigen::Matrix3Xf flow = result.flow.cast<float>();
  const auto tmp = out + ".tmp";
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(flow.data()), static_cast<std::streamsize>(flow.size() * sizeof(float)));
    if (!file) throw Error(out + ": cannot write");
  }
  std::filesystem::rename(tmp, out);
  std::cout << std::fixed << std::setprecision(1) << out << ": " << source.cols() << " source points, "
            << target.cols() << " target points, " << plugin << ", " << result.iterations << " iterations, " << ms
            << " ms; mean |flow| " << std::setprecision(4) << result.flow.colwise().norm().mean() << " m\n";
  return 0;
}

}  // namespace flowcalib::cli
