# Quickstart: the analytic baseline on ICP flow in the synthetic world, with and without
# the ground-plane cue. scripts/run.sh runs it; about a minute on 2 cores.
_base_: _base/synthetic.yaml
name: quickstart
description: motion_geometry on icp flow, synthetic nuScenes-like street scenes
dataset:
  train_scenes: 8
  test_scenes: 16
  seconds: 10
flow:
  plugin: icp
  params: {threads: 1}   # run.threads already puts a sample on every core
features:
  - plugin: geometric
  - plugin: motion_cues   # what motion_geometry reads: the flow's rigid motion and the ground planes
detector:
  plugin: motion_geometry
variants:
  motion_and_ground: {}
  motion_only:
    detector.params.use_ground: false
