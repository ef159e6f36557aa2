# Warnings for the project's own targets; third-party headers come in as SYSTEM includes.
option(FLOWCALIB_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(FLOWCALIB_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; sanitizers on)" OFF)
if(FLOWCALIB_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FLOWCALIB_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
endif()
# float-cast-overflow: clang's -fsanitize=undefined has it, GCC's does not.
set(FLOWCALIB_SANITIZER_FLAGS -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined,float-cast-overflow)

function(flowcalib_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wconversion-null -Wno-psabi
                                           $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)  # GCC 12 false positives on string concatenation (PR 105329)
  if(FLOWCALIB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(FLOWCALIB_SANITIZE OR FLOWCALIB_FUZZ)
    target_compile_options(${target} PRIVATE ${FLOWCALIB_SANITIZER_FLAGS} -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE ${FLOWCALIB_SANITIZER_FLAGS})
  endif()
  if(FLOWCALIB_FUZZ)  # coverage for libFuzzer; tests/fuzz links its driver
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()
