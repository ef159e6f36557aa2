#pragma once
// What built this FlowCalib: the project's version and the git commit of its sources, for
// `flowcalib --version` and each run's provenance. In the runner, not core, so that a new
// commit does not change core's build identity (and with it every sample cache's key).
#include <string>

namespace flowcalib {

struct BuildInfo {
  std::string version;  // the CMake project version, "0.1.0"
  std::string commit;   // 40 hex digits, or "unknown" outside a git checkout
  bool dirty = false;   // tracked files differed from the commit when it was built
  [[nodiscard]] std::string describe() const { return version + " (" + commit + (dirty ? ", modified" : "") + ")"; }
};
const BuildInfo& build_info();

}  // namespace flowcalib
