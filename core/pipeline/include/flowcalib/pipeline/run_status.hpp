#pragma once
// `flowcalib status`: how far a run's cache has come, read from its folder alone, so it
// works while shards are still running anywhere that shares the folder.
#include <filesystem>
#include <string>

namespace flowcalib {

// Per upstream cache (the variants it serves), samples done and missing, per shard when
// shards wrote it, the recent rate and an ETA; an Error naming the folder when it holds no
// run cache.
std::string run_status(const std::filesystem::path& run_dir);

}  // namespace flowcalib
