# flowcalib_core: the library every plugin and the app link (docs/ARCHITECTURE.md).
# PCL stays private: only src/pipeline/ground_ransac.cpp includes it.
flowcalib_add_library(core SOURCES
  src/geometry/geometry.cpp
  src/geometry/types.cpp
  src/geometry/kdtree.cpp
  src/geometry/motion_cues.cpp
  src/geometry/axis_frame.cpp
  src/config/config.cpp
  src/config/params.cpp
  src/config/experiment.cpp
  src/config/drive_options.cpp
  src/plugin/registry.cpp
  src/plugin/library_identity.cpp
  src/data/synthetic_scene.cpp
  src/data/synthetic_lidar.cpp
  src/data/synthetic_dataset.cpp
  src/data/point_files.cpp
  src/data/pose_files.cpp
  src/data/pcd_file.cpp
  src/data/dataset.cpp
  src/data/nuscenes_writer.cpp
  src/pipeline/preprocess.cpp
  src/pipeline/ground_ransac.cpp
  src/pipeline/ground_union.cpp
  src/pipeline/injection.cpp
  src/pipeline/samples.cpp
  src/pipeline/flow_chain.cpp
  src/pipeline/perceived_sample.cpp
  src/pipeline/record_cache.cpp
  src/pipeline/records.cpp
  src/pipeline/run_status.cpp
  src/eval/metrics.cpp
  src/eval/tables.cpp
  src/eval/compare.cpp
  src/nn/adam.cpp
  src/nn/chamfer.cpp
  src/nn/distance_transform.cpp
  src/nn/gemm.cpp
  src/nn/dense.cpp
  src/nn/layers.cpp
  src/nn/sequential.cpp
  src/nn/batch_layers.cpp
  src/nn/bce.cpp
  src/nn/model_file.cpp
  src/util/atomic_file.cpp
  src/util/thread_pool.cpp)
# EIGEN_MALLOC_ALREADY_ALIGNED: Eigen allocates with plain malloc, as Debian's PCL frees
# what it gets (src/pipeline/ground_ransac.cpp says why; a sanitizer build needs it said).
target_compile_definitions(flowcalib_core PUBLIC BOOST_DLL_USE_STD_FS EIGEN_MALLOC_ALREADY_ALIGNED=1)
target_link_libraries(flowcalib_core
  PUBLIC Eigen3::Eigen Boost::headers nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS} Threads::Threads
  PRIVATE yaml-cpp simdjson::simdjson ${PCL_LIBRARIES})
target_include_directories(flowcalib_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenBLAS_INCLUDE_DIRS})
target_compile_definitions(flowcalib_core PRIVATE ${PCL_DEFINITIONS})
# Adam's loop vectorises its square roots only where sqrt need not set errno, and gives the
# same numbers in its vector body and scalar tail only with no multiply-adds fused.
set_source_files_properties(src/nn/adam.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
