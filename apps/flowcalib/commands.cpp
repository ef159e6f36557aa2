#include "commands.hpp"
#include "param_json.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <iostream>
#include <memory>
#include <tuple>

#include <nlohmann/json.hpp>

#include "flowcalib/config/scalars.hpp"
#include "flowcalib/data/nuscenes_writer.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/pipeline/run_status.hpp"
#include "flowcalib/runner/provenance.hpp"
#include "flowcalib/runner/runner.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib::cli {
namespace {

std::string param_line(const ParamSpec& p) {
  std::string line = "  " + p.name + " (" + to_string(p.type) + ", default " + p.default_value + ")";
  if (!p.choices.empty()) {
    line += " one of:";
    for (const auto& c : p.choices) line += " " + c;
  }
  return line + "\n      " + p.doc + "\n";
}

void describe(const PluginDescriptor& p, const std::filesystem::path& library) {
  std::cout << p.name << " (" << to_string(p.kind) << " plugin, " << library.string() << ")\n" << p.description << "\nparameters:\n";
  for (const auto& spec : p.params) std::cout << param_line(spec);
  if (p.params.empty()) std::cout << "  (none)\n";
}

nlohmann::ordered_json plugin_json(const PluginDescriptor& p, const std::filesystem::path& library) {
  auto params = nlohmann::ordered_json::array();
  for (const auto& spec : p.params) params.push_back(param_json(spec));
  return {{"name", p.name}, {"kind", to_string(p.kind)}, {"library", library.string()}, {"description", p.description}, {"params", params}};
}

}  // namespace

void Globals::note(const std::string& line) const {
  if (verbosity() != Verbosity::Quiet) std::cerr << line << "\n";
}

void add_experiment_options(CLI::App& command, RunRequest& r, bool run_options) {
  command.add_option("FILE", r.file, "the experiment file (YAML); - reads it from standard input")->required();
  command.add_option("--set", r.overrides, "override a key of the file: key.path=value (YAML value); repeatable")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  command.add_option("--sweep", r.sweeps,
                     "a grid of variants: key.path=a,b,c makes one variant per value (and per combination when "
                     "repeated), named after the values; repeatable")
      ->type_name("KEY=A,B,...")
      ->allow_extra_args(false);
  if (!run_options) return;
  command.add_option("--out", r.out_dir, "the run folder (default runs/NAME)")->check(not_empty());
  command.add_option_function<std::string>("--variant", [&r](const std::string& v) { r.variant = v; }, "run only this variant");
  command.add_option_function<std::string>("--shard", [&r](const std::string& text) { r.shard = Shard::parse(text); },
                                           "compute only shard K of N (0 <= K < N) into OUT/cache and stop")
      ->type_name("K/N");
}

const CLI::Validator& not_empty() {
  static const CLI::Validator check([](std::string& value) { return value.empty() ? std::string("an empty value") : std::string(); }, "");
  return check;
}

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

void add_run_commands(CLI::App& app, Globals& g) {
  auto run = std::make_shared<RunRequest>();
  auto* run_cmd = app.add_subcommand("run", "run an experiment file and print its tables; with --shard, compute only one "
                                            "shard of the samples into OUT/cache and stop");
  add_experiment_options(*run_cmd, *run, true);
  run_cmd->callback([run, &g] {
    run->command_line = shell_command(g.argv);
    run->verbosity = g.verbosity();
    run_experiment(*run);
  });

  auto check = std::make_shared<RunRequest>();
  auto* validate = app.add_subcommand("validate", "check an experiment file (keys, types, plugins, scenes and splits) without running it");
  add_experiment_options(*validate, *check, false);
  validate->callback([check] {
    const auto experiments = load_experiment(*check);
    std::cout << check->file.string() << ": valid; " << experiments.size() << " variant(s):";
    for (const auto& e : experiments) std::cout << " " << e.variant;
    std::cout << "\n";
    for (const auto& e : experiments)
      for (const auto& note : e.notes) std::cout << "  " << e.variant << ": " << note << "\n";
  });

  auto dir = std::make_shared<std::string>();
  auto* status = app.add_subcommand("status", "samples done and missing per cache and shard, rate and ETA");
  status->add_option("RUN_DIR", *dir, "a run folder")->required();
  status->callback([dir] { std::cout << run_status(*dir); });
}

void add_data_commands(CLI::App& app, Globals& g) {
  struct SynthArgs {
    std::string out, misalign, scenes, seconds, seed;  // empty: the dataset's default
    std::vector<std::string> overrides;
  };
  auto a = std::make_shared<SynthArgs>();
  auto* synth = app.add_subcommand("synth", "write a synthetic dataset in the nuScenes layout (v1.0-synthetic)");
  synth->add_option("--out", a->out, "the dataset folder")->required()->check(not_empty());
  const CLI::Validator count(
      [](std::string& text) {
        int n = 0;
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), n);
        return error == std::errc() && end == text.data() + text.size() && n >= 1 ? std::string()
                                                                                   : "'" + text + "' is not a whole number of 1 or more";
      },
      "N");
  synth->add_option("--scenes", a->scenes, "scenes (dataset.train_scenes, default 8)")->check(count);
  synth->add_option("--seconds", a->seconds, "seconds per scene")->check(CLI::PositiveNumber);
  synth->add_option("--seed", a->seed, "the world's seed");
  synth->add_option("--misalign", a->misalign, "write calibrated_sensor off by these degrees (vehicle axes)")->type_name("R,P,Y");
  synth->add_option("--set", a->overrides, "a synthetic dataset key: key=value; repeatable")->type_name("KEY=VALUE")->allow_extra_args(false);
  synth->callback([a] {
    if (std::filesystem::exists(a->out) && !std::filesystem::is_empty(a->out))
      throw Error("synth: --out " + a->out + " exists and is not empty; give a new folder (a dataset written over another mixes their sweeps)");
    ConfigNode dataset = ConfigNode::map({"flowcalib synth", 0});
    dataset.child("test_scenes") = ConfigNode::scalar("0");
    for (const auto& [flag, key, value] : {std::tuple{"--scenes", "train_scenes", &a->scenes}, std::tuple{"--seconds", "seconds", &a->seconds},
                                           std::tuple{"--seed", "seed", &a->seed}})
      if (!value->empty()) dataset.child(key) = ConfigNode::scalar(*value, {flag, 0});
    for (const auto& o : a->overrides) apply_override(dataset, o);
    SampleTruth error;
    if (!a->misalign.empty()) error.angles_deg = parse_angles("--misalign", a->misalign);
    const Params params(synthetic_param_specs(), dataset, "dataset");
    const auto data = make_synthetic_dataset(params);
    const auto stats = write_nuscenes(*data, a->out, "v1.0-synthetic", "LIDAR_TOP", injection_transform(error, {}));
    std::cout << a->out << ": " << stats.scenes << " scenes, " << stats.keyframes << " keyframes, " << stats.sweeps << " sweeps, "
              << stats.annotations << " annotations, " << stats.points << " points (v1.0-synthetic)\n";
  });

  struct CompareArgs {
    std::vector<std::filesystem::path> runs;
    std::filesystem::path out;
    bool diff = false;
  };
  auto c = std::make_shared<CompareArgs>();
  auto* compare = app.add_subcommand("compare", "runs or variants side by side (Markdown; with --out also CSV, long CSV and "
                                                "LaTeX); warns when they come from different datasets or protocols");
  compare->add_option("RUN_DIR", c->runs, "run folders or variant folders")->required();
  compare->add_option("--out", c->out, "also write comparison.{md,csv,tex} and comparison_long.csv here")->check(not_empty());
  compare->add_flag("--diff", c->diff, "also print the config keys in which the columns differ");
  compare->callback([c, &g] {
    const auto runs = collect_runs(c->runs);
    const std::vector<Table> table = {comparison_table(runs)};
    for (const auto& w : comparison_warnings(runs)) std::cerr << "compare: warning: " << w << "\n";
    std::cout << to_markdown(table);
    if (c->diff) std::cout << to_markdown({config_differences(runs)});
    if (c->out.empty()) return;
    std::filesystem::create_directories(c->out);
    std::vector<std::pair<std::string, std::vector<LongRow>>> long_tables;
    for (const auto& r : runs) long_tables.emplace_back(r.label, r.long_rows);
    write_file_atomic(c->out / "comparison.md", to_markdown(table));
    write_file_atomic(c->out / "comparison.csv", to_csv(table));
    write_file_atomic(c->out / "comparison.tex", to_latex(table));
    write_file_atomic(c->out / "comparison_long.csv", to_long_csv(long_tables));
    g.note("compare: " + std::to_string(runs.size()) + " columns written to " + (c->out / "comparison.{md,csv,tex}").string() +
           " and comparison_long.csv");
  });
}

void add_info_commands(CLI::App& app, Globals& g) {
  auto* sections = app.add_subcommand("sections", "the keys of core's experiment sections, with defaults");
  auto sections_json = std::make_shared<bool>(false);
  sections->add_flag("--json", *sections_json, "as JSON: each section's parameters, with their types, defaults, choices and docs");
  sections->callback([sections_json] {
    if (*sections_json) {
      auto out = nlohmann::ordered_json::object();
      for (const auto& [name, specs] : core_sections())
        for (const auto& spec : specs) out[name].push_back(param_json(spec));
      std::cout << out.dump(2) << "\n";
      return;
    }
    for (const auto& [name, specs] : core_sections()) {
      std::cout << name << ":\n";
      for (const auto& spec : specs) std::cout << param_line(spec);
    }
  });
  auto* plugins = app.add_subcommand("plugins", "list the plugins found on the search path");
  plugins->callback([plugins, &g] {
    if (!plugins->get_subcommands().empty()) return;
    const PluginRegistry registry(PluginRegistry::default_search_path());
    for (const auto* p : registry.plugins()) std::cout << to_string(p->kind) << "\t" << p->name << "\t" << p->description << "\n";
    for (const auto& problem : registry.problems()) std::cerr << "flowcalib: warning: " << problem << "\n";
    if (!registry.problems().empty()) g.exit_code = 1;
  });
  auto name = std::make_shared<std::string>();
  auto* describe_cmd = plugins->add_subcommand("describe", "the parameters of one plugin, by name or as a library file (PATH.so)");
  describe_cmd->add_option("NAME", *name, "a plugin's name, or the path of its .so")->required();
  auto describe_json = std::make_shared<bool>(false);
  describe_cmd->add_flag("--json", *describe_json, "as JSON: a list of the plugins of that name (kind, library, description, params)");
  describe_cmd->callback([name, describe_json] {
    auto json = nlohmann::ordered_json::array();
    std::size_t found = 0;
    const auto show = [&](const PluginDescriptor& p, const std::filesystem::path& library) {
      if (*describe_json) json.push_back(plugin_json(p, library));
      else std::cout << (found > 0 ? "\n" : ""), describe(p, library);
      ++found;
    };
    const auto done = [&] {
      if (*describe_json) std::cout << json.dump(2) << "\n";
    };
    if (names_library(*name)) {
      const auto library = std::filesystem::absolute(*name);
      show(PluginRegistry::load_library(library), library);
      return done();
    }
    const PluginRegistry registry(PluginRegistry::default_search_path());
    for (const auto* p : registry.plugins())  // plugins of two kinds may share a name (python: flow and detector): each is described
      if (p->name == *name) show(*p, registry.library_of(*p));
    if (found > 0) return done();
    std::vector<std::string> known;
    for (const auto* p : registry.plugins()) known.push_back(p->name);
    throw Error("unknown plugin '" + *name + "'; available: " + (known.empty() ? "none" : join(known)));
  });
}

}  // namespace flowcalib::cli
