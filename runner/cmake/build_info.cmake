# Writes OUT (build_info.cpp) with the project's version and the source tree's git commit;
# run at every build, it rewrites the file only when the text changes (configure_file).
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse HEAD OUTPUT_VARIABLE FLOWCALIB_COMMIT
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE not_git)
if(not_git)
  set(FLOWCALIB_COMMIT "unknown")
  set(FLOWCALIB_DIRTY "false")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no OUTPUT_VARIABLE changes ERROR_QUIET)
  if(changes STREQUAL "")
    set(FLOWCALIB_DIRTY "false")
  else()
    set(FLOWCALIB_DIRTY "true")
  endif()
endif()
configure_file("${IN}" "${OUT}" @ONLY)
