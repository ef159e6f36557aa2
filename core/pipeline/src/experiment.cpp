#include "flowcalib/pipeline/experiment.hpp"

#include <algorithm>

#include "flowcalib/config/drive_options.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

const std::vector<ParamSpec>& run_specs() {
  static const std::vector<ParamSpec> specs = {
      {"threads", ParamType::Int, "0", "worker threads (0: one per CPU this process may use: its affinity, SLURM_CPUS_PER_TASK)", {}},
      {"seed", ParamType::Int, "7", "seed of the injected errors", {}},
      {"cache", ParamType::Bool, "true", "keep per-sample flows and features under OUT/cache to resume and share", {}},
  };
  return specs;
}

const std::vector<ParamSpec>& sample_specs() {
  static const std::vector<ParamSpec> specs = {
      {"frames", ParamType::Int, "5", "n_t: frames per sample over the keyframe interval, the keyframe last", {}},
      {"keyframe_stride", ParamType::Int, "1", "use every k-th keyframe", {}},
      {"short_intervals", ParamType::String, "skip",
       "a keyframe interval of fewer sweeps than `frames`: skip it (every sample n_t frames, the paper's), or "
       "fewer_frames: a sample of all its sweeps (a log of 2 Hz keyframes; logs of several rates in one run)",
       {"skip", "fewer_frames"}},
      {"max_test_samples", ParamType::Int, "0", "at most this many test samples, the first in scene order (0: all)", {}},
  };
  return specs;
}

const std::vector<ParamSpec>& evaluation_specs() {
  static const std::vector<ParamSpec> specs = {
      {"calibration_bins", ParamType::Int, "10", "bins of the expected calibration error of P(misaligned)", {}},
      {"mode", ParamType::String, "keyframe",
       "keyframe: each sample its own error (the paper's); drive: each test scene one error throughout; knock: each test "
       "scene aligned, then its error from a random time in its middle half (docs/PROTOCOL.md section 7)",
       {"keyframe", "drive", "knock"}},
      {"plots", ParamType::StringList, "[png, svg]",
       "the run's figures (ROC, reliability, angle error, detection against |angle|) written to RUN_DIR/plots/ at its end, "
       "in these formats: png, svg, pdf; [] for none",
       {}},
  };
  return specs;
}

const ConfigNode& section(const ConfigNode& root, const std::string& name) {
  static const ConfigNode null;
  const auto* node = root.find(name);
  return node ? *node : null;
}

// The plugin a `plugin:` (or `dataset.source:`) value names. A library path is relative to
// the file that names it (a path given on the command line, to the working folder), as
// _base_ and plugin_paths are.
ModuleConfig find_plugin(const ConfigNode& value, const std::string& where, PluginKind kind, const PluginRegistry& registry) {
  ModuleConfig m;
  std::string plugin_name = value.value;
  if (names_library(plugin_name)) {
    fs::path library = plugin_name;
    if (library.is_relative() && fs::is_regular_file(value.origin.file)) library = fs::path(value.origin.file).parent_path() / library;
    plugin_name = fs::absolute(library).lexically_normal().string();
  }
  try {
    m.descriptor = &registry.find(kind, plugin_name);
    m.library = names_library(plugin_name) ? fs::path(plugin_name) : registry.library_of(*m.descriptor);
  } catch (const Error& e) {
    throw Error(value.origin.str() + ": " + where + ": " + e.what());
  }
  m.name = m.descriptor->name;
  return m;
}

// A plugin given as a library keeps its absolute path in the resolved config, so that it
// loads again from anywhere.
std::string plugin_reference(const ModuleConfig& m, const PluginRegistry& registry) {
  return registry.library_of(*m.descriptor) == m.library ? m.descriptor->name : m.library.string();
}

// `{plugin, params}`; a feature module may also give its block a `name`, so that one plugin
// can run twice with other params side by side.
ModuleConfig resolve_module(const ConfigNode& node, const std::string& where, PluginKind kind,
                            const PluginRegistry& registry) {
  const std::vector<std::string> keys =
      kind == PluginKind::Features ? std::vector<std::string>{"plugin", "params", "name"} : std::vector<std::string>{"plugin", "params"};
  if (!node.is_map()) throw Error(node.origin.str() + ": " + where + ": expected {plugin: NAME, params: {...}}");
  for (const auto& [key, value] : node.keys)
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      throw Error(value.origin.str() + ": unknown key '" + where + "." + clipped(key) + "'; did you mean '" + where + "." +
                  closest_match(key, keys) + "'?");
  const auto* plugin = node.find("plugin");
  if (plugin == nullptr || plugin->kind != ConfigNode::Kind::Scalar)
    throw Error(node.origin.str() + ": " + where + ".plugin: a plugin name is required");
  ModuleConfig m = find_plugin(*plugin, where + ".plugin", kind, registry);
  const auto* params = node.find("params");
  m.params = Params(m.descriptor->params, params ? *params : ConfigNode(), where + ".params");
  if (const auto* name = node.find("name")) {
    if (name->kind != ConfigNode::Kind::Scalar || name->value.empty())
      throw Error(name->origin.str() + ": " + where + ".name: expected the name of the feature block");
    m.name = name->value;
  }
  return m;
}

// The module as resolved.
ConfigNode module_node(const ModuleConfig& m, const PluginRegistry& registry) {
  ConfigNode n = ConfigNode::map();
  n.child("plugin") = ConfigNode::scalar(plugin_reference(m, registry));
  if (m.name != m.descriptor->name) n.child("name") = ConfigNode::scalar(m.name);
  n.child("params") = m.params.node();
  return n;
}

const ParamSpec& source_spec() {
  static const ParamSpec spec{"source", ParamType::String, "synthetic",
                              "the dataset plugin the scenes come from (`flowcalib plugins` lists them, `plugins describe "
                              "SOURCE` their keys), or the path of its .so",
                              {}};
  return spec;
}

// `dataset: {source: PLUGIN, KEY: VALUE...}`: the plugin's keys beside its name. Keys of
// another dataset plugin may stay in the file (switching is one --set dataset.source=...):
// they are set aside and named in the run's log.
ModuleConfig resolve_dataset(const ConfigNode& node, const PluginRegistry& registry, std::vector<std::string>& notes) {
  if (node.kind != ConfigNode::Kind::Null && !node.is_map()) throw Error(node.origin.str() + ": dataset: expected a map of keys");
  ConfigNode dataset = node.kind == ConfigNode::Kind::Null ? ConfigNode::map() : node;
  const auto* source = dataset.find("source");
  if (source && source->kind != ConfigNode::Kind::Scalar) throw Error(source->origin.str() + ": dataset.source: expected a plugin name");
  ModuleConfig m = find_plugin(source ? *source : ConfigNode::scalar(source_spec().default_value, node.origin), "dataset.source",
                               PluginKind::Dataset, registry);
  std::vector<ParamSpec> own = {source_spec()};
  own.insert(own.end(), m.descriptor->params.begin(), m.descriptor->params.end());
  const auto owns = [](const std::vector<ParamSpec>& specs, const std::string& key) {
    return std::any_of(specs.begin(), specs.end(), [&](const ParamSpec& p) { return p.name == key; });
  };
  for (const auto* other : registry.plugins()) {
    if (other->kind != PluginKind::Dataset || other == m.descriptor) continue;
    for (const auto& [key, value] : std::vector(dataset.keys))
      if (!owns(own, key) && owns(other->params, key)) {
        notes.push_back(value.origin.str() + ": dataset." + key + " belongs to source " + other->name + "; ignored");
        dataset.erase(key);
      }
  }
  const Origin origin = source ? source->origin : node.origin;
  dataset.child("source") = ConfigNode::scalar(plugin_reference(m, registry), origin);
  m.params = Params(own, dataset, "dataset");
  return m;
}

}  // namespace

std::vector<std::pair<std::string, std::vector<ParamSpec>>> core_sections() {
  return {{"run", run_specs()},
          {"dataset", {source_spec()}},
          {"sample", sample_specs()},
          {"preprocessing", preprocess_param_specs()},
          {"injection", injection_param_specs()},
          {"evaluation", evaluation_specs()},
          {"drive", drive_param_specs()}};
}

const std::vector<std::string>& experiment_sections() {
  static const std::vector<std::string> keys = {"name",  "description", "plugin_paths", "run",       "dataset",
                                                "sample", "preprocessing", "injection", "flow",      "features",
                                                "detector", "evaluation", "drive", "variants"};
  return keys;
}

std::vector<fs::path> experiment_plugin_paths(const ConfigNode& root) {
  std::vector<fs::path> out;
  const auto* paths = root.find("plugin_paths");
  if (paths == nullptr || paths->kind == ConfigNode::Kind::Null) return out;
  if (paths->kind != ConfigNode::Kind::List) throw Error(paths->origin.str() + ": plugin_paths: expected a list of folders");
  for (const auto& p : paths->items) {
    fs::path dir = p.value;
    if (dir.is_relative()) dir = fs::path(p.origin.file).parent_path() / dir;
    if (!fs::is_directory(dir)) throw Error(p.origin.str() + ": plugin_paths: plugin folder '" + dir.string() + "' does not exist");
    out.push_back(dir);
  }
  return out;
}

std::vector<std::pair<std::string, ConfigNode>> expand_variants(const ConfigNode& root) {
  ConfigNode base = root;
  base.erase("variants");
  const auto* variants = root.find("variants");
  if (variants == nullptr || variants->kind == ConfigNode::Kind::Null) return {{"default", base}};
  if (!variants->is_map() || variants->keys.empty())
    throw Error(variants->origin.str() + ": variants: expected a map of NAME: {overrides}");
  std::vector<std::pair<std::string, ConfigNode>> out;
  for (const auto& [name, overrides] : variants->keys) {
    ConfigNode config = base;
    if (overrides.kind != ConfigNode::Kind::Null) {
      if (!overrides.is_map()) throw Error(overrides.origin.str() + ": variants." + name + ": expected a map of overrides");
      for (const auto& [key, value] : overrides.keys) config.merge_at(key, value);
    }
    out.emplace_back(name, config);
  }
  return out;
}

namespace {

// Core's integer keys below their least meaningful value are errors, never clamped.
void check_lower_bounds(const Experiment& e) {
  struct Bound {
    const Params* section;
    const char *name, *key;
    long least;
    const char* why;
  };
  for (const auto& b : {Bound{&e.run, "run", "threads", 0, "0: one per usable CPU"},
                        Bound{&e.sample, "sample", "frames", 2, "the keyframe and a frame before it"},
                        Bound{&e.sample, "sample", "keyframe_stride", 1, "1: every keyframe"},
                        Bound{&e.sample, "sample", "max_test_samples", 0, "0 keeps every test sample"},
                        Bound{&e.preprocessing, "preprocessing", "min_points", 0, "0: a frame is never too thin"},
                        Bound{&e.evaluation, "evaluation", "calibration_bins", 1, "bins of the calibration error"}})
    if (const auto v = b.section->get_int(b.key); v < b.least)
      throw Error(std::string(b.name) + "." + b.key + ": " + std::to_string(v) + " is below " + std::to_string(b.least) + " (" + b.why + ")");
}

}  // namespace

bool is_run_folder_name(const std::string& name) {
  const auto starts = [&](const char* prefix) { return name.starts_with(prefix); };
  return name == "cache" || name == "slurm" || name == "plots" || starts(".") || starts("log.") || starts("tables.") ||
         starts("tables_long.") || starts("comparison.") || starts("config.resolved.");
}

namespace {

void check_folder_name(const std::string& name, const std::string& what) {
  if (name.empty() || name == "." || name == ".." || name.find_first_of(std::string("/\0", 2)) != std::string::npos)
    throw Error(what + ": '" + name + "' is not a folder name (it names the run's folder: no '/', not empty, '.' or '..')");
}

// A variant's folder sits beside the run's own files and folders: none of their names.
void check_variant_name(const std::string& name) {
  check_folder_name(name, "variant name");
  if (is_run_folder_name(name))
    throw Error("variant name: '" + name + "' is the run folder's own (cache, slurm, plots, log.*, tables.*, config.resolved.*, "
                "comparison.* and names starting with '.' are taken)");
}

struct Sweep {
  std::string key, label;
  std::vector<std::string> values;
};

// "key.path=a,b,[c, d],"e,f"": the values split at the commas outside brackets, braces and
// quotes. The keys no sweep may take: those that make no variant of their own.
Sweep parse_sweep(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw Error("--sweep '" + text + "': expected key.path=value,value,...");
  const auto dot = text.rfind('.', eq);
  const std::size_t start = dot == std::string::npos ? 0 : dot + 1;
  Sweep s{text.substr(0, eq), text.substr(start, eq - start), {}};
  if (s.label.empty()) s.label = s.key;
  const auto top = s.key.substr(0, s.key.find('.'));
  for (const char* taken : {"variants", "name", "plugin_paths", "_base_"})
    if (top == taken) throw Error("--sweep " + s.key + ": " + taken + " cannot be swept (every variant would be the same run)");
  int depth = 0;
  char quote = 0;
  std::string value;
  for (const char c : text.substr(eq + 1)) {
    if (quote != 0) quote = c == quote ? 0 : quote;
    else if (c == '"' || c == '\'') quote = c;
    else depth += (c == '[' || c == '{') - (c == ']' || c == '}');
    if (c == ',' && depth == 0 && quote == 0) s.values.push_back(value), value.clear();
    else value += c;
  }
  s.values.push_back(value);
  for (std::size_t i = 0; i < s.values.size(); ++i) {
    if (s.values[i].find_first_not_of(' ') == std::string::npos) throw Error("--sweep " + s.key + ": an empty value");
    if (std::find(s.values.begin(), s.values.begin() + static_cast<long>(i), s.values[i]) != s.values.begin() + static_cast<long>(i))
      throw Error("--sweep " + s.key + ": the value '" + s.values[i] + "' is given twice");
  }
  return s;
}

}  // namespace

std::vector<std::pair<std::string, ConfigNode>> sweep_grid(std::vector<std::pair<std::string, ConfigNode>> variants,
                                                           const std::vector<std::string>& sweeps) {
  std::vector<Sweep> grid;
  std::size_t count = variants.size();
  for (const auto& text : sweeps) {
    grid.push_back(parse_sweep(text));
    for (std::size_t i = 0; i + 1 < grid.size(); ++i)
      if (grid[i].key == grid.back().key) throw Error("--sweep " + grid.back().key + ": swept twice (one --sweep a key, its values after '=')");
    count *= grid.back().values.size();
    if (count > kMaxVariants)
      throw Error("--sweep: more than " + std::to_string(kMaxVariants) + " variants (" + std::to_string(variants.size()) +
                  " variants times the sweeps' values so far); split the grid into runs");
  }
  for (auto& s : grid)
    if (std::count_if(grid.begin(), grid.end(), [&](const Sweep& o) { return o.label == s.label; }) > 1) s.label = s.key;
  for (const auto& s : grid) {
    std::vector<std::pair<std::string, ConfigNode>> next;
    for (const auto& [name, config] : variants)
      for (const auto& v : s.values) {
        const Origin origin{"--sweep " + s.key, 0};
        ConfigNode value = parse_yaml(v, origin.file);
        value.origin = origin;
        ConfigNode swept = config;
        swept.merge_at(s.key, value);
        std::string label = s.label + "=" + (value.kind == ConfigNode::Kind::Scalar ? value.value : v);
        std::replace(label.begin(), label.end(), '/', '_');  // a path as a value still names one folder
        next.emplace_back(name == "default" ? label : name + "_" + label, std::move(swept));
      }
    variants = std::move(next);
  }
  return variants;
}

Experiment resolve_experiment(const ConfigNode& root, const std::string& variant, const PluginRegistry& registry) {
  const auto& sections = experiment_sections();
  for (const auto& [key, value] : root.keys)
    if (std::find(sections.begin(), sections.end(), key) == sections.end())
      throw Error(value.origin.str() + ": unknown key '" + clipped(key) + "'; did you mean '" + closest_match(key, sections) + "'?");
  Experiment e;
  e.variant = variant;
  const auto* name = root.find("name");
  e.name = name && name->kind == ConfigNode::Kind::Scalar ? name->value : "experiment";
  // Both name folders of the run: runs/NAME/VARIANT.
  check_folder_name(e.name, name ? name->origin.str() + ": name" : "name");
  check_variant_name(variant);
  e.run = Params(run_specs(), section(root, "run"), "run");
  e.dataset = resolve_dataset(section(root, "dataset"), registry, e.notes);
  e.sample = Params(sample_specs(), section(root, "sample"), "sample");
  e.preprocessing = Params(preprocess_param_specs(), section(root, "preprocessing"), "preprocessing");
  e.injection = Params(injection_param_specs(), section(root, "injection"), "injection");
  e.evaluation = Params(evaluation_specs(), section(root, "evaluation"), "evaluation");
  e.drive = Params(drive_param_specs(), section(root, "drive"), "drive");
  // Semantic checks of the core sections, so `validate` catches them too.
  (void)preprocess_options(e.preprocessing);
  (void)injection_options(e.injection);
  (void)drive_options(e.drive);
  check_lower_bounds(e);

  const auto& flow = section(root, "flow");
  if (flow.kind == ConfigNode::Kind::Null) throw Error(root.origin.file + ": no flow section (an experiment needs flow and detector)");
  e.flow = resolve_module(flow, "flow", PluginKind::Flow, registry);
  const auto& detector = section(root, "detector");
  if (detector.kind == ConfigNode::Kind::Null) throw Error(root.origin.file + ": no detector section (an experiment needs flow and detector)");
  e.detector = resolve_module(detector, "detector", PluginKind::Detector, registry);
  const auto& features = section(root, "features");
  if (features.kind != ConfigNode::Kind::Null) {
    if (features.kind != ConfigNode::Kind::List)
      throw Error(features.origin.str() + ": features: expected a list of {plugin: NAME, params: {...}}");
    for (std::size_t i = 0; i < features.items.size(); ++i) {
      const std::string where = "features[" + std::to_string(i) + "]";
      e.features.push_back(resolve_module(features.items[i], where, PluginKind::Features, registry));
      for (std::size_t j = 0; j + 1 < e.features.size(); ++j)
        if (e.features[j].name == e.features.back().name)
          throw Error(features.items[i].origin.str() + ": " + where + ": a second block named '" + e.features.back().name +
                      "'; give one of them its own `name:`");
    }
  }

  e.resolved = ConfigNode::map();
  e.resolved.child("name") = ConfigNode::scalar(e.name);
  e.resolved.child("variant") = ConfigNode::scalar(variant);
  for (const auto& [key, p] : std::vector<std::pair<std::string, const Params*>>{
           {"run", &e.run}, {"dataset", &e.dataset.params}, {"sample", &e.sample}, {"preprocessing", &e.preprocessing},
           {"injection", &e.injection}})
    e.resolved.child(key) = p->node();
  e.resolved.child("flow") = module_node(e.flow, registry);
  auto& list = e.resolved.child("features");
  list.kind = ConfigNode::Kind::List;
  for (const auto& f : e.features) list.items.push_back(module_node(f, registry));
  e.resolved.child("detector") = module_node(e.detector, registry);
  e.resolved.child("evaluation") = e.evaluation.node();
  e.resolved.child("drive") = e.drive.node();
  return e;
}

}  // namespace flowcalib
