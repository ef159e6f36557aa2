#pragma once
// Typed parameters with defaults and one-line docs: plugins declare them in their
// descriptor, core declares its experiment sections the same way; a file's values are
// checked against them before anything runs.
#include <string>
#include <vector>

#include "flowcalib/config.hpp"

namespace flowcalib {

enum class ParamType { Bool, Int, Double, String, DoubleList, StringList };
const char* to_string(ParamType type);
// A number as a parameter default: shortest text that reads back the same ("0.6", "1e-09").
std::string param_text(double value);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  std::string default_value;         // YAML text, e.g. "0.5", "[1, 2]", "true"
  std::string doc;                   // one line
  std::vector<std::string> choices;  // allowed values of a String, empty = any
};

// Values checked against their specs, defaults filled in.
class Params {
 public:
  Params() = default;
  // Checks `node` (a Map or Null) against `specs`; errors name `context`, the key and the
  // value's origin, and suggest the closest valid key for an unknown one.
  Params(const std::vector<ParamSpec>& specs, const ConfigNode& node, std::string context);

  [[nodiscard]] bool get_bool(const std::string& name) const;
  [[nodiscard]] int get_int(const std::string& name) const;
  [[nodiscard]] double get_double(const std::string& name) const;
  [[nodiscard]] std::string get_string(const std::string& name) const;
  [[nodiscard]] std::vector<double> get_doubles(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> get_strings(const std::string& name) const;
  // The values as a YAML map (defaults included), for the resolved config and hashing.
  [[nodiscard]] const ConfigNode& node() const { return values_; }
  [[nodiscard]] const std::string& context() const { return context_; }

 private:
  [[nodiscard]] const ConfigNode& at(const std::string& name, ParamType type) const;
  std::vector<ParamSpec> specs_;
  ConfigNode values_;
  std::string context_;
};

}  // namespace flowcalib
