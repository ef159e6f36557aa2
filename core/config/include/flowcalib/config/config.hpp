#pragma once
// Experiment files (README: experiment files): a YAML tree that remembers where each value
// came from, `_base_` includes, `--set` overrides and merging.
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace flowcalib {

struct Origin {
  std::string file;  // a path, or "--set"
  int line = 0;      // 1-based; 0 when unknown
  [[nodiscard]] std::string str() const;
};

class ConfigNode {
 public:
  enum class Kind { Null, Scalar, List, Map };

  ConfigNode() = default;
  static ConfigNode scalar(std::string value, Origin origin = {});
  static ConfigNode map(Origin origin = {});

  Kind kind = Kind::Null;
  std::string value;                                     // Scalar
  std::vector<ConfigNode> items;                         // List
  std::vector<std::pair<std::string, ConfigNode>> keys;  // Map, in file order
  Origin origin;

  [[nodiscard]] bool is_map() const { return kind == Kind::Map; }
  [[nodiscard]] const ConfigNode* find(std::string_view key) const;
  ConfigNode* find(std::string_view key);
  // The child at `key`, made a Map entry (and this node a Map) when absent.
  ConfigNode& child(std::string_view key);
  // The node at a dotted path ("flow.params.max_iterations"), or nullptr.
  [[nodiscard]] const ConfigNode* find_path(std::string_view path) const;
  ConfigNode* find_path(std::string_view path);
  void erase(std::string_view key);
  // Merges `value` at a dotted path, creating the maps on the way ("a.b.c").
  void merge_at(std::string_view path, const ConfigNode& value);

  // `over` onto this: maps merge key by key, anything else replaces.
  void merge(const ConfigNode& over);

  [[nodiscard]] std::string to_yaml() const;
};

// Parses YAML text; errors name `file` and the line.
ConfigNode parse_yaml(const std::string& text, const std::string& file);
// Reads a file ("-": standard input) and resolves its `_base_` includes (a path or a list of paths, relative to
// the including file; later bases and then the file itself override earlier ones).
ConfigNode load_config_file(const std::filesystem::path& path);
// A YAML data file a run wrote (drive_model.yaml, say): a map, no `_base_`; an Error says
// when it is empty, not a regular file, or not a map, naming it as `what`.
ConfigNode load_yaml_file(const std::filesystem::path& path, const std::string& what);
// Applies "a.b.c=value" (value parsed as YAML) onto `root`; "a.b.c=null" (or ~) takes a.b.c out
// where it is.
void apply_override(ConfigNode& root, const std::string& assignment);
// An Error when `assignment` takes out a key `root` does not have (a misspelt variant, say).
void check_override_target(const ConfigNode& root, const std::string& assignment);

}  // namespace flowcalib
