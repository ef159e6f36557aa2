flowcalib_add_plugin(motion_geometry SOURCES noise_model.cpp fitted.cpp motion_geometry.cpp)
