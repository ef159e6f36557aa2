#pragma once
// Per-sample results on disk, keyed by a hash of everything that produced them: variants
// that share a flow compute it once, and an interrupted run resumes where it stopped.
#include <filesystem>
#include <optional>

#include "flowcalib/runner.hpp"

namespace flowcalib {

void save_record(const std::filesystem::path& file, const SampleRecord& record);
// The record, or nothing when the file is absent, truncated or of another format version.
std::optional<SampleRecord> load_record(const std::filesystem::path& file);

}  // namespace flowcalib
