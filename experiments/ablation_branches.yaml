# The paper's ablation (DESIGN.md section 7): the FlowCalib network with its geometric
# branch only, its learned branch only and both, beside the analytic motion_geometry, all
# on the same icp flows (computed once: the variants change only the detector).
# Synthetic data. About 15 minutes on 2 cores: `flowcalib run experiments/ablation_branches.yaml`.
_base_: _base/synthetic.yaml
name: ablation_branches
description: flowcalib_net geometric-only, learned-only and both, beside motion_geometry, on icp flow
dataset:
  train_scenes: 64
  val_scenes: 16
  test_scenes: 40
  seconds: 10
flow:
  plugin: icp
  params: {threads: 1}   # run.threads already puts a sample on every core
features:
  - plugin: geometric
  - plugin: flow_points
detector:
  plugin: flowcalib_net
variants:
  both: {}
  geometric_only:
    detector.params.branches: [geometric]
  learned_only:
    detector.params.branches: [learned]
  motion_geometry:
    detector: {plugin: motion_geometry, params: {}}
