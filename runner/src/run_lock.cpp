#include "flowcalib/runner/run_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <string>

#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {

RunLock::RunLock(const std::filesystem::path& run_dir, Mode mode) {
  const auto file = run_dir / ".lock";
  fd_ = open_own_file(file, O_RDWR | O_CREAT);
  if (::flock(fd_, (mode == Mode::Alone ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
    std::array<char, 256> holder{};
    const auto n = ::pread(fd_, holder.data(), holder.size() - 1, 0);
    std::string who(holder.data(), n > 0 ? static_cast<std::size_t>(n) : 0);
    while (!who.empty() && who.back() == '\n') who.pop_back();
    ::close(fd_);
    throw Error(run_dir.string() + ": another run is writing into this folder (" +
                (who.empty() ? std::string("shards of a run") : "pid " + who) + ", per " + file.string() +
                "); wait for it to end or give another --out");
  }
  if (mode == Mode::Alone) {  // who holds it, for the next one's message
    const std::string who = std::to_string(getpid()) + " on " + host_name() + "\n";
    const bool noted = ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, who.data(), who.size(), 0) == static_cast<ssize_t>(who.size());
    (void)noted;  // the lock holds without the note: the next run's message then lacks the PID
  }
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace flowcalib
