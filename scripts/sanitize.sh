#!/usr/bin/env bash
# The test suite under AddressSanitizer and UBSan (the `sanitize` preset: RelWithDebInfo,
# -fno-sanitize-recover=undefined, leaks on, tests/sanitize/lsan.supp). Any report fails the
# test it comes from. Usage: scripts/sanitize.sh [ctest args], e.g. -R 'PCD header'.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --tests --no-build
cmake --preset sanitize > /dev/null
cmake --build --preset sanitize
ctest --preset sanitize -j "$(nproc)" "$@"
