#pragma once
#include <filesystem>
#include <string>

namespace flowcalib {

// A fresh folder of its own under the system's temporary folder (mkdtemp: no other process
// or planted link has it), removed with everything in it when this goes.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix);  // TMPDIR/PREFIX-XXXXXX; an Error if it cannot be made
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace flowcalib
