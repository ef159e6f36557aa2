#pragma once
// A YAML scalar read as a parameter of each type reads it (params.cpp), for whoever hands
// parameters on (the `python` plugins): true when `text` is one, its value in `out`.
#include <string>

namespace flowcalib {

bool scalar_bool(const std::string& text, bool& out);      // true/True/yes/on, false/False/no/off
bool scalar_int(const std::string& text, int& out);        // decimal, within int
bool scalar_double(const std::string& text, double& out);  // finite numbers only

}  // namespace flowcalib
