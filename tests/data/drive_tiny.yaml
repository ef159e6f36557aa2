# A tiny drive-protocol run: 2 training scenes, 2 test drives of 6 s (12 keyframes each).
# tests/test_drive.cpp runs it in drive and knock mode.
name: drive_tiny
dataset: {source: synthetic, train_scenes: 2, test_scenes: 2, seconds: 6.5}
sample: {frames: 3}
flow: {plugin: icp, params: {threads: 1}}
features: [{plugin: motion_cues}]
detector: {plugin: motion_geometry}
evaluation: {mode: drive}
injection: {mix: [0, 0, 0, 1, 0, 0, 0, 0]}   # every drive a yaw error
