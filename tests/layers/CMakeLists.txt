# A wrong-way include fails the build. For each core layer, one source per other layer that
# includes a header of it, compiled as the layer's own sources are (its include roots and
# those of the layers it links): the layers below it must compile, every other must fail
# for want of the header. The targets are built only by the test (check_layers.sh).
set(layers util geometry config nn data eval plugin pipeline)
set(header_util flowcalib/util/error.hpp)
set(header_geometry flowcalib/geometry/types.hpp)
set(header_config flowcalib/config/params.hpp)
set(header_nn flowcalib/nn/nn.hpp)
set(header_data flowcalib/data/dataset.hpp)
set(header_eval flowcalib/eval/metrics.hpp)
set(header_plugin flowcalib/plugin/plugin.hpp)
set(header_pipeline flowcalib/pipeline/records.hpp)

# The layers `target` links, directly or through others, itself included.
function(layers_reached target out)
  set(reached ${target})
  get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
  foreach(link IN LISTS links)
    if(link MATCHES "^flowcalib_(.+)$" AND CMAKE_MATCH_1 IN_LIST layers)
      layers_reached(${link} below)
      list(APPEND reached ${below})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES reached)
  set(${out} ${reached} PARENT_SCOPE)
endfunction()

set(cases "")
foreach(layer IN LISTS layers)
  layers_reached(flowcalib_${layer} reached)
  foreach(other IN LISTS layers)
    set(name layer_check_${layer}_includes_${other})
    set(source ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
    file(WRITE ${source} "#include \"${header_${other}}\"\n")
    add_library(${name} OBJECT EXCLUDE_FROM_ALL ${source})
    target_link_libraries(${name} PRIVATE flowcalib_${layer})
    if(flowcalib_${other} IN_LIST reached)
      string(APPEND cases "${name} compiles ${header_${other}}\n")
    else()
      string(APPEND cases "${name} fails ${header_${other}}\n")
    endif()
  endforeach()
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cases.txt "${cases}")

# The test that builds them is added by tests/CMakeLists.txt (release_only labels its folder's tests).
