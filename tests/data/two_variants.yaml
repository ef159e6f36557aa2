# A tiny experiment of two variants on one flow (so a shard serves both): 3 scenes of 2.5 s,
# 12 samples. The shard and Slurm tests run it cut and uncut.
name: two_variants
dataset: {source: synthetic, train_scenes: 2, test_scenes: 1, seconds: 2.5}
sample: {frames: 3}
flow: {plugin: icp, params: {threads: 1}}
features: [{plugin: geometric}, {plugin: motion_cues}]
detector: {plugin: motion_geometry}
variants:
  with_ground: {}
  motion_only: {detector.params.use_ground: false}
