#include "flowcalib/util/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include <fstream>
#include <thread>

#include "flowcalib/util/error.hpp"

namespace flowcalib {

std::string host_name() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) return "host";
  return host;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  // A name of this host, process and thread alone: writers of the same file never share one.
  const std::filesystem::path tmp = path.string() + ".tmp." + host_name() + "." + std::to_string(getpid()) + "." +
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

int remove_stale_temporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return 0;
  const std::string mine = ".tmp." + host_name() + ".";
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(mine);
    if (at == std::string::npos) continue;
    const long pid = std::strtol(name.c_str() + at + mine.size(), nullptr, 10);
    if (pid <= 0 || (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)) removed += std::filesystem::remove(entry.path(), ec);
  }
  return removed;
}

}  // namespace flowcalib
