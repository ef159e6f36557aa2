# The shipped model (models/synthetic-hdl32e) on real logs with errors injected: each log
# copied into `copies` drives, each drive holding one error of the paper's mix for the whole
# log (drive mode), nothing fitted (the model and its drive_model.yaml as detect loads
# them). As committed it runs on the first sweeps of the development logs in tests/data/real
# (12 s); docs/RESULTS.md's figures are of the whole logs:
#   build/bin/flowcalib run experiments/real_logs.yaml --out runs/real_logs \
#     --set variants.nuscenes.dataset.logs=[DIR/nuscenes-scene-0523] \
#     --set variants.kitti.dataset.logs=[DIR/kitti-raw-straight,DIR/kitti-raw-stopping]
# A variant a sensor rate: the 2 Hz nuScenes keyframes give 2 frames a sample, as detect
# takes them; KITTI's 10 Hz sweeps the model's 5.
_base_: ../models/synthetic-hdl32e.yaml
name: real_logs
description: the shipped model on real logs, each copied into drives with the paper's errors injected
run: {seed: 7}
dataset:
  source: logs
  copies: 20
detector:
  params: {model: models/synthetic-hdl32e/default/model.fcm}   # paths from the repository's root
evaluation:
  mode: drive
variants:
  nuscenes:
    dataset.logs: [tests/data/real/nuscenes-scene-0523]
    dataset.test_logs: [nuscenes-scene-0523]
    sample.frames: 2
  kitti:
    dataset.logs: [tests/data/real/kitti-raw-straight, tests/data/real/kitti-raw-stopping]
    dataset.test_logs: [kitti-raw-straight, kitti-raw-stopping]
