flowcalib_add_plugin(flow_points SOURCES flow_points.cpp)
