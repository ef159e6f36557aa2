# icp and a flow estimator written in Python (nn_flow.py, found beside this file) side by
# side in one table, on a small synthetic dataset:
#   build/bin/flowcalib run examples/python_flow/python_flow.yaml
name: python_flow
dataset: {source: synthetic, train_scenes: 2, test_scenes: 2, seconds: 4}
sample: {frames: 3}
flow: {plugin: icp, params: {threads: 1}}
features: [{plugin: geometric}, {plugin: motion_cues}]
detector: {plugin: motion_geometry}
variants:
  icp: {}
  python_nn:
    flow.plugin: python
    flow.params: {module: nn_flow, class: NearestNeighbourFlow, iterations: 15}
