# The Python module flowcalib (docs/PYTHON.md): the package python/flowcalib/ with its native
# part _flowcalib (pybind11), laid out in build/python/flowcalib/ so that
# PYTHONPATH=build/python finds it, and installed into the interpreter's site-packages.
# Debian's interpreter, which python3-numpy and python3-pytest serve (a pyenv or venv python
# earlier on the PATH has neither); -DPython3_EXECUTABLE=PATH picks another.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
set(package_dir ${PROJECT_BINARY_DIR}/python/flowcalib)
pybind11_add_module(flowcalib_python MODULE NO_EXTRAS src/module.cpp)  # no LTO: a plain build
target_link_libraries(flowcalib_python PRIVATE flowcalib::runner)
set_target_properties(flowcalib_python PROPERTIES OUTPUT_NAME _flowcalib LIBRARY_OUTPUT_DIRECTORY ${package_dir}
                                                  INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")
flowcalib_set_warnings(flowcalib_python)
# The pure-Python files, copied at every build.
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flowcalib/*.py)
add_custom_target(flowcalib_python_sources ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${python_sources} ${package_dir}
  DEPENDS ${python_sources} COMMENT "the flowcalib Python package")
add_dependencies(flowcalib_python flowcalib_python_sources)

execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib', vars={'platbase': '${CMAKE_INSTALL_PREFIX}'}))"
                OUTPUT_VARIABLE site_packages OUTPUT_STRIP_TRAILING_WHITESPACE)
install(TARGETS flowcalib_python LIBRARY DESTINATION ${site_packages}/flowcalib)
install(FILES ${python_sources} DESTINATION ${site_packages}/flowcalib)

if(FLOWCALIB_BUILD_TESTS)
  add_test(NAME "the Python module: point files, flow plugins on numpy arrays, errors, plugins (pytest)"
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties("the Python module: point files, flow plugins on numpy arrays, errors, plugins (pytest)" PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FLOWCALIB_BIN=$<TARGET_FILE:flowcalib>;FLOWCALIB_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data")
endif()
