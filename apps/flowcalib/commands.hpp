#pragma once
#include <string>
#include <vector>

namespace flowcalib::cli {

using Args = std::vector<std::string>;
int run(const Args& args);
int validate(const Args& args);
int plugins(const Args& args);
int sections(const Args& args);
int synth(const Args& args);
int picture(const Args& args);
int bench(const Args& args);

}  // namespace flowcalib::cli
