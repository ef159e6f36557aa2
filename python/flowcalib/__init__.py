"""FlowCalib from Python (docs/PYTHON.md): point files and flow plugins on numpy arrays.

    import flowcalib
    flow, info = flowcalib.flow(source, target, plugin="icp", max_iterations=50)
"""
from ._flowcalib import Error, describe, flow, plugins, read_points

__all__ = ["Error", "describe", "flow", "plugins", "read_points"]
