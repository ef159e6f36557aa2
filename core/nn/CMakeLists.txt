# nn: the NN toolkit (layers, Adam, BCE, model files, the Chamfer and distance-transform
# losses), static: linked by the plugins that use it (nsfp, flowcalib_net, motion_geometry's
# model file), the tests and the benchmarks, never by core's other layers.
flowcalib_add_library(nn STATIC LAYERS geometry SOURCES
  src/adam.cpp src/chamfer.cpp src/distance_transform.cpp src/gemm.cpp src/dense.cpp src/layers.cpp
  src/sequential.cpp src/batch_layers.cpp src/bce.cpp src/model_file.cpp)
target_link_libraries(flowcalib_nn PRIVATE ${CMAKE_DL_LIBS})  # OpenBLAS is opened at first use
target_include_directories(flowcalib_nn SYSTEM PRIVATE ${OpenBLAS_INCLUDE_DIRS})
# Adam's loop vectorises its square roots only where sqrt need not set errno, and gives the
# same numbers in its vector body and scalar tail only with no multiply-adds fused.
set_source_files_properties(src/adam.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
