# Warnings for the project's own targets; third-party headers come in as SYSTEM includes.
option(FLOWCALIB_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

function(flowcalib_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wconversion-null -Wno-psabi
                                           -Wno-restrict)  # GCC 12 false positives on string concatenation (PR 105329)
  if(FLOWCALIB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(FLOWCALIB_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
