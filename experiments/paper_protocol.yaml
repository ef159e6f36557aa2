# The paper's protocol on synthetic data (_base/paper.yaml): 1667 test samples in the paper's
# exact mix (714 aligned, then roll 112, pitch 93, yaw 117, roll+pitch 100, roll+yaw 109,
# pitch+yaw 101, all three 321, about the LiDAR's axes), 4997 training samples from other
# scenes in the same proportions, and a validation split for early stopping. The paper's
# network; the same with our 7 scalars (what they add); with the motion_cues beside its
# features (beyond the paper); the analytic motion_geometry; all on the same icp flows.
# paper_protocol_vehicle_axes.yaml is the other axis reading; docs/RESULTS.md sets both
# beside the paper. 23-28 minutes on 2 cores: `flowcalib run experiments/paper_protocol.yaml`.
_base_: _base/paper.yaml
name: paper_protocol
description: the paper's protocol (LiDAR axes, one |angle| per sample, UNION ground) on synthetic nuScenes-like scenes, flowcalib_net variants and motion_geometry on icp flow
dataset:
  train_scenes: 263   # 19 samples per 10 s scene: 4997
  val_scenes: 52      # 988
  test_scenes: 88     # 1672, cut to the paper's 1667
  seconds: 10
sample:
  max_test_samples: 1667
flow:
  plugin: icp
  params: {threads: 1}   # run.threads already puts a sample on every core
variants:
  flowcalib_net: {}
  flowcalib_net_all_scalars:
    detector.params.geometric_features: [geometric_all]
  flowcalib_net_motion_cues:
    detector.params.geometric_features: [geometric, motion_cues]
  motion_geometry:
    detector: {plugin: motion_geometry, params: {}}
