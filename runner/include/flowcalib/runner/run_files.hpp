#pragma once
// The run folder's own files (config.resolved.yaml, tables.md, tables_long.csv) over every
// variant folder it holds, not only those of the run that writes them: a run of one variant
// (--variant) into a folder of others leaves the others listed, and `detect --model
// RUN/OTHER` finds their config.
#include <filesystem>
#include <string>
#include <vector>

#include "flowcalib/pipeline/experiment.hpp"

namespace flowcalib {

// Writes the three files over `experiments`, and with `others_too` (a run of some of the
// file's variants) over the other variants the folder's config.resolved.yaml listed, in its
// order, then the new ones; only variants whose folder holds a metrics.json. Returns the
// Markdown of tables.md.
std::string write_run_files(const std::filesystem::path& out, const std::vector<Experiment>& experiments, bool others_too);

}  // namespace flowcalib
