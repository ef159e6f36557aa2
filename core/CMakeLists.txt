# Core in layers, each folder one library that links only the layers below it (the order
# here; docs/ARCHITECTURE.md) and has an include root of its own, flowcalib/<layer>/...:
#   util < geometry < config < nn < data < eval < plugin < pipeline
# nn, the NN toolkit, is a static library that only what trains or stores a model links
# (its code then lies inside those plugins, whose build identity keys the cache).
foreach(layer util geometry config nn data eval plugin pipeline)
  add_subdirectory(${layer})
endforeach()

# flowcalib::core: every layer but nn, what a plugin and the runner link.
add_library(flowcalib_core INTERFACE)
add_library(flowcalib::core ALIAS flowcalib_core)
target_link_libraries(flowcalib_core INTERFACE flowcalib_pipeline flowcalib_eval)
set_target_properties(flowcalib_core PROPERTIES EXPORT_NAME core)
