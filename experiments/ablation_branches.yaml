# The paper's ablation (docs/PROTOCOL.md section 5) under its protocol (_base/paper.yaml):
# the FlowCalib network with its geometric branch only, its learned branch only and both,
# beside the analytic motion_geometry, all on the same icp flows (computed once: the
# variants change only the detector). Beyond the paper: both branches with the
# motion_cues beside the geometric features, and the geometric branch over the motion_cues
# alone. Synthetic data. About 7 minutes on 2 cores: `flowcalib run experiments/ablation_branches.yaml`.
_base_: _base/paper.yaml
name: ablation_branches
description: flowcalib_net geometric-only, learned-only and both, with and without motion_cues, beside motion_geometry, on icp flow, paper protocol
dataset:
  train_scenes: 64
  val_scenes: 16
  test_scenes: 40
  seconds: 10
flow:
  plugin: icp
  params: {threads: 1}   # run.threads already puts a sample on every core
variants:
  both: {}
  geometric_only:
    detector.params.branches: [geometric]
  learned_only:
    detector.params.branches: [learned]
  both_motion_cues:
    detector.params.geometric_features: [geometric, motion_cues]
  motion_cues_only:
    detector.params.branches: [geometric]
    detector.params.geometric_features: [motion_cues]
  motion_geometry:
    detector: {plugin: motion_geometry, params: {}}
