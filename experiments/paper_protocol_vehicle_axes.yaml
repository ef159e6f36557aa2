# paper_protocol.yaml with the other reading of the paper's axes: roll, pitch and yaw about
# the vehicle's x (forward), y (left) and z (up), as docs/PROTOCOL.md section 3 explains.
# The same scenes, mix, magnitudes and variants; other injected rotations, so other flows.
# About 22 minutes on 2 cores.
_base_: paper_protocol.yaml
name: paper_protocol_vehicle_axes
description: paper_protocol with roll, pitch and yaw about the vehicle's axes
injection:
  frame: vehicle
