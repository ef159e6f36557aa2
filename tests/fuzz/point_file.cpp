// Point files as `flowcalib flow` and the dataset readers read them. One target per format,
// built from this file with FLOWCALIB_FUZZ_POINT_FILE set to the file name the reader is given
// (KITTI ".bin", nuScenes ".pcd.bin", PCD ".pcd" ascii and binary).
#include "flowcalib/util/error.hpp"
#include "flowcalib/data/point_files.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = flowcalib::fuzz::input_file(FLOWCALIB_FUZZ_POINT_FILE, data, size);
  try {
    const auto cloud = flowcalib::read_point_file(file);
    // Channels as long as the cloud, or absent (invalid points are the pipeline's to drop).
    const auto n = static_cast<std::size_t>(cloud.size());
    const auto fits = [n](std::size_t channel) { return channel == 0 || channel == n; };
    if (!fits(cloud.intensity.size()) || !fits(cloud.ring.size()) || !fits(cloud.time.size())) __builtin_trap();
  } catch (const flowcalib::Error&) {
  }
  return 0;
}
