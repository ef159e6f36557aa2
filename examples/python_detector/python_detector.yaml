# The quickstart with a third variant: a detector written in Python (cue_logistic.py, found
# beside this file) on the same icp flow, beside the quickstart's two in one table:
#   build/bin/flowcalib run examples/python_detector/python_detector.yaml
_base_: ../../experiments/quickstart.yaml
name: python_detector
description: the quickstart, and logistic regressions in numpy (cue_logistic.py) over its motion cues
variants:
  python_logistic:
    detector.plugin: python
    detector.params: {module: cue_logistic, class: CueLogistic, l2: 1.0}
