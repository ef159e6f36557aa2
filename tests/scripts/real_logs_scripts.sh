#!/usr/bin/env bash
# The scripts behind docs/RESULTS.md's "Real logs" figures, run on the real logs' first sweeps
# (tests/data/real): scripts/real_logs.py (as published and rotated, --cues, --arc, --leave-one-out)
# and scripts/drive_targets.py on experiments/real_logs.yaml's drives. Usage: SCRIPT FLOWCALIB SOURCE_DIR
set -euo pipefail
flowcalib=$1 source_dir=$2
source "$source_dir/tests/lib.sh" real-logs-scripts
cd "$source_dir"
real=tests/data/real
fail() { echo "real_logs_scripts: $1" >&2; cat "$work/out.txt" >&2; exit 1; }

scripts/real_logs.py --flowcalib "$flowcalib" $real/kitti-raw-straight >"$work/out.txt"
[ "$(grep -c '^| kitti-raw-straight |' "$work/out.txt")" = 4 ] || fail "expected 4 rows, as published and 3 rotations"
# Each rotated axis moves by 1 +- 0.15 degrees ("moved by", the last cell).
awk -F'|' '/\| (roll|pitch|yaw) \+1 \|/ { m = $(NF - 1) + 0; if (m < 0.85 || m > 1.15) bad = 1 } END { exit bad }' "$work/out.txt" ||
  fail "a 1 degree rotation did not move its axis by 1 +- 0.15"

scripts/real_logs.py --flowcalib "$flowcalib" --cues $real/*/ >"$work/out.txt"
grep -q "^| the model's reference | +0.15 | +0.01 | -1.19 | +0.42 | -0.94 | +0.01 | |" "$work/out.txt" || fail "no reference row of the shipped model"
[ "$(grep -c '^| \(kitti\|nuscenes\)' "$work/out.txt")" = 3 ] || fail "expected a row a log"

# From the poses alone: nuScenes' first two intervals, 6.2 and 6.0 m/s, chords within a degree of the arc model.
scripts/real_logs.py --arc $real/nuscenes-scene-0523 >"$work/out.txt"
grep -q '^| nuscenes-scene-0523 | 2 | 6.0 to 6.2 | [0-9.]* | [0-9.]* to [0-9.]* | -0\.[0-9]* to -0\.[0-9]* |$' "$work/out.txt" ||
  fail "no --arc row of nuScenes' first two intervals"

scripts/real_logs.py --flowcalib "$flowcalib" --leave-one-out $real/kitti-raw-straight $real/kitti-raw-stopping >"$work/out.txt"
[ "$(grep -c '| as published |' "$work/out.txt")" = 2 ] || fail "expected each log judged with the other's references"

"$flowcalib" -q run experiments/real_logs.yaml --variant nuscenes --set dataset.copies=4 --out "$work/run" >/dev/null
scripts/drive_targets.py "$work/run/nuscenes" >"$work/out.txt"
grep -q '^| run/nuscenes | [0-9]*/[0-9]* = ' "$work/out.txt" || fail "no row of drive targets"
echo "real_logs_scripts: the Real logs scripts run on the first sweeps of the development logs"
