#!/usr/bin/env bash
# ctest: `flowcalib slurm --submit` with 3 shards on a one-node Slurm cluster started here
# (scripts/slurm_local_cluster.sh); the merge job's tables must be those of one process,
# byte for byte. Installs slurm-wlm and munge when they are missing; exits 77 (a ctest skip)
# with the reason where no cluster can start.
set -euo pipefail
flowcalib=${1:?usage: three_shards.sh FLOWCALIB_BINARY}
repo=$(cd "$(dirname "$0")/../.." && pwd)
skip() { echo "SKIP: $*"; exit 77; }

if ! command -v sbatch > /dev/null || ! command -v munged > /dev/null; then
  [[ $(id -u) == 0 ]] && command -v apt-get > /dev/null || skip "slurm-wlm and munge are missing and cannot be installed (not root)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge > /dev/null || skip "apt-get install slurm-wlm munge failed"
fi
work=$(mktemp -d /tmp/flowcalib-slurm-test.XXXXXX)
cluster=$work/cluster
trap '"$repo/scripts/slurm_local_cluster.sh" stop "$cluster"; rm -rf "$work"' EXIT
"$repo/scripts/slurm_local_cluster.sh" start "$cluster" > "$work/start.txt" || {
  [[ $? == 3 ]] && skip "no one-node cluster here (see the line above)"; exit 1; }
export SLURM_CONF=$cluster/slurm.conf

experiment=$repo/tests/data/two_variants.yaml
# The merge job has 1 CPU, so 1 thread: the one-process run below fits with 1 as well.
"$flowcalib" slurm "$experiment" --shards 3 --cpus-per-task 1 --mem 1G --time 10 --out "$work/run" --submit
wait_for() {  # a job id: returns once it COMPLETED, fails on any other end
  local job=$1 state=
  for _ in $(seq 600); do
    state=$(scontrol show job "$job" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2)
    case $state in
      COMPLETED) return 0 ;;
      FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY)
        echo "job $job: $state"; tail -5 "$work"/run/slurm/*.out; return 1 ;;
    esac
    sleep 0.5
  done
  echo "job $job still $state after 300 s"; squeue; return 1
}
wait_for "$(awk '{print $4}' "$work/run/slurm/jobs.txt")"
for k in 0 1 2; do grep -q "shard $k/3 done" "$work/run/log.shard-$k-of-3.txt" || { echo "shard $k/3 did not finish"; exit 1; }; done
"$flowcalib" status "$work/run" | tee "$work/status.txt"
grep -q "12/12 samples done" "$work/status.txt"

"$flowcalib" run "$experiment" --set run.threads=1 --out "$work/one" > /dev/null 2>&1
compare_with_one_process() {
  for variant in with_ground motion_only; do
    cmp "$work/one/$variant/predictions.csv" "$work/run/$variant/predictions.csv"
    python3 -c 'import json, sys; a, b = (json.load(open(f))["metrics"] for f in sys.argv[1:]); sys.exit(a != b)' \
      "$work/one/$variant/metrics.json" "$work/run/$variant/metrics.json" || { echo "$variant: metrics differ"; exit 1; }
  done
}
compare_with_one_process

# A lost shard: its samples gone, resubmitted alone with a new merge (docs/CLUSTER.md).
rm -rf "$work"/run/with_ground "$work"/run/motion_only
for ((i = 1; i < 12; i += 3)); do rm "$work"/run/cache/*/"$i.rec"; done
"$flowcalib" status "$work/run" | grep -q "shard 1/3: 0/4 done; missing samples 1 4 7 10"
jobs=$("$work/run/slurm/submit.sh" 1)
wait_for "$(echo "$jobs" | awk '{print $4}')"
[[ $(grep -c "shard 1/3 done" "$work/run/log.shard-1-of-3.txt") == 2 ]] || { echo "shard 1/3 did not run again"; exit 1; }
compare_with_one_process
echo "slurm: 3 shards and the merge give the tables of one process, and so does shard 1 resubmitted alone"
