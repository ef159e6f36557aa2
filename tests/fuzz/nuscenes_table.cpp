// A nuScenes table: the input's first byte picks one table of a small nuScenes-schema
// database (tests/data/lyft-schema), the rest of the input replaces it; the database is then
// indexed and every sweep's boxes are looked up, as a run does.
#include <array>

#include "flowcalib/util/error.hpp"
#include "fuzz_input.hpp"
#include "nuscenes_dataset.hpp"

namespace {

namespace fs = std::filesystem;
constexpr const char* kVersion = "v1.01-fixture";
constexpr std::array kTables = {"scene", "sample", "sample_data", "ego_pose", "calibrated_sensor", "sensor", "log",
                                "sample_annotation", "instance", "category", "attribute", "visibility", "map"};

// The database, copied once into the scratch folder; each input's table is restored after.
const fs::path& database() {
  static const fs::path root = [] {
    const auto r = flowcalib::fuzz::scratch() / "nuscenes";
    fs::create_directories(r);
    fs::copy(fs::path(FLOWCALIB_FUZZ_DATA) / "lyft-schema", r, fs::copy_options::recursive);
    return r;
  }();
  return root;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const fs::path table = database() / kVersion / (std::string(kTables[data[0] % kTables.size()]) + ".json");
  const fs::path original = fs::path(FLOWCALIB_FUZZ_DATA) / "lyft-schema" / kVersion / table.filename();
  flowcalib::fuzz::write_bytes(table, {reinterpret_cast<const char*>(data + 1), size - 1});
  try {
    flowcalib::NuScenesOptions options;
    options.dataroot = database().string();
    options.version = kVersion;
    const flowcalib::NuScenesDataset dataset(options);
    for (std::size_t s = 0; s < dataset.scenes().size(); ++s)
      for (std::size_t k = 0; k < dataset.scenes()[s].sweeps.size(); ++k) (void)dataset.boxes(s, k);
  } catch (const flowcalib::Error&) {
  }
  fs::copy_file(original, table, fs::copy_options::overwrite_existing);
  return 0;
}
