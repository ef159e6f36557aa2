add_subdirectory(flow/icp)
add_subdirectory(features/geometric)
add_subdirectory(detectors/motion_geometry)
