// A plugin built against another ABI version.
#include "flowcalib/plugin/plugin.hpp"

namespace wrong_abi {
int abi_version() { return flowcalib::kPluginAbiVersion + 100; }
const flowcalib::PluginDescriptor& descriptor() {
  static const flowcalib::PluginDescriptor d;
  return d;
}
}  // namespace wrong_abi

BOOST_DLL_ALIAS(wrong_abi::abi_version, flowcalib_plugin_abi)
BOOST_DLL_ALIAS(wrong_abi::descriptor, flowcalib_plugin_descriptor)
