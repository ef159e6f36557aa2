#pragma once
#include <filesystem>
#include <string>

namespace flowcalib {

// Atomic: written to a temporary file beside `path`, then renamed over it, so a reader sees
// the old content or the new, never a part.
// This machine's host name ("host" if it has none), as temporaries, locks and provenance name it.
std::string host_name();

// The temporary is named PATH.tmp.HOST.PID.THREAD.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);
// Removes the temporaries in `dir` that a process of this host which no longer runs left
// (killed mid-write); those of live processes and of other hosts stay. How many.
int remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace flowcalib
