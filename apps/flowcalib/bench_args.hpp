#pragma once
// What the `bench` commands share: their flags, their clock and their JSON output.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "commands.hpp"
#include "flowcalib/error.hpp"
#include "flowcalib/config.hpp"

namespace flowcalib::cli {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct BenchArgs {
  std::map<std::string, std::string> values;
  [[nodiscard]] std::string get(const std::string& key, const std::string& fallback) const {
    const auto it = values.find(key);
    return it == values.end() ? fallback : it->second;
  }
};

inline BenchArgs parse(const Args& args, std::size_t from, const std::vector<std::string>& keys) {
  BenchArgs b;
  for (std::size_t i = from; i < args.size(); ++i) {
    if (std::find(keys.begin(), keys.end(), args[i]) == keys.end() || i + 1 >= args.size())
      throw Error("bench: unexpected '" + args[i] + "'; options: " + join(keys, " "));
    b.values[args[i]] = args[i + 1];
    ++i;
  }
  return b;
}

inline void emit(const std::string& json, const std::string& out) {
  std::cout << json;
  if (!out.empty()) {
    std::ofstream f(out);
    f << json;
    if (!f) throw Error(out + ": cannot write");
  }
}

int bench_flow(const BenchArgs& args);
int bench_train(const BenchArgs& args);

}  // namespace flowcalib::cli
