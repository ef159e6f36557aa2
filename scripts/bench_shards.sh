#!/usr/bin/env bash
# Local shards against one process (docs/CLUSTER.md): an experiment run as one process with
# T threads, and as T shards at once, each pinned to one CPU (taskset, so `threads: 0` is 1)
# followed by the merge run, from an empty cache each time; alternated for ROUNDS rounds
# (this VM's speed drifts). Prints JSON, also written to OUT when given.
#   scripts/bench_shards.sh [EXPERIMENT] [ROUNDS] [OUT]   (quickstart.yaml, 2 rounds)
set -euo pipefail
cd "$(dirname "$0")/.."
experiment=${1:-experiments/quickstart.yaml}
rounds=${2:-2}
out=${3:-}
flowcalib=${FLOWCALIB:-build/bin/flowcalib}
cpus=$(nproc)
work=$(mktemp -d /tmp/flowcalib-bench-shards.XXXXXX)
trap 'rm -rf "$work"' EXIT
command -v taskset > /dev/null || { echo "bench_shards: taskset (util-linux) is needed to pin the shards" >&2; exit 1; }

now() { date +%s.%N; }
one_process() {
  rm -rf "$work/one"
  "$flowcalib" run "$experiment" --set "run.threads=$cpus" --out "$work/one" > /dev/null 2>&1
}
shards_then_merge() {
  rm -rf "$work/sharded"
  local pids=()
  for ((k = 0; k < cpus; k++)); do
    taskset -c "$k" "$flowcalib" run "$experiment" --out "$work/sharded" --shard "$k/$cpus" > /dev/null 2>&1 &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid"; done
  "$flowcalib" run "$experiment" --set "run.threads=$cpus" --out "$work/sharded" > /dev/null 2>&1
}

one=() sharded=()
for ((r = 0; r < rounds; r++)); do
  t0=$(now); one_process; t1=$(now); shards_then_merge; t2=$(now)
  one+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')")
  sharded+=("$(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%.2f", b - a }')")
done
same=true
for f in "$work"/one/*/predictions.csv; do cmp -s "$f" "$work/sharded/${f#"$work"/one/}" || same=false; done
list() { local IFS=,; echo "$*"; }
ratio=$(awk -v a="$(list "${sharded[@]}")" -v b="$(list "${one[@]}")" \
  'BEGIN { n = split(a, x, ","); split(b, y, ","); for (i = 1; i <= n; i++) { s += x[i]; t += y[i] } printf "%.4f", s / t }')
json=$(printf '{"experiment": "%s", "cpus": %d, "rounds": %d, "one_process_s": [%s], "shards_and_merge_s": [%s], "ratio": %s, "same_predictions": %s}' \
  "$experiment" "$cpus" "$rounds" "$(list "${one[@]}")" "$(list "${sharded[@]}")" "$ratio" "$same")
echo "$json"
[[ -z $out ]] || echo "$json" > "$out"
