#pragma once
#include <filesystem>
#include <string>

#include "flowcalib/util/error.hpp"

namespace flowcalib {

// Atomic: written to a temporary file beside `path`, then renamed over it, so a reader sees
// the old content or the new, never a part.
// This machine's host name ("host" if it has none), as temporaries, locks and provenance name it.
std::string host_name();

// The temporary is named PATH.tmp.HOST.PID.THREAD, opened without following a link there.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);
// open(2) of a file of a run's own: a symbolic link planted in its place is refused, not
// followed (an Error naming it), as is any other failure; the descriptor, close-on-exec.
int open_own_file(const std::filesystem::path& path, int flags);
// The error of a link found where a run writes its own file or folder.
Error planted_link(const std::filesystem::path& path);
// Removes the temporaries in `dir` that a process of this host which no longer runs left
// (killed mid-write); those of live processes and of other hosts stay. How many.
int remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace flowcalib
