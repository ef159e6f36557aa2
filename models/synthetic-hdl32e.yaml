# The model `flowcalib detect` uses when no --model is given (models/README.md): motion_geometry
# over icp flow, as experiments/drive.yaml's `drive` variant, fitted on the synthetic world
# (an HDL-32E 1.84 m up at 20 Hz, as nuScenes' LIDAR_TOP) and calibrated on its validation
# scenes. scripts/fit_models.sh fits it into models/synthetic-hdl32e/ (about a minute on 2
# cores); its two test drives only check that it runs.
_base_: ../experiments/_base/synthetic.yaml
name: synthetic-hdl32e
description: the default model of flowcalib detect, fitted on the synthetic HDL-32E at 20 Hz
dataset:
  train_scenes: 8
  val_scenes: 4
  test_scenes: 2
  seconds: 20.5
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
