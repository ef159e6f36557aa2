// `flowcalib schema`: a JSON Schema (draft 2020-12) of the experiment file, built from the
// parameter tables that read it (core's sections and every plugin on the search path), for
// editors' YAML language servers and for checking files without running them (README,
// "Experiment files in an editor"). Variants take dotted keys (`detector.params.model`) as
// the runner merges them, so each section key is also listed by its path.
#include <nlohmann/json.hpp>

#include <iostream>
#include <map>

#include "commands.hpp"
#include "param_json.hpp"
#include "flowcalib/pipeline/experiment.hpp"
#include "flowcalib/plugin/registry.hpp"

namespace flowcalib::cli {
namespace {

using Json = nlohmann::ordered_json;

Json value_schema(ParamType type, const std::vector<std::string>& choices) {
  if (!choices.empty()) return {{"enum", choices}};
  switch (type) {
    case ParamType::Bool: return {{"type", "boolean"}};
    case ParamType::Int: return {{"type", "integer"}};
    case ParamType::Double: return {{"type", "number"}};
    case ParamType::DoubleList: return {{"type", "array"}, {"items", {{"type", "number"}}}};
    case ParamType::StringList: return {{"type", "array"}, {"items", {{"type", {"string", "number", "boolean"}}}}};
    case ParamType::String: break;
  }
  return {{"type", {"string", "number", "boolean"}}};  // a YAML scalar read as text
}

Json param_schema(const ParamSpec& p) {
  Json s = p.type == ParamType::StringList && !p.choices.empty()
               ? Json{{"type", "array"}, {"items", {{"enum", p.choices}}}}
               : value_schema(p.type, p.choices);
  s["description"] = p.doc;
  if (const auto d = param_json(p)["default"]; !d.is_null()) s["default"] = d;
  return s;
}

// A map of `specs`' keys; a table with kOtherKeys takes keys of its own besides.
Json section_schema(const std::vector<ParamSpec>& specs, const std::string& description) {
  Json properties = Json::object();
  bool open = false;
  for (const auto& spec : specs) {
    if (spec.name == kOtherKeys) open = true;
    else properties[spec.name] = param_schema(spec);
  }
  return {{"type", "object"}, {"description", description}, {"properties", properties}, {"additionalProperties", open}};
}

Json plugin_name_schema(const std::vector<const PluginDescriptor*>& plugins) {
  std::vector<std::string> names;
  for (const auto* p : plugins) names.push_back(p->name);
  return {{"anyOf", Json::array({Json{{"enum", names}},
                                  Json{{"type", "string"}, {"pattern", "\\.so$"}, {"description", "a plugin library's path"}}})}};
}

// `{plugin, params}` (features: and `name`), params checked against the named plugin's table.
Json module_schema(PluginKind kind, const std::vector<const PluginDescriptor*>& plugins) {
  Json properties = {{"plugin", plugin_name_schema(plugins)}, {"params", {{"type", "object"}}}};
  if (kind == PluginKind::Features) properties["name"] = {{"type", "string"}, {"description", "the feature block's name (default: the plugin's)"}};
  Json by_plugin = Json::array();
  for (const auto* p : plugins)
    by_plugin.push_back({{"if", {{"properties", {{"plugin", {{"const", p->name}}}}}}},
                         {"then", {{"properties", {{"params", section_schema(p->params, p->description)}}}}}});
  return {{"type", "object"}, {"properties", properties}, {"additionalProperties", false}, {"allOf", by_plugin}};
}

// The keys of all `plugins`, a key whose plugins differ in type taking any of their values.
std::map<std::string, Json> union_of_params(const std::vector<const PluginDescriptor*>& plugins) {
  std::map<std::string, Json> out;
  for (const auto* p : plugins)
    for (const auto& spec : p->params) {
      if (spec.name == kOtherKeys) continue;
      auto s = param_schema(spec);
      s["description"] = p->name + ": " + spec.doc;
      const auto [at, added] = out.emplace(spec.name, s);
      if (!added && at->second.value("type", Json()) != s.value("type", Json())) at->second = {{"description", "a key of several plugins"}};
    }
  return out;
}

Json experiment_schema(const PluginRegistry& registry) {
  std::map<PluginKind, std::vector<const PluginDescriptor*>> by_kind;
  for (const auto* p : registry.plugins()) by_kind[p->kind].push_back(p);
  Json defs = Json::object(), top = Json::object(), dotted = Json::object();
  for (const auto& [name, specs] : core_sections()) {
    defs[name] = section_schema(specs, "core's " + name + " section");
    for (const auto& spec : specs) dotted[name + "." + spec.name] = param_schema(spec);
  }
  // dataset: `source` names a dataset plugin, its keys beside it; another source's are ignored.
  auto& dataset = defs["dataset"]["properties"];
  dataset["source"] = dotted["dataset.source"] = plugin_name_schema(by_kind[PluginKind::Dataset]);
  for (const auto& [key, s] : union_of_params(by_kind[PluginKind::Dataset])) dataset[key] = dotted["dataset." + key] = s;
  for (const auto& [name, kind] : {std::pair{"flow", PluginKind::Flow}, std::pair{"detector", PluginKind::Detector}}) {
    defs[name] = module_schema(kind, by_kind[kind]);
    dotted[std::string(name) + ".plugin"] = plugin_name_schema(by_kind[kind]);
    dotted[std::string(name) + ".params"] = {{"type", "object"}};
    for (const auto& [key, s] : union_of_params(by_kind[kind])) dotted[std::string(name) + ".params." + key] = s;
  }
  defs["features"] = {{"type", "array"}, {"items", module_schema(PluginKind::Features, by_kind[PluginKind::Features])}};
  const Json text = {{"type", {"string", "number"}}};
  top["_base_"] = {{"description", "experiment files this one extends, relative to it"},
                   {"anyOf", Json::array({Json{{"type", "string"}}, Json{{"type", "array"}, {"items", {{"type", "string"}}}}})}};
  for (const auto& key : experiment_sections()) top[key] = defs.contains(key) ? Json{{"$ref", "#/$defs/" + key}} : text;
  top["plugin_paths"] = {{"type", "array"}, {"items", {{"type", "string"}}}, {"description", "folders searched for plugins, relative to the file"}};
  Json variant = {{"type", {"object", "null"}}, {"properties", top}, {"additionalProperties", false}};
  variant["properties"].erase("variants");
  variant["properties"].update(dotted);
  defs["variant"] = variant;
  top["variants"] = {{"type", "object"}, {"description", "NAME: {overrides}, section maps or dotted keys"},
                     {"additionalProperties", {{"$ref", "#/$defs/variant"}}}};
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"$id", "https://flowcalib.invalid/experiment.schema.json"},
          {"title", "FlowCalib experiment file"},
          {"type", "object"},
          {"properties", top},
          {"additionalProperties", false},
          {"$defs", defs}};
}

}  // namespace

void add_schema_command(CLI::App& app, Globals& /*g*/) {
  auto* schema = app.add_subcommand("schema", "a JSON Schema of the experiment file (core's sections and every plugin's params) for editors and checkers");
  schema->callback([] { std::cout << experiment_schema(PluginRegistry(PluginRegistry::default_search_path())).dump(2) << "\n"; });
}

}  // namespace flowcalib::cli
