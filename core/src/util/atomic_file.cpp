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
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path.string() + ": cannot write (cannot create " + tmp.filename().string() + " beside it)");
    out << content;
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      throw Error(path.string() + ": cannot write (" + std::to_string(content.size()) + " bytes; is the disk full or a file size limit set?)");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error(path.string() + ": cannot put the written file in place (" + ec.message() + ")");
  }
}

}  // namespace flowcalib
