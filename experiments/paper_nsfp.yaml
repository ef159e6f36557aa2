# The paper's pipeline measured: NSFP flow (the reference's settings: the plugin's defaults)
# into the paper's network, beside our icp flow on the identical samples, under the paper's
# protocol (_base/paper.yaml). NSFP takes 150-165 s a sample on one core here, so 70
# samples took about 90 minutes on 2 cores: 14 scenes of 3 s, 40 training samples
# (flowcalib_net holds 20 % of their scenes out for early stopping) and 30 test samples.
# Every accuracy comes with its 95 % interval: at this size they are wide, and 40 samples
# are too few to train the network (docs/RESULTS.md, "The paper's pipeline").
# docs/RESULTS.md also applies networks trained on icp flow of other scenes to these flows.
# `flowcalib run experiments/paper_nsfp.yaml`; docs/RESULTS.md has its tables.
_base_: _base/paper.yaml
name: paper_nsfp
description: the paper's pipeline (nsfp flow, flowcalib_net) beside icp flow on the same samples, paper protocol, synthetic
dataset:
  train_scenes: 8     # 5 samples per 3 s scene: 40
  val_scenes: 0
  test_scenes: 6      # 30
  seconds: 3
flow:
  plugin: icp
  params: {threads: 1}   # run.threads already puts a sample on every core
variants:
  nsfp_flowcalib_net:
    flow: {plugin: nsfp, params: {threads: 1}}
  nsfp_flowcalib_net_motion_cues:
    flow: {plugin: nsfp, params: {threads: 1}}
    detector.params.geometric_features: [geometric, motion_cues]
  nsfp_motion_geometry:
    flow: {plugin: nsfp, params: {threads: 1}}
    detector: {plugin: motion_geometry, params: {}}
  icp_flowcalib_net: {}
  icp_flowcalib_net_motion_cues:
    detector.params.geometric_features: [geometric, motion_cues]
  icp_motion_geometry:
    detector: {plugin: motion_geometry, params: {}}
