find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Throwaway plugins, built outside the plugin folder: the tests copy them where a user would.
set(TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugin_build)
flowcalib_add_plugin(test_zero_flow SOURCES plugins/zero_flow.cpp OUTPUT_DIR ${TEST_PLUGIN_DIR} NO_INSTALL)
flowcalib_add_plugin(test_throwing SOURCES plugins/throwing_factory.cpp OUTPUT_DIR ${TEST_PLUGIN_DIR} NO_INSTALL)
flowcalib_add_plugin(test_wrong_abi SOURCES plugins/wrong_abi.cpp OUTPUT_DIR ${TEST_PLUGIN_DIR} NO_INSTALL)
flowcalib_add_plugin(test_nan_features SOURCES plugins/nan_features.cpp OUTPUT_DIR ${TEST_PLUGIN_DIR} NO_INSTALL)
add_library(flowcalib_not_a_plugin MODULE plugins/not_a_plugin.cpp)
set_target_properties(flowcalib_not_a_plugin PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${TEST_PLUGIN_DIR})

add_executable(flowcalib_tests
  main.cpp
  test_geometry.cpp
  test_config.cpp
  test_plugins.cpp
  test_injection.cpp
  test_ground.cpp
  test_preprocess.cpp
  test_synthetic.cpp
  test_flow.cpp
  test_detector.cpp
  test_metrics.cpp
  test_runner.cpp
  test_point_files.cpp
  test_nuscenes.cpp
  test_kitti.cpp
  test_cli.cpp
  test_shards.cpp
  test_drive.cpp
  test_outputs.cpp
  test_hardening.cpp
  test_fuzz_findings.cpp
  test_nn.cpp
  test_nn_batch.cpp
  test_flowcalib_net.cpp
  test_nsfp.cpp
  test_logs.cpp
  # Plugins' parts tested alone: motion_geometry's fits, the dataset readers' classes.
  ${PROJECT_SOURCE_DIR}/plugins/detectors/motion_geometry/calibration.cpp
  ${PROJECT_SOURCE_DIR}/plugins/detectors/motion_geometry/noise_model.cpp
  ${PROJECT_SOURCE_DIR}/plugins/detectors/motion_geometry/fitted.cpp
  ${PROJECT_SOURCE_DIR}/plugins/datasets/nuscenes/table_rows.cpp
  ${PROJECT_SOURCE_DIR}/plugins/datasets/nuscenes/nuscenes_dataset.cpp
  ${PROJECT_SOURCE_DIR}/plugins/datasets/nuscenes/nuscenes_splits.cpp
  ${PROJECT_SOURCE_DIR}/plugins/datasets/kitti_odometry/kitti_dataset.cpp
  ${PROJECT_SOURCE_DIR}/plugins/datasets/logs/logs_dataset.cpp
  ${PROJECT_SOURCE_DIR}/examples/point_folder_dataset/point_folder_dataset.cpp)
target_link_libraries(flowcalib_tests PRIVATE flowcalib_runner flowcalib_plot flowcalib_nn flowcalib_fixtures Catch2::Catch2 simdjson::simdjson)
target_include_directories(flowcalib_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/plugins/detectors/motion_geometry ${PROJECT_SOURCE_DIR}/plugins/datasets/nuscenes
  ${PROJECT_SOURCE_DIR}/plugins/datasets/kitti_odometry ${PROJECT_SOURCE_DIR}/plugins/datasets/logs
  ${PROJECT_SOURCE_DIR}/examples/point_folder_dataset)
target_compile_definitions(flowcalib_tests PRIVATE
  FLOWCALIB_TEST_PLUGIN_DIR="${TEST_PLUGIN_DIR}"
  FLOWCALIB_PLUGIN_DIR="${FLOWCALIB_PLUGIN_OUTPUT_DIR}"
  FLOWCALIB_BIN="$<TARGET_FILE:flowcalib>"
  FLOWCALIB_BUILD_DIR="${PROJECT_BINARY_DIR}"
  FLOWCALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
flowcalib_set_warnings(flowcalib_tests)
# Every plugin, the test ones included, and the man page and completion that install copies:
# `cmake --build --target flowcalib_tests` (the sanitizer stage's build) then has all that the
# tests load or install.
get_property(plugin_targets GLOBAL PROPERTY FLOWCALIB_PLUGIN_TARGETS)
add_dependencies(flowcalib_tests flowcalib flowcalib_man_and_completion flowcalib_not_a_plugin ${plugin_targets})
catch_discover_tests(flowcalib_tests)
# The same products through each path, whichever the machine picks by itself.
add_test(NAME "Linear's products through BLAS" COMMAND flowcalib_tests "Linear's products*")
set_tests_properties("Linear's products through BLAS" PROPERTIES ENVIRONMENT FLOWCALIB_DENSE_KERNEL=blas)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_test(NAME "Linear's products through the AVX2 kernels" COMMAND flowcalib_tests "Linear's products*")
  set_tests_properties("Linear's products through the AVX2 kernels" PROPERTIES ENVIRONMENT FLOWCALIB_DENSE_KERNEL=avx2)
endif()

find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME "cpack -G DEB makes a package of the install: its files, its dependencies, and unpacked it runs"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/check_deb.sh ${PROJECT_BINARY_DIR}
                 $<$<BOOL:${FLOWCALIB_BUILD_PYTHON}>:${Python3_EXECUTABLE}>)
add_test(NAME install_and_build_example
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_example.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 $<$<BOOL:${FLOWCALIB_BUILD_PYTHON}>:${Python3_EXECUTABLE}>)
# A real one-node Slurm cluster: 3 shards and a merge job against one process (skips, exit
# 77, where no cluster can start).
add_test(NAME "every file of a run, a comparison, plots, a benchmark and a detect parses strictly"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/strict_parse/run_and_check.sh $<TARGET_FILE:flowcalib>)
add_test(NAME "a run killed at five moments and resumed gives the results of one never interrupted"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/crash/kill_and_resume.sh $<TARGET_FILE:flowcalib>)
add_test(NAME "slurm: three shards and a merge job on a one-node cluster give one process's tables"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/three_shards.sh $<TARGET_FILE:flowcalib>)
set_tests_properties("slurm: three shards and a merge job on a one-node cluster give one process's tables"
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
add_test(NAME "the scripts behind the real-log figures run on the first sweeps of the development logs"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/real_logs_scripts.sh $<TARGET_FILE:flowcalib> ${PROJECT_SOURCE_DIR})
add_test(NAME "flowcalib schema validates every shipped experiment file and fails misspelt keys and wrong values (python3-jsonschema)"
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schema.py $<TARGET_FILE:flowcalib> ${PROJECT_SOURCE_DIR})
add_subdirectory(layers)
add_test(NAME "a header of a layer above, or of one not linked, fails the build, and the layers below compile"
         COMMAND layers/check_layers.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/layers/cases.txt
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
add_subdirectory(release_only)  # last: it labels tests of every folder before it
