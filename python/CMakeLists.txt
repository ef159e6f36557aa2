# The Python module flowcalib (docs/PYTHON.md): the package python/flowcalib/ with its native
# part _flowcalib (pybind11), laid out in build/python/flowcalib/ so that
# PYTHONPATH=build/python finds it, and installed under the prefix where the interpreter's own
# scheme puts site-packages (docs/PYTHON.md, "Installing").
set(package_dir ${PROJECT_BINARY_DIR}/python/flowcalib)
pybind11_add_module(flowcalib_pymodule MODULE NO_EXTRAS src/module.cpp)  # no LTO: a plain build
target_link_libraries(flowcalib_pymodule PRIVATE flowcalib::runner)
# site-packages relative to the prefix: sysconfig's path for a prefix P in the interpreter's
# default scheme (Debian's posix_local adds /local to P: its P/local/lib/python3.X/dist-packages
# is what P = /usr/local means), so that `cmake --install --prefix P` puts the module under P.
execute_process(COMMAND ${Python3_EXECUTABLE} -c
  "import os, sysconfig; s = sysconfig.get_default_scheme(); p = sysconfig.get_path('platlib', s, vars={'platbase': '/P', 'base': '/P'}); print(os.path.relpath(p, '/P/local' if s == 'posix_local' else '/P'))"
  OUTPUT_VARIABLE site_packages OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(FLOWCALIB_PYTHON_SITE ${site_packages} CACHE STRING "where the Python module installs, relative to the prefix")
message(STATUS "Python module: for ${Python3_EXECUTABLE} (${Python3_VERSION}), installed to <prefix>/${FLOWCALIB_PYTHON_SITE}/flowcalib")
file(RELATIVE_PATH module_to_libdir /P/${FLOWCALIB_PYTHON_SITE}/flowcalib /P/${CMAKE_INSTALL_LIBDIR})
set_target_properties(flowcalib_pymodule PROPERTIES OUTPUT_NAME _flowcalib LIBRARY_OUTPUT_DIRECTORY ${package_dir}
                                                  INSTALL_RPATH "$ORIGIN/${module_to_libdir}")
flowcalib_set_warnings(flowcalib_pymodule)
# The pure-Python files, copied at every build.
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flowcalib/*.py)
add_custom_target(flowcalib_pymodule_sources ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${python_sources} ${package_dir}
  DEPENDS ${python_sources} COMMENT "the flowcalib Python package")
add_dependencies(flowcalib_pymodule flowcalib_pymodule_sources)

install(TARGETS flowcalib_pymodule LIBRARY DESTINATION ${FLOWCALIB_PYTHON_SITE}/flowcalib)
install(FILES ${python_sources} DESTINATION ${FLOWCALIB_PYTHON_SITE}/flowcalib)

if(FLOWCALIB_BUILD_TESTS)
  # One ctest test per pytest file, so that ctest -j runs them side by side.
  function(flowcalib_add_pytest name file)
    add_test(NAME "${name}" COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/${file})
    set_tests_properties("${name}" PROPERTIES
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FLOWCALIB_BIN=$<TARGET_FILE:flowcalib>;FLOWCALIB_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data")
  endfunction()
  flowcalib_add_pytest("the Python module: point files, flow on numpy arrays, runs read back, errors (pytest)" test_flowcalib.py)
  flowcalib_add_pytest("the python flow plugin beside icp, from the command line and from Python, its errors skip samples (pytest)"
                       test_python_flow.py)
  flowcalib_add_pytest("flowcalib.detect, synth and plot run the command line's commands and read back what they wrote (pytest)"
                       test_commands.py)
  flowcalib_add_pytest("the python detector plugin beside motion_geometry: what it is given, its errors name the sample (pytest)"
                       test_python_detector.py)
endif()
