#include "flowcalib/config/params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "flowcalib/config/scalars.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {

bool scalar_bool(const std::string& s, bool& out) {
  if (s == "true" || s == "True" || s == "yes" || s == "on") return out = true, true;
  if (s == "false" || s == "False" || s == "no" || s == "off") return out = false, true;
  return false;
}

bool scalar_int(const std::string& s, int& out) {
  const auto* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && ptr == end;
}

bool scalar_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

namespace {

// What a value of the type is, for errors: "an integer", "a number", "true or false".
std::string a_value_of(ParamType type) {
  switch (type) {
    case ParamType::Bool: return "true or false";
    case ParamType::Int: return "an integer";
    case ParamType::Double:
    case ParamType::DoubleList: return "a number";
    case ParamType::String:
    case ParamType::StringList: return "a string";
  }
  return "?";
}

bool scalar_fits(ParamType type, const std::string& s) {
  bool b = false;
  int i = 0;
  double d = 0;
  switch (type) {
    case ParamType::Bool: return scalar_bool(s, b);
    case ParamType::Int: return scalar_int(s, i);
    case ParamType::Double:
    case ParamType::DoubleList: return scalar_double(s, d);
    default: return true;
  }
}

bool is_list(ParamType type) { return type == ParamType::DoubleList || type == ParamType::StringList; }

void check_value(const ParamSpec& spec, const ConfigNode& value, const std::string& where) {
  const auto fail = [&](const std::string& what) {
    throw Error(value.origin.str() + ": " + where + spec.name + ": " + what);
  };
  if (is_list(spec.type)) {
    if (value.kind != ConfigNode::Kind::List) fail(std::string("expected a list (") + to_string(spec.type) + ")");
    for (const auto& item : value.items)
      if (item.kind != ConfigNode::Kind::Scalar || !scalar_fits(spec.type, item.value))
        fail("list entry '" + item.value + "' is not " + a_value_of(spec.type));
    return;
  }
  if (value.kind != ConfigNode::Kind::Scalar) fail("expected " + a_value_of(spec.type));
  if (!scalar_fits(spec.type, value.value))
    fail("'" + value.value + "' is not " + a_value_of(spec.type));
  if (!spec.choices.empty() &&
      std::find(spec.choices.begin(), spec.choices.end(), value.value) == spec.choices.end()) {
    fail("'" + value.value + "' is not one of: " + join(spec.choices));
  }
}

}  // namespace

namespace {
template <class T>
std::string shortest_text(T value) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}
}  // namespace

std::string param_text(double value) { return shortest_text(value); }
std::string param_text(float value) { return shortest_text(value); }

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
    case ParamType::DoubleList: return "list of double";
    case ParamType::StringList: return "list of string";
  }
  return "?";
}

namespace {

std::string folder_of_file(const std::string& file) {
  std::error_code ec;
  if (file.empty() || !std::filesystem::is_regular_file(file, ec)) return "";
  return std::filesystem::absolute(file, ec).parent_path().lexically_normal().string();
}

constexpr std::string_view kFolderOf = "<the folder of the file giving ";

// The default of `spec` for `section`: its folder_of_key_default's folder, or its text as YAML.
ConfigNode default_of(const ParamSpec& spec, const ConfigNode& section, const std::string& where) {
  const std::string_view text = spec.default_value;
  if (spec.type != ParamType::String || !text.starts_with(kFolderOf) || !text.ends_with(">"))
    return parse_yaml(spec.default_value, "default of " + where + spec.name);
  const auto* key = section.find(text.substr(kFolderOf.size(), text.size() - kFolderOf.size() - 1));
  return ConfigNode::scalar(key != nullptr ? folder_of_file(key->origin.file) : "");
}

}  // namespace

std::string folder_of_key_default(const std::string& key) { return std::string(kFolderOf) + key + ">"; }

Params::Params(const std::vector<ParamSpec>& specs, const ConfigNode& node, std::string context)
    : specs_(specs), values_(ConfigNode::map(node.origin)), context_(std::move(context)) {
  const std::string where = context_.empty() ? "" : context_ + ".";
  if (node.kind != ConfigNode::Kind::Null && !node.is_map())
    throw Error(node.origin.str() + ": " + context_ + ": expected a map of parameters");
  std::vector<std::string> names;
  for (const auto& s : specs_)
    if (s.name != kOtherKeys) names.push_back(s.name);
  const bool open = std::any_of(specs_.begin(), specs_.end(), [](const ParamSpec& s) { return s.name == kOtherKeys; });
  std::vector<std::pair<std::string, ConfigNode>> others;  // undeclared, where the specs allow them
  for (const auto& [key, value] : node.keys) {
    if (std::find(names.begin(), names.end(), key) != names.end()) continue;
    if (open) {
      others.emplace_back(key, value);
      continue;
    }
    const auto near = closest_match(key, names);
    throw Error(value.origin.str() + ": unknown key '" + where + clipped(key) + "'" +
                (near.empty() ? " (this section takes no keys)" : "; did you mean '" + where + near + "'?"));
  }
  for (const auto& spec : specs_) {
    if (spec.name == kOtherKeys) continue;
    const auto* given = node.find(spec.name);
    ConfigNode value = given ? *given : default_of(spec, node, where);
    if (!given) value.origin = {"default of " + where + spec.name, 0};
    check_value(spec, value, where);
    values_.keys.emplace_back(spec.name, std::move(value));
  }
  values_.keys.insert(values_.keys.end(), others.begin(), others.end());
}

const ConfigNode& Params::at(const std::string& name, ParamType type) const {
  for (const auto& spec : specs_)
    if (spec.name == name) {
      if (spec.type != type)
        throw Error(context_ + "." + name + " is declared " + to_string(spec.type) + ", read as " + to_string(type));
      return *values_.find(name);
    }
  throw Error(context_ + ": no parameter '" + name + "' is declared");
}

bool Params::get_bool(const std::string& name) const {
  bool out = false;
  scalar_bool(at(name, ParamType::Bool).value, out);
  return out;
}

int Params::get_int(const std::string& name) const {
  int out = 0;
  scalar_int(at(name, ParamType::Int).value, out);
  return out;
}

double Params::get_double(const std::string& name) const {
  double out = 0;
  scalar_double(at(name, ParamType::Double).value, out);
  return out;
}

std::string Params::get_string(const std::string& name) const { return at(name, ParamType::String).value; }

std::vector<double> Params::get_doubles(const std::string& name) const {
  std::vector<double> out;
  for (const auto& item : at(name, ParamType::DoubleList).items) {
    double d = 0;
    scalar_double(item.value, d);
    out.push_back(d);
  }
  return out;
}

std::vector<std::string> Params::get_strings(const std::string& name) const {
  std::vector<std::string> out;
  for (const auto& item : at(name, ParamType::StringList).items) out.push_back(item.value);
  return out;
}

}  // namespace flowcalib
