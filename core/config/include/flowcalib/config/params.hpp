#pragma once
// Typed parameters with defaults and one-line docs: plugins declare them in their
// descriptor, core declares its experiment sections the same way; a file's values are
// checked against them before anything runs.
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "flowcalib/config/config.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {

enum class ParamType { Bool, Int, Double, String, DoubleList, StringList };
const char* to_string(ParamType type);
// A number as text: the shortest that reads back as the same value of its type ("0.6",
// "1e-09"; a float 0.008F is "0.008"), so a model header or a default round-trips exactly.
std::string param_text(double value);
std::string param_text(float value);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  std::string default_value;         // YAML text, e.g. "0.5", "[1, 2]", "true"
  std::string doc;                   // one line
  std::vector<std::string> choices;  // allowed values of a String, empty = any
};

// A String spec's default that takes the absolute folder of the file giving the section's
// key `key` ("" where that is no file: --set, standard input), so that a resolved config
// keeps where the experiment was, for what a plugin reads beside it (a Python module, say).
std::string folder_of_key_default(const std::string& key);  // "<the folder of the file giving KEY>"

// A spec of this name lets a section take keys it does not declare: they pass through
// unchecked, in node() (a plugin that hands its parameters on, as `python` does).
inline constexpr const char* kOtherKeys = "*";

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

namespace flowcalib {

// options.validate() with its Error "KEY: what is wrong" told about the section:
// "CONTEXT.KEY: what is wrong". ParamTable::read checks what it reads so.
template <class Options>
void validate_in(const std::string& context, const Options& options) {
  try {
    options.validate();
  } catch (const Error& e) {
    throw Error(context + "." + e.what());
  }
}

// One list that ties each parameter to a field of an options struct, so its type, default
// (the struct's own initialiser), doc and reading are written once:
//   ParamTable<IcpOptions> t;
//   t.add("max_iterations", [](auto& o) -> auto& { return o.max_iterations; }, "ICP iterations");
//   t.specs();       // for the descriptor, defaults from IcpOptions{}
//   t.read(params);  // a filled IcpOptions
// Enumerations are strings with their choices, converted by add_enum's name table.
template <class Options>
class ParamTable {
 public:
  template <class Field>
  ParamTable& add(std::string name, Field field, std::string doc) {
    using T = std::remove_reference_t<std::invoke_result_t<Field, Options&>>;
    Options defaults;
    ParamSpec spec{name, type_of<T>(), text(field(defaults)), std::move(doc), {}};
    specs_.push_back(std::move(spec));
    readers_.push_back([name, field](const Params& p, Options& o) { field(o) = get<T>(p, name); });
    return *this;
  }

  template <class Field, class Enum = std::remove_reference_t<std::invoke_result_t<Field, Options&>>>
  ParamTable& add_enum(std::string name, Field field, std::vector<std::pair<Enum, std::string>> names, std::string doc) {
    Options defaults;
    ParamSpec spec{name, ParamType::String, "", std::move(doc), {}};
    for (const auto& [value, label] : names) {
      spec.choices.push_back(label);
      if (value == field(defaults)) spec.default_value = label;
    }
    specs_.push_back(std::move(spec));
    readers_.push_back([name, field, names](const Params& p, Options& o) {
      const auto label = p.get_string(name);
      for (const auto& [value, l] : names)
        if (l == label) field(o) = value;
    });
    return *this;
  }

  [[nodiscard]] const std::vector<ParamSpec>& specs() const { return specs_; }
  // The filled options, checked by their validate() where they have one: it throws an
  // Error "KEY: what is wrong", which comes out prefixed with the section ("dataset.KEY: ...").
  [[nodiscard]] Options read(const Params& p) const {
    Options o;
    for (const auto& r : readers_) r(p, o);
    if constexpr (requires { o.validate(); }) validate_in(p.context(), o);
    return o;
  }

 private:
  template <class T>
  static constexpr ParamType type_of() {
    if constexpr (std::is_same_v<T, bool>) return ParamType::Bool;
    else if constexpr (std::is_integral_v<T>) return ParamType::Int;
    else if constexpr (std::is_floating_point_v<T>) return ParamType::Double;
    else if constexpr (std::is_same_v<T, std::string>) return ParamType::String;
    else if constexpr (std::is_same_v<T, std::vector<double>>) return ParamType::DoubleList;
    else return ParamType::StringList;
  }
  template <class T>
  static std::string text(const T& v) {
    if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
    else if constexpr (std::is_integral_v<T>) return std::to_string(v);
    else if constexpr (std::is_floating_point_v<T>) return param_text(v);
    else if constexpr (std::is_same_v<T, std::string>) return v.empty() ? "\"\"" : v;  // YAML's empty string, not null
    else {
      std::string out = "[";
      for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + text(v[i]);
      return out + "]";
    }
  }
  template <class T>
  static T get(const Params& p, const std::string& name) {
    if constexpr (std::is_same_v<T, bool>) return p.get_bool(name);
    else if constexpr (std::is_integral_v<T>) return static_cast<T>(p.get_int(name));
    else if constexpr (std::is_floating_point_v<T>) return static_cast<T>(p.get_double(name));
    else if constexpr (std::is_same_v<T, std::string>) return p.get_string(name);
    else if constexpr (std::is_same_v<T, std::vector<double>>) return p.get_doubles(name);
    else return p.get_strings(name);
  }

  std::vector<ParamSpec> specs_;
  std::vector<std::function<void(const Params&, Options&)>> readers_;
};

}  // namespace flowcalib
