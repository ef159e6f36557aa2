#pragma once
// A run folder's lock (OUT/.lock, flock): a run takes it alone, the shards of one run
// (`--shard K/N`, on one machine or many) share it, so a second run into the same folder
// stops at once with an error naming the first's PID and host instead of mixing files.
// The kernel drops the lock when its process ends, however it ends.
#include <filesystem>

namespace flowcalib {

class RunLock {
 public:
  enum class Mode { Alone, Shared };
  // An Error naming the holder when the folder is taken.
  RunLock(const std::filesystem::path& run_dir, Mode mode);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace flowcalib
