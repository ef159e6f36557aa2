#!/usr/bin/env bash
# docs/RESULTS.md's drive figures: experiments/drive.yaml with N test drives (default 200)
# instead of 40, in drive and knock mode, into runs/drive_N. About 45 minutes on 2 cores
# for 200 (8480 samples a mode).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-200}
build/bin/flowcalib run experiments/drive.yaml --set "dataset.test_scenes=$n" --out "runs/drive_$n"
