flowcalib_add_plugin(motion_geometry SOURCES noise_model.cpp calibration.cpp fitted.cpp motion_geometry.cpp LIBS flowcalib::nn)
