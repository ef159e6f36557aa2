#pragma once
#include <string>
#include <vector>

#include "flowcalib/runner.hpp"

namespace flowcalib::cli {

using Args = std::vector<std::string>;
// `run`'s arguments: FILE, --set, --out, --variant, --shard.
RunRequest parse_run_request(const Args& args);
// The integer value of a command-line flag; an Error naming the flag otherwise.
int int_flag(const std::string& flag, const std::string& text);
// "R,P,Y" degrees; an Error naming the flag otherwise.
Eigen::Vector3d parse_angles(const std::string& flag, const std::string& text);
int run(const Args& args);
int validate(const Args& args);
int plugins(const Args& args);
int sections(const Args& args);
int synth(const Args& args);
int picture(const Args& args);
int bench(const Args& args);
int flow(const Args& args);
int compare(const Args& args);
int slurm(const Args& args);
int status(const Args& args);
int detect(const Args& args);

}  // namespace flowcalib::cli
