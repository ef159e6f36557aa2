# The command line. It links core only: every plugin is found and loaded at run time.
add_executable(flowcalib main.cpp commands.cpp)
target_link_libraries(flowcalib PRIVATE flowcalib_core)
flowcalib_set_warnings(flowcalib)
