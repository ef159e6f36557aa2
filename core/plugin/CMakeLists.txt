# plugin: the four plugin interfaces, the registry (search path, Boost.DLL loading, ABI check)
# and a library's build identity.
flowcalib_add_library(plugin LAYERS data SOURCES src/plugin.cpp src/registry.cpp src/library_identity.cpp)
target_compile_definitions(flowcalib_plugin PUBLIC BOOST_DLL_USE_STD_FS)
target_link_libraries(flowcalib_plugin PUBLIC Boost::headers ${CMAKE_DL_LIBS})
