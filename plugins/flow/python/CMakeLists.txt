# The `python` flow plugin: a flow estimator written in Python, through the embedded
# interpreter (libpython; inside a Python process the running interpreter's symbols win).
flowcalib_add_plugin(python_flow SOURCES python_flow.cpp LIBS flowcalib_python_embed)
