#pragma once
// What the `bench` commands share: their flags, their clock and their JSON output.
#include <chrono>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flowcalib/config/config.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::cli {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The options of every benchmark; each `bench` subcommand registers those it reads.
struct BenchArgs {
  int sweeps = 200, threads = 0, scenes = 850, pairs = 4, samples = 5000, seed = 1;
  std::string dir = "build/bench-nuscenes", source = "nuscenes", plugins = "icp,ceres_rigid,nsfp", nsfp, params = "{}", out;
};

inline void emit(const nlohmann::ordered_json& json, const std::string& out) {
  const std::string text = json.dump(2) + "\n";
  std::cout << text;
  if (out.empty()) return;
  if (const auto dir = std::filesystem::path(out).parent_path(); !dir.empty()) std::filesystem::create_directories(dir);
  write_file_atomic(out, text);
}

int bench_flow(const BenchArgs& args);
int bench_train(const BenchArgs& args);

}  // namespace flowcalib::cli
