#include "flowcalib/atomic_file.hpp"

#include <unistd.h>

#include <fstream>
#include <thread>

#include "flowcalib/error.hpp"

namespace flowcalib {

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  // A name of this process and thread alone: writers of the same file never share one.
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(getpid()) + "." +
                                    std::to_string(std::hash<std::thread::id>()(std::this_thread::get_id()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(tmp.string() + ": cannot write");
    out << content;
    if (!out.flush()) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw Error(tmp.string() + ": write failed");
    }
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace flowcalib
