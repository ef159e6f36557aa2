# Fit on one dataset, test on another: motion_geometry fitted on the quickstart's world
# (runs/quickstart, scripts/run.sh) and tested on another synthetic world written in the
# nuScenes layout (steeper roads, more camber, more traffic, another seed), beside the same
# detector fitted on that world's own training half. Synthetic data.
# scripts/cross_dataset.sh writes the world and runs this; docs/RESULTS.md reports it.
_base_: _base/synthetic.yaml
name: cross_dataset
description: motion_geometry fitted on the quickstart's world and on another world's training half, tested on the other world's test half
dataset:
  source: nuscenes
  dataroot: runs/world_b            # flowcalib synth --out runs/world_b (scripts/cross_dataset.sh)
  version: v1.0-synthetic
  official_splits: false
  test_scene_names: [synthetic-6, synthetic-7, synthetic-8, synthetic-9, synthetic-10, synthetic-11]
flow:
  plugin: icp
  params: {threads: 1}
features:
  - plugin: geometric
  - plugin: motion_cues
detector:
  plugin: motion_geometry
variants:
  fitted_on_world_b: {}
  fitted_on_quickstart_world:
    detector.params.model: runs/quickstart/motion_and_ground/model.fcm
