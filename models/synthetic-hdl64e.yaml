# A model for HDL-64E logs (models/README.md): the synthetic-hdl32e experiment with the
# synthetic world seen by its HDL-64E twin (10 Hz, 64 beams, 1.73 m up, as KITTI's), the
# route of a synthetic twin of the user's sensor. scripts/fit_models.sh synthetic-hdl64e fits it.
_base_: ../experiments/_base/synthetic.yaml
name: synthetic-hdl64e
description: a default model of flowcalib detect for HDL-64E logs (detect --sensor hdl64e), fitted on the synthetic HDL-64E at 10 Hz
dataset:
  train_scenes: 8
  val_scenes: 4
  test_scenes: 2
  seconds: 20.5
  sensor: hdl64e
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
