# An example dataset plugin, and FlowCalib's reader of a folder of point files with a poses
# file. Built with FlowCalib (plugins/CMakeLists.txt adds this folder) and, as any plugin of
# your own, out of the tree against an installed FlowCalib:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<flowcalib install prefix> && cmake --build build
#   flowcalib plugins describe build/lib/flowcalib/plugins/flowcalib_point_folder.so
cmake_minimum_required(VERSION 3.22)
if(NOT TARGET flowcalib::core)  # on its own, not inside FlowCalib's build
  project(point_folder_dataset LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  find_package(flowcalib REQUIRED)
endif()
flowcalib_add_plugin(point_folder SOURCES point_folder_dataset.cpp point_folder_plugin.cpp)
