#!/usr/bin/env bash
# The test suite under AddressSanitizer and UBSan (the `sanitize` preset: RelWithDebInfo,
# -fno-sanitize-recover=undefined,float-cast-overflow, leaks on, tests/sanitize/lsan.supp).
# Any report fails the test it comes from. Usage: scripts/sanitize.sh [--ci] [ctest args],
# e.g. -R 'PCD header'; --ci leaves out the tests in tests/sanitize/heavy.txt (CI's time).
set -euo pipefail
cd "$(dirname "$0")/.."
args=()
if [[ ${1:-} == --ci ]]; then
  shift
  args=(-E "^($(sed -e 's/ *#.*//' -e '/^$/d' tests/sanitize/heavy.txt | paste -sd '|'))")
fi
scripts/setup.sh --tests --no-build
cmake --preset sanitize > /dev/null
cmake --build --preset sanitize
ctest --preset sanitize -j "$(nproc)" "${args[@]}" "$@"
