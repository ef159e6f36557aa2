#!/usr/bin/env bash
# Set-up, then the quickstart experiment; prints its tables. Extra arguments go to `flowcalib run`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build/bin/flowcalib run experiments/quickstart.yaml --out runs/quickstart "$@"
