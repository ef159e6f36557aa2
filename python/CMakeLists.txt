# The Python module flowcalib (docs/PYTHON.md): the package python/flowcalib/ with its native
# part _flowcalib (pybind11), laid out in build/python/flowcalib/ so that
# PYTHONPATH=build/python finds it, and installed into the interpreter's site-packages.
set(package_dir ${PROJECT_BINARY_DIR}/python/flowcalib)
pybind11_add_module(flowcalib_pymodule MODULE NO_EXTRAS src/module.cpp)  # no LTO: a plain build
target_link_libraries(flowcalib_pymodule PRIVATE flowcalib::runner)
set_target_properties(flowcalib_pymodule PROPERTIES OUTPUT_NAME _flowcalib LIBRARY_OUTPUT_DIRECTORY ${package_dir}
                                                  INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")
flowcalib_set_warnings(flowcalib_pymodule)
# The pure-Python files, copied at every build.
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flowcalib/*.py)
add_custom_target(flowcalib_pymodule_sources ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${python_sources} ${package_dir}
  DEPENDS ${python_sources} COMMENT "the flowcalib Python package")
add_dependencies(flowcalib_pymodule flowcalib_pymodule_sources)

execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib', vars={'platbase': '${CMAKE_INSTALL_PREFIX}'}))"
                OUTPUT_VARIABLE site_packages OUTPUT_STRIP_TRAILING_WHITESPACE)
install(TARGETS flowcalib_pymodule LIBRARY DESTINATION ${site_packages}/flowcalib)
install(FILES ${python_sources} DESTINATION ${site_packages}/flowcalib)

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
  flowcalib_add_pytest("the python detector plugin beside motion_geometry: what it is given, its errors name the sample (pytest)"
                       test_python_detector.py)
endif()
