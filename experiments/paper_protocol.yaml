# The paper's protocol (DESIGN.md section 6) on synthetic data: 1667 test samples holding
# the paper's mix exactly (714 aligned, then roll 112, pitch 93, yaw 117, roll+pitch 100,
# roll+yaw 109, pitch+yaw 101, all three 321: its Table 2), and 4997 training samples from
# other scenes in the same proportions, with a validation split for early stopping. The
# paper's network (both branches), the same network with the motion_cues beside its
# geometric features (beyond the paper), and the analytic motion_geometry, all on the same
# icp flows. docs/RESULTS.md sets its tables beside the paper's.
# About 25 minutes on 2 cores: `flowcalib run experiments/paper_protocol.yaml`.
_base_: _base/synthetic.yaml
name: paper_protocol
description: the paper's evaluation mix on synthetic nuScenes-like scenes, flowcalib_net (with and without motion_cues) and motion_geometry on icp flow
dataset:
  train_scenes: 263   # 19 samples per 10 s scene: 4997
  val_scenes: 52      # 988
  test_scenes: 88     # 1672, cut to the paper's 1667
  seconds: 10
sample:
  max_test_samples: 1667
injection:
  exact_mix: true       # the default mix is the paper's counts
flow:
  plugin: icp
  params: {threads: 1}   # run.threads already puts a sample on every core
features:
  - plugin: geometric
  - plugin: flow_points
  - plugin: motion_cues
detector:
  plugin: flowcalib_net
variants:
  flowcalib_net: {}
  flowcalib_net_motion_cues:
    detector.params.geometric_features: [geometric, motion_cues]
  motion_geometry:
    detector: {plugin: motion_geometry, params: {}}
