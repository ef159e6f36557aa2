cmake_minimum_required(VERSION 3.22)
# C is enabled because find_package(PCL) on Debian 12 fails in VTK's MPI lookup without it.
project(flowcalib VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLOWCALIB_BUILD_TESTS "Build the Catch2 test suite" ON)
option(FLOWCALIB_WERROR "Treat warnings in the project's own code as errors" ON)
option(FLOWCALIB_BUILD_PYTHON "Build the Python module flowcalib (pybind11)" ON)

# ccache, where installed, for rebuilds of a tree and for the stages of one CI run (each
# build folder is its own configuration, so only same-flag rebuilds hit).
find_program(FLOWCALIB_CCACHE ccache)
if(FLOWCALIB_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${FLOWCALIB_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FLOWCALIB_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(FlowcalibWarnings)
include(FlowcalibLibrary)
include(FlowcalibPlugin)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(FLOWCALIB_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/flowcalib/plugins)  # as installed
set(FLOWCALIB_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/flowcalib/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../..")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(simdjson REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)  # the JSON a run writes
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenBLAS REQUIRED openblas)  # cblas.h only: core opens the library at run time
find_package(PCL 1.13 REQUIRED COMPONENTS common sample_consensus kdtree search registration filters)
# Debian's interpreter, which python3-numpy, python3-pytest and python3-jsonschema serve (a
# pyenv or venv python earlier on the PATH has none of them); -DPython3_EXECUTABLE=PATH picks another.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(FLOWCALIB_BUILD_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module Development.Embed REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)  # the module (python/) and the `python` flow plugin
endif()

if(FLOWCALIB_BUILD_TESTS)
  enable_testing()  # before the folders that add tests (python/ does)
endif()
add_subdirectory(core)
add_subdirectory(tests/fixtures)  # the training benchmark uses them too
add_subdirectory(plot)
add_subdirectory(runner)
add_subdirectory(plugins)
add_subdirectory(apps)
if(FLOWCALIB_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(FLOWCALIB_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(FLOWCALIB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(FlowcalibInstall)
include(FlowcalibPackage)
