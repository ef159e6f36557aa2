flowcalib_add_plugin(logs SOURCES logs_dataset.cpp logs_plugin.cpp)
