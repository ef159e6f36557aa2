# libFuzzer targets of the readers (the fuzz preset; scripts/fuzz.sh builds and runs them
# over corpus/NAME). `fuzzers` builds them all, and only the libraries they need.
add_custom_target(fuzzers)

function(flowcalib_add_fuzzer name source)
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE flowcalib::core)
  target_compile_definitions(fuzz_${name} PRIVATE ${ARGN})
  flowcalib_set_warnings(fuzz_${name})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers fuzz_${name})
endfunction()

flowcalib_add_fuzzer(kitti_bin point_file.cpp FLOWCALIB_FUZZ_POINT_FILE="points.bin")
flowcalib_add_fuzzer(nuscenes_bin point_file.cpp FLOWCALIB_FUZZ_POINT_FILE="points.pcd.bin")
flowcalib_add_fuzzer(pcd point_file.cpp FLOWCALIB_FUZZ_POINT_FILE="points.pcd")
set(nuscenes ${PROJECT_SOURCE_DIR}/plugins/datasets/nuscenes)
flowcalib_add_fuzzer(nuscenes_table nuscenes_table.cpp FLOWCALIB_FUZZ_DATA="${PROJECT_SOURCE_DIR}/tests/data")
target_sources(fuzz_nuscenes_table PRIVATE ${nuscenes}/table_rows.cpp ${nuscenes}/nuscenes_dataset.cpp ${nuscenes}/nuscenes_splits.cpp)
target_include_directories(fuzz_nuscenes_table PRIVATE ${nuscenes})
target_link_libraries(fuzz_nuscenes_table PRIVATE simdjson::simdjson)
flowcalib_add_fuzzer(experiment_yaml experiment_yaml.cpp)
flowcalib_add_fuzzer(model_file model_file.cpp)
flowcalib_add_fuzzer(cache_record cache_record.cpp)
