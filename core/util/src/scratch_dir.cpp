#include "flowcalib/util/scratch_dir.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <vector>

#include "flowcalib/util/error.hpp"

namespace flowcalib {

ScratchDir::ScratchDir(const std::string& prefix) {
  const auto pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  if (::mkdtemp(name.data()) == nullptr) throw Error(pattern + ": cannot make a scratch folder: " + std::strerror(errno));
  path_ = name.data();
}

ScratchDir::~ScratchDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

}  // namespace flowcalib
