#include "flowcalib/plugin/registry.hpp"

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <map>
#include <mutex>

#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

struct LoadedLibrary {
  boost::dll::shared_library library;
  const PluginDescriptor* descriptor = nullptr;
  std::string error;
};

// Process-wide: a library once loaded is never unloaded, not even at exit (the map is never
// destroyed): static objects of a plugin may outlive this file's statics, and a plugin's
// code must stay mapped while anything it made lives.
std::map<fs::path, LoadedLibrary>& loaded() {
  static auto* libraries = new std::map<fs::path, LoadedLibrary>;
  return *libraries;
}
std::mutex& loaded_mutex() {
  static std::mutex m;
  return m;
}

LoadedLibrary open_library(const fs::path& file) {
  LoadedLibrary out;
  try {
    out.library = boost::dll::shared_library(file, boost::dll::load_mode::default_mode);
  } catch (const std::exception& e) {
    out.error = file.string() + ": cannot load library: " + e.what();
    return out;
  }
  if (!out.library.has("flowcalib_plugin_abi") || !out.library.has("flowcalib_plugin_descriptor")) {
    out.error = file.string() + ": not a FlowCalib plugin (exports no flowcalib_plugin_descriptor)";
    return out;
  }
  const int abi = out.library.get_alias<int()>("flowcalib_plugin_abi")();
  if (abi != kPluginAbiVersion) {
    out.error = file.string() + ": plugin ABI version " + std::to_string(abi) + ", this FlowCalib needs " +
                std::to_string(kPluginAbiVersion) + " (rebuild the plugin)";
    return out;
  }
  try {
    out.descriptor = &out.library.get_alias<const PluginDescriptor&()>("flowcalib_plugin_descriptor")();
  } catch (const std::exception& e) {
    out.error = file.string() + ": plugin descriptor threw: " + e.what();
  }
  return out;
}

const LoadedLibrary& load_cached(const fs::path& file) {
  const auto key = fs::weakly_canonical(file);
  std::lock_guard lock(loaded_mutex());
  auto& libs = loaded();
  auto it = libs.find(key);
  if (it == libs.end()) it = libs.emplace(key, open_library(key)).first;
  return it->second;
}

bool is_plugin_file(const fs::path& p) {
  const auto name = p.filename().string();
  return name.starts_with("flowcalib_") && p.extension() == ".so";
}

template <class T>
std::unique_ptr<T> instantiate(const PluginDescriptor& d, const std::function<std::unique_ptr<T>(const Params&)>& make,
                               const Params& params) {
  if (!make) throw Error("plugin '" + d.name + "' has no factory for its kind " + to_string(d.kind));
  try {
    return make(params);
  } catch (const Error& e) {
    throw Error("plugin '" + d.name + "': " + e.what());
  } catch (const std::exception& e) {
    throw Error("plugin '" + d.name + "' failed to start: " + e.what());
  }
}

}  // namespace

bool names_library(const std::string& plugin) {
  return plugin.find('/') != std::string::npos || plugin.ends_with(".so") || plugin.find(".so.") != std::string::npos;
}

std::vector<fs::path> PluginRegistry::default_search_path() {
  std::vector<fs::path> dirs;
  // Beside FlowCalib's own libraries (this one's folder), in the build tree as installed:
  // lib/flowcalib/plugins/, whatever program loaded them (the CLI, a test, Python).
  const fs::path lib = boost::dll::this_line_location().parent_path();
  if (const auto d = lib / "flowcalib" / "plugins"; fs::is_directory(d)) dirs.push_back(fs::weakly_canonical(d));
  if (const char* env = std::getenv("FLOWCALIB_PLUGIN_PATH")) {
    std::string list = env;
    std::size_t start = 0;
    while (start <= list.size()) {
      const auto end = std::min(list.find(':', start), list.size());
      if (end > start) dirs.emplace_back(list.substr(start, end - start));
      start = end + 1;
    }
  }
  return dirs;
}

PluginRegistry::PluginRegistry(const std::vector<fs::path>& dirs) {
  for (const auto& dir : dirs) {
    if (!fs::is_directory(dir)) throw Error("plugin folder '" + dir.string() + "' does not exist");
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_regular_file() && is_plugin_file(entry.path())) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      const auto& lib = load_cached(file);
      if (!lib.descriptor) {
        problems_.push_back(lib.error);
        continue;
      }
      const bool shadowed = std::any_of(plugins_.begin(), plugins_.end(), [&](const PluginDescriptor* p) {
        return p->kind == lib.descriptor->kind && p->name == lib.descriptor->name;
      });
      if (shadowed) continue;  // the first on the search path wins
      plugins_.push_back(lib.descriptor);
      files_.push_back(fs::weakly_canonical(file));
    }
  }
}

const PluginDescriptor& PluginRegistry::load_library(const fs::path& file) {
  if (!fs::exists(file)) throw Error("plugin library '" + file.string() + "' does not exist");
  const auto& lib = load_cached(file);
  if (!lib.descriptor) throw Error(lib.error);
  return *lib.descriptor;
}

const PluginDescriptor& PluginRegistry::find(PluginKind kind, const std::string& name) const {
  if (names_library(name)) {
    const auto& d = load_library(name);
    if (d.kind != kind)
      throw Error(name + ": plugin '" + d.name + "' is a " + to_string(d.kind) + " plugin, expected " + to_string(kind));
    return d;
  }
  std::vector<std::string> known;
  for (const auto* p : plugins_) {
    if (p->kind != kind) continue;
    if (p->name == name) return *p;
    known.push_back(p->name);
  }
  std::string message = std::string("unknown ") + to_string(kind) + " plugin '" + name + "'; available: " +
                        (known.empty() ? "none" : join(known));
  for (const auto& problem : problems_) message += "; " + problem;
  throw Error(message);
}

fs::path PluginRegistry::library_of(const PluginDescriptor& d) const {
  for (std::size_t i = 0; i < plugins_.size(); ++i)
    if (plugins_[i] == &d) return files_[i];
  return {};
}

std::unique_ptr<FlowEstimator> make_flow(const PluginDescriptor& d, const Params& params) {
  return instantiate(d, d.make_flow, params);
}
std::unique_ptr<FeatureExtractor> make_features(const PluginDescriptor& d, const Params& params) {
  return instantiate(d, d.make_features, params);
}
std::unique_ptr<Detector> make_detector(const PluginDescriptor& d, const Params& params) {
  return instantiate(d, d.make_detector, params);
}
std::unique_ptr<Dataset> make_dataset(const PluginDescriptor& d, const Params& params) {
  return instantiate(d, d.make_dataset, params);
}

}  // namespace flowcalib
