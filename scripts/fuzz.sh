#!/usr/bin/env bash
# Builds the readers' libFuzzer targets (tests/fuzz, the `fuzz` preset: clang, ASan + UBSan,
# -O1 with line tables) and runs each for FUZZ_SECONDS (default 25) from its seed corpus in
# tests/fuzz/corpus, FUZZ_JOBS targets at a time (default: one a CPU; a fuzzer uses one).
# A crash, a sanitizer report, a leak, an escaped exception, a hang past 10 s or more than
# 2 GiB fails the script; the input that did it is kept in build-fuzz/findings/TARGET/.
# Usage: scripts/fuzz.sh [TARGET...]   (default: every target); scripts/fuzz.sh --build-only
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-25} jobs=${FUZZ_JOBS:-$(nproc)}
for var in FUZZ_SECONDS:"$seconds" FUZZ_JOBS:"$jobs"; do
  [[ ${var#*:} =~ ^[1-9][0-9]{0,5}$ ]] || { echo "fuzz: ${var%%:*} must be a whole number from 1, not '${var#*:}'" >&2; exit 2; }
done
build_only=false
[[ ${1:-} == --build-only ]] && { build_only=true; shift; }
targets=("$@")
((${#targets[@]})) || targets=(kitti_bin nuscenes_bin pcd nuscenes_table table_rows experiment_yaml model_file cache_record log_files drive_model)
for t in "${targets[@]}"; do
  [ -d "tests/fuzz/corpus/$t" ] || { echo "fuzz: no target '$t' (tests/fuzz/corpus has: $(ls tests/fuzz/corpus | tr '\n' ' '))" >&2; exit 2; }
done
scripts/setup.sh --fuzz --no-build
cmake --preset fuzz > /dev/null
cmake --build --preset fuzz
$build_only && exit 0

# Fuzzes one target; its exit status goes to build-fuzz/fuzz_TARGET.status. New inputs go to
# build-fuzz/corpus (kept between runs), never into the repository's seeds.
fuzz_target() {
  local t=$1 status=0
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/findings/$t"
  build-fuzz/bin/fuzz_"$t" "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" -max_total_time="$seconds" -rss_limit_mb=2048 \
    -timeout=10 -max_len=65536 -artifact_prefix="build-fuzz/findings/$t/" -print_final_stats=1 > "build-fuzz/fuzz_$t.log" 2>&1 || status=$?
  echo "$status" > "build-fuzz/fuzz_$t.status"
}
for t in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
  fuzz_target "$t" &
done
wait

failed=()
for t in "${targets[@]}"; do
  log=build-fuzz/fuzz_$t.log
  if [ "$(cat "build-fuzz/fuzz_$t.status")" = 0 ]; then
    echo "fuzz: $t: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') inputs in ${seconds} s, no finding"
  else
    echo "fuzz: $t FAILED; the input is in build-fuzz/findings/$t, the report:" >&2
    grep -a -E -A25 'ERROR|runtime error|==[0-9]+==|terminate called|uncaught' "$log" | head -60 >&2
    failed+=("$t")
  fi
done
((${#failed[@]} == 0)) || { echo "fuzz: findings in ${failed[*]}" >&2; exit 1; }
