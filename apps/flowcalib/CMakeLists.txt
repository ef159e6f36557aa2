# The command line. It links core, the runner, and for its benchmarks nn and the fixtures: every plugin is found and loaded at run time.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_executable(flowcalib main.cpp commands.cpp flow_command.cpp picture.cpp bench.cpp bench_flow.cpp bench_train.cpp slurm_command.cpp detect_command.cpp detect_verdict.cpp plot_command.cpp
  param_json.cpp schema_command.cpp)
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
