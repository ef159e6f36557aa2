# The quickstart with a third variant: its flow from an estimator written in Python
# (nn_flow.py, found beside this file), beside the two on icp in one table:
#   build/bin/flowcalib run examples/python_flow/python_flow.yaml
_base_: ../../experiments/quickstart.yaml
name: python_flow
description: the quickstart, and motion_geometry on the flow of a numpy estimator (nn_flow.py)
variants:
  python_nn:
    flow.plugin: python
    flow.params: {module: nn_flow, class: NearestNeighbourFlow, iterations: 15}
