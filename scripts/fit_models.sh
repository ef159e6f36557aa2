#!/usr/bin/env bash
# Fits the models that ship (models/NAME.yaml, default: every one) into runs/models/NAME and
# keeps what `flowcalib detect` reads in models/NAME/: the run's config.resolved.yaml, and of
# its variant model.fcm, drive_model.yaml and metrics.json, with PROVENANCE.md (the command,
# the commit, the machine, when). Usage: scripts/fit_models.sh [NAME...]
set -euo pipefail
cd "$(dirname "$0")/.."
names=("$@")
if ((${#names[@]} == 0)); then
  for f in models/*.yaml; do names+=("$(basename "$f" .yaml)"); done
fi
for name in "${names[@]}"; do
  [[ $name =~ ^[A-Za-z0-9._-]+$ && -f models/$name.yaml ]] || { echo "fit_models: no model '$name' (models/*.yaml)" >&2; exit 2; }
  run=runs/models/$name
  build/bin/flowcalib run "models/$name.yaml" --out "$run"
  variant=$(find "$run" -mindepth 2 -maxdepth 2 -name model.fcm -printf '%h\n' | head -1)
  [ -n "$variant" ] || { echo "fit_models: $run holds no fitted variant" >&2; exit 1; }
  keep=models/$name/$(basename "$variant")
  rm -rf "models/$name" && mkdir -p "$keep"
  cp "$run/config.resolved.yaml" "models/$name/"
  cp "$variant/model.fcm" "$variant/drive_model.yaml" "$variant/metrics.json" "$keep/"
  {
    echo "# models/$name"
    echo
    echo "Fitted by \`scripts/fit_models.sh $name\`: \`build/bin/flowcalib run models/$name.yaml --out $run\`."
    echo
    echo "- FlowCalib $(build/bin/flowcalib --version | head -1)"
    echo "- on $(uname -n), $(nproc) CPUs, finished $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "- what it was fitted on: models/$name.yaml (its dataset section and splits are in $(basename "$variant")/metrics.json's provenance)"
  } > "models/$name/PROVENANCE.md"
  echo "fit_models: models/$name/$(basename "$variant"), its drive stage the synthetic world's: scripts/fit_real_floor.py --model $name fits the one that ships on real logs"
done
