# The command line. It links core, the runner, and for its benchmarks nn and the fixtures: every plugin is found and loaded at run time.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_executable(flowcalib main.cpp commands.cpp flow_command.cpp picture.cpp bench.cpp bench_flow.cpp bench_train.cpp slurm_command.cpp detect_command.cpp plot_command.cpp)
target_link_libraries(flowcalib PRIVATE flowcalib_runner flowcalib_plot flowcalib_nn flowcalib_fixtures PkgConfig::CAIRO)
flowcalib_set_warnings(flowcalib)
