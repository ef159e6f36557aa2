# A model for VLP-16 logs (models/README.md): the synthetic-hdl32e experiment with the
# synthetic world seen by its VLP-16 twin (a Velodyne VLP-16: 10 Hz, 16 beams over +-15 degrees, 1.8 m up on a roof;
# docs/SYNTHETIC_WORLD.md "Sensors"), the route of a synthetic twin of the user's sensor.
# scripts/fit_models.sh synthetic-vlp16 fits it.
_base_: ../experiments/_base/synthetic.yaml
name: synthetic-vlp16
description: a default model of flowcalib detect for VLP-16 logs (detect --sensor vlp16), fitted on the synthetic VLP-16 at 10 Hz
dataset:
  train_scenes: 8
  val_scenes: 4
  test_scenes: 2
  seconds: 20.5
  sensor: vlp16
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
