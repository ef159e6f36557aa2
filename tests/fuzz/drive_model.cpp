// A drive_model.yaml as the drive stage loads it (drive.calibration, detect --drive-model, a
// model's own): every value checked, any failure an Error naming the file.
#include "flowcalib/runner/drive_eval.hpp"
#include "flowcalib/util/error.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = flowcalib::fuzz::input_file("drive_model.yaml", data, size);
  try {
    (void)flowcalib::load_drive_calibration(file.string());
  } catch (const flowcalib::Error&) {
  }
  return 0;
}
