#!/usr/bin/env bash
# ctest: a run killed (SIGKILL) at five moments and then run to its end writes the same
# predictions and metrics as a run never interrupted (the timing fields aside), and leaves no
# temporary file. The moments are fixed, so that a failure reproduces; each kill lands later
# in the work, as the cache keeps what the earlier attempts finished.
# Usage: kill_and_resume.sh FLOWCALIB
set -euo pipefail
flowcalib=$1
source "$(dirname "$0")/../lib.sh" crash
{ tiny_experiment crash 3 6; echo "variants: {with_ground: {}, motion_only: {detector.params.use_ground: false}}"; } > "$work/exp.yaml"
"$flowcalib" -q run "$work/exp.yaml" --out "$work/whole" > /dev/null
for delay in 0.3 0.7 1.2 1.8 2.5; do
  "$flowcalib" -q run "$work/exp.yaml" --out "$work/killed" > /dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -KILL "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
done
"$flowcalib" -q run "$work/exp.yaml" --out "$work/killed" > /dev/null
for variant in with_ground motion_only; do
  cmp "$work/whole/$variant/predictions.csv" "$work/killed/$variant/predictions.csv"
  python3 -c 'import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
sys.exit(0 if a["metrics"] == b["metrics"] and a["test_samples"] == b["test_samples"] else "metrics differ")' \
    "$work/whole/$variant/metrics.json" "$work/killed/$variant/metrics.json"
done
left=$(find "$work/killed" -name '*.tmp*' -o -name '.incomplete')
[[ -z $left ]] || { echo "left behind: $left"; exit 1; }
echo "killed at 5 moments, then resumed: the same predictions and metrics as one uninterrupted run"
