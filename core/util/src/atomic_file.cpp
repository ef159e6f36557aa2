#include "flowcalib/util/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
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
  const int fd = open_own_file(tmp, O_WRONLY | O_CREAT | O_TRUNC);
  std::size_t written = 0;
  while (written < content.size()) {
    const auto n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    written += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 || written < content.size()) {
    std::filesystem::remove(tmp, ec);
    throw Error(path.string() + ": cannot write (" + std::to_string(content.size()) + " bytes; is the disk full or a file size limit set?)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error(path.string() + ": cannot put the written file in place (" + ec.message() + ")");
  }
}

Error planted_link(const std::filesystem::path& path) {
  return Error(path.string() + ": is a symbolic link; flowcalib writes its own files there, never through a link (remove it)");
}

int open_own_file(const std::filesystem::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd >= 0) return fd;
  if (errno == ELOOP) throw planted_link(path);
  throw Error(path.string() + ": cannot open (" + std::strerror(errno) + ")");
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
