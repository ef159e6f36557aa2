#!/usr/bin/env bash
# docs/RESULTS.md's drive figures: experiments/drive.yaml with N test drives (default 200)
# of S seconds (default 20.5: keyframes up to 20 s) instead of 40, into runs/drive_N[_S];
# further arguments go to `flowcalib run` (e.g. --variant drive). 57 minutes on 2 cores
# for 200 drives of 20 s in both modes (8480 samples a mode, measured alongside other work).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-200}
seconds=${2:-20.5}
shift $(( $# < 2 ? $# : 2 ))
out="runs/drive_$n"
[[ "$seconds" == 20.5 ]] || out+="_$seconds"
build/bin/flowcalib run experiments/drive.yaml --set "dataset.test_scenes=$n" --set "dataset.seconds=$seconds" --out "$out" "$@"
