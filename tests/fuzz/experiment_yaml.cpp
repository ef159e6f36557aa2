// An experiment file as `flowcalib validate` reads it: parsed, its `_base_` included, its
// variants expanded and each resolved against core's sections. An input with a line "#8<"
// is two files: what comes before is experiment.yaml, what comes after base.yaml, which the
// first may include. No plugins are loaded: a flow or detector section ends in an Error
// naming the plugin, after every core section has been checked.
#include "flowcalib/config/config.hpp"
#include "flowcalib/pipeline/experiment.hpp"
#include "flowcalib/util/error.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto cut = input.find("\n#8<\n");
  const auto dir = flowcalib::fuzz::scratch();
  flowcalib::fuzz::write_bytes(dir / "experiment.yaml", input.substr(0, cut));
  if (cut == std::string_view::npos)
    fs::remove(dir / "base.yaml");
  else
    flowcalib::fuzz::write_bytes(dir / "base.yaml", input.substr(cut + 5));
  static const flowcalib::PluginRegistry no_plugins({});
  try {
    const auto root = flowcalib::load_config_file(dir / "experiment.yaml");
    for (const auto& [name, config] : flowcalib::expand_variants(root)) (void)flowcalib::resolve_experiment(config, name, no_plugins);
  } catch (const flowcalib::Error&) {
  }
  return 0;
}
