#!/usr/bin/env bash
# The test suite under AddressSanitizer, LeakSanitizer and UBSan (the `sanitize` preset: clang,
# -O2 with line tables, -fno-sanitize-recover=undefined,float-cast-overflow,
# tests/sanitize/lsan.supp). Any report fails the test it comes from.
# Usage: scripts/sanitize.sh [--all | --build-only] [ctest args], e.g. -R 'PCD header'.
# By default (CI's stage) it builds the unit tests, the command line and the plugins they load,
# and runs every test but those labelled release_only (tests/release_only/list.txt says why
# each is left out); --all builds everything and runs every test; --build-only only builds.
set -euo pipefail
cd "$(dirname "$0")/.."
build=(cmake --build --preset sanitize) tests=(-LE release_only) run_tests=true
case ${1:-} in
  --all) shift; build+=(--target all); tests=() ;;
  --build-only) shift; run_tests=false ;;
esac
scripts/setup.sh --tests --fuzz --no-build
cmake --preset sanitize > /dev/null
"${build[@]}"
$run_tests || exit 0
ctest --preset sanitize -j "$(nproc)" "${tests[@]}" "$@"
