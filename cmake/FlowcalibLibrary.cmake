# flowcalib_add_library(NAME SOURCES file...): one layer of FlowCalib, the shared library
# flowcalib_NAME (flowcalib::NAME in the build tree and in the installed package), its
# public headers in the folder's include/, the project's warnings on.
function(flowcalib_add_library name)
  cmake_parse_arguments(arg "" "" "SOURCES" ${ARGN})
  add_library(flowcalib_${name} SHARED ${arg_SOURCES})
  add_library(flowcalib::${name} ALIAS flowcalib_${name})
  target_include_directories(flowcalib_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(flowcalib_${name} PROPERTIES OUTPUT_NAME flowcalib_${name} EXPORT_NAME ${name})
  flowcalib_set_warnings(flowcalib_${name})
endfunction()
