flowcalib_add_plugin(icp SOURCES icp_flow.cpp point_to_plane.cpp pcl_icp.cpp LIBS ${PCL_LIBRARIES})
target_include_directories(flowcalib_icp SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
