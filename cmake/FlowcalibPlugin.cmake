# flowcalib_add_plugin(NAME SOURCES ... [LIBS ...] [OUTPUT_DIR dir] [NO_INSTALL])
# Builds a FlowCalib plugin: a shared library named flowcalib_<NAME>.so with hidden
# visibility that exports only its descriptor (FLOWCALIB_PLUGIN in plugin.hpp).
function(flowcalib_add_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIR" "SOURCES;LIBS" ${ARGN})
  set(target flowcalib_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  set_property(GLOBAL APPEND PROPERTY FLOWCALIB_PLUGIN_TARGETS ${target})  # what the tests load
  if(TARGET flowcalib::core)
    target_link_libraries(${target} PRIVATE flowcalib::core ${ARG_LIBS})
  else()
    target_link_libraries(${target} PRIVATE flowcalib_core ${ARG_LIBS})
  endif()
  if(COMMAND flowcalib_set_warnings)
    flowcalib_set_warnings(${target})
  endif()
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR ${FLOWCALIB_PLUGIN_OUTPUT_DIR})
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${target}
    LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(NOT ARG_NO_INSTALL AND FLOWCALIB_PLUGIN_INSTALL_DIR)
    install(TARGETS ${target} LIBRARY DESTINATION ${FLOWCALIB_PLUGIN_INSTALL_DIR})
  endif()
endfunction()
