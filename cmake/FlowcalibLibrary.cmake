# flowcalib_add_library(NAME [STATIC] SOURCES file... [LAYERS layer...]): one layer of FlowCalib,
# the library flowcalib_NAME (flowcalib::NAME in the build tree and in the installed package;
# shared unless STATIC), its public headers in the folder's include/flowcalib/NAME/, linking
# the LAYERS below it publicly, the project's warnings on. A layer sees the headers of the
# layers it links and no others: an include of a higher layer's header fails to compile.
function(flowcalib_add_library name)
  cmake_parse_arguments(arg "STATIC" "" "SOURCES;LAYERS" ${ARGN})
  set(type SHARED)
  if(arg_STATIC)
    set(type STATIC)
  endif()
  add_library(flowcalib_${name} ${type} ${arg_SOURCES})
  add_library(flowcalib::${name} ALIAS flowcalib_${name})
  target_include_directories(flowcalib_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  foreach(layer IN LISTS arg_LAYERS)
    target_link_libraries(flowcalib_${name} PUBLIC flowcalib_${layer})
  endforeach()
  set_target_properties(flowcalib_${name} PROPERTIES OUTPUT_NAME flowcalib_${name} EXPORT_NAME ${name})
  flowcalib_set_warnings(flowcalib_${name})
endfunction()
