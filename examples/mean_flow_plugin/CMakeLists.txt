# An out-of-tree FlowCalib plugin, built against an installed FlowCalib:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<flowcalib install prefix> && cmake --build build
#   FLOWCALIB_PLUGIN_PATH=$PWD/build/lib/flowcalib/plugins flowcalib plugins describe mean_flow
cmake_minimum_required(VERSION 3.22)
project(mean_flow_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(flowcalib REQUIRED)
flowcalib_add_plugin(mean_flow SOURCES mean_flow.cpp)
