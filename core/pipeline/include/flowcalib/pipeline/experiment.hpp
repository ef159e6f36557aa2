#pragma once
// One experiment file resolved: every section checked against its parameters (core's
// sections here, plugins' from their descriptors), defaults filled in, variants expanded.
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "flowcalib/config/params.hpp"
#include "flowcalib/plugin/registry.hpp"

namespace flowcalib {

class Dataset;

struct ModuleConfig {
  const PluginDescriptor* descriptor = nullptr;
  std::filesystem::path library;  // the file it was loaded from
  Params params;
  std::string name;  // the plugin's; a feature module's block (`name:`, default the plugin's name)
};

struct Experiment {
  std::string name;
  std::string variant;
  ConfigNode resolved;  // what ran, defaults included
  Params run, sample, preprocessing, injection, evaluation, drive;
  ModuleConfig dataset, flow, detector;  // dataset.params: the section, `source` first
  std::vector<ModuleConfig> features;
  std::vector<std::string> notes;  // what the resolution set aside, for the log
  std::map<std::string, std::vector<std::string>> split_scenes;  // the dataset's scenes per split, once loaded (SplitScenes)
  std::shared_ptr<const Dataset> data;  // once loaded: one per run for the variants whose dataset sections are the same
};

// Core's sections and their parameters (of dataset only `source`: the rest are its plugin's), for docs.
std::vector<std::pair<std::string, std::vector<ParamSpec>>> core_sections();
// The top-level keys an experiment file may have.
const std::vector<std::string>& experiment_sections();
// `plugin_paths` of the file, each relative to the file that names it.
std::vector<std::filesystem::path> experiment_plugin_paths(const ConfigNode& root);
// (variant name, config) pairs: the `variants` map applied one at a time over the rest of
// the file (each entry a nested map or "dotted.key: value"), or ("default", root) alone.
std::vector<std::pair<std::string, ConfigNode>> expand_variants(const ConfigNode& root);
// Each variant once per combination of the sweeps' values ("key.path=a,b,c", YAML values;
// commas inside brackets, braces or quotes do not split), named after them:
// "voxel=0.1_frames=3", or "NAME_voxel=0.1" for a variant NAME of the file; the key's last
// segment, unless two sweeps share it. An Error names a sweep without '=', with an empty or
// repeated value, a key swept twice or one that makes no variant (variants, name,
// plugin_paths, _base_), and a grid of more than kMaxVariants.
constexpr std::size_t kMaxVariants = 1000;
std::vector<std::pair<std::string, ConfigNode>> sweep_grid(std::vector<std::pair<std::string, ConfigNode>> variants,
                                                           const std::vector<std::string>& sweeps);
// The names of a run folder's own files and folders (cache, slurm, plots, log.*, tables.*,
// config.resolved.*, comparison.*, names starting with '.'): no variant may take one.
bool is_run_folder_name(const std::string& name);
Experiment resolve_experiment(const ConfigNode& root, const std::string& variant, const PluginRegistry& registry);

}  // namespace flowcalib
