# What the `python` flow and detector plugins share: the embedded interpreter and the
# user's class (python_embed.hpp); linked into each, so each stays one library.
add_library(flowcalib_python_embed STATIC python_embed.cpp)
set_target_properties(flowcalib_python_embed PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
target_include_directories(flowcalib_python_embed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flowcalib_python_embed PUBLIC flowcalib_core pybind11::embed ${CMAKE_DL_LIBS})
flowcalib_set_warnings(flowcalib_python_embed)
