#pragma once
// Finds plugin libraries (flowcalib_*.so) on a search path, loads them with Boost.DLL and
// keeps them loaded for the life of the process (objects they made hold their code).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "flowcalib/plugin/plugin.hpp"

namespace flowcalib {

// Whether a `plugin:` value names a library file rather than a plugin: a path (it holds a
// '/') or a shared object's name ("x.so", "libx.so.6").
bool names_library(const std::string& plugin);

class PluginRegistry {
 public:
  // The default search path: flowcalib/plugins in the folder of FlowCalib's libraries (in
  // the build tree and when installed, whatever program loaded them; skipped when absent),
  // then FLOWCALIB_PLUGIN_PATH (':'-separated).
  static std::vector<std::filesystem::path> default_search_path();

  // Scans `dirs` in order; a folder that does not exist is an error naming it, except the
  // program-relative defaults. A library that fails to load is kept as a problem.
  explicit PluginRegistry(const std::vector<std::filesystem::path>& dirs);

  // The plugin of `kind` called `name`, or the library at `name` when it names a .so file.
  // Unknown names list the plugins that exist and the libraries that failed to load.
  [[nodiscard]] const PluginDescriptor& find(PluginKind kind, const std::string& name) const;
  [[nodiscard]] const std::vector<const PluginDescriptor*>& plugins() const { return plugins_; }
  [[nodiscard]] const std::vector<std::string>& problems() const { return problems_; }
  [[nodiscard]] std::filesystem::path library_of(const PluginDescriptor& d) const;

  // Loads one library file; throws an Error naming it if it is not a FlowCalib plugin of
  // this ABI version.
  static const PluginDescriptor& load_library(const std::filesystem::path& file);

 private:
  std::vector<const PluginDescriptor*> plugins_;
  std::vector<std::filesystem::path> files_;
  std::vector<std::string> problems_;
};

// Instantiates a plugin, reporting its exceptions with its name.
std::unique_ptr<FlowEstimator> make_flow(const PluginDescriptor& d, const Params& params);
std::unique_ptr<FeatureExtractor> make_features(const PluginDescriptor& d, const Params& params);
std::unique_ptr<Detector> make_detector(const PluginDescriptor& d, const Params& params);
std::unique_ptr<Dataset> make_dataset(const PluginDescriptor& d, const Params& params);

}  // namespace flowcalib
