# Read by ctest: labels the tests list.txt names release_only. A name no test has is an error
# of ctest's own ("Can not find test"), checked by check.cmake too.
include(${CMAKE_CURRENT_LIST_DIR}/names.cmake)
read_release_only(${CMAKE_CURRENT_LIST_DIR}/list.txt names)
foreach(name IN LISTS names)
  set_tests_properties("${name}" PROPERTIES LABELS release_only)
endforeach()
