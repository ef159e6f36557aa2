# config: the YAML tree with origins, _base_, --set, typed parameters (Params, ParamTable), the
# drive section's options.
flowcalib_add_library(config LAYERS util SOURCES src/config.cpp src/params.cpp src/drive_options.cpp)
target_link_libraries(flowcalib_config PRIVATE yaml-cpp)
