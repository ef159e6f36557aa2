# `cmake --install` exports a CMake package: find_package(flowcalib) gives flowcalib::core (every
# core layer but nn), each layer alone (flowcalib::util ... flowcalib::pipeline, flowcalib::nn),
# flowcalib::plot, flowcalib::runner and flowcalib_add_plugin() for out-of-tree plugins.
include(CMakePackageConfigHelpers)
set(flowcalib_layers util geometry config nn data eval plugin pipeline)
set(flowcalib_installed flowcalib_core flowcalib_plot flowcalib_runner)
foreach(layer IN LISTS flowcalib_layers)
  list(APPEND flowcalib_installed flowcalib_${layer})
  install(DIRECTORY core/${layer}/include/flowcalib DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(TARGETS ${flowcalib_installed} EXPORT flowcalibTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY plot/include/flowcalib runner/include/flowcalib DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The experiment files and the example plugins beside the models (apps/flowcalib installs those):
# share/flowcalib/{experiments,examples,models}.
install(DIRECTORY experiments examples DESTINATION ${CMAKE_INSTALL_DATADIR}/flowcalib)
install(TARGETS flowcalib RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT flowcalibTargets NAMESPACE flowcalib:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flowcalib)
configure_package_config_file(cmake/flowcalibConfig.cmake.in
  ${CMAKE_BINARY_DIR}/flowcalibConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flowcalib)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/flowcalibConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/flowcalibConfig.cmake ${CMAKE_BINARY_DIR}/flowcalibConfigVersion.cmake
              cmake/FlowcalibPlugin.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flowcalib)
