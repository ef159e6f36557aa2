#pragma once
#include <filesystem>
#include <string>

namespace flowcalib {

// Atomic: written to a temporary file beside `path`, then renamed over it, so a reader sees
// the old content or the new, never a part.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

}  // namespace flowcalib
