#include "flowcalib/runner/provenance.hpp"

#include <array>
#include <chrono>
#include <ctime>

#include "flowcalib/data/dataset.hpp"
#include "flowcalib/runner/build_info.hpp"
#include "flowcalib/util/atomic_file.hpp"

namespace flowcalib {

std::string utc_timestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text.data();
}

RunOrigin RunOrigin::now(std::string command_line) { return {std::move(command_line), host_name(), utc_timestamp()}; }

std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                                             "-_./=:,+@%") == std::string::npos;
  if (plain) return word;
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string shell_command(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& arg : argv) line += (line.empty() ? "" : " ") + shell_word(arg);
  return line;
}

namespace {

void flatten_into(const ConfigNode& node, const std::string& path, std::map<std::string, std::string>& out) {
  if (node.is_map()) {
    for (const auto& [key, child] : node.keys) flatten_into(child, path.empty() ? key : path + "." + key, out);
    return;
  }
  if (node.kind != ConfigNode::Kind::List) {
    out[path] = node.kind == ConfigNode::Kind::Null ? "null" : node.value;
    return;
  }
  std::string scalars = "[";
  for (std::size_t i = 0; i < node.items.size(); ++i) {
    const auto& item = node.items[i];
    if (item.kind != ConfigNode::Kind::Scalar) {
      flatten_into(item, path + "." + std::to_string(i), out);
      continue;
    }
    scalars += (scalars.size() > 1 ? ", " : "") + item.value;
  }
  if (scalars.size() > 1 || node.items.empty()) out[path] = scalars + "]";
}

}  // namespace

std::map<std::string, std::string> flatten_config(const ConfigNode& config) {
  std::map<std::string, std::string> out;
  flatten_into(config, "", out);
  return out;
}

std::map<std::string, std::string> module_sources(const Experiment& e) {
  std::vector<std::pair<std::string, const ModuleConfig*>> modules = {{"flow", &e.flow}, {"detector", &e.detector}};
  for (const auto& f : e.features) modules.emplace_back("features." + f.name, &f);
  std::map<std::string, std::string> out;
  for (const auto& [key, m] : modules)
    if (m->descriptor->identity) out[key] = m->descriptor->identity(m->params);
  return out;
}

nlohmann::ordered_json provenance_json(const RunOrigin& origin, const Experiment& e, int threads, const CacheUse& cache) {
  const auto& build = build_info();
  auto splits = nlohmann::ordered_json::object();
  for (const auto& [split, scenes] : e.split_scenes) splits[split] = {{"scenes", scenes.size()}, {"names", scenes}};
  return {{"flowcalib_version", build.version},
          {"commit", build.commit},
          {"modified", build.dirty},
          {"command_line", origin.command_line},
          {"host", origin.host},
          {"started", origin.started},
          {"written", utc_timestamp()},
          {"threads", threads},
          {"dataset", {{"source", e.dataset.params.get_string("source")},
                       {"splits", splits},
                       {"sweep_rate_hz", e.data ? sweep_rate_hz(*e.data) : 0.0}}},  // detect compares a log's with it
          {"cache", {{"samples", cache.samples},
                     {"resumed", cache.resumed},
                     {"hit_rate", cache.samples > 0 ? static_cast<double>(cache.resumed) / static_cast<double>(cache.samples) : NAN}}},
          {"config", flatten_config(e.resolved)},
          {"sources", module_sources(e)}};
}

std::string provenance_line(const RunOrigin& origin, int threads) {
  return "flowcalib " + build_info().describe() + " on " + origin.host + ", started " + origin.started + ", " +
         std::to_string(threads) + " threads" + (origin.command_line.empty() ? "" : ": " + origin.command_line);
}

}  // namespace flowcalib
