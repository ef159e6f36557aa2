# flowcalib_plot: a run's figures drawn with Cairo (PNG, SVG, PDF) from its predictions.csv
# and metrics.json, for `flowcalib plot` and the runner's evaluation.plots.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_library(flowcalib_plot SHARED
  src/figure.cpp
  src/plots.cpp
  src/predictions_csv.cpp)
add_library(flowcalib::plot ALIAS flowcalib_plot)
target_include_directories(flowcalib_plot PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(flowcalib_plot PUBLIC flowcalib_core PRIVATE PkgConfig::CAIRO)
set_target_properties(flowcalib_plot PROPERTIES OUTPUT_NAME flowcalib_plot EXPORT_NAME plot)
flowcalib_set_warnings(flowcalib_plot)
