flowcalib_add_plugin(flowcalib_net SOURCES network.cpp training.cpp flowcalib_net.cpp LIBS flowcalib::nn)
