# flowcalib_plot: a run's figures drawn with Cairo (PNG, SVG, PDF) from its predictions.csv
# and metrics.json, for `flowcalib plot` and the runner's evaluation.plots.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
flowcalib_add_library(plot SOURCES
  src/figure.cpp
  src/plots.cpp
  src/predictions_csv.cpp
  src/timeline.cpp)
target_link_libraries(flowcalib_plot PUBLIC flowcalib_core PRIVATE PkgConfig::CAIRO)
