# The drive stage's floor and correlation fitted on real logs rather than the synthetic world:
# the shipped model (models/synthetic-hdl32e, references from the synthetic world) on each
# development log, its drive stage fitted on the other logs, leave one log out, so no log is
# judged by a floor that saw it. Each log copied into `copies` drives, each drive holding one
# error of the paper's mix for the whole log (drive mode), on the fitting logs as on the judged
# one. As committed it runs on the first sweeps of the logs in tests/data/real (about 30 s);
# docs/RESULTS.md's figures are of the whole logs:
#   build/bin/flowcalib run experiments/real_floor.yaml --out runs/real_floor \
#     --set dataset.logs=[DIR/nuscenes-scene-0523,DIR/kitti-raw-straight,DIR/kitti-raw-stopping]
# The logs hold sweeps at 2 Hz (nuScenes keyframes) and 10 Hz (KITTI): a keyframe interval
# of fewer sweeps than the model's 5 frames gives a sample of those it holds.
_base_: ../models/synthetic-hdl32e.yaml
name: real_floor
description: the shipped model, its drive stage fitted on the other real logs (leave one log out)
run: {seed: 7}
dataset:
  source: logs
  copies: 20
  logs: [tests/data/real/nuscenes-scene-0523, tests/data/real/kitti-raw-straight, tests/data/real/kitti-raw-stopping]
sample: {short_intervals: fewer_frames}
detector:
  params: {model: models/synthetic-hdl32e/default/model.fcm}   # paths from the repository's root
evaluation:
  mode: drive
variants:
  nuscenes:
    dataset.val_logs: [kitti-raw-straight, kitti-raw-stopping]
    dataset.test_logs: [nuscenes-scene-0523]
  kitti_straight:
    dataset.val_logs: [nuscenes-scene-0523, kitti-raw-stopping]
    dataset.test_logs: [kitti-raw-straight]
  kitti_stopping:
    dataset.val_logs: [nuscenes-scene-0523, kitti-raw-straight]
    dataset.test_logs: [kitti-raw-stopping]
