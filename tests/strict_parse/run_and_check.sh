#!/usr/bin/env bash
# ctest: a run with hostile variant names (quotes, commas, LaTeX specials) in keyframe and
# drive mode, its comparison and its plots in all three formats, a benchmark's JSON and a
# detect on a synthetic log; then every file they wrote is read by a strict parser
# (check_files.py). Usage: run_and_check.sh FLOWCALIB
set -euo pipefail
flowcalib=$1
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../lib.sh" strict
{ tiny_experiment strict 2 4.5; cat <<'YAML'; } > "$work/exp.yaml"
evaluation: {plots: [png, svg, pdf]}
variants:
  'say "hi", & $x_{1}^~\ 100%': {}
  plain: {detector.params.observable_sigma_deg: 0.8}
YAML
"$flowcalib" -q run "$work/exp.yaml" --out "$work/run" --sweep evaluation.mode=keyframe,drive > /dev/null
"$flowcalib" -q compare "$work/run" --out "$work/compare" --diff > /dev/null
"$flowcalib" -q plot "$work/run" --out "$work/plots" --format png,svg,pdf > /dev/null
"$flowcalib" bench synth --sweeps 4 --threads 2 --out "$work/bench/synth.json" > /dev/null
"$flowcalib" -q synth --out "$work/log" --scenes 1 --seconds 4.5 --misalign 0,0,1.5 > /dev/null
"$flowcalib" -q detect --model "$work/run/plain_mode=drive" --nuscenes "$work/log" --nuscenes-version v1.0-synthetic \
  --out "$work/detect" > /dev/null
rm -rf "$work/log"  # the synthetic dataset is input, not output
python3 "$here/check_files.py" "$work/run" "$work/compare" "$work/plots" "$work/bench" "$work/detect"

# The checker itself fails on what it must catch.
bad=$work/bad
for case in 'csv:a,b\n1,2,3' 'json:{"x": NaN}' 'tex:\\begin{tabular}{lr}\na & b & c \\\\' 'svg:<svg><g></svg>' 'png:not a png'; do
  rm -rf "$bad" && mkdir -p "$bad"
  printf "${case#*:}" > "$bad/f.${case%%:*}"
  if python3 "$here/check_files.py" "$bad" > /dev/null 2>&1; then echo "check_files.py passed a bad .${case%%:*}"; exit 1; fi
done
echo "check_files.py refuses a ragged CSV, NaN in JSON, a ragged tabular, broken SVG and PNG"
