#!/usr/bin/env bash
# The paper's network trained on icp flow of other scenes, applied to paper_nsfp's 30 test
# samples under both flows (docs/RESULTS.md, "The paper's pipeline"). paper_nsfp's own 40
# training samples are too few to train it; these models see 1900 training and 380
# validation samples of a world with another seed (dataset.seed 2), so no test scene was
# seen in training. Run experiments/paper_nsfp.yaml into runs/paper_nsfp first: its cache
# holds the NSFP flows (90 minutes); this script adds about 8 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
flowcalib=${FLOWCALIB:-build/bin/flowcalib}
models=runs/icp_models_seed2
out=runs/paper_nsfp_icp_models
[[ -d runs/paper_nsfp/cache ]] || { echo "paper_nsfp_transfer: runs/paper_nsfp/cache missing: run experiments/paper_nsfp.yaml first" >&2; exit 1; }

other_world=(--set dataset.seed=2 --set dataset.train_scenes=100 --set dataset.val_scenes=20 --set dataset.test_scenes=4)
mkdir -p "$out"
cp -rn runs/paper_nsfp/cache "$out/"   # the flows are the same: reuse them, do not recompute
for model in flowcalib_net flowcalib_net_motion_cues; do
  "$flowcalib" run experiments/paper_protocol.yaml "${other_world[@]}" --variant "$model" --out "$models"
  for flow in nsfp icp; do
    "$flowcalib" run experiments/paper_nsfp.yaml --variant "${flow}_${model}" \
      --set "detector.params.model=$models/$model/model.fcm" --out "$out"
  done
done
python3 scripts/results_tables.py \
  "nsfp, trained on icp"="$out/nsfp_flowcalib_net" "icp, trained on icp"="$out/icp_flowcalib_net" \
  "nsfp, + cues"="$out/nsfp_flowcalib_net_motion_cues" "icp, + cues"="$out/icp_flowcalib_net_motion_cues"
