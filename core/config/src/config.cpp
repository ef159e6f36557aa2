#include "flowcalib/config/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <sstream>

#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {
namespace {

// What a file may expand to once its aliases are copied out: experiment files hold a few
// hundred values; nested aliases ("billion laughs") would hold billions.
struct ExpansionBudget {
  static constexpr std::size_t kValues = 1'000'000, kBytes = 64U << 20U;
  std::size_t values = 0, bytes = 0;
  void spend(const std::string& file, std::size_t scalar_bytes) {
    if (++values > kValues || (bytes += scalar_bytes) > kBytes)
      throw Error(file + ": more than " + std::to_string(kValues) + " values or " + std::to_string(kBytes >> 20U) +
                  " MB once its aliases are expanded (nested aliases?); an experiment file holds a few hundred");
  }
};

ConfigNode from_yaml(const YAML::Node& node, const std::string& file, ExpansionBudget& budget) {
  budget.spend(file, node.IsScalar() ? node.Scalar().size() : 0);
  ConfigNode out;
  out.origin = {file, node.Mark().line + 1};
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      out.kind = ConfigNode::Kind::Scalar;
      out.value = node.Scalar();
      break;
    case YAML::NodeType::Sequence:
      out.kind = ConfigNode::Kind::List;
      for (const auto& item : node) out.items.push_back(from_yaml(item, file, budget));
      break;
    case YAML::NodeType::Map:
      out.kind = ConfigNode::Kind::Map;
      for (const auto& kv : node) {
        const auto key = kv.first.Scalar();
        if (out.find(key) != nullptr)
          throw Error(file + ":" + std::to_string(kv.first.Mark().line + 1) + ": duplicate key '" + key + "'");
        out.keys.emplace_back(key, from_yaml(kv.second, file, budget));
      }
      break;
    default:
      out.kind = ConfigNode::Kind::Null;
  }
  return out;
}

YAML::Node to_yaml_node(const ConfigNode& node) {
  switch (node.kind) {
    case ConfigNode::Kind::Scalar: return YAML::Node(node.value);
    case ConfigNode::Kind::List: {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const auto& item : node.items) out.push_back(to_yaml_node(item));
      return out;
    }
    case ConfigNode::Kind::Map: {
      YAML::Node out(YAML::NodeType::Map);
      for (const auto& [key, child] : node.keys) out[key] = to_yaml_node(child);
      return out;
    }
    default: return YAML::Node();
  }
}

// An experiment file is text of a few kilobytes: a device or an endless pipe is refused, not
// read until memory runs out.
constexpr std::size_t kMaxConfigBytes = std::size_t{16} << 20;

std::string read_stream(std::istream& in, const std::string& name) {
  std::string text;
  std::array<char, 1 << 16> chunk{};
  while (in.read(chunk.data(), chunk.size()) || in.gcount() > 0) {
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxConfigBytes) throw Error(name + ": over 16 MiB, not an experiment file");
  }
  return text;
}

// The type of the file at `path`, not_found when there is none; an error the file system
// gives (a name too long, a loop of links, no permission) is an Error under `context`.
std::filesystem::file_type type_of(const std::filesystem::path& path, const std::string& context) {
  std::error_code ec;
  const auto type = std::filesystem::status(path, ec).type();
  if (ec && type != std::filesystem::file_type::not_found) throw Error(context + ": " + ec.message());
  return type;
}

std::string read_text(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const auto type = type_of(path, path.string());
  if (type == fs::file_type::directory) throw Error(path.string() + ": a folder, not an experiment file");
  if (type != fs::file_type::regular && type != fs::file_type::fifo && type != fs::file_type::not_found)
    throw Error(path.string() + ": not a regular file");
  std::ifstream in(path);
  if (!in) throw Error(path.string() + ": cannot open file");
  return read_stream(in, path.string());
}

ConfigNode load_with_bases(const std::filesystem::path& path, std::set<std::filesystem::path>& stack) {
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(path, ec);
  if (ec) throw Error(path.string() + ": " + ec.message());
  if (stack.count(canonical)) throw Error(path.string() + ": _base_ includes itself");
  stack.insert(canonical);
  // "-": standard input, its _base_ paths relative to the working folder.
  const bool from_stdin = path == "-";
  const std::string name = from_stdin ? "<stdin>" : path.string();
  const std::string text = from_stdin ? read_stream(std::cin, name) : read_text(path);
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw Error(name + ": not a text file (byte " + std::to_string(nul) + " is NUL)");
  ConfigNode own = parse_yaml(text, name);
  if (own.kind == ConfigNode::Kind::Null) throw Error(name + ": an empty experiment file");
  if (!own.is_map()) throw Error(name + ":" + std::to_string(own.origin.line) + ": an experiment file is a map of sections");
  ConfigNode merged = ConfigNode::map(own.origin);
  if (const auto* bases = own.find("_base_")) {
    std::vector<const ConfigNode*> list;
    if (bases->kind == ConfigNode::Kind::Scalar) list.push_back(bases);
    else if (bases->kind == ConfigNode::Kind::List) for (const auto& b : bases->items) list.push_back(&b);
    for (const auto* b : list) {
      if (b->kind != ConfigNode::Kind::Scalar) throw Error(b->origin.str() + ": _base_ entries are file paths");
      const auto base_path = path.parent_path() / b->value;
      const auto where = b->origin.str() + ": _base_ file '" + base_path.string() + "'";
      const auto type = type_of(base_path, where);
      if (type == std::filesystem::file_type::not_found) throw Error(where + " does not exist");
      // Only experiment files: a pipe would block, and an error would quote the lines of any
      // other file (a key of /etc/shadow is a line of it).
      if (type != std::filesystem::file_type::regular) throw Error(where + " is not a regular file");
      if (const auto ext = base_path.extension(); ext != ".yaml" && ext != ".yml") throw Error(where + " is not a .yaml or .yml file");
      merged.merge(load_with_bases(base_path, stack));
    }
    own.erase("_base_");
  }
  merged.merge(own);
  stack.erase(canonical);
  return merged;
}

void set_origin(ConfigNode& node, const Origin& origin) {
  node.origin = origin;
  for (auto& item : node.items) set_origin(item, origin);
  for (auto& [key, child] : node.keys) set_origin(child, origin);
}

}  // namespace

std::string Origin::str() const {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

ConfigNode ConfigNode::scalar(std::string value, Origin origin) {
  ConfigNode n;
  n.kind = Kind::Scalar;
  n.value = std::move(value);
  n.origin = std::move(origin);
  return n;
}

ConfigNode ConfigNode::map(Origin origin) {
  ConfigNode n;
  n.kind = Kind::Map;
  n.origin = std::move(origin);
  return n;
}

const ConfigNode* ConfigNode::find(std::string_view key) const {
  for (const auto& [k, v] : keys)
    if (k == key) return &v;
  return nullptr;
}

ConfigNode* ConfigNode::find(std::string_view key) {
  return const_cast<ConfigNode*>(std::as_const(*this).find(key));
}

ConfigNode& ConfigNode::child(std::string_view key) {
  if (kind != Kind::Map) {
    kind = Kind::Map;
    items.clear();
    value.clear();
  }
  if (auto* c = find(key)) return *c;
  keys.emplace_back(std::string(key), ConfigNode::map(origin));
  keys.back().second.kind = Kind::Null;
  return keys.back().second;
}

const ConfigNode* ConfigNode::find_path(std::string_view path) const {
  const ConfigNode* node = this;
  while (node != nullptr && !path.empty()) {
    const auto dot = path.find('.');
    node = node->find(path.substr(0, dot));
    path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
  }
  return node;
}

ConfigNode* ConfigNode::find_path(std::string_view path) {
  return const_cast<ConfigNode*>(std::as_const(*this).find_path(path));
}

void ConfigNode::erase(std::string_view key) {
  std::erase_if(keys, [&](const auto& kv) { return kv.first == key; });
}

void ConfigNode::merge_at(std::string_view path, const ConfigNode& over) {
  ConfigNode* node = this;
  while (true) {
    const auto dot = path.find('.');
    const auto key = path.substr(0, dot);
    const bool made = node->find(key) == nullptr;
    node = &node->child(key);
    if (made) node->origin = over.origin;  // a key the override adds is the override's, not the file's
    if (dot == std::string_view::npos) break;
    path = path.substr(dot + 1);
  }
  node->merge(over);
}

// A module map that names another plugin is replaced whole: the first plugin's params would
// not fit the second.
void ConfigNode::merge(const ConfigNode& over) {
  const auto* mine_plugin = find("plugin");
  const auto* their_plugin = over.find("plugin");
  const bool other_plugin = mine_plugin && their_plugin && mine_plugin->value != their_plugin->value;
  if (over.kind == Kind::Map && kind == Kind::Map && !other_plugin) {
    for (const auto& [key, theirs] : over.keys) {
      if (auto* mine = find(key)) mine->merge(theirs);
      else keys.emplace_back(key, theirs);
    }
    return;
  }
  *this = over;
}

std::string ConfigNode::to_yaml() const {
  YAML::Emitter out;
  out << to_yaml_node(*this);
  return std::string(out.c_str()) + "\n";
}

ConfigNode parse_yaml(const std::string& text, const std::string& file) {
  try {
    ExpansionBudget budget;
    return from_yaml(YAML::Load(text), file, budget);
  } catch (const YAML::Exception& e) {
    throw Error(file + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
}

ConfigNode load_config_file(const std::filesystem::path& path) {
  std::set<std::filesystem::path> stack;
  return load_with_bases(path, stack);
}

ConfigNode load_yaml_file(const std::filesystem::path& path, const std::string& what) {
  if (type_of(path, path.string()) != std::filesystem::file_type::regular) throw Error(path.string() + ": not a regular file, not a " + what);
  const ConfigNode node = parse_yaml(read_text(path), path.string());
  if (node.kind == ConfigNode::Kind::Null) throw Error(path.string() + ": empty, not a " + what);
  if (!node.is_map()) throw Error(path.string() + ": not a map of keys, not a " + what);
  return node;
}

void check_override_target(const ConfigNode& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) return;  // apply_override names it
  const auto path = assignment.substr(0, eq);
  if (parse_yaml(assignment.substr(eq + 1), "--set " + path).kind == ConfigNode::Kind::Null && root.find_path(path) == nullptr)
    throw Error("--set " + clipped(path) + "=null: there is no such key to take out");
}

void apply_override(ConfigNode& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error("--set '" + assignment + "': expected key.path=value");
  const std::string path = assignment.substr(0, eq);
  for (std::size_t start = 0;;) {
    const auto dot = path.find('.', start);
    const auto key = path.substr(start, dot - start);
    if (key.empty() || key.find_first_of(" \t\r\n/") != std::string::npos)
      throw Error("--set " + clipped(path) + ": '" + clipped(key) + "' is not a key (the path is keys joined by '.')");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  ConfigNode value = parse_yaml(assignment.substr(eq + 1), "--set " + path);
  if (value.kind == ConfigNode::Kind::Null) {  // KEY=null: the key taken out (an inherited variant, a setting back to its default)
    const auto dot = path.rfind('.');
    auto* parent = dot == std::string::npos ? &root : root.find_path(path.substr(0, dot));
    if (parent != nullptr && parent->is_map()) parent->erase(path.substr(dot == std::string::npos ? 0 : dot + 1));
    return;
  }
  set_origin(value, {"--set " + path, 0});  // its text has no lines of a file
  root.merge_at(path, value);
}

}  // namespace flowcalib
