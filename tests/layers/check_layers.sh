#!/usr/bin/env bash
# check_layers.sh BUILD_DIR CASES: builds each target of CASES ("TARGET compiles|fails HEADER")
# and checks the outcome; a failure must be the header not found, not some other error.
set -uo pipefail
build=$1 cases=$2
bad=0 checked=0
while read -r target expected header; do
  output=$(cmake --build "$build" --target "$target" 2>&1)
  status=$?
  checked=$((checked + 1))
  if [[ $expected == compiles && $status -ne 0 ]]; then
    echo "$target: expected to compile, failed:"; echo "$output" | grep -m3 error; bad=1
  elif [[ $expected == fails && ( $status -eq 0 || $output != *"$header: No such file or directory"* ) ]]; then
    echo "$target: expected '$header' not to be found (status $status):"; echo "$output" | grep -m3 error; bad=1
  fi
done < "$cases"
echo "$checked layer includes checked"
[[ $checked -eq 64 ]] || { echo "expected 64 cases"; bad=1; }
exit $bad
