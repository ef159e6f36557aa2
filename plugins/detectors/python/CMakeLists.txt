# The `python` detector plugin: a detector written in Python (python_embed.hpp).
flowcalib_add_plugin(python_detector SOURCES python_detector.cpp LIBS flowcalib_python_embed)
