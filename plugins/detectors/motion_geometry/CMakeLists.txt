flowcalib_add_plugin(motion_geometry SOURCES motion_cues.cpp noise_model.cpp motion_geometry.cpp)
