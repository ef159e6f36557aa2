#pragma once
// A parameter table's entry for machines: `sections --json`, `plugins describe --json` and
// `schema` print the same names, types, typed defaults, choices and docs.
#include <nlohmann/json.hpp>

#include "flowcalib/config/params.hpp"

namespace flowcalib::cli {

// {name, type, default (typed: a number, a bool, a list; the YAML text as default_yaml), choices, doc}.
nlohmann::ordered_json param_json(const ParamSpec& p);

}  // namespace flowcalib::cli
