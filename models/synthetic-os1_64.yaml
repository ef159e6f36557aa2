# A model for OS1-64 logs (models/README.md): the synthetic-hdl32e experiment with the
# synthetic world seen by its OS1-64 twin (an Ouster OS1-64: 10 Hz, 64 beams over +-16.6 degrees, 1.9 m up on a roof;
# docs/SYNTHETIC_WORLD.md "Sensors"), the route of a synthetic twin of the user's sensor.
# scripts/fit_models.sh synthetic-os1_64 fits it.
_base_: ../experiments/_base/synthetic.yaml
name: synthetic-os1_64
description: a default model of flowcalib detect for OS1-64 logs (detect --sensor os1_64), fitted on the synthetic OS1-64 at 10 Hz
dataset:
  train_scenes: 8
  val_scenes: 4
  test_scenes: 2
  seconds: 20.5
  sensor: os1_64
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
