# Shared defaults: the synthetic world, the paper's sample builder and injection mix, our
# preprocessing (docs/PROTOCOL.md section 6 says whose each setting is). Experiments include
# this with `_base_: _base/synthetic.yaml`.
run:
  threads: 0          # one per CPU this process may use
  seed: 7             # seed of the injected errors
dataset:
  source: synthetic
  seed: 1
  train_scenes: 8
  test_scenes: 8
  seconds: 10
sample:
  frames: 5           # n_t over the 0.5 s keyframe interval, the keyframe last
preprocessing:
  max_range: 60
  ground_threshold: 0.15
  voxel: 0.3
injection:
  mix: [714, 112, 93, 117, 100, 109, 101, 321]   # the paper's evaluation set
