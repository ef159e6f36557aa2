#pragma once
// One sample as the pipeline computed it (records.hpp), the cache keeps it (record_cache.hpp)
// and the runner fits and evaluates on it.
#include <cstdint>
#include <limits>
#include <string>

#include "flowcalib/geometry/types.hpp"
#include "flowcalib/pipeline/preprocess.hpp"

namespace flowcalib {

// What one sample became; a skipped sample keeps its reason and no input.
struct SampleRecord {
  std::string id, split;
  std::string scene;  // the scene's name: in drive and knock modes, the drive
  double time = 0;    // the keyframe's time, seconds from the scene's first sweep
  double knock_time = std::numeric_limits<double>::infinity();  // the scene's knock (knock mode), else infinite
  SampleTruth truth;  // what the keyframe carries
  DetectorSample input;
  PreprocessStats stats;
  std::string skip_reason;
  double seconds = 0;  // preprocessing, flow and features
  bool from_cache = false;  // read back from the run's cache, not computed by this process
  std::uint64_t data_fingerprint = 0;  // of the files it was computed from (files_fingerprint)
};

}  // namespace flowcalib
