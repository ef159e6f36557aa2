# The label release_only: the tests of list.txt run in the release suite only, not under the
# sanitizers (scripts/sanitize.sh runs `ctest -LE release_only`; --all runs them too). A
# folder of its own because ctest reads a folder's TEST_INCLUDE_FILES before the folder's own
# tests: here, last, every test of tests/ and its folders is defined when label.cmake runs.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/label.cmake)
add_test(NAME "each Catch test case is one ctest test, and every test release_only/list.txt names is labelled"
         COMMAND ${CMAKE_COMMAND} -DTESTS=$<TARGET_FILE:flowcalib_tests> -DCTEST=${CMAKE_CTEST_COMMAND}
                 -DBUILD=${PROJECT_BINARY_DIR} -DLIST=${CMAKE_CURRENT_SOURCE_DIR}/list.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/check.cmake)
