#include "commands.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <iostream>

#include "flowcalib/atomic_file.hpp"
#include "flowcalib/error.hpp"
#include "flowcalib/injection.hpp"
#include "flowcalib/nuscenes_writer.hpp"
#include "flowcalib/run_status.hpp"
#include "flowcalib/runner.hpp"
#include "flowcalib/synthetic_world.hpp"

namespace flowcalib::cli {
namespace {

RunRequest parse_request(const Args& args, bool allow_run_options) {
  RunRequest r;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto& a = args[i];
    const auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw Error(a + ": expects a value");
      return args[++i];
    };
    if (a == "--set") r.overrides.push_back(value());
    else if (a.starts_with("--set=")) r.overrides.push_back(a.substr(6));
    else if (allow_run_options && a == "--out") r.out_dir = value();
    else if (allow_run_options && a == "--variant") r.variant = value();
    else if (allow_run_options && a == "--shard") r.shard = Shard::parse(value());
    else if (a.starts_with("-")) throw Error("unknown option '" + a + "'");
    else if (r.file.empty()) r.file = a;
    else throw Error("unexpected argument '" + a + "'");
  }
  if (r.file.empty()) throw Error("an experiment file is required");
  return r;
}

std::string param_line(const ParamSpec& p) {
  std::string line = "  " + p.name + " (" + to_string(p.type) + ", default " + p.default_value + ")";
  if (!p.choices.empty()) {
    line += " one of:";
    for (const auto& c : p.choices) line += " " + c;
  }
  return line + "\n      " + p.doc + "\n";
}

}  // namespace

int int_flag(const std::string& flag, const std::string& text) {
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) throw Error(flag + ": '" + text + "' is not an integer");
  return value;
}

RunRequest parse_run_request(const Args& args) { return parse_request(args, true); }

Eigen::Vector3d parse_angles(const std::string& flag, const std::string& text) {
  Eigen::Vector3d v;
  std::stringstream in(text);
  std::string part;
  int n = 0;
  for (; std::getline(in, part, ','); ++n) {
    std::size_t used = 0;
    double x = NAN;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (n >= 3 || used == 0 || used != part.size() || !std::isfinite(x))
      throw Error(flag + ": '" + text + "': expected roll,pitch,yaw in degrees, three numbers");
    v[n] = x;
  }
  if (n != 3) throw Error(flag + ": '" + text + "': expected roll,pitch,yaw in degrees, three numbers");
  return v;
}

int run(const Args& args) {
  run_experiment(parse_request(args, true));
  return 0;
}

int status(const Args& args) {
  if (args.size() != 1) throw Error("usage: flowcalib status RUN_DIR");
  std::cout << run_status(args[0]);
  return 0;
}

int validate(const Args& args) {
  const auto request = parse_request(args, false);
  const auto experiments = load_experiment(request);
  std::cout << request.file.string() << ": valid; " << experiments.size() << " variant(s):";
  for (const auto& e : experiments) std::cout << " " << e.variant;
  std::cout << "\n";
  for (const auto& e : experiments)
    for (const auto& note : e.notes) std::cout << "  " << e.variant << ": " << note << "\n";
  return 0;
}

int synth(const Args& args) {
  std::string out;
  Eigen::Vector3d misalign = Eigen::Vector3d::Zero();
  ConfigNode dataset = ConfigNode::map({"flowcalib synth", 0});
  dataset.child("source") = ConfigNode::scalar("synthetic");
  dataset.child("test_scenes") = ConfigNode::scalar("0");
  const std::vector<std::pair<std::string, std::string>> flags = {
      {"--scenes", "train_scenes"}, {"--seconds", "seconds"}, {"--seed", "seed"}};
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw Error(args[i] + ": expects a value");
      return args[++i];
    };
    const auto flag = std::find_if(flags.begin(), flags.end(), [&](const auto& f) { return f.first == args[i]; });
    if (args[i] == "--out") out = value();
    else if (args[i] == "--misalign") misalign = parse_angles("--misalign", value());
    else if (flag != flags.end()) dataset.child(flag->second) = ConfigNode::scalar(value(), {args[i], 0});
    else if (args[i] == "--set") apply_override(dataset, value());
    else throw Error("synth: unknown argument '" + args[i] + "' (--out DIR --scenes N --seconds S --seed K --misalign R,P,Y --set key=value)");
  }
  if (out.empty()) throw Error("synth: --out DIR is required");
  const Params params(dataset_param_specs("synthetic"), dataset, "dataset");
  const auto data = make_synthetic_dataset(params);
  SampleTruth error;
  error.angles_deg = misalign;
  const auto stats = write_nuscenes(*data, out, "v1.0-synthetic", "LIDAR_TOP", injection_transform(error, {}));
  std::cout << out << ": " << stats.scenes << " scenes, " << stats.keyframes << " keyframes, " << stats.sweeps
            << " sweeps, " << stats.annotations << " annotations, " << stats.points << " points (v1.0-synthetic)\n";
  return 0;
}

int compare(const Args& args) {
  std::vector<std::filesystem::path> runs;
  std::filesystem::path out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--out") {
      if (i + 1 >= args.size()) throw Error("--out: expects a folder");
      out = args[++i];
    } else if (args[i].starts_with("-")) {
      throw Error("compare: unknown option '" + args[i] + "' (compare RUN_DIR... [--out DIR])");
    } else {
      runs.emplace_back(args[i]);
    }
  }
  if (runs.empty()) throw Error("compare: give at least one run folder (compare RUN_DIR... [--out DIR])");
  const std::vector<Table> table = {comparison_table(collect_runs(runs))};
  std::cout << to_markdown(table);
  if (!out.empty()) {
    std::filesystem::create_directories(out);
    write_file_atomic(out / "comparison.md", to_markdown(table));
    write_file_atomic(out / "comparison.csv", to_csv(table));
    write_file_atomic(out / "comparison.tex", to_latex(table));
    std::cerr << "compare: " << table.front().header.size() - 1 << " columns written to " << (out / "comparison.{md,csv,tex}").string() << "\n";
  }
  return 0;
}

int sections(const Args& args) {
  if (!args.empty()) throw Error("usage: flowcalib sections");
  for (const auto& [name, specs] : core_sections()) {
    std::cout << name << ":\n";
    for (const auto& spec : specs) std::cout << param_line(spec);
  }
  return 0;
}

int plugins(const Args& args) {
  const PluginRegistry registry(PluginRegistry::default_search_path());
  if (args.empty()) {
    for (const auto* p : registry.plugins())
      std::cout << to_string(p->kind) << "\t" << p->name << "\t" << p->description << "\n";
    for (const auto& problem : registry.problems()) std::cerr << "flowcalib: warning: " << problem << "\n";
    return registry.problems().empty() ? 0 : 1;
  }
  if (args[0] != "describe" || args.size() != 2) throw Error("usage: flowcalib plugins [describe NAME]");
  for (const auto* p : registry.plugins())
    if (p->name == args[1]) {
      std::cout << p->name << " (" << to_string(p->kind) << " plugin, " << registry.library_of(*p).string() << ")\n"
                << p->description << "\nparameters:\n";
      for (const auto& spec : p->params) std::cout << param_line(spec);
      if (p->params.empty()) std::cout << "  (none)\n";
      return 0;
    }
  std::vector<std::string> known;
  for (const auto* p : registry.plugins()) known.push_back(p->name);
  throw Error("unknown plugin '" + args[1] + "'; available: " + (known.empty() ? "none" : join(known)));
}

}  // namespace flowcalib::cli
