# The drive protocol (docs/PROTOCOL.md section 7, ours): each test scene is one drive of
# 20 s holding one error drawn from the paper's mix; the drive stage (docs/DRIVE.md) fuses
# motion_geometry's keyframes and decides per axis. Variant `knock`: each test scene starts
# aligned and is knocked at a random time in its middle half (knock_cusum: the same with the
# CUSUM change detector, for comparison). About 7 minutes a mode on 2
# cores (411 s for the 2080 samples of drive; drive_capped reuses them); docs/RESULTS.md's
# figures are of scripts/drive_protocol.sh, the same with 200 drives.
_base_: _base/synthetic.yaml
name: drive
description: motion_geometry on icp flow, decisions over 20 s drives and knocks
dataset:
  train_scenes: 8
  val_scenes: 4      # the drive stage's floor is fitted on these (out of sample)
  test_scenes: 40
  seconds: 20.5      # keyframes at 0.5, 1.0, ... 20.0 s
flow:
  plugin: icp
  params: {threads: 1}
features:
  - plugin: motion_cues
detector:
  plugin: motion_geometry
  params: {calibrate: true, noise_fit: gaussian}   # sigmas right for weak evidence (docs/DRIVE.md)
evaluation:
  mode: drive
variants:
  drive: {}
  drive_capped:                 # the noise fit of every other figure in docs, for comparison
    detector.params.noise_fit: capped
  knock:
    evaluation.mode: knock
  knock_cusum:                  # the change detector before the GLR: a shift of change_deg only
    evaluation.mode: knock      # (reuses knock's samples)
    drive.change_detector: cusum
