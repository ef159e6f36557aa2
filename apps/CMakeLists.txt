add_subdirectory(flowcalib)
