# The paper's protocol in the reading that fits its counts best (docs/PROTOCOL.md section 3,
# docs/RESULTS.md): angles about the LiDAR's own axes (roll about its x, pitch about its y),
# one |angle| per sample shared by its perturbed axes (Eq. 1's single alpha_err), each split
# holding the paper's mix exactly, UNION's ground removal (III-B). The paper's network with
# its geometric features as the paper names them; the same features with our 7 scalars as a
# second block (`geometric_all`), the flow vectors and our motion cues, for the variants.
# Settings the paper does not give are ours: docs/PROTOCOL.md section 6 lists them.
_base_: synthetic.yaml
injection:
  exact_mix: true        # the default mix is the paper's counts (its Table 2)
  frame: lidar
  magnitude: per_sample
preprocessing:
  ground: union
features:
  - plugin: geometric                 # scalars: paper (14 + 3 x 72)
  - plugin: geometric
    name: geometric_all
    params: {scalars: all}            # 21 + 3 x 72: with our 7
  - plugin: flow_points
  - plugin: motion_cues
detector:
  plugin: flowcalib_net               # pos_weight none, threshold 0.5: the paper-neutral defaults
