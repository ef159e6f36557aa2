#pragma once
// Per-sample results on disk, keyed by a hash of everything that produced them: variants
// that share a flow compute it once, and an interrupted run resumes where it stopped.
#include <filesystem>
#include <optional>
#include <string>

#include "flowcalib/pipeline/sample_record.hpp"
#include "flowcalib/util/atomic_file.hpp"

namespace flowcalib {

// Written whole under a temporary name, then renamed: concurrent writers of one file leave
// one intact copy, and a killed writer leaves no part of one.
void save_record(const std::filesystem::path& file, const SampleRecord& record);

// A record read back; `problem` names the file and what is wrong when one is there but
// unusable (truncated, checksum mismatch, another format version). Absent: neither.
struct CachedRecord {
  std::optional<SampleRecord> record;
  std::string problem;
};
CachedRecord load_record(const std::filesystem::path& file);

}  // namespace flowcalib
