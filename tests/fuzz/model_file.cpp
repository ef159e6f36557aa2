// A model file (model.fcm) as the detectors load it: the container, then its YAML header,
// and motion_geometry's header read and checked whole. Both kinds the shipped detectors
// write are tried; the one the file is not fails at once.
#include "flowcalib/config/config.hpp"
#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"
#include "fitted.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = flowcalib::fuzz::input_file("model.fcm", data, size);
  try {
    (void)flowcalib::motion_geometry::load_fitted(file);
  } catch (const flowcalib::Error&) {
  }
  for (const char* kind : {"flowcalib_net", "motion_geometry"}) {
    try {
      const auto model = flowcalib::nn::load_model(file, kind, 2);
      (void)flowcalib::parse_yaml(model.header, file.string());
    } catch (const flowcalib::Error&) {
    }
  }
  return 0;
}
