#!/usr/bin/env bash
# docs/RESULTS.md, "Fit on one dataset, test on another": the quickstart (its fitted
# motion_geometry), another synthetic world written as nuScenes (12 scenes of 10 s: seed 9,
# grades to 6 %, camber 3 %, 8 moving cars), then experiments/cross_dataset.yaml. About
# 5 minutes on 2 cores after the build.
set -euo pipefail
cd "$(dirname "$0")/.."
flowcalib=${FLOWCALIB:-build/bin/flowcalib}
"$flowcalib" run experiments/quickstart.yaml --variant motion_and_ground --out runs/quickstart > /dev/null
[[ -d runs/world_b/v1.0-synthetic ]] ||
  "$flowcalib" synth --out runs/world_b --scenes 12 --seconds 10 --seed 9 \
    --set max_grade=0.06 --set camber=0.03 --set moving_objects=8
"$flowcalib" run experiments/cross_dataset.yaml --out runs/cross_dataset
