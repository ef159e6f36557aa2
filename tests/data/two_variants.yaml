# A tiny experiment of two variants on one flow (so a shard serves both): 3 scenes of 2.5 s,
# 12 samples, seen by a coarse LiDAR (360 columns a turn, a third of the default): the shard
# and Slurm tests run it cut and uncut and compare files, not accuracy.
name: two_variants
dataset: {source: synthetic, train_scenes: 2, test_scenes: 1, seconds: 2.5, azimuth_steps: 360}
sample: {frames: 3}
flow: {plugin: icp, params: {threads: 1}}
features: [{plugin: geometric}, {plugin: motion_cues}]
detector: {plugin: motion_geometry}
variants:
  with_ground: {}
  motion_only: {detector.params.use_ground: false}
