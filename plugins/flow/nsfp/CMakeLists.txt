flowcalib_add_plugin(nsfp SOURCES nsfp_flow.cpp LIBS flowcalib::nn)
