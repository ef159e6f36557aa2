# The ground cue's plane over the whole ground (as every other experiment) against one
# refitted on the ground the car stands on (preprocessing.ground_cue_corridor, ours), under
# drive.yaml's protocol and detector: 40 drives of 20 s. docs/RESULTS.md, "Real logs", sets
# the same two beside each other on the real development logs. About 14 minutes on 2 cores.
_base_: _base/synthetic.yaml
name: ground_corridor
description: the ground cue over the whole ground plane and over the car's own lane
dataset:
  train_scenes: 8
  val_scenes: 4
  test_scenes: 40
  seconds: 20.5
flow:
  plugin: icp
  params: {threads: 1}
features:
  - plugin: motion_cues
detector:
  plugin: motion_geometry
  params: {calibrate: true, noise_fit: gaussian}
evaluation:
  mode: drive
variants:
  whole_plane: {}
  corridor:
    preprocessing.ground_cue_corridor: [15, 2]
