#!/usr/bin/env bash
# Set-up (with the test tools: Slurm, munge), then the whole test suite through ctest; the
# Slurm test starts its own one-node cluster and stops it.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --tests
ctest --preset release -j "$(nproc)" "$@"
