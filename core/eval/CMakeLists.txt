# eval: metrics (the paper's tables with Wilson intervals, ROC AUC, calibration error), their
# writers, and the side-by-side comparison of runs.
flowcalib_add_library(eval LAYERS geometry config SOURCES src/metrics.cpp src/tables.cpp src/compare.cpp)
target_link_libraries(flowcalib_eval PUBLIC nlohmann_json::nlohmann_json PRIVATE simdjson::simdjson)
