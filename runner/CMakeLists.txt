# flowcalib_runner: runs experiment files (fit, predict, the drive stage, tables) over the
# samples core computes. A library of its own above core: the cache key of a sample is
# core's and the plugins' build identity, so changing what only evaluates keeps a cache.
add_library(flowcalib_runner SHARED
  src/experiment_runner.cpp
  src/drive_monitor.cpp
  src/drive_eval.cpp)
add_library(flowcalib::runner ALIAS flowcalib_runner)
target_include_directories(flowcalib_runner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(flowcalib_runner PUBLIC flowcalib_core)
set_target_properties(flowcalib_runner PROPERTIES OUTPUT_NAME flowcalib_runner EXPORT_NAME runner)
flowcalib_set_warnings(flowcalib_runner)
