# motion_geometry and a detector written in Python (cue_logistic.py, found beside this
# file) side by side in one table, on a small synthetic dataset:
#   build/bin/flowcalib run examples/python_detector/python_detector.yaml
name: python_detector
dataset: {source: synthetic, train_scenes: 4, test_scenes: 2, seconds: 6}
sample: {frames: 3}
flow: {plugin: icp, params: {threads: 1}}
features: [{plugin: motion_cues}]
detector: {plugin: motion_geometry}
variants:
  motion_geometry: {}
  python_logistic:
    detector.plugin: python
    detector.params: {module: cue_logistic, class: CueLogistic, l2: 1.0}
