# The command line. It links core, the runner, and for its benchmarks nn and the fixtures: every plugin is found and loaded at run time.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_executable(flowcalib main.cpp commands.cpp flow_command.cpp picture.cpp bench.cpp bench_flow.cpp bench_train.cpp slurm_command.cpp detect_command.cpp detect_verdict.cpp plot_command.cpp
  param_json.cpp schema_command.cpp docs_command.cpp)
target_link_libraries(flowcalib PRIVATE flowcalib_runner flowcalib_plot flowcalib_nn flowcalib_fixtures PkgConfig::CAIRO)
flowcalib_set_warnings(flowcalib)
# The models that ship (models/, README "Your own logs"): share/flowcalib/models beside the
# command line, installed and in the build tree alike, found from the executable's folder.
file(RELATIVE_PATH data_from_bindir ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/flowcalib)
target_compile_definitions(flowcalib PRIVATE FLOWCALIB_DATA_FROM_BINDIR="${data_from_bindir}")
file(GLOB_RECURSE model_files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/models/*)
foreach(file IN LISTS model_files)
  configure_file(${PROJECT_SOURCE_DIR}/models/${file} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${data_from_bindir}/models/${file} COPYONLY)
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flowcalib/models)
# The manual page and the bash completion, written by the command line itself from its tree of
# commands and options (docs_command.cpp), in the build tree as they install.
function(flowcalib_command_output output subcommand)
  get_filename_component(folder ${output} DIRECTORY)
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${folder}
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:flowcalib>;${subcommand}" -DOUTPUT=${output}
            -P ${PROJECT_SOURCE_DIR}/cmake/WriteCommandOutput.cmake
    DEPENDS flowcalib VERBATIM)
endfunction()
set(man_page ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_MANDIR}/man1/flowcalib.1)
set(completion ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/bash-completion/completions/flowcalib)
flowcalib_command_output(${man_page} man)
flowcalib_command_output(${completion} completion)
add_custom_target(flowcalib_man_and_completion ALL DEPENDS ${man_page} ${completion})
install(FILES ${man_page} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${completion} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
