#!/usr/bin/env bash
# Builds the readers' libFuzzer targets (tests/fuzz, the `fuzz` preset: clang, ASan + UBSan)
# and runs each for FUZZ_SECONDS (default 25) from its seed corpus in tests/fuzz/corpus.
# A crash, a sanitizer report, a leak, an escaped exception, a hang past 10 s or more than
# 2 GiB fails the script; the input that did it is kept in build-fuzz/findings/TARGET/.
# Usage: scripts/fuzz.sh [TARGET...]   (default: every target)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --fuzz --no-build
cmake --preset fuzz > /dev/null
cmake --build --preset fuzz
seconds=${FUZZ_SECONDS:-25}
targets=("$@")
((${#targets[@]})) || targets=(kitti_bin nuscenes_bin pcd nuscenes_table table_rows experiment_yaml model_file cache_record)
failed=()
for t in "${targets[@]}"; do
  [ -d "tests/fuzz/corpus/$t" ] || { echo "fuzz: no target '$t' (tests/fuzz/corpus has: $(ls tests/fuzz/corpus | tr '\n' ' '))" >&2; exit 2; }
  work=build-fuzz/corpus/$t findings=build-fuzz/findings/$t
  mkdir -p "$work" "$findings"
  log=build-fuzz/fuzz_$t.log
  # New inputs go to build-fuzz/corpus (kept between runs), never into the repository's seeds.
  if build-fuzz/bin/fuzz_"$t" "$work" "tests/fuzz/corpus/$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
       -max_len=65536 -artifact_prefix="$findings/" -print_final_stats=1 > "$log" 2>&1; then
    echo "fuzz: $t: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') inputs in ${seconds} s, no finding"
  else
    echo "fuzz: $t FAILED; the input is in $findings, the report:" >&2
    grep -a -E -A25 'ERROR|runtime error|==[0-9]+==|terminate called|uncaught' "$log" | head -60 >&2
    failed+=("$t")
  fi
done
((${#failed[@]} == 0)) || { echo "fuzz: findings in ${failed[*]}" >&2; exit 1; }
