# pipeline: experiments resolved, preprocessing (PCL stays private: only src/ground_ransac.cpp
# includes it), injection, samples, flow chaining, the samples computed and cached.
flowcalib_add_library(pipeline LAYERS plugin SOURCES
  src/experiment.cpp src/preprocess.cpp src/ground_ransac.cpp src/ground_union.cpp src/injection.cpp
  src/samples.cpp src/flow_chain.cpp src/records.cpp src/record_cache.cpp src/run_status.cpp)
target_link_libraries(flowcalib_pipeline PRIVATE simdjson::simdjson ${PCL_LIBRARIES})
target_include_directories(flowcalib_pipeline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(flowcalib_pipeline PRIVATE ${PCL_DEFINITIONS})
