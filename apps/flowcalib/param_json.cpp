#include "param_json.hpp"

#include <cmath>

#include "flowcalib/config/config.hpp"
#include "flowcalib/config/scalars.hpp"

namespace flowcalib::cli {
namespace {

// A YAML scalar of a parameter's type as JSON: what --json prints for a default.
nlohmann::ordered_json typed(const std::string& text, ParamType type) {
  double number = 0;
  switch (type) {
    case ParamType::Bool: return text == "true";
    case ParamType::Int:
    case ParamType::Double:
    case ParamType::DoubleList:
      if (!scalar_double(text, number)) return text;
      if (type == ParamType::Int) return static_cast<long long>(number);
      return std::isfinite(number) ? nlohmann::ordered_json(number) : nlohmann::ordered_json(text);  // JSON has no infinity
    default: return text;
  }
}

}  // namespace

// A parameter for machines (`--json`): its name, type, default (typed; the YAML text too), choices and doc.
nlohmann::ordered_json param_json(const ParamSpec& p) {
  const auto node = parse_yaml(p.default_value, "default of " + p.name);
  nlohmann::ordered_json value;
  if (node.kind == ConfigNode::Kind::List) {
    value = nlohmann::ordered_json::array();
    for (const auto& item : node.items) value.push_back(typed(item.value, p.type));
  } else {
    value = node.kind == ConfigNode::Kind::Null ? nlohmann::ordered_json(nullptr) : typed(node.value, p.type);
  }
  return {{"name", p.name}, {"type", to_string(p.type)}, {"default", value}, {"default_yaml", p.default_value},
          {"choices", p.choices}, {"doc", p.doc}};
}

}  // namespace flowcalib::cli
