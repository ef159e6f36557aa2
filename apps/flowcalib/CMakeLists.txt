# The command line. It links core only: every plugin is found and loaded at run time.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_executable(flowcalib main.cpp commands.cpp picture.cpp bench.cpp)
target_link_libraries(flowcalib PRIVATE flowcalib_core PkgConfig::CAIRO)
flowcalib_set_warnings(flowcalib)
