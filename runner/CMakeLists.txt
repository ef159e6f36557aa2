# flowcalib_runner: runs experiment files (fit, predict, the drive stage, tables, plots,
# provenance) over the samples core computes. A library of its own above core: the cache key
# of a sample is core's and the plugins' build identity, so changing what only evaluates
# keeps a cache. build_info.cpp (version, commit) is written at every build, here for that
# reason too.
set(build_info_cpp ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(flowcalib_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/src/build_info.cpp.in -DOUT=${build_info_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${build_info_cpp}
  COMMENT "FlowCalib's version and commit")
flowcalib_add_library(runner SOURCES
  ${build_info_cpp}
  src/experiment_runner.cpp
  src/provenance.cpp
  src/run_files.cpp
  src/run_lock.cpp
  src/drive_monitor.cpp
  src/drive_eval.cpp)
add_dependencies(flowcalib_runner flowcalib_build_info)
target_link_libraries(flowcalib_runner PUBLIC flowcalib_core PRIVATE flowcalib_plot)
